"""A parametric kick of the Nao, played by the walking engine from standing.

The kick is a motion in the walk frame of the stance it starts from, in phases whose
durations and poses are :class:`KickParams` (the values CMA-ES tunes):

1. *shift*: the torso moves sideways over the support foot (``shift`` beyond its ankle line),
   so that the kicking foot carries no weight;
2. *lift*: the kicking ankle rises to ``lift_height`` and draws back by ``retract``;
3. *swing*: it swings forward to ``reach`` ahead of its standing spot at ``kick_height``, in
   ``swing_time``: the fast part, that meets the ball;
4. *return* and *land*: back over its standing spot, then down onto it;
5. *unshift*: the torso back to the middle of the feet.

Each pose is reached along a smooth step (zero velocity at the keyframes), the support foot
stays planted, both soles stay parallel to the ground, and the leg inverse kinematics turns the
poses into joint angles (:func:`~soccer_marl.walking.leg_targets.leg_angles`, the walk's own).
The kick direction turns the swing (and the kicking foot) by up to ``max_direction`` about the
vertical. The support leg's ankle takes the walk's balance feedback on the perceived torso
orientation. The engine hands over to the motion when it stands, and takes the robot back when
the motion ends (:meth:`WalkingEngine.kick <soccer_marl.walking.engine.WalkingEngine.kick>`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from soccer_marl.config import load
from soccer_marl.walking.leg_targets import SIDES, leg_angles
from soccer_marl.walking.pose2d import Pose2D

Side = str


@dataclass(frozen=True)
class KickParams:
    """The kick's timing (s) and poses (m, rad); the defaults are a hand-set start for tuning."""

    shift_time: float = 0.6
    shift: float = 0.012  # torso centre beyond the support ankle's line, sideways
    lift_time: float = 0.35
    lift_height: float = 0.07  # kicking ankle above its standing height
    retract: float = 0.06  # ... drawn back behind its standing spot
    swing_time: float = 0.08
    reach: float = 0.14  # the swing's end, ahead of the standing spot
    kick_height: float = 0.04
    return_time: float = 0.3
    land_time: float = 0.3
    unshift_time: float = 0.6
    max_direction: float = 0.5  # rad: the most the swing turns from straight ahead

    def validate(self) -> None:
        """ValueError naming the first setting out of range."""
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ValueError(f"kick {f.name} must be a non-negative number, got {value!r}")
        for name in ("shift_time", "lift_time", "swing_time", "return_time", "land_time",
                     "unshift_time"):
            if getattr(self, name) <= 0:
                raise ValueError(f"kick {name} must be positive, got {getattr(self, name)}")
        if self.kick_height > self.lift_height:
            raise ValueError("kick kick_height must not exceed lift_height")

    @property
    def duration(self) -> float:
        """The whole motion's length (s)."""
        return (self.shift_time + self.lift_time + self.swing_time + self.return_time
                + self.land_time + self.unshift_time)


def load_kick_params(path: str | None = "kick/default.yaml", **overrides: float) -> KickParams:
    """The shipped kick (or the YAML at ``path``, a path or relative to ``configs/``; None: the
    code defaults) with ``overrides``; unknown keys raise ConfigError."""
    params = load(KickParams, path, **overrides)
    params.validate()
    return params


def smooth(u: float) -> float:
    """The smooth step 3u^2 - 2u^3 of ``u`` clipped to [0, 1]."""
    u = min(max(u, 0.0), 1.0)
    return u * u * (3.0 - 2.0 * u)


