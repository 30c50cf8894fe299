"""Players of a match of teams that the environment drives itself, each with its own policy.

``parallel_env(task="dribble", team_size=2, opponent="scripted", players={"blue_1": "frozen"})``
drives every red player with its own scripted dribbler and ``blue_1`` standing still; the other
players (here ``blue_0``) are the agents. A spec is anything :func:`policies.make_policy` takes
(a registered name, a policy file, ``"package.module:factory"``) or a policy object; specs are
built once per player, seeded :data:`~soccer_marl.envs.opponents.OPPONENT_SEED` plus the
player's robot index, and a policy that reads the 1v1 observation plays from the 1v1 view
(:func:`policies.base.team_player`). Matches of teams have no curriculum and no respawns: the
match's rules end the episode at the first fall or exit (``soccer_marl.tasks.dribble``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from policies import is_policy, make_policy
from policies.base import team_player
from policies.residual import Residual
from soccer_marl.envs.opponents import OPPONENT_SEED
from soccer_marl.skills import WalkSkill
from soccer_marl.tasks.observations import ObservationLayout
from soccer_marl.tasks.roster import Roster
from soccer_marl.walking.params import Request


def driven_players(roster: Roster, opponent: Any, players: Mapping[str, Any] | None
                   ) -> dict[str, Any]:
    """The spec of each player the environment drives: ``opponent`` (unless None or
    "external") for every red player, then ``players`` ({player name: spec}) over it;
    ValueError for an unknown player name, or when no player is left to be an agent."""
    driven: dict[str, Any] = {}
    if opponent not in (None, "external"):
        driven = {roster.names[r]: opponent for r in roster.members("red")}
    if players is not None:
        if not isinstance(players, Mapping):
            raise ValueError(f"players must be a mapping {{player name: policy spec}}, got "
                             f"{players!r}")
        unknown = [name for name in players if name not in roster.names]
        if unknown:
            raise ValueError(f"unknown player(s) {unknown} in players; this match's players "
                             f"are {list(roster.names)}")
        driven.update(players)
    if len(driven) == len(roster.names):
        raise ValueError(f"every player of the match is driven by a policy "
                         f"({sorted(driven)}): leave at least one to be an agent")
    return driven


class TeamDrivers:
    """The policies that drive some players of a match of teams, and their observations."""

    def __init__(self, roster: Roster, specs: Mapping[str, Any],
                 layout: ObservationLayout, task: str = "dribble") -> None:
        """``specs``: {player name: policy spec} (:func:`driven_players`), each built now for
        ``task``, an unknown one a ValueError naming its player (FileNotFoundError for a
        missing file)."""
        robots = {name: i for i, name in enumerate(roster.names)}
        self.policies: dict[int, Any] = {}
        #: what drives each driven player, by name
        self.labels: dict[str, str] = {}
        for name, spec in specs.items():
            robot = robots[name]
            self.policies[robot] = team_player(self._build(name, spec, robot, task), layout)
            self.labels[name] = (os.fspath(spec) if isinstance(spec, (str, os.PathLike))
                                 else type(spec).__name__)
        self.robots = tuple(sorted(self.policies))
        self._observations: dict[int, np.ndarray] = {}

    @staticmethod
    def _build(name: str, spec: Any, robot: int, task: str) -> Any:
        if not isinstance(spec, (str, os.PathLike)):
            if not is_policy(spec):
                raise ValueError(f"players[{name!r}] = {spec!r} is neither a policy spec nor "
                                 f"a policy with reset() and act(observation)")
            return spec
        try:
            return make_policy(os.fspath(spec), seed=OPPONENT_SEED + robot, task=task)
        except ValueError as exc:
            raise ValueError(f"players[{name!r}]: {exc}") from exc

    def reset(self) -> None:
        """A new episode: every policy forgets its memory."""
        for policy in self.policies.values():
            policy.reset()

    def observe(self, robot: int, observation: np.ndarray) -> None:
        """Driven robot ``robot``'s own observation, for its next action."""
        self._observations[robot] = observation

    def commands(self, skill: WalkSkill) -> dict[int, tuple[Request, float | None]]:
        """Each driven robot's command (walking request, kick) for its latest observation."""
        return {r: skill.policy_command(p, self._observations[r], f"player {r}")
                for r, p in self.policies.items()}


def action_bases(spec: str | None, agents: list[str], task: str, layout: ObservationLayout,
                 skill: WalkSkill) -> dict[str, Residual]:
    """Each agent's base (the environment's ``action_base``): ``spec`` built once per agent
    (one memory each), reading the agent's observation as a team player does, its actions
    the task's ``skill``'s; {} for None."""
    if spec is None:
        return {}
    try:
        return {a: Residual(team_player(make_policy(spec, seed=OPPONENT_SEED, task=task),
                                        layout), skill=skill) for a in agents}
    except (ValueError, FileNotFoundError) as exc:
        raise ValueError(f"action_base: {exc}") from exc
