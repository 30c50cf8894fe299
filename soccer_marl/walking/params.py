"""Parameters of the omnidirectional walking engine (``configs/walk/*.yaml`` override them)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from soccer_marl.config import load

#: A walking request: (ux, uy, utheta) in m/s, m/s and rad/s.
Request = tuple[float, float, float]

#: ITAndroids' request limits: 0.9 m/s forward, 0.4 m/s sideways, 300 deg/s turning.
REQUEST_LIMITS = (0.9, 0.4, math.radians(300.0))


@dataclass(frozen=True)
class WalkParams:
    """Everything that shapes the gait. Lengths in metres, times in seconds, angles in radians.

    Geometry is of the walk frame: the ground is z = 0, feet are placed by their ankle points,
    the torso centre moves at ``walk_height``; the LIPM's CoM sits ``com_offset_x`` ahead of and
    at ``com_height`` above the ground under the torso centre.
    """

    # timing
    step_period: float = 0.2  # one step (half a walk cycle)
    double_support_ratio: float = 0.1  # fraction of a step with both feet down, split in two
    # geometry
    walk_height: float = 0.35  # torso centre above the ground while walking
    com_height: float = 0.26  # LIPM height z_c
    com_offset_x: float = 0.01  # CoM ahead of the torso centre
    foot_separation: float = 0.055  # lateral ankle offset from the torso centre line
    step_height: float = 0.02  # swing-foot lift
    swing_ramp: float = 0.15  # fraction of the swing spent accelerating (and decelerating)
    torso_pitch: float = 0.0  # forward lean of the torso
    # ZMP on the support foot, relative to its ankle (x forward, y outward)
    zmp_x_start: float = 0.02
    zmp_x_end: float = 0.02
    zmp_y: float = 0.0  # positive: ZMP outside the ankle line
    # largest shift of the single-support ZMP (x; half of it in y) that keeps the CoM velocity
    # continuous between steps; 0 solves each step with CoM positions only
    zmp_shift_max: float = 0.0
    # fraction of a CoM velocity mismatch at a step boundary spread smoothly over the new step
    velocity_blend: float = 1.0
    # engine limits on the request (tighter than REQUEST_LIMITS where stability needs it)
    max_forward: float = 0.9
    max_backward: float = 0.4
    max_sideways: float = 0.4
    max_turn: float = math.radians(300.0)
    # bounded acceleration of the planned velocity (m/s^2, m/s^2, rad/s^2), applied per step;
    # slowing down a forward walk has its own bound
    accel_forward: float = 0.5
    decel_forward: float = 0.5
    accel_sideways: float = 0.5
    accel_turn: float = 4.0
    # balance feedback on the perceived torso orientation and rate
    ankle_pitch_gain: float = 0.0  # rad of ankle pitch per rad of torso pitch error
    ankle_roll_gain: float = 0.0
    hip_roll_gain: float = 0.0
    gyro_pitch_gain: float = 0.0  # rad per rad/s
    gyro_roll_gain: float = 0.0
    # stepping strategy: the swing foot lands further along the perceived fall direction
    step_pitch_gain: float = 0.0  # m of forward step per rad of torso pitch error
    step_pitch_rate_gain: float = 0.0  # m per rad/s of pitch rate
    step_roll_gain: float = 0.0  # m of sideways step per rad of torso roll
    step_roll_rate_gain: float = 0.0  # m per rad/s of roll rate
    # perceived tilt (rad) beyond which a step is planned toward a zero request
    tilt_slowdown: float = 1.0
    # swing-leg shaping
    swing_hip_roll: float = 0.0  # extra outward hip roll of the swing leg at mid-swing

    def validate(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not math.isfinite(value):
                raise ValueError(f"walk parameter {f.name} must be finite, got {value!r}")
        if not 0.06 <= self.step_period <= 1.0:
            raise ValueError(f"step_period must be in [0.06, 1.0] s, got {self.step_period}")
        if not 0.0 < self.double_support_ratio < 0.9:
            raise ValueError("double_support_ratio must be in (0, 0.9)")
        if not 0.0 < self.swing_ramp <= 0.5:
            raise ValueError("swing_ramp must be in (0, 0.5]")
        for name in ("walk_height", "com_height", "foot_separation", "step_height",
                     "max_forward", "max_backward", "max_sideways", "max_turn",
                     "accel_forward", "decel_forward", "accel_sideways", "accel_turn"):
            if getattr(self, name) <= 0:
                raise ValueError(f"walk parameter {name} must be positive")

    @property
    def limits(self) -> tuple[float, float, float, float]:
        """(forward, backward, sideways, turn) limits: the engine's and ITAndroids', whichever
        is tighter."""
        fx, fy, ft = REQUEST_LIMITS
        return (min(self.max_forward, fx), min(self.max_backward, fx),
                min(self.max_sideways, fy), min(self.max_turn, ft))


def load_walk_params(path: str | None = "walk/default.yaml", **overrides: float) -> WalkParams:
    """The shipped defaults (or the YAML at ``path``; None for the code defaults), with
    ``overrides``. Unknown keys raise ConfigError."""
    return load(WalkParams, path, **overrides)
