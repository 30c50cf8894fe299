"""The RoboCup 3D ball: radius 0.042 m, mass 0.026 kg, with rolling resistance."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

BALL_RADIUS = 0.042
BALL_MASS = 0.026
GRAVITY = 9.81


@dataclass(frozen=True)
class BallConfig:
    """The ball and how fast it stops rolling.

    ``rolling_deceleration`` (m/s^2) is what a freely rolling ball loses per second; MuJoCo's
    rolling-friction coefficient (a length) is derived from it for a solid sphere:
    ``a = mu_roll * g / (1.4 r)``. The default 0.5 m/s^2 stops a ball rolling at 1 m/s in 1.0 m
    (see docs/physics.md for the figure's source).
    """

    radius: float = BALL_RADIUS
    mass: float = BALL_MASS
    rolling_deceleration: float = 0.5
    sliding_friction: float = 0.8
    torsional_friction: float = 0.005

    def validate(self) -> None:
        for name in ("radius", "mass", "rolling_deceleration", "sliding_friction"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"ball {name} must be positive, got {value!r}")

    @property
    def rolling_friction(self) -> float:
        """MuJoCo's rolling friction coefficient (m) giving ``rolling_deceleration``."""
        return self.rolling_deceleration * 1.4 * self.radius / GRAVITY

    def stopping_distance(self, speed: float) -> float:
        """Distance (m) a ball rolling at ``speed`` (m/s) covers before it stops."""
        return speed * speed / (2.0 * self.rolling_deceleration)


def build_ball(worldbody: ET.Element, config: BallConfig, pos: tuple[float, float]) -> None:
    """Append the ball (a free body named ``ball``) to ``worldbody``."""
    body = ET.SubElement(worldbody, "body", name="ball",
                         pos=f"{pos[0]:.9g} {pos[1]:.9g} {config.radius:.9g}")
    ET.SubElement(body, "freejoint", name="ball")
    ET.SubElement(body, "geom", name="ball", type="sphere", size=f"{config.radius:.9g}",
                  mass=f"{config.mass:.9g}", condim="6", rgba="1 0.95 0.9 1",
                  priority="1",
                  friction=f"{config.sliding_friction:.9g} {config.torsional_friction:.9g} "
                           f"{config.rolling_friction:.9g}",
                  contype="1", conaffinity="1")
