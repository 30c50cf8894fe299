"""Who drives the dribble's red robot: an outside agent, or a policy inside the environment.

Opponent specs: the environment's own modes ``"external"`` (red is an agent) and
``"curriculum"`` (the curriculum's opponent stage picks frozen, scripted, the league member
set with ``league_opponent`` or ``set_opponent(..., league=True)``, or at its mixture stage one
of the mixture's opponents, drawn per episode); anything else goes through
the one policy registry,
:func:`policies.make_policy`: a registered name (``"frozen"``, ``"scripted"``, ``"blocker"``,
``"random"``, ``"go-straight=0.7"``, ...), a policy file, ``"package.module:factory"``, or any
object with ``reset()`` and ``act(observation)`` (for example a league member loaded from a
checkpoint). A policy's ``normalized`` attribute (default False) says whether its actions are
fractions of the limits. Policies the environment builds from a spec get seed
:data:`OPPONENT_SEED`; they are kept for later episodes, a policy file under its path and the
sha256 of its bytes (a file rewritten in place is loaded again), the latest
:data:`FILE_CACHE` files only.

An opponent may carry a numeric id (``opponent_id``, e.g. a league member's registry id), which
the episode's infos report (``opponent_id``, -1 for none: an opponent given without one, or the
curriculum's frozen and scripted stages), so that a trainer knows who played each episode.

Changes are two-phase, so that a reset validates everything before it changes anything:
:meth:`OpponentSlot.choose`, :meth:`OpponentSlot.league_member` and
:meth:`OpponentSlot.plan` only check and build; :meth:`OpponentSlot.begin` applies a plan.
"""

from __future__ import annotations

import os
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from policies import file_sha256, is_policy, make_policy, spec_file
from soccer_marl.curriculum import SELF
from soccer_marl.skills import WalkSkill
from soccer_marl.walking.params import Request

#: The dribble robot an internal opponent drives (red, attacking -x).
OPPONENT_ROBOT = 1
#: The opponent modes the environment handles itself; every other name is a policy.
MODES = ("external", "curriculum")
#: The seed of the policies the environment builds from a spec (``make_policy(spec, seed=...)``).
OPPONENT_SEED = 0
#: The id of an opponent that has none (``opponent_id`` in the infos).
NO_ID = -1
#: The ``opponent_id`` a training copy reports for a seat pair's episode: the learner played
#: itself in both seats (``soccer_marl.adapters.copies``).
SEAT_PAIR_ID = -2
#: How many policy files an environment keeps loaded (the latest used).
FILE_CACHE = 16


@dataclass(frozen=True)
class Choice:
    """An internal opponent: ``"curriculum"`` (policy None) or ``"fixed"`` with its policy."""

    mode: str
    policy: Any
    label: str
    key: str | None = None  # the spec a built policy is cached under
    opponent_id: int = NO_ID


@dataclass(frozen=True)
class LeagueOpponent:
    """The policy the curriculum's "league" stage plays, with its label and id."""

    policy: Any
    label: str
    opponent_id: int = NO_ID


@dataclass(frozen=True)
class Plan:
    """What the next episode's opponent is, checked: the choice, the league member, and the
    policy, label and id that play it; at the curriculum's mixture stage, ``pool`` holds every
    (label, policy, id) the episode may draw instead (:meth:`OpponentSlot.begin`)."""

    choice: Choice | None
    league: LeagueOpponent | None
    policy: Any
    label: str
    opponent_id: int = NO_ID
    pool: tuple[tuple[str, Any, int], ...] = ()


def _checked_id(opponent_id: Any) -> int:
    if isinstance(opponent_id, bool) or not isinstance(opponent_id, (int, np.integer)) \
            or opponent_id < NO_ID:
        raise ValueError(f"opponent_id must be an integer >= 0 (or -1 for none), got "
                         f"{opponent_id!r}")
    return int(opponent_id)


