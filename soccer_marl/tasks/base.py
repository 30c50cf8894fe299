"""The task contract: what a task owns (scene, spawns, observations, rewards, episode ends) and
what it leaves to the environment adapter (the API, actions, stepping, seeding, rendering).

The order of one policy step, written out once (``soccer_marl.envs.parallel_env``):

1. the environment turns each agent's action into a walking request (validated, clipped);
2. it runs ``action_repeat`` cycles: every walker ticks, then the world steps one 20 ms cycle;
3. :meth:`Task.update` reads the new state once (poses, filtered velocities, events);
4. :meth:`Task.judge` gives each agent its reward terms and, when its episode ends, the outcome;
5. :meth:`Task.maintain` respawns robots that the task keeps in play (the dribble's opponent);
6. :meth:`Task.observe` builds each agent's observation.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

import numpy as np

from soccer_marl.physics_config import CYCLE_DT
from soccer_marl.skills.walk import WalkSkill
from soccer_marl.tasks.observations import ObservationLayout, wrap
from soccer_marl.walking.params import REQUEST_LIMITS, Request
from soccer_marl.walking.walker import Walker
from soccer_marl.world.scene import SceneSpec
from soccer_marl.world.world import FALL_HEIGHT, World, quat_to_yaw


@dataclass(frozen=True)
class RenderConfig:
    """Offscreen image size (pixels) and the follow camera (m, degrees)."""

    width: int = 640
    height: int = 480
    distance: float = 7.0  # camera distance from the point it follows
    elevation: float = -40.0  # degrees below the horizon
    azimuth: float = 90.0  # degrees about z; 90 looks across the field from -y

    def validate(self) -> None:
        if not (16 <= self.width <= 4096 and 16 <= self.height <= 4096):
            raise ValueError(f"render size must be 16..4096 pixels, got {self.width}x"
                             f"{self.height}")
        if not self.distance > 0:
            raise ValueError("render distance must be positive")


@dataclass(frozen=True)
class TaskConfig:
    """Settings every task shares (``configs/env/<task>.yaml`` overrides them)."""

    action_repeat: int = 5  # walking cycles (20 ms) per policy step: 10 Hz
    max_steps: int = 400  # policy steps before the episode is truncated
    settle_cycles: int = 30  # cycles with a zero request after the spawn, before observing
    action_limits: tuple[float, float, float] = REQUEST_LIMITS  # |ux| m/s, |uy| m/s, |ut| rad/s
    normalized_actions: bool = False  # actions in [-1, 1], scaled by action_limits
    perception_noise: bool = True  # the walking engines sense noisy joint angles and IMU
    walk: str | None = "walk/default.yaml"  # walk parameters (None: the code defaults)
    velocity_filter: float = 0.5  # alpha of the first-order low-pass filter on velocities
    strict_options: bool = False  # True: unknown reset options raise; False: they only warn
    action_base: str | None = None  # a policy spec: each agent's action is a correction added
    # to this policy's request for the agent's observation (policies.residual); None: none
    render: RenderConfig = field(default_factory=RenderConfig)

    def validate(self) -> None:
        if self.action_repeat < 1 or self.max_steps < 1 or self.settle_cycles < 0:
            raise ValueError("action_repeat and max_steps must be >= 1, settle_cycles >= 0")
        if not all(math.isfinite(v) and v > 0 for v in self.action_limits):
            raise ValueError(f"action_limits must be positive, got {self.action_limits}")
        if not 0 < self.velocity_filter <= 1:
            raise ValueError(f"velocity_filter must be in (0, 1], got {self.velocity_filter}")

    @property
    def step_seconds(self) -> float:
        """Simulated seconds per policy step."""
        return self.action_repeat * CYCLE_DT


class PoseTracker:
    """One robot's torso pose, read from the simulator, with velocities differentiated at the
    policy rate and low-pass filtered: ``v <- alpha * dp/dt + (1 - alpha) * v``.

    Velocities are in the field frame (m/s, rad/s). :meth:`reset` starts the filter at zero.
    """

    __slots__ = ("_q", "_a", "_dt", "_alpha", "x", "y", "z", "yaw", "vx", "vy", "vyaw")

    def __init__(self, world: World, robot: int, dt: float, alpha: float) -> None:
        self._q = world.data.qpos
        self._a = world.robots[robot].root_qpos
        self._dt = dt
        self._alpha = alpha
        self.x = self.y = self.z = self.yaw = 0.0
        self.vx = self.vy = self.vyaw = 0.0

    def _read(self) -> tuple[float, float, float, float]:
        x, y, z, qw, qx, qy, qz = self._q[self._a:self._a + 7].tolist()
        return x, y, z, quat_to_yaw(qw, qx, qy, qz)

    def reset(self) -> None:
        """Read the pose; velocities zero."""
        self.x, self.y, self.z, self.yaw = self._read()
        self.vx = self.vy = self.vyaw = 0.0

    def update(self) -> None:
        """Read the pose after one policy step and update the filtered velocities."""
        x, y, z, yaw = self._read()
        a, k = self._alpha, self._alpha / self._dt
        self.vx = k * (x - self.x) + (1.0 - a) * self.vx
        self.vy = k * (y - self.y) + (1.0 - a) * self.vy
        self.vyaw = k * wrap(yaw - self.yaw) + (1.0 - a) * self.vyaw
        self.x, self.y, self.z, self.yaw = x, y, z, yaw

    @property
    def fallen(self) -> bool:
        """Torso centre below 0.2 m."""
        return self.z < FALL_HEIGHT


class Judgement(NamedTuple):
    """One agent's reward for a step, its terms, and the outcome if its episode ended."""

    reward: float
    raw: dict[str, float]
    weighted: dict[str, float]
    outcome: str | None


