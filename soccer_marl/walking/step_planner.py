"""Step planner: from the walking request, the torso and swing-foot poses at the end of a step.

The request is saturated (ITAndroids' limits and the engine's own), then the planned velocity
moves toward it by at most the acceleration bound times the step period per step, so a large
change of request takes several steps. Each step moves the torso by the planned velocity times
the step period. The swing foot lands beside the torso's end pose; a foot that leads a
sideways or turning motion lands one step further ahead, so the trailing foot never has to cross
it and the hip yaw-pitch joint, which in SimSpark only opens each foot outward, is never asked to
turn a foot inward.
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

from soccer_marl.walking.params import WalkParams
from soccer_marl.walking.pose2d import Pose2D

Side = Literal["left", "right"]


def other(side: Side) -> Side:
    """The other foot."""
    return "right" if side == "left" else "left"


class StepPlan(NamedTuple):
    """One step: the support foot stays; the swing foot and the torso move start -> end."""

    support: Side
    support_foot: Pose2D
    swing_start: Pose2D
    swing_end: Pose2D
    torso_start: Pose2D
    torso_end: Pose2D
    velocity: tuple[float, float, float]

    @property
    def swing(self) -> Side:
        return other(self.support)


class StepPlanner:
    """Saturates requests, bounds the acceleration, and places footsteps."""

    def __init__(self, params: WalkParams) -> None:
        self.params = params
        self._limits = params.limits
        self.velocity = (0.0, 0.0, 0.0)

    def reset(self) -> None:
        """Forget the planned velocity (the robot stands)."""
        self.velocity = (0.0, 0.0, 0.0)

    def saturate(self, request: tuple[float, float, float]) -> tuple[float, float, float]:
        """The request clipped to the limits; combined requests are scaled into the ellipsoid
        of the limits, so that forward, sideways and turning steps never all peak together."""
        fwd, back, side, turn = self._limits
        ux, uy, ut = float(request[0]), float(request[1]), float(request[2])
        if not (math.isfinite(ux) and math.isfinite(uy) and math.isfinite(ut)):
            raise ValueError(f"walking request must be finite, got {request!r}")
        ux = min(max(ux, -back), fwd)
        uy = min(max(uy, -side), side)
        ut = min(max(ut, -turn), turn)
        norm = math.sqrt((ux / (fwd if ux >= 0 else back)) ** 2 + (uy / side) ** 2
                         + (ut / turn) ** 2)
        if norm > 1.0:
            ux, uy, ut = ux / norm, uy / norm, ut / norm
        return ux, uy, ut

    def accelerate(self, request: tuple[float, float, float],
                   period: float) -> tuple[float, float, float]:
        """Move the planned velocity toward the saturated request by at most the acceleration
        bounds over one step of ``period`` seconds."""
        p = self.params
        tx, ty, tt = self.saturate(request)
        vx, vy, vt = self.velocity
        slowing = abs(tx) < abs(vx) or tx * vx < 0
        bx = (p.decel_forward if slowing else p.accel_forward) * period
        by, bt = p.accel_sideways * period, p.accel_turn * period
        self.velocity = (vx + min(max(tx - vx, -bx), bx), vy + min(max(ty - vy, -by), by),
                         vt + min(max(tt - vt, -bt), bt))
        return self.velocity

    def plan(self, request: tuple[float, float, float], support: Side, support_foot: Pose2D,
             swing_foot: Pose2D, torso: Pose2D, period: float,
             correction: tuple[float, float] = (0.0, 0.0)) -> StepPlan:
        """The next step of duration ``period`` with ``support`` on the ground, starting from
        the current poses; ``correction`` (m, torso frame) moves the landing of the swing foot
        (the stepping strategy of balance)."""
        p = self.params
        vx, vy, vt = self.accelerate(request, period)
        torso_end = torso.compose(Pose2D(vx * period, vy * period, vt * period))
        swing_side = other(support)
        sign = 1.0 if swing_side == "left" else -1.0
        lead_y = vy * period if vy * sign > 0 else 0.0
        lead_t = vt * period if vt * sign > 0 else 0.0
        dx, dy = correction
        if sign * dy < 0:  # never step across the support foot
            dy = 0.0
        swing_end = torso_end.compose(Pose2D(vx * period / 2 + dx,
                                             sign * p.foot_separation + lead_y + dy, lead_t))
        return StepPlan(support, support_foot, swing_foot, swing_end, torso, torso_end,
                        (vx, vy, vt))
