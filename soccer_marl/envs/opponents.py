"""Who drives the dribble's red robot: an outside agent, or a policy inside the environment.

Opponent specs: ``"external"`` (red is an agent), ``"frozen"``, ``"scripted"``, ``"curriculum"``
(the curriculum's opponent stage picks frozen, scripted or the league member set with
``league_opponent``), or any object with ``reset()`` and ``act(observation)`` (for example a
league member loaded from a checkpoint); a policy's ``normalized`` attribute (default False)
says whether its actions are fractions of the limits.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from policies import Frozen, ScriptedDribbler, is_policy
from soccer_marl.envs.actions import Request, to_request

#: The dribble robot an internal opponent drives (red, attacking -x).
OPPONENT_ROBOT = 1
NAMED = ("frozen", "scripted")


class OpponentSlot:
    """The opponent mode of an environment and, when internal, the policy driving it."""

    def __init__(self, task: str, spec: Any) -> None:
        self.task = task
        self._league: Any = None
        self._named: dict[str, Any] = {}
        self._observation: np.ndarray | None = None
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
        self.set(spec)

    def _named_policy(self, name: str) -> Any:
        if name not in self._named:
            self._named[name] = Frozen() if name == "frozen" else ScriptedDribbler()
        return self._named[name]

    def set(self, spec: Any) -> None:
        """Change the internal opponent (from the next reset on)."""
        if self.robot is None:
            raise ValueError(f"opponent {spec!r} needs an internal opponent; this environment "
                             f"was made with opponent={self.label!r}, whose set of agents "
                             f"cannot change")
        if spec == "curriculum":
            self.mode, self.policy, self.label = "curriculum", None, "curriculum"
        elif isinstance(spec, str):
            if spec not in NAMED:
                raise ValueError(f"unknown opponent {spec!r}; choose 'external', 'frozen', "
                                 f"'scripted', 'curriculum' or a policy object")
            self.mode, self.policy, self.label = "fixed", self._named_policy(spec), spec
        elif is_policy(spec):
            self.mode, self.policy, self.label = "fixed", spec, type(spec).__name__
        else:
            raise ValueError(f"opponent {spec!r} is neither a mode name nor a policy with "
                             f"reset() and act(observation)")

    def set_league(self, policy: Any) -> None:
        """The policy that the curriculum's "league" stage plays."""
        if not is_policy(policy):
            raise ValueError(f"league_opponent {policy!r} is not a policy with reset() and "
                             f"act(observation)")
        self._league = policy

    def begin(self, stage: str | None) -> None:
        """Start of an episode; ``stage`` is the curriculum's opponent stage, if any."""
        if self.mode == "curriculum":
            if stage == "league":
                if self._league is None:
                    raise RuntimeError("the curriculum's opponent stage is 'league' but no "
                                       "league member is set: pass reset(options="
                                       "{'league_opponent': policy})")
                self.policy, self.label = self._league, "league"
            else:
                self.policy, self.label = self._named_policy(stage or "frozen"), stage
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
