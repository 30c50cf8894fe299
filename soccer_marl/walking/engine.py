"""The ZMP/LIPM omnidirectional walking engine, ticking once per 20 ms cycle.

Each step: the step planner chooses the torso and swing-foot poses at the step's end; the CoM
follows the analytic LIPM solution for a ZMP path that runs from the middle of the feet onto the
support foot (first half of the double support), along the support foot (single support), and to
the middle of the feet again (second half of the double support); the swing foot moves during
single support; the analytic inverse kinematics turns torso and feet into leg joint angles. The
engine only sees what a robot senses (its percept): torso orientation and rates feed a small
balance correction; it never reads the simulator's ground truth. Its own odometry lives in the
*walk frame*, the ground frame in which the feet are planted.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal

import numpy as np

from soccer_marl.jit import bound
from soccer_marl.physics_config import CYCLE_DT
from soccer_marl.robot.description import NaoParams, joint_names, robot_type
from soccer_marl.robot.poses import STAND_DEG
from soccer_marl.walking import leg_targets, step_boundary
from soccer_marl.walking.kick import KickMotion, KickParams
from soccer_marl.walking.kinematics import LegGeometry
from soccer_marl.walking.lipm import LipmChain, omega
from soccer_marl.walking.params import WalkParams
from soccer_marl.walking.pose2d import Pose2D
from soccer_marl.walking.step_planner import Side, saturate

#: Arms hang beside the body as in the standing pose.
_ARMS_DEG = {name: deg for name, deg in STAND_DEG.items() if "aj" in name}
_ZERO = (0.0, 0.0, 0.0)


class WalkingEngine:
    """Omnidirectional walk for one robot, commanded with a velocity request (ux, uy, utheta)."""

    def __init__(self, params: WalkParams | None = None, robot: NaoParams | None = None,
                 names: Sequence[str] | None = None, dt: float = CYCLE_DT) -> None:
        self.params = params or WalkParams()
        self.params.validate()
        self.robot = robot or robot_type(0)
        self.dt = dt
        self.names = tuple(names) if names is not None else tuple(joint_names(self.robot))
        self.legs = {side: LegGeometry.from_params(self.robot, side) for side in ("left", "right")}
        index = {n: i for i, n in enumerate(self.names)}
        #: Where the legs' joints are in the targets: lj1..lj6 of the left leg, then the right.
        self._leg_index = np.array([index[f"{side[0]}lj{k}"] for side in leg_targets.SIDES
                                    for k in range(1, 7)], dtype=np.int64)
        self._base = np.zeros(len(self.names))
        for n, deg in _ARMS_DEG.items():
            if n in index:
                self._base[index[n]] = math.radians(deg)
        self._targets = self._base.copy()
        self._limits = self.params.limits
        self._omega = omega(self.params.com_height)
        # Steps last a whole number of engine ticks.
        self.period = max(3, round(self.params.step_period / dt)) * dt
        self._lean = (math.cos(self.params.torso_pitch), math.sin(self.params.torso_pitch))
        # Every step has the same phase durations: their LIPM functions are computed once.
        self._chain = LipmChain(self._omega, self._durations())
        self._walk = self._walk_record()
        self._step = np.zeros(1, leg_targets.STEP)  # the kernel's view of the current step
        self._boundary = self._boundary_record()
        self._frame = np.zeros(1, step_boundary.FRAME)  # the walk-frame state between steps
        self._bind_kernel()
        example = (0.0,) * 7
        self._begin_step = bound(step_boundary.begin_step, self._boundary, self._frame,
                                 self._step, *example, 0, False, False)
        self._end_step = bound(step_boundary.end_step, self._boundary, self._frame, self._step,
                               *example, False)
        self._request = self._saturated = _ZERO
        #: the kick the engine plays from standing (:meth:`kick`)
        self.kick_params = KickParams()
        self.reset()

    def bind_output(self, out: np.ndarray) -> None:
        """From now on write the joint targets into ``out`` (for instance a robot's slice of a
        :class:`~soccer_marl.walking.walker.WalkerTeam`'s array) instead of an own array."""
        if out.shape != self._targets.shape:
            raise ValueError(f"output of shape {out.shape} for {len(self.names)} joints")
        out[:] = self._targets
        self._targets = out
        self._bind_kernel()

    @property
    def leg_index(self) -> np.ndarray:
        """Where the legs' joints are in the targets: lj1..lj6 of the left leg, then the
        right."""
        return self._leg_index

    def bind_records(self, walk: np.ndarray, step: np.ndarray) -> None:
        """From now on keep the kernels' records in ``walk`` and ``step`` (one-element views
        of a :class:`~soccer_marl.walking.walker.WalkerTeam`'s arrays of
        :data:`~soccer_marl.walking.leg_targets.WALK` and
        :data:`~soccer_marl.walking.leg_targets.STEP`, which it runs for all robots at once),
        copying them there."""
        for name, view, own in (("walk", walk, self._walk), ("step", step, self._step)):
            if view.dtype != own.dtype or view.shape != (1,):
                raise ValueError(f"the {name} record must be a one-element array of the "
                                 f"engine's dtype, got {view.dtype} of shape {view.shape}")
        walk[:] = self._walk
        step[:] = self._step
        self._walk, self._step = walk, step
        self._bind_kernel()

    def _bind_kernel(self) -> None:
        """The joint-target kernel for this engine's arrays (:func:`soccer_marl.jit.bound`)."""
        self._leg_targets = bound(leg_targets.leg_targets, self._walk, self._step, 0.0, 0.0,
                                  0.0, 0.0, 0.0, self._leg_index, self._targets)

    # -- commands -------------------------------------------------------------------------
    def set_request(self, ux: float, uy: float, utheta: float) -> None:
        """Ask for a walking velocity (m/s, m/s, rad/s), robot frame. Saturated by the planner."""
        request = (float(ux), float(uy), float(utheta))
        if not all(math.isfinite(v) for v in request):
            raise ValueError(f"walking request must be finite, got {(ux, uy, utheta)!r}")
        self._request, self._saturated = request, saturate(request, self._limits)

    @property
    def request(self) -> tuple[float, float, float]:
        """The walking velocity asked for (m/s, m/s, rad/s), before the planner saturates
        it."""
        return self._request

    def kick(self, side: Side, direction: float = 0.0) -> None:
        """Kick with ``side``'s foot toward ``direction`` (rad from the torso's heading, within
        the kick's ``max_direction``): at once when standing, else after the walk has come to
        a stop (the request counts as zero until then). The motion
        (:class:`~soccer_marl.walking.kick.KickMotion`) ends standing in the stance it started
        from; the walk then follows the request again. Ignored while a kick is under way."""
        if side not in ("left", "right"):
            raise ValueError(f"kick side must be 'left' or 'right', got {side!r}")
        if not math.isfinite(direction):
            raise ValueError(f"kick direction must be finite, got {direction!r}")
        if self.state != "kicking" and self._kick_asked is None:
            self._kick_asked = (side, float(direction))

    @property
    def kicking(self) -> bool:
        """Whether a kick is under way or waits for the walk to stop."""
        return self.state == "kicking" or self._kick_asked is not None

    def reset(self, pose: Pose2D | None = None) -> None:
        """Stand still with the torso at ``pose`` (default: the origin) of the walk frame, feet
        beside it."""
        pose = pose or Pose2D()
        w = self.params.foot_separation
        frame = self._frame[0]
        frame["torso"] = frame["torso_end"] = pose
        frame["feet"] = (pose.compose(Pose2D(0.0, w, 0.0)), pose.compose(Pose2D(0.0, -w, 0.0)))
        frame["com"] = frame["zmp_end"] = self._com_of(pose)
        frame["com_velocity"], frame["velocity"] = 0.0, 0.0
        frame["support"], frame["steps"] = step_boundary.RIGHT, 0
        self.state: Literal["standing", "walking", "kicking"] = "standing"
        self._kick_asked: tuple[Side, float] | None = None
        #: the kick under way (None: none)
        self.kick_motion: KickMotion | None = None
        self.phase_time = 0.0
        self._request = self._saturated = _ZERO
        step_boundary.record_standing(self._frame, self._step)

    # -- the walk-frame state (kept in the step boundary's record) ----------------------------
    @property
    def torso(self) -> Pose2D:
        """The torso's pose (walk frame) at the start of the current step, or standing."""
        return Pose2D(*self._frame[0]["torso"].tolist())

    @property
    def feet(self) -> dict[Side, Pose2D]:
        """The planted feet (walk frame); the swing foot where it lifted off."""
        left, right = self._frame[0]["feet"].tolist()
        return {"left": Pose2D(*left), "right": Pose2D(*right)}

    @property
    def com(self) -> tuple[float, float]:
        """The CoM (walk frame) at the start of the current step, or standing."""
        x, y = self._frame[0]["com"].tolist()
        return x, y

    @property
    def support(self) -> Side:
        """The current step's support foot."""
        return leg_targets.SIDES[int(self._frame[0]["support"])]  # type: ignore[return-value]

    @property
    def steps(self) -> int:
        """Steps ended since the reset."""
        return int(self._frame[0]["steps"])

    # -- the 50 Hz tick ---------------------------------------------------------------------
    def tick(self, roll: float = 0.0, pitch: float = 0.0, gyro_roll: float = 0.0,
             gyro_pitch: float = 0.0) -> np.ndarray:
        """Advance one cycle; the joint angle targets (rad) for the end of this cycle.

        ``roll``, ``pitch`` (rad) and the gyro rates (rad/s) are the robot's perceived torso
        orientation; they drive the balance feedback (and, at each step boundary
        (:mod:`~soccer_marl.walking.step_boundary`), the stepping strategy) only.
        """
        t = self.advance(roll, pitch, gyro_roll, gyro_pitch)
        if t >= 0.0:
            self._leg_targets(self._walk, self._step, t, roll, pitch, gyro_roll, gyro_pitch,
                              self._leg_index, self._targets)
        return self._targets

    def plain_time(self) -> float | None:
        """:meth:`advance` for a cycle that needs no percept (neither a kick nor the walk's
        start nor a step's end falls on it): the clock moved on and the time into the step
        returned, as :meth:`advance` would; None (and nothing changed) when it does need
        the percept."""
        if self.state == "walking":
            t = self.phase_time + self.dt
            if t >= self.period - 1e-9:
                return None
            self.phase_time = t
            return min(t + self.dt, self.period)
        if self.state == "standing" and self._kick_asked is None and self._saturated == _ZERO:
            return min(self.phase_time + self.dt, self.period)
        return None

    def advance(self, roll: float, pitch: float, gyro_roll: float, gyro_pitch: float) -> float:
        """:meth:`tick` but for the walk's joint targets: a kick started or played on (its
        targets written), the walk started, a step ended and the next one planned. Returns
        the time into the step for which :func:`~soccer_marl.walking.leg_targets.leg_targets`
        gives this cycle's targets, or -1 when the kick has written them (a
        :class:`~soccer_marl.walking.walker.WalkerTeam` runs every robot's walk targets in one
        call)."""
        if self.state == "standing":
            if self._kick_asked is not None:
                self._start_kick()
            else:
                tx, ty, tt = self._saturated
                if (tx, ty, tt) != _ZERO:
                    self.state = "walking"
                    lead = ty if abs(ty) > 1e-9 else tt  # lift the foot on the side we move to
                    self._begin_step(self._boundary, self._frame, self._step, tx, ty, tt, roll,
                                     pitch, gyro_roll, gyro_pitch,
                                     step_boundary.LEFT if lead < 0 else step_boundary.RIGHT,
                                     False, True)
                    self.phase_time = 0.0
        if self.state == "kicking":
            self._kick_targets(roll, pitch, gyro_roll, gyro_pitch)
            return -1.0
        if self.state == "walking":
            self.phase_time += self.dt
            if self.phase_time >= self.period - 1e-9:
                tx, ty, tt = self._saturated
                if self._end_step(self._boundary, self._frame, self._step, tx, ty, tt, roll,
                                  pitch, gyro_roll, gyro_pitch, self._kick_asked is not None):
                    self.state = "standing"
                self.phase_time = 0.0
        return min(self.phase_time + self.dt, self.period)

    def _durations(self) -> tuple[float, float, float]:
        """Durations of the first double support, the single support and the second double
        support of a step."""
        ds = self.params.double_support_ratio * self.period / 2
        return ds, self.period - 2 * ds, ds

    def _com_of(self, torso: Pose2D) -> tuple[float, float]:
        """Where the CoM rests when standing with the feet beside ``torso`` (the walk frame's
        torso pose is the middle of the ankles): over the middle of the feet's ZMP points."""
        p = self.params
        return torso.point((p.zmp_x_start + p.zmp_x_end) / 2, 0.0)

    # -- the kick ---------------------------------------------------------------------------
    def _start_kick(self) -> None:
        assert self._kick_asked is not None
        side, direction = self._kick_asked
        self._kick_asked = None
        c, s_ = math.cos(self.torso.theta), math.sin(self.torso.theta)
        offset = self.params.com_offset_x  # the standing torso centre, as the kernel places it
        centre = (self.com[0] - c * offset, self.com[1] - s_ * offset)
        self.kick_motion = KickMotion(self.kick_params, side, direction, self.torso, centre,
                                self.feet, self.legs, self._walk)
        self.state = "kicking"

    def _kick_targets(self, roll: float, pitch: float, gyro_roll: float,
                      gyro_pitch: float) -> np.ndarray:
        kick = self.kick_motion
        assert kick is not None
        kick.targets(self.dt, roll, pitch, gyro_roll, gyro_pitch, self._targets,
                     self._leg_index)
        if kick.done:  # back in the stance it started from: the walk takes over
            self.kick_motion = None
            self.state = "standing"
        return self._targets

    # -- the kernels' constants -------------------------------------------------------------
    def _boundary_record(self) -> np.ndarray:
        """The constants of :mod:`~soccer_marl.walking.step_boundary`."""
        p = self.params
        boundary = np.zeros(1, step_boundary.BOUNDARY)
        b = boundary[0]
        for name in ("step_pitch_gain", "step_pitch_rate_gain", "step_roll_gain",
                     "step_roll_rate_gain", "torso_pitch", "tilt_slowdown", "zmp_x_start",
                     "zmp_x_end", "zmp_y", "zmp_shift_max", "velocity_blend", "foot_separation",
                     "accel_forward", "decel_forward", "accel_sideways", "accel_turn"):
            b[name] = getattr(p, name)
        chain = self._chain
        b["period"], b["omega"], b["duration"] = self.period, chain.omega, chain.duration
        b["durations"], b["sinh"], b["cosh"] = chain.durations_array, chain.sinh, chain.cosh
        b["ends"], b["shifted"] = chain.ends_array, (1, 2)
        return boundary

    def _walk_record(self) -> np.ndarray:
        """The constants of :func:`~soccer_marl.walking.leg_targets.leg_targets`."""
        p = self.params
        ds, single, _ = self._durations()
        walk = np.zeros(1, leg_targets.WALK)
        w = walk[0]
        for name in ("com_offset_x", "swing_ramp", "step_height", "walk_height", "torso_pitch",
                     "ankle_pitch_gain", "gyro_pitch_gain", "ankle_roll_gain",
                     "gyro_roll_gain", "hip_roll_gain", "swing_hip_roll"):
            w[name] = getattr(p, name)
        w["lean"] = self._lean
        w["period"], w["double_support"], w["single_support"] = self.period, ds, single
        w["omega"], w["ends"] = self._omega, self._chain.ends_array
        for k, side in enumerate(leg_targets.SIDES):
            w["ankle_height"][k] = self.legs[side].ankle_height
            w["ik"][k] = self.legs[side].ik_constants
        return walk

    def stance(self) -> np.ndarray:
        """The standing joint angles (rad) of a fresh engine, for placing robots at reset."""
        self._leg_targets(self._walk, self._step, min(self.phase_time + self.dt, self.period),
                          0.0, 0.0, 0.0, 0.0, self._leg_index, self._targets)
        return self._targets.copy()
