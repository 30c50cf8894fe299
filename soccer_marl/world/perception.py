"""What a robot senses: joint angles, torso orientation and gyro rates, optionally noisy.

SimSpark reports joint angles in degrees (two decimals) and can add noise to its perceptors. The
noise model here is Gaussian, per reading, from a seeded generator; see docs/physics.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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
        self.rng = rng if rng is not None else np.random.default_rng()
        c = self.config
        self._sig_q = math.radians(c.joint_angle_deg) if c.noise else 0.0
        self._sig_o = math.radians(c.orientation_deg) if c.noise else 0.0
        self._sig_g = math.radians(c.gyro_deg_s) if c.noise else 0.0
        self._quantum = math.radians(c.quantum_deg) if c.noise else 0.0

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
