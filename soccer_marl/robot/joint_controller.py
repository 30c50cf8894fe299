"""SimSpark-style 50 Hz angle loop: joint angle targets become velocity motor commands.

SimSpark has no position gain: an agent sends a target angular velocity per joint each cycle,
clamped at 6.1395 rad/s. The loop here feeds the target's own rate forward and corrects the
error left at the start of the cycle proportionally:

    v = (q_target - q_target_previous) / 0.02 s + gain * (q_target_previous - q) / 0.02 s,

clamped at each joint's speed limit. Without feedforward (or on the first cycle after a reset)
it is the plain proportional loop ``v = gain * (q_target - q) / 0.02 s``.

Targets beyond a joint's limits are first clamped into them. SimSpark switches a joint's motor off
at its limit, so an agent can never drive a joint through its stop; in MuJoCo the limit is a soft
constraint, and a 10 N m motor pushing a light arm into it would overshoot it by degrees.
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

    gain: float = 0.6
    feedforward: bool = True

    def validate(self) -> None:
        if not (math.isfinite(self.gain) and 0 < self.gain <= 2):
            raise ValueError(f"joint controller gain must be in (0, 2], got {self.gain}")


class JointController:
    """Angle loop for several robots, each with its own per-joint speed limits."""

    def __init__(self, max_speeds: Sequence[np.ndarray],
                 config: JointControllerConfig | None = None,
                 ranges: Sequence[np.ndarray] | None = None) -> None:
        """``max_speeds[i]``: per-joint speed limits of robot ``i`` (rad/s); ``ranges[i]``
        (optional): its joint limits, one (low, high) row per joint (rad)."""
        self.config = config or JointControllerConfig()
        self.config.validate()
        self.max_speeds = [np.asarray(v, dtype=float) for v in max_speeds]
        if ranges is not None and len(ranges) != len(self.max_speeds):
            raise ValueError(f"{len(ranges)} joint-range arrays for {len(self.max_speeds)} robots")
        self.ranges = None if ranges is None else [np.asarray(r, dtype=float) for r in ranges]
        # (low, high) as contiguous arrays, for fast clamping
        self._limits = [] if self.ranges is None else [
            (np.ascontiguousarray(r[:, 0]), np.ascontiguousarray(r[:, 1])) for r in self.ranges]
        self._k = self.config.gain / CYCLE_DT
        self._previous: list[np.ndarray | None] = [None] * len(self.max_speeds)

    def reset(self, robot: int) -> None:
        """Forget ``robot``'s previous target (after a placement)."""
        self._previous[robot] = None

    def command(self, robot: int, targets: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """Velocity commands (rad/s) for ``robot`` given target and perceived angles (rad)."""
        vmax = self.max_speeds[robot]
        if self.ranges is not None:
            lo_hi = self._limits[robot]
            targets = np.minimum(np.maximum(targets, lo_hi[0]), lo_hi[1])
        else:
            targets = np.array(targets, dtype=float)
        previous = self._previous[robot]
        if self.config.feedforward and previous is not None:
            v = targets - previous
            v *= 1.0 / CYCLE_DT
            v += (previous - measured) * self._k
        else:
            v = (targets - measured) * self._k
        self._previous[robot] = targets
        np.minimum(v, vmax, out=v)
        np.maximum(v, -vmax, out=v)
        return v