class KickMotion:
    """One kick, from the stance ``torso`` with the feet ``feet`` (walk frame), by ``side``'s
    foot toward ``direction`` (rad from the torso's heading); :meth:`targets` per cycle."""

    def __init__(self, params: KickParams, side: Side, direction: float, torso: Pose2D,
                 centre: tuple[float, float], feet: dict[Side, Pose2D],
                 legs: dict[Side, object], walk: np.ndarray) -> None:
        """``centre``: the standing torso centre (walk frame); ``legs``: both legs'
        :class:`~soccer_marl.walking.kinematics.LegGeometry`; ``walk``: the engine's
        :data:`~soccer_marl.walking.leg_targets.WALK` record."""
        if side not in SIDES:
            raise ValueError(f"kick side must be 'left' or 'right', got {side!r}")
        if not math.isfinite(direction):
            raise ValueError(f"kick direction must be finite, got {direction!r}")
        self.params = params
        self.side = side
        self.support = "right" if side == "left" else "left"
        self.direction = min(max(direction, -params.max_direction), params.max_direction)
        self.torso = torso
        self.centre = centre
        self.feet = dict(feet)
        self.time = 0.0
        self._walk = walk[0]
        self._legs = legs
        k = self._walk
        self._lean = (float(k["lean"][0]), float(k["lean"][1]))

    @property
    def done(self) -> bool:
        return self.time >= self.params.duration - 1e-9

    def _poses(self, t: float) -> tuple[float, float, float]:
        """(torso's sideways shift toward the support foot as a share of the way over it,
        kicking ankle's displacement along the swing, its height) at time ``t``."""
        p = self.params
        t1 = p.shift_time
        t2 = t1 + p.lift_time
        t3 = t2 + p.swing_time
        t4 = t3 + p.return_time
        t5 = t4 + p.land_time
        shift = smooth(t / t1) - smooth((t - t5) / p.unshift_time)
        if t < t2:
            k = smooth((t - t1) / p.lift_time)
            return shift, -p.retract * k, p.lift_height * k
        if t < t3:
            k = smooth((t - t2) / p.swing_time)
            return (shift, -p.retract + (p.reach + p.retract) * k,
                    p.lift_height + (p.kick_height - p.lift_height) * k)
        if t < t4:
            k = smooth((t - t3) / p.return_time)
            return shift, p.reach * (1.0 - k), p.kick_height + (p.lift_height - p.kick_height) * k
        k = smooth((t - t4) / p.land_time)
        return shift, 0.0, p.lift_height * (1.0 - k)

    def targets(self, dt: float, roll: float, pitch: float, gyro_roll: float,
                gyro_pitch: float, out: np.ndarray, index: np.ndarray) -> None:
        """Advance ``dt`` and write the leg joint targets for its end into ``out[index]`` (the
        engine's leg order: lj1..lj6 of the left leg, then the right)."""
        self.time = min(self.time + dt, self.params.duration)
        share, along, up = self._poses(self.time)
        w, torso = self._walk, self.torso
        support = self.feet[self.support]
        sup = torso.relative_to(support)  # the torso seen from the support ankle
        lateral = -share * math.copysign(abs(sup.y) + self.params.shift, sup.y)  # over it
        yaw = torso.theta
        tx = self.centre[0] - math.sin(yaw) * lateral
        ty = self.centre[1] + math.cos(yaw) * lateral
        cp, sp = self._lean
        kick = self.feet[self.side]
        heading = kick.theta + self.direction
        kx = kick.x + along * math.cos(heading)
        ky = kick.y + along * math.sin(heading)
        pitch_err = pitch - w["torso_pitch"]
        ankle_pitch = w["ankle_pitch_gain"] * pitch_err + w["gyro_pitch_gain"] * gyro_pitch
        ankle_roll = w["ankle_roll_gain"] * roll + w["gyro_roll_gain"] * gyro_roll
        for leg, side in enumerate(SIDES):
            if side == self.side:
                px, py, height, theta = kx, ky, up, heading
            else:
                px, py, height, theta = support.x, support.y, 0.0, support.theta
            geometry = self._legs[side]
            q = leg_angles(geometry.ik_constants, geometry.ankle_height,  # type: ignore[attr-defined]
                           float(w["walk_height"]), cp, sp, yaw, tx, ty, px, py, height, theta)
            o = 6 * leg
            for j in range(6):
                out[index[o + j]] = q[j]
            if side == self.support:
                out[index[o + 4]] += ankle_pitch
                out[index[o + 5]] += ankle_roll
