"""The payoff table: each pair's recent results as an exponentially weighted win probability.

For members i and j, x_ij estimates i's probability of beating j from their matches, newer ones
weighing more: the k-th of n counted results r_k (1 for i's win, 0 for j's, 0.5 for a draw when
draws count) has weight (1 - rate)^(n - k), and ``prior_games`` pseudo-games at ``prior`` stand
in for the unknown,

    x_ij = (prior_games * prior + sum_k (1 - rate)^(n - k) r_k)
           / (prior_games + sum_k (1 - rate)^(n - k)),

an exponential moving average of the results that starts at ``prior`` instead of at the first
result (AlphaStar's league keeps its payoff as such decayed counts). An unseen pair, or one
whose every match was a draw left out, has x = ``prior``; x_ji = 1 - x_ij and x_ii = 0.5.
Draws (time-outs, falls, a robot out, the ball over a side line: no one dribbled) are left
out by default (``draws: exclude``, as the tournament's metric M leaves them out), or count as
half a win for each side (``draws: half``).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np


@dataclass(frozen=True)
class PayoffConfig:
    """How the payoff table weighs results."""

    rate: float = 0.01  # weight of the newest result: the weights decay by (1 - rate) a game
    prior: float = 0.5  # the win probability of a pair without results
    prior_games: float = 1.0  # how many games the prior counts as (0: the results alone)
    draws: Literal["exclude", "half"] = "exclude"  # a draw is left out, or half a win each

    def validate(self) -> None:
        """ValueError naming the first setting out of range."""
        if not 0 < self.rate <= 1:
            raise ValueError(f"rate must be in (0, 1], got {self.rate}")
        if not 0 <= self.prior <= 1:
            raise ValueError(f"prior must be in [0, 1], got {self.prior}")
        if not self.prior_games >= 0:
            raise ValueError(f"prior_games must be at least 0, got {self.prior_games}")


@dataclass
class _Pair:
    score: float = 0.0  # decayed sum of the first member's results
    weight: float = 0.0  # decayed count
    games: int = 0  # results counted (not decayed)


class PayoffTable:
    """Win probabilities of every pair of members, updated one match at a time.

    Feed it the registry's matches in order (:meth:`add_matches` takes ``league.registry``'s
    ``Match`` objects, or anything with ``id``, ``a``, ``b`` and ``outcome``); it remembers the
    last match id it saw, so that ``table.add_matches(registry.matches(after=table.last_id))``
    brings it up to date.
    """

    def __init__(self, config: PayoffConfig | None = None) -> None:
        self.config = config or PayoffConfig()
        self._pairs: dict[tuple[str, str], _Pair] = {}
        self.last_id = 0

    def add(self, a: str, b: str, outcome: str) -> None:
        """Count one match of A against B that ``outcome`` ("a", "b" or "draw") ended."""
        if outcome not in ("a", "b", "draw"):
            raise ValueError(f"outcome must be 'a', 'b' or 'draw', got {outcome!r}")
        if a == b or (outcome == "draw" and self.config.draws == "exclude"):
            return
        result = {"a": 1.0, "b": 0.0, "draw": 0.5}[outcome]
        if b < a:  # kept from the side of the name that sorts first
            a, b, result = b, a, 1.0 - result
        pair = self._pairs.setdefault((a, b), _Pair())
        keep = 1.0 - self.config.rate
        pair.score = keep * pair.score + result
        pair.weight = keep * pair.weight + 1.0
        pair.games += 1

    def add_matches(self, matches: Iterable[Any]) -> int:
        """Count ``matches`` (objects with ``id``, ``a``, ``b``, ``outcome``) in order;
        returns how many were newer than :attr:`last_id` (older ones are skipped)."""
        added = 0
        for match in matches:
            if match.id <= self.last_id:
                continue
            self.add(match.a, match.b, match.outcome)
            self.last_id = match.id
            added += 1
        return added

    def _pair(self, i: str, j: str) -> _Pair | None:
        return self._pairs.get((i, j) if i < j else (j, i))

    def win_prob(self, i: str, j: str) -> float:
        """x_ij: the probability that member ``i`` beats member ``j``."""
        if i == j:
            return 0.5
        pair, c = self._pair(i, j), self.config
        if pair is None or pair.weight + c.prior_games == 0:
            return c.prior
        x = (c.prior_games * c.prior + pair.score) / (c.prior_games + pair.weight)
        return x if i < j else 1.0 - x

    def games(self, i: str, j: str) -> int:
        """How many results of ``i`` against ``j`` the table counted."""
        pair = self._pair(i, j)
        return 0 if pair is None or i == j else pair.games

    def matrix(self, names: Sequence[str], unseen: float = float("nan")) -> np.ndarray:
        """x of every row member against every column member; ``unseen`` where a pair has no
        counted result (and on the diagonal)."""
        out = np.full((len(names), len(names)), unseen, dtype=np.float64)
        for r, i in enumerate(names):
            for c, j in enumerate(names):
                if i != j and self.games(i, j):
                    out[r, c] = self.win_prob(i, j)
        return out
