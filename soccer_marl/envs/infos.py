"""The environments' infos: flat, numeric, the same keys at reset and at every step.

Array-based libraries (TorchRL's ``PettingZooWrapper``, RLlib, SuperSuit's vector environments)
turn every info value into an array whose shape and keys are fixed by the first reset, so each
agent's info is a flat ``{str: int | float}`` dict with one fixed set of keys per environment:

=============================  ===========================================================
``outcome``                    int code of how the episode ended, 0 (``"none"``) until it
                               has; names in :data:`OUTCOMES`, :func:`outcome_name`
``episode_steps``              policy steps so far (at the end: the episode's length)
``episode_seconds``            simulated seconds so far
``episode_return``             the agent's reward summed so far
``reward/<term>``              this step's weighted term (0 at reset); they sum to the reward
``reward_raw/<term>``          this step's raw term (before its weight)
``episode_reward/<term>``      the weighted term summed so far
dribble only:
``opponent_respawns``          respawns of the internal opponent so far
``ball_respawns``              the game: the ball's kick-ins so far (``ball_out: kick_in``)
``spawn_scale``                the learner's spawn scale c of this episode
``opponent_spawn_scale``       the opponent's spawn scale f of this episode
``curriculum/steps``           the environment's curriculum's step count, -1 without one
``curriculum/spawn_level``     its spawn level, -1 without one
``curriculum/opponent_level``  its opponent-stage level (index into its ``opponent_stages``),
                               -1 without one
``opponent_id``                the id the opponent playing this episode was given
                               (``set_opponent``), -1 for none
``opponent_draw``              at the curriculum's mixture stage, the index of this
                               episode's opponent in ``curriculum.mixture_names``; -1 else
``fall_cause``                 at the end of an episode the agent fell in, the code of the
                               fall's cause (``soccer_marl.tasks.falls.CAUSES``, 1-based;
                               ``cause_name``), else 0
=============================  ===========================================================

Episode figures are running values, so the last step's info holds the episode's totals. The
human-readable forms come from helpers: :func:`outcome_name`, :func:`reward_terms`, and the
environment's ``opponent_label``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy as np

#: Outcome names by code. 0: the episode goes on; 1: the time limit (a truncation); the rest
#: are terminations (racing: 2-4, dribble: 3 and 5-12, 11-12 in matches of teams). Codes never
#: change meaning.
OUTCOMES = ("none", "time_limit", "finished", "fell", "left_track", "dribbled",
            "opponent_dribbled", "ball_out", "out", "opponent_fell", "opponent_out",
            "teammate_fell", "teammate_out", "goal", "conceded")
_CODES = {name: code for code, name in enumerate(OUTCOMES)}

#: Key prefixes of the reward terms: this step's weighted and raw values, the episode's sums.
PREFIXES = {"weighted": "reward/", "raw": "reward_raw/", "episode": "episode_reward/"}

#: The dribble's curriculum keys, -1 when the environment has no curriculum.
CURRICULUM_KEYS = ("curriculum/steps", "curriculum/spawn_level", "curriculum/opponent_level")


def outcome_code(name: str | None) -> int:
    """The code of outcome ``name`` (None: 0, the episode goes on)."""
    if name is None:
        return 0
    try:
        return _CODES[name]
    except KeyError:
        raise ValueError(f"unknown outcome {name!r}; outcomes are {list(OUTCOMES)}") from None


def outcome_name(code: int | float | Mapping[str, Any]) -> str:
    """The name of outcome ``code`` (or of an info dict's ``outcome``); floats that hold an
    integer are accepted, as array libraries hand codes back as floats."""
    if isinstance(code, Mapping):
        code = code["outcome"]
    index = int(code)
    if index != code or not 0 <= index < len(OUTCOMES):
        raise ValueError(f"unknown outcome code {code!r}; codes are 0..{len(OUTCOMES) - 1}")
    return OUTCOMES[index]


def reward_terms(info: Mapping[str, Any],
                 kind: Literal["weighted", "raw", "episode"] = "weighted") -> dict[str, float]:
    """``{term: value}`` from a flat info: this step's weighted (default) or raw terms, or the
    episode's sums of the weighted terms."""
    if kind not in PREFIXES:
        raise ValueError(f"kind must be one of {list(PREFIXES)}, got {kind!r}")
    prefix = PREFIXES[kind]
    return {k[len(prefix):]: float(v) for k, v in info.items() if k.startswith(prefix)}


def episode_log(ended: Sequence[Mapping[str, Any]], terms: Sequence[str] | None = None
                ) -> dict[str, float]:
    """Training-log figures of finished episodes (their final infos): the mean return and
    length (``/episode/return``, ``/episode/length``), the mean of each ``episode_reward/<term>``
    (``terms``: those keys; None: the first episode's) and the share of each outcome
    (``/outcome/<name>``); empty without episodes."""
    if not ended:
        return {}
    if terms is None:
        terms = [k for k in ended[0] if k.startswith(PREFIXES["episode"])]
    log = {"/episode/return": float(np.mean([e["episode_return"] for e in ended])),
           "/episode/length": float(np.mean([e["episode_steps"] for e in ended]))}
    for key in terms:
        log[f"/{key}"] = float(np.mean([e[key] for e in ended]))
    outcomes = [outcome_name(e) for e in ended]
    for outcome in sorted(set(outcomes)):
        log[f"/outcome/{outcome}"] = outcomes.count(outcome) / len(ended)
    return log


class InfoBook:
    """One agent's running info: episode figures and reward terms, kept in one flat dict.

    ``reset`` starts an episode, ``record`` adds a step's terms, ``snapshot`` hands out a copy.
    """

    __slots__ = ("_info", "_terms", "_weighted", "_raw", "_episode", "_keys")

    def __init__(self, terms: Sequence[str], extra: Mapping[str, int | float]) -> None:
        self._terms = tuple(terms)
        self._weighted = tuple(PREFIXES["weighted"] + t for t in self._terms)
        self._raw = tuple(PREFIXES["raw"] + t for t in self._terms)
        self._episode = tuple(PREFIXES["episode"] + t for t in self._terms)
        #: per term: its name and its weighted, raw and episode keys
        self._keys = tuple(zip(self._terms, self._weighted, self._raw, self._episode,
                               strict=True))
        self._info: dict[str, int | float] = {}
        self.reset(extra)

    def reset(self, extra: Mapping[str, int | float]) -> None:
        """Zero every figure and term; ``extra`` holds the task's own keys (same every time)."""
        info: dict[str, int | float] = {"outcome": 0, "episode_steps": 0,
                                        "episode_seconds": 0.0, "episode_return": 0.0}
        for keys in (self._weighted, self._raw, self._episode):
            info.update(dict.fromkeys(keys, 0.0))
        info.update(extra)
        self._info = info

    def record(self, reward: float, weighted: Mapping[str, float], raw: Mapping[str, float],
               steps: int, seconds: float) -> None:
        """Add one step: its reward and terms, and the episode's length so far."""
        info = self._info
        info["episode_steps"] = steps
        info["episode_seconds"] = seconds
        info["episode_return"] += float(reward)
        for term, w_key, r_key, e_key in self._keys:
            w = float(weighted[term])
            info[w_key] = w
            info[r_key] = float(raw[term])
            info[e_key] += w

    def update(self, values: Mapping[str, int | float]) -> None:
        """Set existing keys (the outcome, the opponent's respawns, the curriculum's count)."""
        for key, value in values.items():
            if key not in self._info:
                raise KeyError(f"{key!r} is not an info key")
            self._info[key] = value

    def snapshot(self) -> dict[str, int | float]:
        """A copy of the info now."""
        return dict(self._info)
