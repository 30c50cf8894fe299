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
from typing import Any

import numpy as np

from soccer_marl.jit import kernel
from soccer_marl.physics_config import CYCLE_DT


@dataclass(frozen=True)
class JointControllerConfig:
    """Gain of the angle loop (fraction of the angle error closed per 20 ms cycle)."""

    gain: float = 0.6
    feedforward: bool = True

    def validate(self) -> None:
        if not (math.isfinite(self.gain) and 0 < self.gain <= 2):
            raise ValueError(f"joint controller gain must be in (0, 2], got {self.gain}")


class JointController:
    """Angle loop for several robots, each with its own per-joint speed limits.

    The robots' joints are kept concatenated in robot order, so that :meth:`command_all`
    updates every robot of a scene with one set of array operations per cycle; :meth:`command`
    updates one robot on its slice of the same arrays.
    """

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
        sizes = [len(v) for v in self.max_speeds]
        ends = np.cumsum([0, *sizes])
        #: Each robot's slice of the concatenated joint arrays.
        self.slices = [slice(int(a), int(b)) for a, b in zip(ends[:-1], ends[1:], strict=True)]
        self._vmax = np.concatenate(self.max_speeds) if sizes else np.zeros(0)
        self._vmin = -self._vmax
        # (low, high) as contiguous arrays, for fast clamping
        self._lo = self._hi = None
        if self.ranges is not None and sizes:
            self._lo = np.ascontiguousarray(np.concatenate([r[:, 0] for r in self.ranges]))
            self._hi = np.ascontiguousarray(np.concatenate([r[:, 1] for r in self.ranges]))
        self._k = self.config.gain / CYCLE_DT
        self._previous = np.zeros(int(ends[-1]))  # last targets, valid where _seen
        # Per joint, for the compiled :func:`angle_loop`: the ranges (infinite without them)
        # and whether the joint's robot has a previous target (for the feedforward term).
        self._low = self._lo if self._lo is not None else np.full(int(ends[-1]), -np.inf)
        self._high = self._hi if self._hi is not None else np.full(int(ends[-1]), np.inf)
        self._seen = np.zeros(int(ends[-1]), dtype=np.bool_)

    def reset(self, robot: int) -> None:
        """Forget ``robot``'s previous target (after a placement)."""
        self._seen[self.slices[robot]] = False

    def _clamp(self, targets: np.ndarray, part: slice) -> np.ndarray:
        """``targets`` clamped into the joint ranges of ``part`` (a new array)."""
        if self._lo is None or self._hi is None:
            return np.array(targets, dtype=float)
        return np.minimum(np.maximum(targets, self._lo[part]), self._hi[part])

    def command(self, robot: int, targets: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """Velocity commands (rad/s) for ``robot`` given target and perceived angles (rad)."""
        part = self.slices[robot]
        targets = self._clamp(targets, part)
        previous = self._previous[part]
        if self.config.feedforward and self._seen[part].all():
            v = targets - previous
            v *= 1.0 / CYCLE_DT
            v += (previous - measured) * self._k
        else:
            v = (targets - measured) * self._k
        previous[:] = targets
        self._seen[part] = True
        np.minimum(v, self._vmax[part], out=v)
        np.maximum(v, self._vmin[part], out=v)
        return v

    def command_all(self, targets: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """Velocity commands (rad/s) of every robot at once: ``targets`` and ``measured``
        hold all robots' joints concatenated in robot order. The same numbers as
        :meth:`command` robot by robot, in one compiled loop."""
        return angle_loop(targets, measured, *self.loop_constants())  # type: ignore[no-any-return]

    def loop_constants(self) -> tuple[Any, ...]:
        """The arguments of :func:`angle_loop` after ``targets`` and ``measured``: the joint
        ranges, the previous targets and which joints have one (the controller's own arrays,
        updated in place), the feedforward flag, the gain and the speed limits."""
        return (self._low, self._high, self._previous, self._seen, self.config.feedforward,
                self._k, self._vmin, self._vmax)


@kernel
def angle_loop(targets: np.ndarray, measured: np.ndarray, low: np.ndarray, high: np.ndarray,
               previous: np.ndarray, seen: np.ndarray, feedforward: bool, gain: float,
               vmin: np.ndarray, vmax: np.ndarray) -> np.ndarray:
    """:func:`angle_loop_into` into a new array."""
    v = np.empty(len(targets))
    angle_loop_into(targets, measured, low, high, previous, seen, feedforward, gain, vmin,
                    vmax, v)
    return v


@kernel
def angle_loop_into(targets: np.ndarray, measured: np.ndarray, low: np.ndarray,
                    high: np.ndarray, previous: np.ndarray, seen: np.ndarray, feedforward: bool,
                    gain: float, vmin: np.ndarray, vmax: np.ndarray, out: np.ndarray) -> None:
    """:meth:`JointController.command_all` (compiled) into ``out``: per joint, the target
    clamped into [``low``, ``high``], the velocity command (with ``feedforward``, the
    feedforward loop where the joint has a previous target (``seen``), else the plain
    proportional loop, ``gain`` per second) clamped into [``vmin``, ``vmax``]; the clamped
    targets are stored in ``previous`` and every joint marked ``seen``."""
    rate = 1.0 / CYCLE_DT
    for j in range(len(targets)):
        t = max(targets[j], low[j])
        t = min(t, high[j])
        if feedforward and seen[j]:
            u = (t - previous[j]) * rate + (previous[j] - measured[j]) * gain
        else:
            u = (t - measured[j]) * gain
        previous[j] = t
        seen[j] = True
        out[j] = max(min(u, vmax[j]), vmin[j])
