"""What a robot senses: joint angles, torso orientation and gyro rates, optionally noisy.

SimSpark reports joint angles in degrees (two decimals) and can add noise to its perceptors. The
noise model here is Gaussian, per reading, from a seeded generator; see docs/physics.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from soccer_marl.jit import bound, kernel
from soccer_marl.world.world import World


@dataclass(frozen=True)
class PerceptionConfig:
    """Noise standard deviations; all zero means exact perception."""

    noise: bool = False
    joint_angle_deg: float = 0.1
    orientation_deg: float = 0.5
    gyro_deg_s: float = 1.0
    quantum_deg: float = 0.01  # SimSpark sends joint angles with two decimals

    def validate(self) -> None:
        for name in ("joint_angle_deg", "orientation_deg", "gyro_deg_s", "quantum_deg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"perception {name} must be non-negative, got {value!r}")


@dataclass
class Percept:
    """One robot's sensed state in one cycle."""

    joint_angles: np.ndarray  # rad, SimSpark joint order
    roll: float  # rad
    pitch: float  # rad
    yaw: float  # rad
    gyro: np.ndarray  # rad/s, torso frame


class Perception:
    """Reads a robot's percepts from the world, adding configured noise."""

    def __init__(self, world: World, config: PerceptionConfig | None = None,
                 rng: np.random.Generator | None = None) -> None:
        self.world = world
        self.config = config or PerceptionConfig()
        self.config.validate()
        self._rng = rng if rng is not None else np.random.default_rng()
        self._on_new_rng: list[Callable[[], object]] = []  # told when rng is replaced
        c = self.config
        self._sig_q = math.radians(c.joint_angle_deg) if c.noise else 0.0
        self._sig_o = math.radians(c.orientation_deg) if c.noise else 0.0
        self._sig_g = math.radians(c.gyro_deg_s) if c.noise else 0.0
        self._quantum = math.radians(c.quantum_deg) if c.noise else 0.0

    @property
    def rng(self) -> np.random.Generator:
        """The generator of the noise (an environment's seeded reset replaces it)."""
        return self._rng

    @rng.setter
    def rng(self, rng: np.random.Generator) -> None:
        self._rng = rng
        for told in self._on_new_rng:
            told()

    def sense(self, robot: int) -> Percept:
        """The percept of ``robot`` now."""
        w = self.world
        h = w.robots[robot]
        q = w.data.qpos[h.qpos]  # fancy indexing copies
        r = w.data.xmat[h.torso_body].tolist()  # row-major 3x3 rotation, torso to world
        roll = math.atan2(r[7], r[8])
        pitch = -math.asin(max(-1.0, min(1.0, r[6])))
        yaw = math.atan2(r[3], r[0])
        b = h.root_qvel
        gyro = w.data.qvel[b + 3:b + 6].copy()
        if self.config.noise:
            n = len(q)
            noise = self.rng.standard_normal(n + 6)
            q += noise[:n] * self._sig_q
            roll += float(noise[n]) * self._sig_o
            pitch += float(noise[n + 1]) * self._sig_o
            yaw += float(noise[n + 2]) * self._sig_o
            gyro += noise[n + 3:] * self._sig_g
        if self._quantum > 0:
            q *= 1.0 / self._quantum
            np.rint(q, out=q)
            q *= self._quantum
        return Percept(q, roll, pitch, yaw, gyro)


#: Cycles of noise a :class:`PerceptionBatch` draws per robot at once.
NOISE_BLOCK = 50


