"""Who drives the dribble's red robot: an outside agent, or a policy inside the environment.

Opponent specs: the environment's own modes ``"external"`` (red is an agent) and
``"curriculum"`` (the curriculum's opponent stage picks frozen, scripted or the league member
set with ``league_opponent``); anything else goes through the one policy registry,
:func:`policies.make_policy`: a registered name (``"frozen"``, ``"scripted"``, ``"blocker"``,
``"random"``, ``"go-straight=0.7"``, ...), a policy file, ``"package.module:factory"``, or any
object with ``reset()`` and ``act(observation)`` (for example a league member loaded from a
checkpoint). A policy's ``normalized`` attribute (default False) says whether its actions are
fractions of the limits. Policies the environment builds from a spec get seed
:data:`OPPONENT_SEED`.

Changes are two-phase, so that a reset validates everything before it changes anything:
:meth:`OpponentSlot.choose`, :meth:`OpponentSlot.league_member` and
:meth:`OpponentSlot.plan` only check and build; :meth:`OpponentSlot.begin` applies a plan.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from policies import Frozen, is_policy, make_policy
from soccer_marl.envs.actions import Request, to_request

#: The dribble robot an internal opponent drives (red, attacking -x).
OPPONENT_ROBOT = 1
#: The opponent modes the environment handles itself; every other name is a policy.
MODES = ("external", "curriculum")
#: The seed of the policies the environment builds from a spec (``make_policy(spec, seed=...)``).
OPPONENT_SEED = 0


@dataclass(frozen=True)
class Choice:
    """An internal opponent: ``"curriculum"`` (policy None) or ``"fixed"`` with its policy."""

    mode: str
    policy: Any
    label: str
    key: str | None = None  # the spec a built policy is cached under


@dataclass(frozen=True)
class Plan:
    """What the next episode's opponent is, checked: the choice, the league member, and the
    policy and label that play it."""

    choice: Choice | None
    league: Any
    policy: Any
    label: str


class OpponentSlot:
    """The opponent mode of an environment and, when internal, the policy driving it."""

    def __init__(self, task: str, spec: Any) -> None:
        self.task = task
        self.league: Any = None
        self._built: dict[str, Any] = {}
        self._observation: np.ndarray | None = None
        self.choice: Choice | None = None
        self.policy: Any = None
        self.label = "none"
        if task != "dribble":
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
    def choose(self, spec: Any) -> Choice:
        """The internal opponent ``spec`` names, built and checked but not applied."""
        if self.robot is None:
            raise ValueError(f"opponent {spec!r} needs an internal opponent; this environment "
                             f"was made with opponent={self.label!r}, whose set of agents "
                             f"cannot change")
        if spec == "curriculum":
            return Choice("curriculum", None, "curriculum")
        if spec == "external":
            raise ValueError("opponent 'external' makes red an agent, which only the "
                             "constructor can do: the set of agents is fixed")
        if isinstance(spec, (str, os.PathLike)):
            key = os.fspath(spec)
            return Choice("fixed", self._build(key), key, key)
        if is_policy(spec):
            return Choice("fixed", spec, type(spec).__name__)
        raise ValueError(f"opponent {spec!r} is neither a mode name ({', '.join(MODES)}), a "
                         f"policy spec nor a policy with reset() and act(observation)")

    def _build(self, key: str) -> Any:
        if key in self._built:
            return self._built[key]
        try:
            return make_policy(key, seed=OPPONENT_SEED, task="dribble")
        except ValueError as exc:
            raise ValueError(f"unknown opponent {key!r}: not one of the environment's modes "
                             f"({', '.join(MODES)}) nor a policy: {exc}") from exc

    @staticmethod
    def league_member(policy: Any) -> Any:
        """``policy`` checked as the league member (the curriculum's "league" stage)."""
        if not is_policy(policy):
            raise ValueError(f"league_opponent {policy!r} is not a policy with reset() and "
                             f"act(observation)")
        return policy

    def plan(self, stage: str | None, choice: Choice | None = None,
             league: Any = None) -> Plan:
        """The next episode's opponent with ``choice`` and ``league`` (None: keep the current
        ones) at curriculum stage ``stage``; RuntimeError when the league stage has no member."""
        choice = choice or self.choice
        league = league if league is not None else self.league
        if choice is None:
            return Plan(None, league, None, self.label)
        if choice.mode != "curriculum":
            return Plan(choice, league, choice.policy, choice.label)
        if stage == "league":
            if league is None:
                raise RuntimeError("the curriculum's opponent stage is 'league' but no league "
                                   "member is set: pass reset(options={'league_opponent': "
                                   "policy})")
            return Plan(choice, league, league, "league")
        stage = stage or "frozen"
        return Plan(choice, league, self._build(stage), stage)

    # -- applying ---------------------------------------------------------------------------
    def _keep(self, choice: Choice) -> None:
        if choice.key is not None:
            self._built.setdefault(choice.key, choice.policy)

    def begin(self, plan: Plan) -> None:
        """Apply ``plan`` at the start of an episode and reset the policy that plays it."""
        self.league = plan.league
        if plan.choice is not None:
            self.choice, self.mode = plan.choice, plan.choice.mode
            self._keep(plan.choice)
            if plan.choice.mode == "curriculum" and plan.label != "league":
                self._built.setdefault(plan.label, plan.policy)
        self.policy, self.label = plan.policy, plan.label
        if self.policy is not None:
            self.policy.reset()

    def observe(self, observation: np.ndarray) -> None:
        """The opponent's own observation, for its next action."""
        self._observation = observation

    def request(self, limits: tuple[float, float, float]) -> Request:
        """The opponent policy's walking request for its latest observation."""
        if type(self.policy) is Frozen:
            return (0.0, 0.0, 0.0)
        action = self.policy.act(self._observation)
        return to_request(action, limits, bool(getattr(self.policy, "normalized", False)),
                          "opponent")

    def respawned(self) -> None:
        """The opponent's robot was put back in play."""
        self.policy.reset()
