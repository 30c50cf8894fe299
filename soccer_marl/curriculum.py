"""The dribble curriculum: spawn distances and the opponent's skill, in one serialisable object.

Two features change over training (the paper's section 5.2):

* spawn distances: the learner's largest spawn distance from the ball grows (scale ``c`` of the
  learner's spawn ranges) while the opponent's shrinks (scale ``f`` of the opponent's);
* the opponent stage: ``"frozen"`` (stands still), then ``"scripted"`` (the hand-coded dribbler),
  then ``"league"`` (a member of the league, supplied by the trainer); or ``"mixture"``: an
  opponent drawn afresh for every episode from :attr:`Curriculum.mixture`, a weight per policy
  spec (``{"frozen": 1, "pursuer": 2, "self": 1, ...}``), where :data:`SELF` is the league
  member the trainer sets (``soccer-marl train`` keeps it a recent snapshot of the learner).
  The environment draws with its own seeded generator and reports the draw in the infos
  (``opponent_draw``: the index into :attr:`Curriculum.mixture_names`).

In ``"steps"`` mode both follow the policy-step clock (defaults from the released code: c = 0.2
below 300k steps, 0.6 below 600k, 1.0 below 1M, then 1.2; the opponent frozen until 1.4M, then
scripted, then league from 2M). In ``"success"`` mode a reported success rate at or above
``promote_at`` moves one level up: first the spawn levels, then the opponent stages; with
``max_steps_per_level`` set, a level that long is left whatever the success rate.

The league and mixture stages play *matches*, on a head-to-head tournament's terms, unless
``league_match`` is off: both spawn scales are 1 (:data:`MATCH_SCALES`), a coin decides which
robot takes the learner's spawn, and the opponent's fall or exit ends the episode instead of a
respawn (:attr:`Curriculum.match`; the dribble task applies it, ``DribbleTask.place``). The
drills' shortened spawns and respawned opponent teach the approach; league games are the test the
tournaments set, and a learner that meets the drills' terms there learns a game no tournament
plays.

A trainer keeps one curriculum, advances it, and hands ``to_dict()`` to every worker through
``env.reset(options={"curriculum": ...})``; environments apply it at their next reset.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import numpy as np

from soccer_marl.config import from_dict

OPPONENT_STAGES = ("frozen", "scripted", "league", "mixture")
#: The stages that play matches on the tournament's terms (with ``league_match``).
MATCH_STAGES = ("league", "mixture")
#: The mixture's name for the league member (in training: a recent snapshot of the learner).
SELF = "self"
#: The learner's and the opponent's spawn scales in a match (the tournament's).
MATCH_SCALES = (1.0, 1.0)


@dataclass
class Curriculum:
    """Schedule (the first block of fields) and progress (``steps`` and the two levels)."""

    mode: Literal["steps", "success"] = "steps"
    spawn_steps: tuple[int, ...] = (300_000, 600_000, 1_000_000)  # level boundaries
    spawn_scales: tuple[float, ...] = (0.2, 0.6, 1.0, 1.2)  # learner's c per level
    opponent_spawn_scales: tuple[float, ...] = (1.0, 0.85, 0.7, 0.6)  # opponent's f per level
    opponent_steps: tuple[int, ...] = (1_400_000, 2_000_000)  # stage boundaries
    opponent_stages: tuple[str, ...] = ("frozen", "scripted", "league")  # the released code's
    promote_at: float = 0.6  # success mode: the success rate that moves one level up
    min_steps_per_level: int = 0  # success mode: steps to spend on a level before moving up
    max_steps_per_level: int = 0  # success mode: move up after this many steps anyway (0: never)
    league_match: bool = True  # the league and mixture stages play matches (tournament's terms)
    mixture: dict[str, float] = field(default_factory=dict)  # "mixture": spec -> weight
    steps: int = 0
    spawn_level: int = 0
    opponent_level: int = 0
    level_started: int = 0  # step count when the current level began (success mode)

    def __post_init__(self) -> None:
        if self.mode == "steps":  # in steps mode the levels follow the step count
            self._follow_steps()

    def _follow_steps(self) -> None:
        self.spawn_level = min(bisect.bisect_right(self.spawn_steps, self.steps),
                               len(self.spawn_scales) - 1)
        self.opponent_level = min(bisect.bisect_right(self.opponent_steps, self.steps),
                                  len(self.opponent_stages) - 1)

    def validate(self) -> None:
        if len(self.spawn_scales) != len(self.spawn_steps) + 1:
            raise ValueError("spawn_scales needs one more entry than spawn_steps")
        if len(self.opponent_spawn_scales) != len(self.spawn_scales):
            raise ValueError("opponent_spawn_scales needs as many entries as spawn_scales")
        if len(self.opponent_stages) != len(self.opponent_steps) + 1:
            raise ValueError("opponent_stages needs one more entry than opponent_steps")
        for name in ("spawn_steps", "opponent_steps"):
            bounds = list(getattr(self, name))
            if bounds != sorted(bounds) or any(b < 0 for b in bounds):
                raise ValueError(f"{name} must be non-negative and increasing")
        if any(not s > 0 for s in (*self.spawn_scales, *self.opponent_spawn_scales)):
            raise ValueError("spawn scales must be positive")
        unknown = sorted(set(self.opponent_stages) - set(OPPONENT_STAGES))
        if unknown:
            raise ValueError(f"unknown opponent stage(s) {unknown}; stages are "
                             f"{list(OPPONENT_STAGES)}")
        self._validate_mixture()
        if not 0 <= self.spawn_level < len(self.spawn_scales):
            raise ValueError(f"spawn_level {self.spawn_level} out of range")
        if not 0 <= self.opponent_level < len(self.opponent_stages):
            raise ValueError(f"opponent_level {self.opponent_level} out of range")
        if self.steps < 0 or self.min_steps_per_level < 0 or self.max_steps_per_level < 0:
            raise ValueError("steps, min_steps_per_level and max_steps_per_level must be "
                             "non-negative")
        if 0 < self.max_steps_per_level < self.min_steps_per_level:
            raise ValueError("max_steps_per_level must be 0 (none) or at least "
                             "min_steps_per_level")

    def _validate_mixture(self) -> None:
        if not isinstance(self.mixture, dict):
            raise ValueError(f"mixture must be a mapping of opponent spec to weight, got "
                             f"{self.mixture!r}")
        for name, weight in self.mixture.items():
            if not isinstance(name, str) or not name.strip():
                raise ValueError(f"mixture: opponent names must be non-empty strings, got "
                                 f"{name!r}")
            if isinstance(weight, bool) or not isinstance(weight, (int, float)) \
                    or not math.isfinite(weight) or weight < 0:
                raise ValueError(f"mixture: the weight of {name!r} must be a non-negative "
                                 f"number, got {weight!r}")
        if "mixture" in self.opponent_stages and not sum(self.mixture.values()) > 0:
            raise ValueError("the 'mixture' opponent stage needs a mixture with a positive "
                             "weight, e.g. mixture: {frozen: 1, scripted: 1}")

    # -- the mixture ------------------------------------------------------------------------
    @property
    def mixture_names(self) -> tuple[str, ...]:
        """The mixture's opponents in their order (``opponent_draw`` indexes it)."""
        return tuple(self.mixture)

    def draw(self, rng: np.random.Generator) -> int:
        """The index (into :attr:`mixture_names`) of an opponent drawn by weight."""
        weights = np.asarray(list(self.mixture.values()), dtype=np.float64)
        if not weights.sum() > 0:
            raise ValueError("the mixture has no opponent with a positive weight")
        return int(rng.choice(len(weights), p=weights / weights.sum()))

    # -- progress ---------------------------------------------------------------------------
    def advance(self, steps: int = 0, success_rate: float | None = None) -> bool:
        """Count ``steps`` more policy steps and, in success mode, judge ``success_rate``
        (fraction of recent episodes won). Returns whether a level changed."""
        if steps < 0:
            raise ValueError(f"steps must be non-negative, got {steps}")
        before = (self.spawn_level, self.opponent_level)
        self.steps += int(steps)
        if self.mode == "steps":
            self._follow_steps()
        elif self._promoted(success_rate):
            if self.spawn_level < len(self.spawn_scales) - 1:
                self.spawn_level += 1
            elif self.opponent_level < len(self.opponent_stages) - 1:
                self.opponent_level += 1
        changed = (self.spawn_level, self.opponent_level) != before
        if changed:
            self.level_started = self.steps
        return changed

    def _promoted(self, success_rate: float | None) -> bool:
        on_level = self.steps - self.level_started
        if 0 < self.max_steps_per_level <= on_level:
            return True
        return (success_rate is not None and success_rate >= self.promote_at
                and on_level >= self.min_steps_per_level)

    @property
    def match(self) -> bool:
        """Whether episodes now are matches on the tournament's terms (the league and mixture
        stages, with ``league_match``)."""
        return self.league_match and self.opponent_stage in MATCH_STAGES

    @property
    def spawn_scale(self) -> float:
        """The learner's spawn scale c now (1 in a match)."""
        return MATCH_SCALES[0] if self.match else self.spawn_scales[self.spawn_level]

    @property
    def opponent_spawn_scale(self) -> float:
        """The opponent's spawn scale f now (1 in a match)."""
        return MATCH_SCALES[1] if self.match else self.opponent_spawn_scales[self.spawn_level]

    def scale_pairs(self) -> list[tuple[float, float]]:
        """Every (c, f) pair the schedule can use, the match's included when it has one."""
        pairs = list(zip(self.spawn_scales, self.opponent_spawn_scales, strict=True))
        if self.league_match and any(s in self.opponent_stages for s in MATCH_STAGES):
            pairs.append(MATCH_SCALES)
        return pairs

    @property
    def opponent_stage(self) -> str:
        """"frozen", "scripted", "league" or "mixture"."""
        return self.opponent_stages[self.opponent_level]

    def state(self) -> dict[str, Any]:
        """What applies now, for logs and infos."""
        return {"steps": self.steps, "spawn_level": self.spawn_level,
                "spawn_scale": self.spawn_scale,
                "opponent_spawn_scale": self.opponent_spawn_scale,
                "opponent_stage": self.opponent_stage, "match": self.match}

    # -- serialisation ----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Plain JSON/YAML-ready data: schedule and progress."""
        return {k: list(v) if isinstance(v, tuple) else dict(v) if isinstance(v, dict) else v
                for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Curriculum:
        """Rebuild from :meth:`to_dict`; unknown keys raise ConfigError (a ValueError)."""
        return from_dict(cls, data)

    def copy(self) -> Curriculum:
        """An independent copy."""
        return Curriculum.from_dict(self.to_dict())
