"""Linear inverted pendulum with a piecewise-linear ZMP, solved analytically.

Per horizontal axis the CoM obeys x'' = w^2 (x - p), w = sqrt(g / z_c). On a segment of duration
T where the ZMP moves linearly from a to b, the deviation y = x - p obeys y'' = w^2 y, so with the
CoM fixed at both ends

    x(t) = p(t) + [(x0 - a) sinh(w (T - t)) + (xT - b) sinh(w t)] / sinh(w T).

A step is a chain of such segments. Two boundary-value problems are solved in closed form:

* positions at both ends (:meth:`LipmTrajectory.boundary_value`): the interior knots follow from
  continuity of the CoM velocity, a tridiagonal linear system (Thomas algorithm);
* position and velocity at the start, position at the end (:meth:`LipmTrajectory.shifted`): the
  trajectory is the initial-value solution, and a uniform shift of chosen ZMP knots (the ZMP
  moving on the support foot) is solved for, as the end position is affine in it. This keeps the
  CoM velocity continuous from step to step; the shift is clamped to stay on the foot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from soccer_marl.jit import clamp, kernel

GRAVITY = 9.81


class Segment(NamedTuple):
    """One piece of the CoM trajectory: duration, ZMP end points and CoM end points."""

    duration: float
    zmp_start: float
    zmp_end: float
    com_start: float
    com_end: float


class LipmChain:
    """Segment durations with their hyperbolic functions, computed once.

    A walking engine's steps all have the same phase durations; it keeps one chain and solves
    each step's trajectories on it (:meth:`boundary_value`, :meth:`shifted`) without
    recomputing them.
    """

    def __init__(self, omega: float, durations: Sequence[float]) -> None:
        if len(durations) < 1 or any(not d > 0 for d in durations):
            raise ValueError("need n >= 1 positive segment durations")
        self.omega = omega
        self.durations = tuple(durations)
        #: sinh and cosh of omega times each duration (arrays, as the compiled functions below
        #: read them).
        self.sinh = np.array([math.sinh(omega * d) for d in durations])
        self.cosh = np.array([math.cosh(omega * d) for d in durations])
        ends = []
        total = 0.0
        for d in durations:
            total += d
            ends.append(total)
        self.ends = tuple(ends)
        self.duration = total
        # The same as arrays, for the compiled functions below.
        self.durations_array = np.array(self.durations)
        self.ends_array = np.array(ends)

    def boundary_value(self, zmp_knots: Sequence[float], com_start: float,
                       com_end: float) -> LipmTrajectory:
        """:meth:`LipmTrajectory.boundary_value` on these durations."""
        self._check_knots(zmp_knots)
        zmp = np.array(zmp_knots, dtype=np.float64)
        com = _solve_knots(self.omega, self.durations_array, zmp, com_start, com_end,
                           self.cosh, self.sinh)
        return LipmTrajectory._on_chain(self, zmp, com)

    def _check_knots(self, zmp_knots: Sequence[float]) -> None:
        if len(zmp_knots) != len(self.durations) + 1:
            raise ValueError("need n >= 1 segment durations and n + 1 ZMP knots")

    def shifted(self, zmp_knots: Sequence[float], com_start: float, velocity_start: float,
                com_end: float, shifted_knots: Sequence[int],
                max_shift: float) -> LipmTrajectory:
        """:meth:`LipmTrajectory.shifted` on these durations."""
        self._check_knots(zmp_knots)
        zmp, com, shift = shifted_solution(
            self.omega, self.durations_array, np.array(zmp_knots, dtype=np.float64), com_start,
            velocity_start, com_end, np.array(shifted_knots, dtype=np.int64), max_shift)
        traj = LipmTrajectory._on_chain(self, zmp, com)
        traj.shift = shift
        return traj


class LipmTrajectory:
    """The CoM trajectory of one axis over a chain of linear-ZMP segments."""

    def __init__(self, omega: float, durations: Sequence[float], zmp_knots: Sequence[float],
                 com_knots: Sequence[float], chain: LipmChain | None = None) -> None:
        """``zmp_knots`` and ``com_knots`` hold the ZMP and the CoM at the n + 1 boundaries of
        n segments. ``chain``: the durations' precomputed functions (same omega and
        durations), if at hand."""
        _check(durations, zmp_knots)
        if len(com_knots) != len(zmp_knots):
            raise ValueError("need as many CoM knots as ZMP knots")
        self._set(chain if chain is not None else LipmChain(omega, durations),
                  np.array(zmp_knots, dtype=np.float64), np.array(com_knots, dtype=np.float64))

    @classmethod
    def _on_chain(cls, chain: LipmChain, zmp_knots: np.ndarray,
                  com_knots: np.ndarray) -> LipmTrajectory:
        """The trajectory on ``chain`` with knots (arrays) already checked against it."""
        traj = cls.__new__(cls)
        traj._set(chain, zmp_knots, com_knots)
        return traj

    def _set(self, chain: LipmChain, zmp: np.ndarray, com: np.ndarray) -> None:
        self.omega = chain.omega
        self.shift = 0.0
        #: One row per segment: (duration, zmp start, zmp end, com start, com end,
        #: sinh(w duration)); what the compiled functions below evaluate.
        self.table = _table(chain.durations_array, chain.sinh, zmp, com)
        self._ends = chain.ends_array
        self.duration = chain.duration

    @property
    def segments(self) -> tuple[Segment, ...]:
        """The pieces of the trajectory."""
        return tuple(Segment(*row[:5]) for row in self.table.tolist())

    @classmethod
    def boundary_value(cls, omega: float, durations: Sequence[float],
                       zmp_knots: Sequence[float], com_start: float,
                       com_end: float) -> LipmTrajectory:
        """The trajectory with the CoM at ``com_start`` and ``com_end``, velocity continuous
        inside the chain (it may jump at the ends)."""
        _check(durations, zmp_knots)
        return LipmChain(omega, durations).boundary_value(zmp_knots, com_start, com_end)

    @classmethod
    def shifted(cls, omega: float, durations: Sequence[float], zmp_knots: Sequence[float],
                com_start: float, velocity_start: float, com_end: float,
                shifted_knots: Sequence[int], max_shift: float) -> LipmTrajectory:
        """The trajectory leaving ``com_start`` at ``velocity_start`` that reaches ``com_end``
        by shifting the ZMP knots ``shifted_knots`` by a common offset, at most ``max_shift``
        either way (then it ends as close as it can). The offset used is in ``.shift``."""
        _check(durations, zmp_knots)
        return LipmChain(omega, durations).shifted(zmp_knots, com_start, velocity_start,
                                                    com_end, shifted_knots, max_shift)

    def _locate(self, t: float) -> tuple[tuple[float, ...], float]:
        """The segment holding time ``t`` and the time into it (both clamped to the chain)."""
        i, tau = locate(self.table, self._ends, t)
        return tuple(self.table[i].tolist()), tau

    def zmp(self, t: float) -> float:
        """The ZMP at time ``t`` from the start of the chain."""
        (d, a, b, _, _, _), tau = self._locate(t)
        return a + (b - a) * tau / d

    def position(self, t: float) -> float:
        """CoM position at time ``t`` (clamped to the chain)."""
        return chain_position(self.table, self._ends, self.omega, t)

    def velocity(self, t: float) -> float:
        """CoM velocity at time ``t`` (clamped to the chain)."""
        return chain_velocity(self.table, self._ends, self.omega, t)

    def acceleration(self, t: float) -> float:
        """CoM acceleration at time ``t``: w^2 (x - p) by construction."""
        return self.omega ** 2 * (self.position(t) - self.zmp(t))


@kernel
def locate(table: np.ndarray, ends: np.ndarray, t: float) -> tuple[int, float]:
    """The row of ``table`` (a :attr:`LipmTrajectory.table`) whose segment holds time ``t``
    of a chain ending its segments at ``ends``, and the time into it (both clamped to the
    chain)."""
    start = 0.0
    last = len(ends) - 1
    for i in range(last + 1):
        end = ends[i]
        if t <= end or i == last:
            tau = t - start
            d = table[i, 0]
            return i, (0.0 if tau < 0.0 else d if tau > d else tau)
        start = end
    return last, 0.0  # unreachable: a chain has a segment


@kernel
def chain_position(table: np.ndarray, ends: np.ndarray, omega: float, t: float) -> float:
    """CoM position at time ``t`` of the trajectory with pieces ``table`` on a chain ending
    its segments at ``ends`` (:meth:`LipmTrajectory.position`, compiled)."""
    i, tau = locate(table, ends, t)
    d, a, b, x0, x1, sh = table[i, 0], table[i, 1], table[i, 2], table[i, 3], table[i, 4], \
        table[i, 5]
    p = a + (b - a) * tau / d
    return p + ((x0 - a) * math.sinh(omega * (d - tau)) + (x1 - b) * math.sinh(omega * tau)) / sh


@kernel
def chain_velocity(table: np.ndarray, ends: np.ndarray, omega: float, t: float) -> float:
    """CoM velocity at time ``t``, as :func:`chain_position` its position."""
    i, tau = locate(table, ends, t)
    d, a, b, x0, x1, sh = table[i, 0], table[i, 1], table[i, 2], table[i, 3], table[i, 4], \
        table[i, 5]
    return (b - a) / d + omega * (-(x0 - a) * math.cosh(omega * (d - tau))
                                  + (x1 - b) * math.cosh(omega * tau)) / sh


@kernel
def _table(durations: np.ndarray, sinh: np.ndarray, zmp: np.ndarray,
           com: np.ndarray) -> np.ndarray:
    """The pieces of :attr:`LipmTrajectory.table` from the knots."""
    n = len(durations)
    table = np.empty((n, 6))
    for i in range(n):
        table[i, 0], table[i, 1], table[i, 2] = durations[i], zmp[i], zmp[i + 1]
        table[i, 3], table[i, 4], table[i, 5] = com[i], com[i + 1], sinh[i]
    return table


def _check(durations: Sequence[float], zmp_knots: Sequence[float]) -> None:
    if len(durations) < 1 or len(zmp_knots) != len(durations) + 1:
        raise ValueError("need n >= 1 segment durations and n + 1 ZMP knots")
    if any(not d > 0 for d in durations):
        raise ValueError("segment durations must be positive")


@kernel
def integrate(w: float, durations: np.ndarray, zmp: np.ndarray, x0: float,
              v0: float) -> np.ndarray:
    """CoM positions at every knot of the initial-value solution from (x0, v0)."""
    knots = np.empty(len(durations) + 1)
    knots[0] = x0
    x, v = x0, v0
    for i in range(len(durations)):
        d = durations[i]
        slope = (zmp[i + 1] - zmp[i]) / d
        y, yd = x - zmp[i], v - slope
        c, s = math.cosh(w * d), math.sinh(w * d)
        x = zmp[i + 1] + y * c + yd * s / w
        v = slope + y * w * s + yd * c
        knots[i + 1] = x
    return knots


@kernel
def shifted_solution(w: float, durations: np.ndarray, zmp: np.ndarray, x0: float, v0: float,
                  x_end: float, indices: np.ndarray,
                  max_shift: float) -> tuple[np.ndarray, np.ndarray, float]:
    """:meth:`LipmTrajectory.shifted`'s knots: the ZMP knots with ``indices`` shifted, the
    CoM knots of the initial-value solution from (x0, v0) on them, and the shift."""
    base = integrate(w, durations, _moved(zmp, indices, 0.0), x0, v0)[-1]
    gain = integrate(w, durations, _moved(zmp, indices, 1.0), x0, v0)[-1] - base
    shift = clamp((x_end - base) / gain if abs(gain) > 1e-12 else 0.0, -max_shift, max_shift)
    moved = _moved(zmp, indices, shift)
    return moved, integrate(w, durations, moved, x0, v0), shift


@kernel
def _moved(zmp: np.ndarray, indices: np.ndarray, shift: float) -> np.ndarray:
    out = zmp.copy()
    for i in indices:
        out[i] += shift
    return out


@kernel
def _solve_knots(w: float, durations: np.ndarray, zmp: np.ndarray, x0: float, xn: float,
                 cosh: np.ndarray, sinh: np.ndarray) -> np.ndarray:
    """CoM at every segment boundary such that the CoM velocity is continuous inside the chain.

    With y_i = X_i - zmp_i, C_i = cosh(w T_i), S_i = sinh(w T_i) and ZMP slope s_i, velocity
    continuity at knot k (between segments k-1 and k) reads
        -w/S_{k-1} y_{k-1} + w (C_{k-1}/S_{k-1} + C_k/S_k) y_k - w/S_k y_{k+1} = s_k - s_{k-1},
    since a segment's deviation rate is w (-y_start C + y_end) / S at its start and
    w (-y_start + y_end C) / S at its end. ``cosh`` and ``sinh``: C and S of the durations.
    """
    n = len(durations)
    knots = np.empty(n + 1)
    knots[0], knots[n] = x0, xn
    if n == 1:
        return knots
    c, s = cosh, sinh
    slope = np.empty(n)
    for i in range(n):
        slope[i] = (zmp[i + 1] - zmp[i]) / durations[i]
    y0, yn = x0 - zmp[0], xn - zmp[n]
    # Unknowns y_1..y_{n-1}; row k (1-based) couples y_{k-1}, y_k, y_{k+1}.
    m = n - 1
    lower, diag, upper, rhs = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    for r in range(m):
        k = r + 1
        lower[r] = -w / s[k - 1]
        diag[r] = w * (c[k - 1] / s[k - 1] + c[k] / s[k])
        upper[r] = -w / s[k]
        rhs[r] = slope[k] - slope[k - 1]
    rhs[0] -= lower[0] * y0
    rhs[m - 1] -= upper[m - 1] * yn
    # Thomas algorithm.
    for r in range(1, m):
        f = lower[r] / diag[r - 1]
        diag[r] -= f * upper[r - 1]
        rhs[r] -= f * rhs[r - 1]
    y = np.empty(m)
    y[m - 1] = rhs[m - 1] / diag[m - 1]
    for r in range(m - 2, -1, -1):
        y[r] = (rhs[r] - upper[r] * y[r + 1]) / diag[r]
    for i in range(m):
        knots[i + 1] = y[i] + zmp[i + 1]
    return knots


def omega(com_height: float, gravity: float = GRAVITY) -> float:
    """The pendulum's natural frequency sqrt(g / z_c) (1/s)."""
    if com_height <= 0:
        raise ValueError(f"CoM height must be positive, got {com_height}")
    return math.sqrt(gravity / com_height)
