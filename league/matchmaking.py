"""Matchmaking: whom the learner plays next, by prioritised fictitious self-play (PFSP).

AlphaStar's PFSP (Vinyals et al. 2019, "Grandmaster level in StarCraft II using multi-agent
reinforcement learning", Methods) picks opponent B from the pool C with probability

    P(B) = f(x_B) / sum_{C in pool} f(x_C),   x_B = the learner's win probability against B

(the payoff table, ``league.payoff``), with a weighting f:

* ``hard``: f_hard(x) = (1 - x)^p: the opponents the learner loses to, the more so the larger p;
  one it always beats is (almost) never drawn;
* ``var``: f_var(x) = x (1 - x): the opponents of about its level;
* ``uniform``: f = 1: plain fictitious self-play.

A share ``self_play`` of the games goes to the latest self (the learner against its current
policy; AlphaStar's main agents: 35 %), a share ``permanent_share`` (default 0) to the pool's
permanent members, evenly, whatever the learner's results against them (so that a learner
keeps meeting the opponents it is judged by, which PFSP's f_hard stops drawing once it beats
them), and the rest to the pool by PFSP. The pool: every other
member of the league, permanent members (Frozen, the scripted dribbler, ...) always, learned
members all or only the latest ``max_learned``. When every weight is 0 (the learner beats the
whole pool, with f_hard, or the pool's x are all 0 or 1, with f_var) the pool is drawn
uniformly; with an empty pool every game is self-play.

Roles (AlphaStar's league): a ``main`` agent plays as above; a ``main_exploiter`` plays only the
main agents' latest selves (PFSP over them; the main pool while there is no main agent), to
find what beats them now; a ``league_exploiter`` plays PFSP over the whole pool. Exploiters
never play themselves.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

WEIGHTINGS = ("hard", "var", "uniform")
#: The learners' roles (AlphaStar's league; ``league.registry.ROLES``): whom each plays.
ROLES = ("main", "main_exploiter", "league_exploiter")
EXPLOITERS = ROLES[1:]


@dataclass(frozen=True)
class MatchmakingConfig:
    """How opponents are drawn."""

    weighting: Literal["hard", "var", "uniform"] = "hard"
    p: float = 2.0  # the exponent of f_hard
    self_play: float = 0.35  # share of games against the latest self
    max_learned: int = 0  # learned members in the pool: the latest this many (0: all)
    permanent_share: float = 0.0  # share of games spread evenly over the permanent members

    def validate(self) -> None:
        """ValueError naming the first setting out of range."""
        if not self.p > 0:
            raise ValueError(f"p must be greater than 0, got {self.p}")
        if not 0 <= self.self_play <= 1:
            raise ValueError(f"self_play must be in [0, 1], got {self.self_play}")
        if self.max_learned < 0:
            raise ValueError(f"max_learned must be at least 0, got {self.max_learned}")
        if not 0 <= self.permanent_share <= 1 - self.self_play:
            raise ValueError(f"permanent_share must be in [0, 1 - self_play] = [0, "
                             f"{1 - self.self_play:g}], got {self.permanent_share}")


def f_hard(x: np.ndarray | float, p: float = 2.0) -> np.ndarray:
    """(1 - x)^p: weighs the opponents the learner loses to."""
    return np.power(1.0 - np.asarray(x, dtype=np.float64), p)


def f_var(x: np.ndarray | float) -> np.ndarray:
    """x (1 - x): weighs the opponents of the learner's level."""
    x = np.asarray(x, dtype=np.float64)
    return x * (1.0 - x)


def weights(x: np.ndarray | Sequence[float], config: MatchmakingConfig) -> np.ndarray:
    """f(x) of the configured weighting for each win probability in ``x``."""
    x = np.asarray(x, dtype=np.float64)
    if config.weighting == "hard":
        return f_hard(x, config.p)
    if config.weighting == "var":
        return f_var(x)
    return np.ones_like(x)


def pfsp(x: np.ndarray | Sequence[float], config: MatchmakingConfig) -> np.ndarray:
    """PFSP's probabilities over a pool whose win probabilities are ``x`` (uniform when every
    weight is 0)."""
    w = weights(x, config)
    if len(w) == 0:
        return w
    total = w.sum()
    return w / total if total > 0 else np.full(len(w), 1.0 / len(w))


@dataclass(frozen=True)
class Candidate:
    """A league member as matchmaking sees it (``league.registry.Member`` fits)."""

    name: str
    kind: str  # "permanent" or "learned"


def pool(learner: str, members: Sequence[Any], config: MatchmakingConfig,
         role: str = "main") -> list[str]:
    """The learner's possible opponents, in ``members``' order (registration order), not the
    learner itself. A ``main`` agent or a ``league_exploiter``: every permanent member, and the
    learned ones (all, or the latest ``max_learned``) but the exploiters' live members: an
    exploiter joins the league through its snapshots (AlphaStar's main agents play the past
    players), so a main agent neither trains against one that is still training on it nor is
    gated by it. A ``main_exploiter``: the main agents' live members (their latest selves),
    else, while there is none, the main pool. ``members`` have ``name``, ``kind`` and (for
    roles) ``role`` and ``learner``."""
    others = [m for m in members if m.name != learner]
    if role == "main_exploiter":
        mains = [m.name for m in others if getattr(m, "role", None) == "main"
                 and getattr(m, "learner", False)]
        if mains:
            return mains
    elif role not in ROLES:
        raise ValueError(f"unknown role {role!r}; roles are {ROLES}")
    others = [m for m in others if not (getattr(m, "learner", False)
                                        and getattr(m, "role", None) in EXPLOITERS)]
    learned = [m.name for m in others if m.kind != "permanent"]
    keep = set(learned[-config.max_learned:] if config.max_learned else learned)
    return [m.name for m in others if m.kind == "permanent" or m.name in keep]


def probabilities(learner: str, members: Sequence[Any], win_prob: Callable[[str, str], float],
                  config: MatchmakingConfig, role: str = "main") -> dict[str, float]:
    """Each opponent's probability for the learner's next game, the learner's own name
    standing for the latest self; ``win_prob(i, j)`` is the payoff table's x_ij
    (``PayoffTable.win_prob``). The values sum to 1. Only a ``main`` agent plays itself (its
    ``self_play`` share); exploiters play their pool (:func:`pool`). The ``permanent_share``
    goes to the pool's permanent members evenly (to PFSP when the pool has none)."""
    names = pool(learner, members, config, role)
    if not names:
        return {learner: 1.0}
    x = np.array([win_prob(learner, name) for name in names], dtype=np.float64)
    self_play = config.self_play if role == "main" else 0.0
    kinds = {m.name: m.kind for m in members}
    permanent = [name for name in names if kinds.get(name) == "permanent"]
    even = config.permanent_share if permanent else 0.0
    share = 1.0 - self_play - even
    out = {learner: self_play} if self_play > 0 else {}
    out.update({name: share * float(q) for name, q in zip(names, pfsp(x, config), strict=True)})
    for name in permanent:
        out[name] += even / len(permanent)
    return out


def draw(probs: dict[str, float], rng: np.random.Generator, n: int = 1) -> list[str]:
    """``n`` opponents drawn with ``probs`` (from :func:`probabilities`) by ``rng``: the same
    generator state gives the same opponents."""
    if n < 0:
        raise ValueError(f"n must be at least 0, got {n}")
    names = list(probs)
    p = np.array([probs[name] for name in names], dtype=np.float64)
    picks = rng.choice(len(names), size=n, p=p / p.sum())
    return [names[int(i)] for i in picks]
