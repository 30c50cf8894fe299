"""The policy interface the environments drive internal opponents with, and simple policies.

A policy maps one agent's observation (its own egocentric view, ``soccer_marl.tasks.observations``)
to a walking request ``(ux, uy, utheta)``. ``normalized`` says which units ``act`` returns: False,
metres and radians per second; True, fractions of the environment's action limits in [-1, 1].
Environments clip what they get into the limits.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable

import numpy as np

from soccer_marl.skills.walk import is_normalized
from soccer_marl.tasks.game import game_duel_view
from soccer_marl.tasks.observations import DRIBBLE, ObservationLayout, duel_view
from soccer_marl.walking.params import REQUEST_LIMITS


class Policy(ABC):
    """reset() at the start of each episode (and when the robot it drives is respawned);
    act(observation) -> action[3]; act_batch(observations[N, d]) -> actions[N, 3]."""

    normalized: bool = False

    def reset(self) -> None:  # noqa: B027 - stateless policies need no reset
        """Forget any per-episode state."""

    @abstractmethod
    def act(self, observation: np.ndarray) -> np.ndarray:
        """The action for one observation."""

    def act_batch(self, observations: np.ndarray) -> np.ndarray:
        """Actions for a batch of observations, one row per environment; override to
        vectorise. This default runs ``act`` row by row, which suits policies without memory;
        a policy with per-episode memory keeps one per row (``ScriptedDribbler``)."""
        observations = np.asarray(observations)
        if observations.ndim != 2:
            raise ValueError(f"act_batch expects observations[N, d], got shape "
                             f"{observations.shape}")
        if len(observations) == 0:
            return np.zeros((0, 3), dtype=np.float32)
        return np.stack([np.asarray(self.act(o), dtype=np.float32) for o in observations])


def is_policy(obj: object) -> bool:
    """Whether ``obj`` offers the policy interface (callable ``reset`` and ``act``)."""
    return callable(getattr(obj, "reset", None)) and callable(getattr(obj, "act", None))


class DuelView(Policy):
    """A policy that reads the 1v1 dribble observation playing in a match of teams: it gets the
    head of the team player's observation (``soccer_marl.tasks.observations.duel_view``: the
    1v1 view against the opponent nearest the ball) and acts as it would 1v1."""

    def __init__(self, policy: object, view: Callable[[np.ndarray], np.ndarray] = duel_view
                 ) -> None:
        """``view``: the 1v1 observation within a team player's (the game's:
        ``soccer_marl.tasks.game.game_duel_view``)."""
        if not is_policy(policy):
            raise ValueError(f"{policy!r} is not a policy: it needs callable reset() and act()")
        self.policy = policy
        self.view = view
        self.normalized = is_normalized(policy)

    def reset(self) -> None:
        self.policy.reset()  # type: ignore[attr-defined]

    def act(self, observation: np.ndarray) -> np.ndarray:
        return self.policy.act(self.view(np.asarray(observation)))  # type: ignore[attr-defined]

    def __repr__(self) -> str:
        return f"DuelView({self.policy!r})"


def team_player(policy: object, layout: ObservationLayout) -> object:
    """``policy`` as a player of a match whose observations follow ``layout``: as it is when
    it reads the whole observation (a network whose ``input_size`` is the layout's, or a
    policy whose ``team_observation`` attribute is true: it reads any team size's), else
    reading the 1v1 view within it (:class:`DuelView`; in the game, with the posts and the
    kicking flag at its tail, for a network that reads the 1v1 game observation)."""
    size = getattr(policy, "input_size", None)
    if (layout.size == DRIBBLE.size or size == layout.size
            or getattr(policy, "team_observation", False)):
        return policy
    if layout.task == "game" and size is not None and size != DRIBBLE.size:
        return DuelView(policy, game_duel_view)
    return DuelView(policy)


class Frozen(Policy):
    """Stands still: the zero request (the curriculum's first opponent)."""

    def act(self, observation: np.ndarray) -> np.ndarray:
        return np.zeros(3, dtype=np.float32)


class GoStraight(Policy):
    """The paper's open-loop racing baseline: a constant forward request."""

    def __init__(self, speed: float = 0.5) -> None:
        if not math.isfinite(float(speed)):
            raise ValueError(f"GoStraight's speed must be a finite number (m/s), got {speed!r}")
        self.speed = float(speed)

    def act(self, observation: np.ndarray) -> np.ndarray:
        return np.array([self.speed, 0.0, 0.0], dtype=np.float32)


class RandomActions(Policy):
    """Uniformly random requests over the full limits, from its own seeded generator."""

    def __init__(self, seed: int | None = None,
                 limits: tuple[float, float, float] = REQUEST_LIMITS) -> None:
        self.seed = seed
        self.limits = np.asarray(limits, dtype=np.float64)
        self.rng = np.random.default_rng(seed)

    def reset(self) -> None:
        """Random policies keep drawing from the same stream across episodes."""

    def act(self, observation: np.ndarray) -> np.ndarray:
        return self.rng.uniform(-self.limits, self.limits).astype(np.float32)
