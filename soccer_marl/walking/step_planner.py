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

from soccer_marl.jit import clamp, kernel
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


def saturate(request: tuple[float, float, float],
             limits: tuple[float, float, float, float]) -> tuple[float, float, float]:
    """``request`` clipped to ``limits`` (:attr:`WalkParams.limits`); combined requests are
    scaled into the ellipsoid of the limits, so that forward, sideways and turning steps never
    all peak together."""
    fwd, back, side, turn = limits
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
        """The request clipped to the limits (:func:`saturate`)."""
        return saturate(request, self._limits)

    def accelerate(self, request: tuple[float, float, float],
                   period: float) -> tuple[float, float, float]:
        """Move the planned velocity toward the saturated request by at most the acceleration
        bounds over one step of ``period`` seconds."""
        p = self.params
        self.velocity = accelerated(*self.velocity, *self.saturate(request), p.accel_forward,
                                    p.decel_forward, p.accel_sideways, p.accel_turn, period)
        return self.velocity

    def plan(self, request: tuple[float, float, float], support: Side, support_foot: Pose2D,
             swing_foot: Pose2D, torso: Pose2D, period: float,
             correction: tuple[float, float] = (0.0, 0.0)) -> StepPlan:
        """The next step of duration ``period`` with ``support`` on the ground, starting from
        the current poses; ``correction`` (m, torso frame) moves the landing of the swing foot
        (the stepping strategy of balance)."""
        vx, vy, vt = self.accelerate(request, period)
        sign = 1.0 if other(support) == "left" else -1.0
        *torso_end, sx, sy, st = landing(*torso, vx, vy, vt, period, sign,
                                         self.params.foot_separation, *correction)
        return StepPlan(support, support_foot, swing_foot, Pose2D(sx, sy, st), torso,
                        Pose2D(*torso_end), (vx, vy, vt))


@kernel
def accelerated(vx: float, vy: float, vt: float, tx: float, ty: float, tt: float,
                accel_forward: float, decel_forward: float, accel_sideways: float,
                accel_turn: float, period: float) -> tuple[float, float, float]:
    """The planned velocity ``(vx, vy, vt)`` moved toward the saturated request ``(tx, ty,
    tt)`` by at most the acceleration bounds times ``period`` (:meth:`StepPlanner.accelerate`,
    compiled: the walking engine's step boundary calls it too)."""
    slowing = abs(tx) < abs(vx) or tx * vx < 0
    bx = (decel_forward if slowing else accel_forward) * period
    by, bt = accel_sideways * period, accel_turn * period
    return (vx + clamp(tx - vx, -bx, bx), vy + clamp(ty - vy, -by, by),
            vt + clamp(tt - vt, -bt, bt))


@kernel
def landing(x: float, y: float, theta: float, vx: float, vy: float, vt: float, period: float,
            sign: float, foot_separation: float, dx: float,
            dy: float) -> tuple[float, float, float, float, float, float]:
    """The torso's pose at the end of a step of ``period`` at the planned velocity from
    ``(x, y, theta)``, and where the swing foot lands (``sign``: +1 swinging the left foot,
    -1 the right; ``(dx, dy)``: the balance correction, torso frame): both as (x, y, theta),
    as :meth:`StepPlanner.plan` places them."""
    c, s = math.cos(theta), math.sin(theta)
    ox, oy = vx * period, vy * period  # Pose2D.compose of the step's displacement
    ex, ey, et = x + c * ox - s * oy, y + s * ox + c * oy, theta + vt * period
    lead_y = vy * period if vy * sign > 0 else 0.0
    lead_t = vt * period if vt * sign > 0 else 0.0
    if sign * dy < 0:  # never step across the support foot
        dy = 0.0
    fx, fy = vx * period / 2 + dx, sign * foot_separation + lead_y + dy
    c, s = math.cos(et), math.sin(et)
    return ex, ey, et, ex + c * fx - s * fy, ey + s * fx + c * fy, et + lead_t
