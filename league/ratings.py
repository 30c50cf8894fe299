"""Skill ratings of league members with openskill (Weng and Lin's Bayesian approximation).

Every member has a rating, a normal belief N(mu, sigma^2) about its skill; each rated match
moves the winner's mu up and the loser's down and shrinks both sigmas (openskill's
Plackett-Luce model by default, or Bradley-Terry; with two players they differ only slightly).
``tau`` adds a little variance before every update, so that sigma never collapses and a member
that keeps changing (a learner) can still move. Members are ranked by the conservative rating
mu - z sigma (z = 3: the skill is above it with about 99.9 % belief).

Which matches are rated: a decisive one (one side dribbled) as a win and a loss; a match that
counts for neither side (time-out, fall, robot out, ball over a side line) is a *draw*, left out
(``draws: exclude``, the default, as the tournament's metric M leaves it out) or rated as a tie
(``draws: tie``); a member against itself is never rated. Matches are rated one at a time in
the order they were recorded (``league.registry`` does it in the transaction that records the
match), so the ratings are a function of that order and :func:`replay` reproduces them.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Literal

OUTCOMES = ("a", "b", "draw")


@dataclass(frozen=True)
class RatingConfig:
    """The openskill model and its parameters (openskill's defaults), and what counts."""

    model: Literal["plackett_luce", "bradley_terry"] = "plackett_luce"
    mu: float = 25.0  # a new member's mean
    sigma: float = 25.0 / 3.0  # a new member's standard deviation
    beta: float = 25.0 / 6.0  # performance noise: the skill gap for about 76 % wins
    tau: float = 25.0 / 300.0  # dynamics: standard deviation added before every update
    draws: Literal["exclude", "tie"] = "exclude"  # matches no one won: not rated, or a tie
    z: float = 3.0  # the conservative rating is mu - z sigma

    def validate(self) -> None:
        """ValueError naming the first setting out of range."""
        for name in ("sigma", "beta"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be greater than 0, got {getattr(self, name)}")
        if not (self.tau >= 0 and self.z >= 0):
            raise ValueError(f"tau and z must be at least 0, got {self.tau} and {self.z}")


@dataclass(frozen=True)
class Rating:
    """A member's rating: the mean and standard deviation of its skill."""

    mu: float
    sigma: float

    def conservative(self, z: float = 3.0) -> float:
        """mu - z sigma: the rating members are ranked by."""
        return self.mu - z * self.sigma


def initial(config: RatingConfig) -> Rating:
    """A new member's rating."""
    return Rating(config.mu, config.sigma)


@functools.lru_cache(maxsize=8)
def _model(config: RatingConfig) -> Any:
    from openskill.models import BradleyTerryFull, PlackettLuce

    cls = PlackettLuce if config.model == "plackett_luce" else BradleyTerryFull
    return cls(mu=config.mu, sigma=config.sigma, beta=config.beta, tau=config.tau)


def is_rated(config: RatingConfig, a: str, b: str, outcome: str) -> bool:
    """Whether the match of members ``a`` and ``b`` with ``outcome`` changes their ratings."""
    if outcome not in OUTCOMES:
        raise ValueError(f"outcome must be one of {OUTCOMES}, got {outcome!r}")
    return a != b and (outcome != "draw" or config.draws == "tie")


def update(config: RatingConfig, a: Rating, b: Rating, outcome: str) -> tuple[Rating, Rating]:
    """The ratings of A and B after a match that ``outcome`` ("a", "b" or "draw") ended (a
    draw as a tie: :func:`is_rated` says whether to rate it at all)."""
    if outcome not in OUTCOMES:
        raise ValueError(f"outcome must be one of {OUTCOMES}, got {outcome!r}")
    model = _model(config)
    ranks = {"a": [0, 1], "b": [1, 0], "draw": [0, 0]}[outcome]
    (ra,), (rb,) = model.rate([[model.rating(mu=a.mu, sigma=a.sigma)],
                               [model.rating(mu=b.mu, sigma=b.sigma)]], ranks=ranks)
    return Rating(float(ra.mu), float(ra.sigma)), Rating(float(rb.mu), float(rb.sigma))


def win_probability(config: RatingConfig, a: Rating, b: Rating) -> float:
    """The model's probability that A beats B."""
    model = _model(config)
    return float(model.predict_win([[model.rating(mu=a.mu, sigma=a.sigma)],
                                    [model.rating(mu=b.mu, sigma=b.sigma)]])[0])


def replay(config: RatingConfig, members: Iterable[str],
           matches: Iterable[tuple[str, str, str]]) -> dict[str, Rating]:
    """Every member's rating after the matches ``(a, b, outcome)``, rated in the given order
    from :func:`initial` ratings (what the registry's incremental ratings must equal)."""
    ratings = {name: initial(config) for name in members}
    for a, b, outcome in matches:
        if is_rated(config, a, b, outcome):
            ratings[a], ratings[b] = update(config, ratings[a], ratings[b], outcome)
    return ratings
