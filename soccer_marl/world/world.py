"""The simulated world: one MuJoCo model and data, the robots' handles and the 20 ms cycle.

A cycle is SimSpark's: joint angle targets go through the 50 Hz angle loop into velocity motor
commands, then the physics runs ``substeps`` steps of ``timestep`` seconds.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from soccer_marl.physics_config import CYCLE_DT
from soccer_marl.robot.description import joint_names
from soccer_marl.robot.joint_controller import JointController, JointControllerConfig
from soccer_marl.world.scene import SceneSpec, build_model

#: Torso centre height below which a robot counts as fallen (m).
FALL_HEIGHT = 0.2

#: MuJoCo's warnings for a diverged simulation (it resets the data when one fires).
_DIVERGENCE_WARNINGS = {
    int(mujoco.mjtWarning.mjWARN_BADQPOS): "position",
    int(mujoco.mjtWarning.mjWARN_BADQVEL): "velocity",
    int(mujoco.mjtWarning.mjWARN_BADQACC): "acceleration",
}
#: The same warnings as one run of MuJoCo's warning counters (they are adjacent in mjtWarning).
_DIVERGENCE_RUN = slice(min(_DIVERGENCE_WARNINGS), max(_DIVERGENCE_WARNINGS) + 1)
assert _DIVERGENCE_RUN.stop - _DIVERGENCE_RUN.start == len(_DIVERGENCE_WARNINGS)


class PhysicsInstabilityError(RuntimeError):
    """The simulation diverged (NaN, Inf or a huge value) and MuJoCo reset it.

    After a divergence MuJoCo puts the whole scene back to its initial state, which would
    teleport every robot and the ball; the world raises this instead of going on silently.
    """


@dataclass(frozen=True)
class RobotHandle:
    """Index arrays of one robot in the model, resolved once by name."""

    name: str
    joint_names: tuple[str, ...]
    torso_body: int
    root_qpos: int  # first of 7 (x, y, z, qw, qx, qy, qz)
    root_qvel: int  # first of 6 (linear world-frame, angular body-frame)
    qpos: np.ndarray  # joint angle addresses in qpos
    qvel: np.ndarray  # joint velocity addresses in qvel
    actuators: np.ndarray
    foot_geoms: tuple[int, int]  # (left, right)
    standing_height: float


def _as_slice(index: np.ndarray) -> slice | np.ndarray:
    """``index`` as the equivalent slice when it is a contiguous ascending run (cheaper to
    read and write through), else unchanged."""
    if len(index) and np.array_equal(index, np.arange(index[0], index[0] + len(index))):
        return slice(int(index[0]), int(index[0]) + len(index))
    return index


def state_digest(data: mujoco.MjData) -> str:
    """The sha256 of the time, joint positions and joint velocities of ``data``: two states
    with one digest are the same to the bit (a replay's end against its recording's)."""
    h = hashlib.sha256()
    for part in (np.array([data.time]), data.qpos, data.qvel):
        h.update(np.ascontiguousarray(part, dtype=np.float64).tobytes())
    return h.hexdigest()


def quat_to_yaw(qw: float, qx: float, qy: float, qz: float) -> float:
    """Yaw (rad) of a unit quaternion, z-y-x convention."""
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


class World:
    """A compiled scene with per-robot handles, a joint controller and the cycle clock."""

    def __init__(self, spec: SceneSpec,
                 controller: JointControllerConfig | None = None) -> None:
        self.spec = spec
        self.model = build_model(spec)
        self.data = mujoco.MjData(self.model)
        self.substeps = spec.physics.substeps
        m = self.model
        self.robots: list[RobotHandle] = []
        joint_ranges: list[np.ndarray] = []  # (low, high) of each robot's joints, rad
        for r in spec.robots:
            names = tuple(joint_names(r.params))
            jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, r.prefix + n) for n in names]
            aids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, r.prefix + n)
                    for n in names]
            root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, r.prefix + "root")
            joint_ranges.append(m.jnt_range[jids].copy())
            self.robots.append(RobotHandle(
                name=r.name, joint_names=names,
                torso_body=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, r.prefix + "torso"),
                root_qpos=int(m.jnt_qposadr[root]), root_qvel=int(m.jnt_dofadr[root]),
                qpos=m.jnt_qposadr[jids].astype(np.intp), qvel=m.jnt_dofadr[jids].astype(np.intp),
                actuators=np.asarray(aids, dtype=np.intp),
                foot_geoms=(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, r.prefix + "lfoot"),
                            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, r.prefix + "rfoot")),
                standing_height=r.params.standing_height))
        self.index = {h.name: i for i, h in enumerate(self.robots)}
        ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "ball")
        self.ball_qpos = int(m.jnt_qposadr[ball]) if ball >= 0 else -1
        self.ball_qvel = int(m.jnt_dofadr[ball]) if ball >= 0 else -1
        self.controller = JointController(
            [m.actuator_ctrlrange[h.actuators, 1] for h in self.robots], controller,
            ranges=joint_ranges)
        #: Every robot's actuators in robot order (a slice where they are contiguous): where
        #: :meth:`apply_all_targets` writes the motor commands of all robots at once.
        actuators = (np.concatenate([h.actuators for h in self.robots]) if self.robots
                     else np.zeros(0, dtype=np.intp))
        self._all_actuators: slice | np.ndarray = _as_slice(actuators)
        #: Every robot's joint angle addresses in qpos, robot order (one read per cycle).
        self.all_joint_qpos = (np.concatenate([h.qpos for h in self.robots]) if self.robots
                               else np.zeros(0, dtype=np.intp))
        #: a view of MuJoCo's counters of the divergence warnings
        self._divergence_counts = self.data.warning.number[_DIVERGENCE_RUN]
        self._ctrl = self.data.ctrl  # a view: MjData's arrays stay where they are
        #: Every robot's motor commands as one view of ``ctrl``, robot order (None: their
        #: actuators are not contiguous).
        self.ctrl_view = (self._ctrl[self._all_actuators]
                           if isinstance(self._all_actuators, slice) else None)
        self.time_cycles = 0
        self._divergences_seen = 0  # divergence warnings already raised as errors
        mujoco.mj_forward(m, self.data)

    # -- stepping ---------------------------------------------------------------------------
    def step_cycle(self, n: int = 1) -> None:
        """Advance ``n`` 20 ms cycles with the current motor commands.

        Raises :class:`PhysicsInstabilityError` if the physics diverged on the way."""
        mujoco.mj_step(self.model, self.data, nstep=self.substeps * n)
        self.time_cycles += n
        seen = self._divergences()
        if seen != self._divergences_seen:
            self._divergences_seen = seen
            self._raise_divergence()

    def _divergences(self) -> int:
        """MuJoCo's count of divergence warnings since the data was last reset."""
        return sum(self._divergence_counts.tolist())

    def _raise_divergence(self) -> None:
        w = self.data.warning
        kinds = [f"{kind} (DOF {w[i].lastinfo})" for i, kind in _DIVERGENCE_WARNINGS.items()
                 if w[i].number]
        raise PhysicsInstabilityError(
            f"the physics diverged before t = {self.time:.2f} s: NaN, Inf or huge "
            f"{', '.join(kinds)}; MuJoCo reset the scene. The physics settings are unstable "
            "for this scene: see docs/physics.md for the stable ones")

    def apply_targets(self, robot: int, targets: np.ndarray, measured: np.ndarray) -> None:
        """Turn joint angle targets into velocity commands for ``robot`` (the angle loop)."""
        h = self.robots[robot]
        self.data.ctrl[h.actuators] = self.controller.command(robot, targets, measured)

    def apply_all_targets(self, targets: np.ndarray, measured: np.ndarray) -> None:
        """The angle loop of every robot at once: ``targets`` and ``measured`` hold all
        robots' joint angles concatenated in robot order (as :attr:`all_joint_qpos`)."""
        self._ctrl[self._all_actuators] = self.controller.command_all(targets, measured)

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self.time_cycles * CYCLE_DT

    # -- placement (task resets only) ------------------------------------------------------
    def reset(self) -> None:
        """Back to the model's initial state: time zero, solver warm start and motor commands
        cleared, every robot's angle loop reset. Tasks call it before placing robots and ball,
        so that an episode does not depend on the one before it."""
        mujoco.mj_resetData(self.model, self.data)
        for i in range(len(self.robots)):
            self.controller.reset(i)
        self.time_cycles = 0
        self._divergences_seen = 0  # mj_resetData cleared MuJoCo's warning counts
        mujoco.mj_forward(self.model, self.data)

    def place_robot(self, robot: int, x: float, y: float, yaw: float,
                    joint_angles: np.ndarray | None = None) -> None:
        """Put ``robot`` standing at (x, y) facing ``yaw``, at rest. For task resets only."""
        h = self.robots[robot]
        q = self.data.qpos
        a = h.root_qpos
        q[a:a + 3] = (x, y, h.standing_height)
        q[a + 3:a + 7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        q[h.qpos] = 0.0 if joint_angles is None else joint_angles
        self.data.qvel[h.root_qvel:h.root_qvel + 6] = 0.0
        self.data.qvel[h.qvel] = 0.0
        self.data.ctrl[h.actuators] = 0.0
        self.controller.reset(robot)

    def settle_height(self, robot: int, foot_clearance: float = 0.0005) -> None:
        """Lower or raise ``robot`` so that its lowest foot point is just above the ground."""
        mujoco.mj_kinematics(self.model, self.data)
        h = self.robots[robot]
        lowest = math.inf
        for g in h.foot_geoms:
            half = self.model.geom_size[g]
            rot = self.data.geom_xmat[g].reshape(3, 3)
            extent = np.abs(rot[2]) @ half
            lowest = min(lowest, self.data.geom_xpos[g][2] - extent)
        self.data.qpos[h.root_qpos + 2] += foot_clearance - lowest

    def place_ball(self, x: float, y: float) -> None:
        """Put the ball at rest on the ground at (x, y). For task resets only."""
        if self.ball_qpos < 0:
            raise RuntimeError("this scene has no ball")
        radius = self.spec.ball.radius if self.spec.ball else 0.0
        a = self.ball_qpos
        self.data.qpos[a:a + 7] = (x, y, radius, 1.0, 0.0, 0.0, 0.0)
        self.data.qvel[self.ball_qvel:self.ball_qvel + 6] = 0.0

    def forward(self) -> None:
        """Recompute derived quantities after a placement."""
        mujoco.mj_forward(self.model, self.data)

    # -- ground truth -----------------------------------------------------------------------
    def joint_angles(self, robot: int) -> np.ndarray:
        """True joint angles of ``robot`` (rad), in SimSpark's joint order."""
        return self.data.qpos[self.robots[robot].qpos]

    def torso_height(self, robot: int) -> float:
        """Height of ``robot``'s torso centre (m)."""
        return float(self.data.qpos[self.robots[robot].root_qpos + 2])

    def fallen(self, robot: int) -> bool:
        """Whether ``robot``'s torso centre is below 0.2 m."""
        return self.torso_height(robot) < FALL_HEIGHT