class Task(ABC):
    """Game logic of one task over a :class:`World` whose robots are driven by walkers."""

    name: ClassVar[str]
    robot_names: tuple[str, ...]  # world order; every one may be an agent
    layout: ObservationLayout  # each agent's observation (the class's: a 1v1 player's)
    action_size: ClassVar[int] = 3  # the values of an action: a walking request
    outcomes: ClassVar[tuple[str, ...]]  # what ``Judgement.outcome`` can be
    terms: ClassVar[tuple[str, ...]]  # reward term names, in the order they are reported
    #: a contested task: an opponent robot (external or driven by the environment), a
    #: curriculum, respawns and spawn scales, falls put down to their cause
    contested: ClassVar[bool] = False

    def __init__(self, config: TaskConfig) -> None:
        self.config = config
        self.world: World | None = None
        self.walkers: list[Walker] = []
        self.agents: tuple[int, ...] = ()
        self.trackers: list[PoseTracker] = []
        self._low = self.layout.low
        self._high = self.layout.high

    @abstractmethod
    def scene(self) -> SceneSpec:
        """The scene this task plays in."""

    def bind(self, world: World, walkers: Sequence[Walker], agents: Sequence[int]) -> None:
        """Attach to the built world; ``agents`` are the robots driven from outside the task."""
        self.world = world
        self.walkers = list(walkers)
        self.agents = tuple(agents)
        self.trackers = [PoseTracker(world, i, self.config.step_seconds,
                                     self.config.velocity_filter)
                         for i in range(len(self.robot_names))]

    @abstractmethod
    def place(self, rng: np.random.Generator, scales: tuple[float, float],
              match: bool = False) -> None:
        """Spawn robots (and ball) for a new episode. ``scales``: the curriculum's factors on
        the learner's and the opponent's spawn distances; ``match``: play the episode on a
        head-to-head tournament's terms (tasks with an opponent)."""

    def arrange(self, poses: Sequence[tuple[float, float, float]],
                ball: tuple[float, float] | None = None) -> None:
        """Put the robots standing at ``poses`` (x, y, yaw; world order), the ball (if any) at
        rest at ``ball``, and start the episode's bookkeeping there. Resets go through
        :meth:`place`; tests and tools build hand-made situations with this."""
        assert self.world is not None, "bind() the task to a world first"
        for walker, pose in zip(self.walkers, poses, strict=True):
            walker.place(*pose)
        if ball is not None:
            self.world.place_ball(*ball)
        self.world.forward()
        self.begin()

    @property
    def team_size(self) -> int:
        """Players per team (1 but in the dribble's matches of teams)."""
        return 1

    def spawn_scales(self) -> tuple[float, float]:
        """The spawn scales (the learner's, the opponent's) of an episode placed without a
        curriculum (1, 1 unless the task's config says otherwise)."""
        return (1.0, 1.0)

    @property
    def advances_curriculum(self) -> bool:
        """Whether the environment counts its own steps on its curriculum (the config's
        ``advance_curriculum``, a contested task's)."""
        return False

    def begin(self) -> None:
        """After the settle cycles: start trackers and per-episode state from the state now."""
        for t in self.trackers:
            t.reset()

    def update(self) -> None:
        """After a policy step's cycles: read the state once."""
        for t in self.trackers:
            t.update()

    @abstractmethod
    def observe(self, robot: int) -> np.ndarray:
        """``robot``'s observation (a new float32 array, clipped into the layout's bounds)."""

    @abstractmethod
    def judge(self, robot: int, request: Request, correction: float = 0.0) -> Judgement:
        """``robot``'s reward and outcome for the step just taken with ``request``;
        ``correction``: the size of a residual learner's correction in it (the ``correction``
        reward term; 0 without an ``action_base``)."""

    def maintain(self, rng: np.random.Generator) -> list[int]:
        """Keep the play going (respawns); the robots respawned."""
        return []

    def skill(self) -> WalkSkill:
        """What an agent's action commands (:mod:`soccer_marl.skills`): walking."""
        return WalkSkill(self.config.action_limits)

    def kick(self, robot: int, direction: float) -> None:
        """Hand ``robot`` a kick toward ``direction`` (tasks whose skill kicks)."""
        raise NotImplementedError(f"the {self.name} task has no kick")

    def counters(self) -> dict[str, int]:
        """This episode's counts the task reports in every step's infos (the game's
        ``ball_respawns``); none by default."""
        return {}

    def state(self) -> np.ndarray:
        """Global state: each robot's (x, y, z, yaw) in the field frame."""
        return np.array([v for t in self.trackers for v in (t.x, t.y, t.z, t.yaw)],
                        dtype=np.float32)

    def focus(self) -> tuple[float, float]:
        """The ground point a follow camera should look at."""
        xs = [t.x for t in self.trackers]
        ys = [t.y for t in self.trackers]
        return sum(xs) / len(xs), sum(ys) / len(ys)

    def _finish(self, values: Sequence[float]) -> np.ndarray:
        """``values`` as a fresh float32 observation clipped into the layout's bounds."""
        out = np.array(values, dtype=np.float32)
        np.maximum(out, self._low, out=out)  # np.clip, in two calls that cost less
        return np.minimum(out, self._high, out=out)
