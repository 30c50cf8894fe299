"""Planar poses (x, y, theta) on the ground: composition, inverse and interpolation."""

from __future__ import annotations

import math
from typing import NamedTuple


def wrap_angle(a: float) -> float:
    """``a`` wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class Pose2D(NamedTuple):
    """A pose on the ground plane: position (m) and heading (rad)."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0

    def compose(self, other: Pose2D) -> Pose2D:
        """``other`` (given in this pose's frame) expressed in the parent frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(self.x + c * other.x - s * other.y, self.y + s * other.x + c * other.y,
                      self.theta + other.theta)

    def inverse(self) -> Pose2D:
        """The parent frame expressed in this pose's frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(-c * self.x - s * self.y, s * self.x - c * self.y, -self.theta)

    def relative_to(self, base: Pose2D) -> Pose2D:
        """This pose expressed in the frame of ``base``."""
        return base.inverse().compose(self)

    def point(self, dx: float, dy: float) -> tuple[float, float]:
        """The parent-frame coordinates of the point (dx, dy) of this pose's frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return self.x + c * dx - s * dy, self.y + s * dx + c * dy
