"""SimSpark-style 50 Hz angle loop: joint angle targets become velocity motor commands.

SimSpark has no position gain: an agent sends a target angular velocity per joint each cycle,
clamped at 6.1395 rad/s. The loop here is a proportional controller on the perceived angle,
``v = gain * (q_target - q) / 0.02 s``, clamped at each joint's speed limit; ``gain = 1`` would
close the whole error in one cycle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from soccer_marl.world.physics_config import CYCLE_DT


@dataclass(frozen=True)
class JointControllerConfig:
    """Gain of the angle loop (fraction of the angle error closed per 20 ms cycle)."""

    gain: float = 0.8

    def validate(self) -> None:
        if not (math.isfinite(self.gain) and 0 < self.gain <= 2):
            raise ValueError(f"joint controller gain must be in (0, 2], got {self.gain}")


class JointController:
    """Angle loop for several robots, each with its own per-joint speed limits."""

    def __init__(self, max_speeds: Sequence[np.ndarray],
                 config: JointControllerConfig | None = None) -> None:
        self.config = config or JointControllerConfig()
        self.config.validate()
        self.max_speeds = [np.asarray(v, dtype=float) for v in max_speeds]
        self._k = self.config.gain / CYCLE_DT

    def command(self, robot: int, targets: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """Velocity commands (rad/s) for ``robot`` given target and perceived angles (rad)."""
        vmax = self.max_speeds[robot]
        v = (np.asarray(targets, dtype=float) - measured) * self._k
        return np.clip(v, -vmax, vmax)