class PerceptionBatch:
    """The percepts of every robot of a world, read together once per cycle.

    One read of all joint angles, torso orientations and gyros; each robot's noise still comes
    from its own :class:`Perception` and generator (so the draws, and the numbers, are those
    of :meth:`Perception.sense` robot by robot; the generators are drawn from
    :data:`NOISE_BLOCK` cycles at a time, so their state runs ahead of the cycles sensed).
    Robots whose perceptions differ in their configuration are sensed one by one.
    """

    def __init__(self, world: World, perceptions: Sequence[Perception]) -> None:
        """``perceptions[i]`` senses robot ``i`` of ``world`` (all robots, robot order)."""
        if len(perceptions) != len(world.robots):
            raise ValueError(f"{len(perceptions)} perceptions for {len(world.robots)} robots")
        self.world = world
        self.perceptions = list(perceptions)
        uniform = all(p.config == self.perceptions[0].config for p in self.perceptions)
        robots = world.robots
        self._torsos = np.array([h.torso_body for h in robots], dtype=np.intp)
        self._gyros = np.array([h.root_qvel + k for h in robots for k in (3, 4, 5)],
                               dtype=np.intp)
        self._joints = len(robots[0].qpos) if robots else 0
        if any(len(h.qpos) != self._joints for h in robots):
            uniform = False
        # Each robot's standard normal draws for the next NOISE_BLOCK cycles, drawn at once
        # from its own generator (the same numbers as one draw per cycle), the row to use next,
        # and the generator they came from (a new generator, as after a seeded reset, starts a
        # new block).
        self._noise = np.zeros((len(robots), NOISE_BLOCK, self._joints + 6))
        self._next = np.full(len(robots), NOISE_BLOCK, dtype=np.int64)
        self._sources: list[np.random.Generator | None] = [None] * len(robots)
        self._imu = np.zeros((len(robots), 6))
        self._fresh = 0  # cycles every robot's block still holds (0: check them)
        for p in self.perceptions:
            p._on_new_rng.append(self._expire)
        # sense_robots' arguments, the same objects every cycle (MjData's arrays as views,
        # which stay where they are), and its code bound to their types; None: sensed robot by
        # robot
        self._kernel: Callable[..., np.ndarray] | None = None
        self._noisy = False
        if uniform and self.perceptions:
            first, d = self.perceptions[0], world.data
            self._noisy = first.config.noise
            self._arguments = (d.qpos, d.xmat, d.qvel, world.all_joint_qpos, self._torsos,
                               self._gyros, self._noisy, self._noise, self._next, first._sig_q,
                               first._sig_o, first._sig_g, first._quantum, self._imu)
            self._kernel = bound(sense_robots, *self._arguments)

    def sense(self) -> tuple[np.ndarray, list[tuple[float, float, float, float, float, float]]]:
        """All robots' perceived joint angles (rad, concatenated in robot order, a new array)
        and each robot's (roll, pitch, yaw, gyro x, gyro y, gyro z) (rad, rad/s)."""
        if self._kernel is None:
            percepts = [p.sense(i) for i, p in enumerate(self.perceptions)]
            q = (np.concatenate([s.joint_angles for s in percepts]) if percepts
                 else np.zeros(0))
            return q, [(s.roll, s.pitch, s.yaw, *s.gyro.tolist()) for s in percepts]
        q, imu = self.read()
        return q, list(map(tuple, imu.tolist()))

    @property
    def batched(self) -> bool:
        """Whether the robots are sensed in one compiled call (same configuration and joint
        count for all), so that :meth:`read` can be used."""
        return self._kernel is not None

    def read(self) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`sense` as arrays: the joint angles (a new array) and the batch's own array
        of each robot's (roll, pitch, yaw, gyro x, gyro y, gyro z) row, overwritten by the next
        read. Only when :attr:`batched`."""
        arguments = self.prepared()
        assert self._kernel is not None
        return self._kernel(*arguments), self._imu

    @property
    def arguments(self) -> tuple[Any, ...]:
        """The objects :meth:`prepared` hands out (the same every cycle; for binding a kernel
        to their types). Only when :attr:`batched`."""
        if self._kernel is None:
            raise RuntimeError("these robots' perceptions differ: sense() them one by one")
        return self._arguments

    def prepared(self) -> tuple[Any, ...]:
        """The arguments of :func:`sense_robots` for this cycle's read, the noise blocks
        refilled where they ran out (:meth:`read` passes them; a compiled caller that senses
        within its own kernel calls this once per cycle instead). Only when
        :attr:`batched`."""
        if self._kernel is None:
            raise RuntimeError("these robots' perceptions differ: sense() them one by one")
        if self._noisy:
            if self._fresh <= 0:
                self._draw()
            self._fresh -= 1
        return self._arguments

    def _draw(self) -> None:
        """Refill the noise blocks used up or drawn from a generator no longer the robot's."""
        for k, p in enumerate(self.perceptions):
            if self._next[k] >= NOISE_BLOCK or p.rng is not self._sources[k]:
                p.rng.standard_normal(out=self._noise[k])
                self._next[k] = 0
                self._sources[k] = p.rng
        self._fresh = NOISE_BLOCK - max(self._next.tolist())

    def _expire(self) -> None:
        """A robot's generator was replaced: check the blocks before the next cycle."""
        self._fresh = 0


@kernel
def sense_robots(qpos: np.ndarray, xmat: np.ndarray, qvel: np.ndarray, joints: np.ndarray,
                 torsos: np.ndarray, gyros: np.ndarray, noisy: bool, noise: np.ndarray,
                 row: np.ndarray, sig_q: float, sig_o: float, sig_g: float, quantum: float,
                 imu: np.ndarray) -> np.ndarray:
    """:meth:`PerceptionBatch.sense` on MuJoCo's ``qpos``, ``xmat`` and ``qvel`` (compiled):
    the joint angles at ``joints`` (a new array, robot after robot), and each robot's torso
    orientation (body ``torsos[k]``) and gyro rates (``qvel[gyros[3k:3k + 3]]``) into row k of
    ``imu``. With ``noisy``, ``noise[k, row[k]]`` (robot k's standard normal draws for this
    cycle, the joints' first, then orientation and gyro) is scaled by the standard deviations
    and added, and ``row[k]`` moves on; a ``quantum`` > 0 rounds the joint angles to its
    multiples."""
    robots = len(torsos)
    q = np.empty(len(joints))
    for i in range(len(joints)):
        q[i] = qpos[joints[i]]
    n = len(joints) // robots if robots else 0
    if noisy:
        for k in range(robots):
            for j in range(n):
                q[k * n + j] += noise[k, row[k], j] * sig_q
    for k in range(robots):
        r = xmat[torsos[k]]  # row-major 3x3 rotation, torso to world
        roll = math.atan2(r[7], r[8])
        pitch = -math.asin(max(-1.0, min(1.0, r[6])))
        yaw = math.atan2(r[3], r[0])
        gx, gy, gz = qvel[gyros[3 * k]], qvel[gyros[3 * k + 1]], qvel[gyros[3 * k + 2]]
        if noisy:
            e = noise[k, row[k]]
            row[k] += 1
            roll += e[n] * sig_o
            pitch += e[n + 1] * sig_o
            yaw += e[n + 2] * sig_o
            gx, gy, gz = gx + e[n + 3] * sig_g, gy + e[n + 4] * sig_g, gz + e[n + 5] * sig_g
        imu[k, 0], imu[k, 1], imu[k, 2] = roll, pitch, yaw
        imu[k, 3], imu[k, 4], imu[k, 5] = gx, gy, gz
    if quantum > 0:
        scale = 1.0 / quantum
        for i in range(len(q)):
            q[i] = np.rint(q[i] * scale) * quantum
    return q
