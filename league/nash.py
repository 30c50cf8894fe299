"""Nash averaging: the members of a league judged against the Nash mixture of their payoffs.

For members whose empirical payoff is the antisymmetric matrix ``A`` (``A[i, j]`` = i's win
probability against j minus one half; ``A[j, i] = -A[i, j]``), the symmetric zero-sum game
``A`` has value 0 and a set of Nash equilibria; Nash averaging (Balduzzi, Tuyls, Perolat and
Graepel, "Re-evaluating evaluation", NeurIPS 2018) picks the one of maximum entropy, which is
unique and does not change when a member is copied into the population. Each member's *Nash
score* is its expected payoff against that mixture, ``(A p)[i]``: at most 0, and 0 exactly for
the members the mixture holds.

The equilibrium comes from two solves with SciPy: a linear program for the game's value ``v``
(the largest ``v`` with ``A^T p >= v``, ``p`` a distribution; 0 for an antisymmetric matrix),
then the distribution of maximum entropy among those that still guarantee ``v`` (SLSQP).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: How far below the game's value a mixture's worst payoff may fall and still count as optimal.
TOLERANCE = 1e-7


@dataclass(frozen=True)
class NashAveraging:
    """The maximum-entropy Nash mixture of a population and each member's score against it."""

    names: tuple[str, ...]
    weights: np.ndarray  # the mixture, one weight per member, summing to 1
    scores: np.ndarray  # each member's expected payoff against the mixture (<= 0)
    value: float  # the game's value (0 for an antisymmetric payoff)

    def weight(self, name: str) -> float:
        """Member ``name``'s weight in the mixture."""
        return float(self.weights[self.names.index(name)])

    def score(self, name: str) -> float:
        """Member ``name``'s expected payoff against the mixture."""
        return float(self.scores[self.names.index(name)])


def game_value(payoff: np.ndarray) -> tuple[float, np.ndarray]:
    """The value of the zero-sum game whose row player gets ``payoff`` and an optimal mixture
    of the rows (a linear program)."""
    from scipy.optimize import linprog

    a = _checked(payoff)
    n = len(a)
    # variables (p_1 .. p_n, v): maximise v subject to v - (A^T p)_j <= 0, sum p = 1, p >= 0
    cost = np.zeros(n + 1)
    cost[-1] = -1.0
    upper = np.hstack([-a.T, np.ones((n, 1))])
    equal = np.hstack([np.ones((1, n)), np.zeros((1, 1))])
    result = linprog(cost, A_ub=upper, b_ub=np.zeros(n), A_eq=equal, b_eq=[1.0],
                     bounds=[(0.0, 1.0)] * n + [(None, None)], method="highs")
    if not result.success:  # pragma: no cover - a bounded LP with a feasible point always solves
        raise RuntimeError(f"the game's linear program failed: {result.message}")
    return float(result.x[-1]), np.clip(result.x[:n], 0.0, None)


def max_entropy_nash(payoff: np.ndarray) -> tuple[np.ndarray, float]:
    """The maximum-entropy optimal mixture of the rows of ``payoff`` and the game's value."""
    from scipy.optimize import minimize

    a = _checked(payoff)
    n = len(a)
    value, start = game_value(a)
    if n == 1:
        return np.ones(1), value

    def negative_entropy(p: np.ndarray) -> float:
        q = np.clip(p, 1e-300, None)
        return float(np.sum(q * np.log(q)))

    def gradient(p: np.ndarray) -> np.ndarray:
        return np.log(np.clip(p, 1e-12, None)) + 1.0

    constraints = [{"type": "eq", "fun": lambda p: np.sum(p) - 1.0,
                    "jac": lambda p: np.ones_like(p)},
                   {"type": "ineq", "fun": lambda p: a.T @ p - (value - TOLERANCE),
                    "jac": lambda p: a.T}]
    guess = 0.5 * start + 0.5 * _support_uniform(start)
    result = minimize(negative_entropy, guess, jac=gradient, method="SLSQP",
                      bounds=[(0.0, 1.0)] * n, constraints=constraints,
                      options={"ftol": 1e-12, "maxiter": 500})
    p = np.clip(result.x if result.success else start, 0.0, None)
    if np.min(a.T @ p) < value - 1e-5:  # the optimiser strayed: keep the LP's mixture
        p = start
    p[p < 1e-6] = 0.0
    return p / p.sum(), value


def nash_averaging(names: Sequence[str], win_probs: np.ndarray) -> NashAveraging:
    """Nash averaging of the members ``names`` from their win probabilities (``win_probs[i,
    j]``: i beats j; NaN for a pair never played, taken as even; the diagonal is ignored)."""
    x = np.array(win_probs, dtype=np.float64)
    if x.shape != (len(names), len(names)):
        raise ValueError(f"win_probs must be {len(names)} x {len(names)} for {len(names)} "
                         f"members, got shape {x.shape}")
    x = np.where(np.isnan(x), 0.5, x)
    np.fill_diagonal(x, 0.5)
    if np.any((x < 0) | (x > 1)):
        raise ValueError("win probabilities must lie in [0, 1]")
    a = (x - x.T) / 2  # antisymmetric: the mean of x_ij - 1/2 and 1/2 - x_ji
    weights, value = max_entropy_nash(a)
    return NashAveraging(tuple(names), weights, a @ weights, value)


def empirical_win_probs(names: Sequence[str], matches: Iterable[Any]) -> np.ndarray:
    """Each pair's share of its decisive matches won, the paper's M (rows against columns):
    ``matches`` are objects with ``a``, ``b`` and ``outcome`` ("a", "b" or "draw", left out);
    NaN for a pair without a decisive match, and on the diagonal."""
    index = {name: i for i, name in enumerate(names)}
    wins = np.zeros((len(names), len(names)))
    for m in matches:
        if m.outcome == "draw" or m.a == m.b or m.a not in index or m.b not in index:
            continue
        winner, loser = (m.a, m.b) if m.outcome == "a" else (m.b, m.a)
        wins[index[winner], index[loser]] += 1
    decisive = wins + wins.T
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(decisive > 0, wins / np.where(decisive > 0, decisive, 1), np.nan)


def _support_uniform(p: np.ndarray) -> np.ndarray:
    support = p > 1e-9
    return support / support.sum()


def _checked(payoff: np.ndarray) -> np.ndarray:
    a = np.asarray(payoff, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        raise ValueError(f"the payoff must be a non-empty square matrix, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("the payoff must be finite")
    return a


@dataclass(frozen=True)
class Exploitability:
    """The best exploiter's win rate against a main agent (AlphaStar's estimate of how far a
    main agent is from unexploitable): M over their decisive matches."""

    main: str
    exploiter: str
    win_rate: float


def exploitability(members: Sequence[Any], win_probs: np.ndarray) -> list[Exploitability]:
    """For each main agent's live member (``role`` "main", ``learner``), the exploiter member
    (a main or league exploiter, or one of their snapshots) with the highest win rate against
    it in ``win_probs`` (:func:`empirical_win_probs` over ``members``' names, in order); main
    agents no exploiter has a decisive match with are left out."""
    names = [m.name for m in members]
    exploiters = [i for i, m in enumerate(members)
                  if getattr(m, "role", None) in ("main_exploiter", "league_exploiter")]
    out = []
    for j, m in enumerate(members):
        if getattr(m, "role", None) != "main" or not getattr(m, "learner", False):
            continue
        rates = [(win_probs[i, j], names[i]) for i in exploiters if np.isfinite(win_probs[i, j])]
        if rates:
            rate, best = max(rates)
            out.append(Exploitability(m.name, best, float(rate)))
    return out