class OpponentSlot:
    """The opponent mode of an environment and, when internal, the policy driving it."""

    def __init__(self, task: str, spec: Any, contested: bool) -> None:
        """``task``: its name; ``contested``: whether it has an opponent robot."""
        self.task = task
        self.league: LeagueOpponent | None = None
        self._built: dict[str, Any] = {}
        self._files: OrderedDict[tuple[str, str], Any] = OrderedDict()
        self._observation: np.ndarray | None = None
        self.choice: Choice | None = None
        self.policy: Any = None
        self.label = "none"
        self.opponent_id = NO_ID
        if not contested:
            if spec not in (None, "external"):
                raise ValueError(f"the {task} task has no opponent; got opponent={spec!r}")
            self.mode, self.robot = "none", None
            return
        if spec is None or spec == "external":
            self.mode, self.robot, self.label = "external", None, "external"
            return
        self.robot = OPPONENT_ROBOT
        self.choice = self.choose(spec)
        self.mode = self.choice.mode
        self._keep(self.choice)

    # -- checking (nothing changes) ---------------------------------------------------------
    def choose(self, spec: Any, opponent_id: int = NO_ID) -> Choice:
        """The internal opponent ``spec`` names, built and checked but not applied."""
        opponent_id = _checked_id(opponent_id)
        if self.robot is None:
            raise ValueError(f"opponent {spec!r} needs an internal opponent; this environment "
                             f"was made with opponent={self.label!r}, whose set of agents "
                             f"cannot change")
        if spec == "curriculum":
            return Choice("curriculum", None, "curriculum", opponent_id=opponent_id)
        if spec == "external":
            raise ValueError("opponent 'external' makes red an agent, which only the "
                             "constructor can do: the set of agents is fixed")
        if isinstance(spec, (str, os.PathLike)):
            key = os.fspath(spec)
            return Choice("fixed", self._build(key), key, key, opponent_id)
        if is_policy(spec):
            return Choice("fixed", spec, type(spec).__name__, opponent_id=opponent_id)
        raise ValueError(f"opponent {spec!r} is neither a mode name ({', '.join(MODES)}), a "
                         f"policy spec nor a policy with reset() and act(observation)")

    def _build(self, key: str) -> Any:
        """The policy of spec ``key``: kept by name, a policy file by path and sha256."""
        file = spec_file(key)
        if key in self._built and file is None:
            return self._built[key]
        file_key = None
        if file is not None and Path(file).is_file():
            file_key = (key.partition("=")[0] if file != key else "", os.path.abspath(file),
                        file_sha256(file))
            if file_key in self._files:
                self._files.move_to_end(file_key)
                return self._files[file_key]
        try:
            policy = make_policy(key, seed=OPPONENT_SEED, task=self.task)
        except ValueError as exc:
            raise ValueError(f"unknown opponent {key!r}: not one of the environment's modes "
                             f"({', '.join(MODES)}) nor a policy: {exc}") from exc
        if file_key is None:
            self._built[key] = policy
        else:
            self._files[file_key] = policy
            while len(self._files) > FILE_CACHE:
                self._files.popitem(last=False)
        return policy

    def league_member(self, spec: Any, opponent_id: int = NO_ID) -> LeagueOpponent:
        """``spec`` (a policy, or a spec ``policies.make_policy`` takes) checked and built as
        the league member (the curriculum's "league" stage)."""
        opponent_id = _checked_id(opponent_id)
        if isinstance(spec, (str, os.PathLike)) and os.fspath(spec) not in MODES:
            key = os.fspath(spec)
            try:
                return LeagueOpponent(self._build(key), key, opponent_id)
            except ValueError as exc:
                raise ValueError(f"league_opponent {key!r} is not a policy: {exc}") from exc
        if not is_policy(spec):
            raise ValueError(f"league_opponent {spec!r} is not a policy with reset() and "
                             f"act(observation)")
        return LeagueOpponent(spec, type(spec).__name__, opponent_id)

    def plan(self, stage: str | None, choice: Choice | None = None,
             league: LeagueOpponent | None = None, mixture: Sequence[str] = ()) -> Plan:
        """The next episode's opponent with ``choice`` and ``league`` (None: keep the current
        ones) at curriculum stage ``stage`` (``mixture``: the names the mixture stage draws
        from); RuntimeError when the league stage, or a mixture naming :data:`SELF`, has no
        league member."""
        choice = choice or self.choice
        league = league if league is not None else self.league
        if choice is None:
            return Plan(None, league, None, self.label)
        if choice.mode != "curriculum":
            return Plan(choice, league, choice.policy, choice.label, choice.opponent_id)
        if stage == "league":
            member = self._required(league, "the curriculum's opponent stage is 'league'")
            return Plan(choice, league, member.policy, "league", member.opponent_id)
        if stage == "mixture":
            pool = tuple(self._mixture_entry(name, league) for name in mixture)
            return Plan(choice, league, pool[0][1], pool[0][0], pool[0][2], pool)
        stage = stage or "frozen"
        return Plan(choice, league, self._build(stage), stage)

    @staticmethod
    def _required(league: LeagueOpponent | None, why: str) -> LeagueOpponent:
        if league is None:
            raise RuntimeError(f"{why} but no league member is set: pass "
                               f"reset(options={{'league_opponent': policy}}) or call "
                               f"set_opponent(spec, league=True)")
        return league

    def check_mixture(self, names: Sequence[str]) -> None:
        """Build every opponent of a mixture (but :data:`SELF`, the league member set later):
        ValueError (FileNotFoundError for a missing file) for one that is not a policy."""
        for name in names:
            if name != SELF:
                self._mixture_entry(name, None)

    def _mixture_entry(self, name: str, league: LeagueOpponent | None
                       ) -> tuple[str, Any, int]:
        """(label, policy, id) of the mixture's opponent ``name``: the league member for
        :data:`SELF`, else the policy the spec names."""
        if name == SELF:
            member = self._required(league, f"the curriculum's mixture names {SELF!r}")
            return SELF, member.policy, member.opponent_id
        if name in MODES:
            raise ValueError(f"the curriculum's mixture names {name!r}, an opponent mode; "
                             f"name policies (frozen, scripted, blocker, a file, ...) or "
                             f"{SELF!r}")
        return name, self._build(name), NO_ID

    # -- applying ---------------------------------------------------------------------------
    def _keep(self, choice: Choice) -> None:
        if choice.key is not None and spec_file(choice.key) is None:  # files: by sha256
            self._built.setdefault(choice.key, choice.policy)

    def begin(self, plan: Plan, draw: int | None = None) -> None:
        """Apply ``plan`` at the start of an episode and reset the policy that plays it; at the
        mixture stage ``draw`` is the index of the pool's opponent that plays."""
        self.league = plan.league
        policy, label, opponent_id = plan.policy, plan.label, plan.opponent_id
        if plan.pool:
            if draw is None or not 0 <= draw < len(plan.pool):
                raise ValueError(f"a mixture plan needs a draw in 0..{len(plan.pool) - 1}, got "
                                 f"{draw!r}")
            label, policy, opponent_id = plan.pool[draw]
        if plan.choice is not None:
            self.choice, self.mode = plan.choice, plan.choice.mode
            self._keep(plan.choice)
            if plan.choice.mode == "curriculum" and not plan.pool and label != "league":
                self._built.setdefault(label, policy)
        self.policy, self.label, self.opponent_id = policy, label, opponent_id
        if self.policy is not None:
            self.policy.reset()

    def observe(self, observation: np.ndarray) -> None:
        """The opponent's own observation, for its next action."""
        self._observation = observation

    def command(self, skill: WalkSkill) -> tuple[Request, float | None]:
        """The opponent policy's command (walking request, kick) for its latest
        observation."""
        return skill.policy_command(self.policy, self._observation, "opponent")

    def respawned(self) -> None:
        """The opponent's robot was put back in play."""
        self.policy.reset()

