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
from soccer_marl.walking import leg_targets
from soccer_marl.walking.kick import KickMotion, KickParams
from soccer_marl.walking.kinematics import LegGeometry
from soccer_marl.walking.lipm import LipmChain, omega
from soccer_marl.walking.params import WalkParams
from soccer_marl.walking.pose2d import Pose2D
from soccer_marl.walking.step_planner import Side, StepPlan, StepPlanner, other

#: Arms hang beside the body as in the standing pose.
_ARMS_DEG = {name: deg for name, deg in STAND_DEG.items() if "aj" in name}
_STOP_TOLERANCE = 1e-3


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
        self.planner = StepPlanner(self.params)
        self._omega = omega(self.params.com_height)
        # Steps last a whole number of engine ticks.
        self.period = max(3, round(self.params.step_period / dt)) * dt
        self._lean = (math.cos(self.params.torso_pitch), math.sin(self.params.torso_pitch))
        # Every step has the same phase durations: their LIPM functions are computed once.
        self._chain = LipmChain(self._omega, self._durations())
        self._walk = self._walk_record()
        self._step = np.zeros(1, leg_targets.STEP)  # the kernel's view of the current step
        self._bind_kernel()
        self.request = (0.0, 0.0, 0.0)
        self._percept = (0.0, 0.0, 0.0, 0.0)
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
        self.request = request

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
        self.torso = pose
        self.feet: dict[Side, Pose2D] = {"left": pose.compose(Pose2D(0.0, w, 0.0)),
                                        "right": pose.compose(Pose2D(0.0, -w, 0.0))}
        self.com = self._com_of(pose)
        self.com_velocity = (0.0, 0.0)
        self.state: Literal["standing", "walking", "kicking"] = "standing"
        self._kick_asked: tuple[Side, float] | None = None
        #: the kick under way (None: none)
        self.kick_motion: KickMotion | None = None
        self.support: Side = "right"
        self.plan: StepPlan | None = None
        self.phase_time = 0.0
        self.steps = 0
        self.planner.reset()
        self._zmp_end = self.com
        self.request = (0.0, 0.0, 0.0)
        self._record_step()

    # -- the 50 Hz tick ---------------------------------------------------------------------
    def tick(self, roll: float = 0.0, pitch: float = 0.0, gyro_roll: float = 0.0,
             gyro_pitch: float = 0.0) -> np.ndarray:
        """Advance one cycle; the joint angle targets (rad) for the end of this cycle.

        ``roll``, ``pitch`` (rad) and the gyro rates (rad/s) are the robot's perceived torso
        orientation; they drive the balance feedback only.
        """
        self._percept = (roll, pitch, gyro_roll, gyro_pitch)
        if self.state == "standing" and self._kick_asked is not None:
            self._start_kick()
        if self.state == "kicking":
            return self._kick_targets(roll, pitch, gyro_roll, gyro_pitch)
        if self.state == "standing" and self.planner.saturate(self.request) != (0.0, 0.0, 0.0):
            self.state = "walking"
            self._begin_step(self._first_support(), start=True)
        if self.state == "walking":
            assert self.plan is not None
            self.phase_time += self.dt
            if self.phase_time >= self.period - 1e-9:
                self._end_step()
        return self._joint_targets(roll, pitch, gyro_roll, gyro_pitch)

    # -- steps ------------------------------------------------------------------------------
    def _first_support(self) -> Side:
        _, vy, vt = self.planner.saturate(self.request)
        lead = vy if abs(vy) > 1e-9 else vt
        return "left" if lead < 0 else "right"  # lift the foot on the side we move toward

    def _begin_step(self, support: Side, start: bool = False) -> None:
        p = self.params
        self.support = support
        swing = other(support)
        roll, pitch, gyro_roll, gyro_pitch = self._percept
        correction = (p.step_pitch_gain * (pitch - p.torso_pitch) + p.step_pitch_rate_gain
                      * gyro_pitch, p.step_roll_gain * roll + p.step_roll_rate_gain * gyro_roll)
        # Tilting too far: slow down (plan this step toward a zero request).
        tilted = max(abs(pitch - p.torso_pitch), abs(roll)) > p.tilt_slowdown
        stopping = self._kick_asked is not None  # a kick waits for the walk to stop
        request = (0.0, 0.0, 0.0) if tilted or stopping else self.request
        plan = self.planner.plan(request, support, self.feet[support], self.feet[swing],
                                 self.torso, self.period, correction)
        self.plan = plan
        self.phase_time = 0.0
        out = 1.0 if support == "left" else -1.0
        centre = (p.zmp_x_start + p.zmp_x_end) / 2
        # From standing, the ZMP starts under the foot about to swing, which sends the CoM
        # toward the support foot; otherwise it continues from where the last step left it.
        k0 = plan.swing_start.point(centre, 0.0) if start else self._zmp_end
        foot = plan.support_foot
        c, s_ = math.cos(foot.theta), math.sin(foot.theta)
        outward = out * p.zmp_y  # the support foot's points, as Pose2D.point finds them
        k1 = (foot.x + c * p.zmp_x_start - s_ * outward,
              foot.y + s_ * p.zmp_x_start + c * outward)
        k2 = (foot.x + c * p.zmp_x_end - s_ * outward, foot.y + s_ * p.zmp_x_end + c * outward)
        a = (foot.x + c * centre, foot.y + s_ * centre)
        b = plan.swing_end.point(centre, 0.0)
        k3 = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
        # Sagittal: CoM velocity continuous across steps, absorbed by shifting the ZMP along
        # the support foot. Lateral: the periodic boundary values (CoM at the middle of the
        # feet at every step boundary), which steady walking joins without a velocity jump.
        zx, zy = (k0[0], k1[0], k2[0], k3[0]), (k0[1], k1[1], k2[1], k3[1])
        chain = self._chain
        if p.zmp_shift_max > 0:
            sagittal = chain.shifted(zx, self.com[0], self.com_velocity[0], k3[0], (1, 2),
                                     p.zmp_shift_max)
        else:
            sagittal = chain.boundary_value(zx, self.com[0], k3[0])
        lateral = chain.boundary_value(zy, self.com[1], k3[1])
        self._lipm = (sagittal, lateral)
        # Where the boundary-value solution starts at another speed than the last step ended,
        # spread the difference over the step (g(0) = 0, g'(0) = 1, g(T) = g'(T) = 0) instead of
        # jerking the torso at the step boundary.
        self._dv = tuple(p.velocity_blend * (self.com_velocity[i] - self._lipm[i].velocity(0.0))
                         for i in (0, 1))
        self._zmp_end = k3
        self._record_step()

    def _end_step(self) -> None:
        plan = self.plan
        assert plan is not None
        self.feet[plan.swing] = plan.swing_end
        self.torso = plan.torso_end
        end = self._lipm[0].duration
        self.com = (self._lipm[0].position(end), self._lipm[1].position(end))
        self.com_velocity = (self._lipm[0].velocity(end), self._lipm[1].velocity(end))
        self.steps += 1
        if self._can_stop():
            left, right = self.feet["left"], self.feet["right"]
            self.torso = Pose2D((left.x + right.x) / 2, (left.y + right.y) / 2, left.theta)
            self.state = "standing"
            self.plan = None
            self.phase_time = 0.0
            self.planner.reset()
            self.com_velocity = (0.0, 0.0)
            self._record_step()
            return
        self._begin_step(plan.swing)

    def _can_stop(self) -> bool:
        """Zero request, zero planned velocity, and the feet side by side at the stance width
        (the balance corrections may have moved both a little off the planned torso)."""
        if self._kick_asked is None and self.planner.saturate(self.request) != (0.0, 0.0, 0.0):
            return False
        if any(abs(v) > 1e-9 for v in self.planner.velocity):
            return False
        rel = self.feet["left"].relative_to(self.feet["right"])
        return (abs(rel.x) < _STOP_TOLERANCE and abs(rel.theta) < _STOP_TOLERANCE
                and abs(rel.y - 2 * self.params.foot_separation) < 10 * _STOP_TOLERANCE)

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

    # -- kinematics -------------------------------------------------------------------------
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

    def _record_step(self) -> None:
        """Copy the current step (or the standing pose) into the kernel's record."""
        plan = self.plan
        feet = (tuple(self.feet["left"]), tuple(self.feet["right"]))
        if self.state != "walking" or plan is None:
            step = self._step[0]
            step["walking"], step["feet"], step["com"] = False, feet, self.com
            step["yaw"] = self.torso.theta
            return
        sagittal, lateral = self._lipm
        self._step[0] = (True, leg_targets.SIDES.index(plan.swing), feet,
                         tuple(plan.swing_start), tuple(plan.swing_end),
                         (plan.torso_start.theta, plan.torso_end.theta), self.com, self._dv,
                         (sagittal.table, lateral.table))

    def _joint_targets(self, roll: float, pitch: float, gyro_roll: float,
                       gyro_pitch: float) -> np.ndarray:
        t = min(self.phase_time + self.dt, self.period)
        self._leg_targets(self._walk, self._step, t, roll, pitch, gyro_roll, gyro_pitch,
                          self._leg_index, self._targets)
        return self._targets

    def stance(self) -> np.ndarray:
        """The standing joint angles (rad) of a fresh engine, for placing robots at reset."""
        return self._joint_targets(0.0, 0.0, 0.0, 0.0).copy()
