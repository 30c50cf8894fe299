"""One head-to-head episode: two policies (or two teams), one seed, a side assignment.

Both robots are agents of the dribble environment, or of the game's (``task: game`` among the
environment's settings, :data:`TASKS`), with ``opponent="external"``, so policy A drives one of
them and policy B the other through the same egocentric observation. An episode is fully
determined by the two policy specs, the seed and which side A plays: the environment's
``reset(seed)`` draws the spawns and the perception noise, built-in policies are made afresh for
every episode with a seed derived from the episode's (:func:`policy_seed`), and any other policy
is loaded once per process and ``reset()`` before each episode (it must then act
deterministically, as a learned policy evaluated by its mean action does).

What ends an episode (the environment's outcomes, ``docs/environment.md``), seen from the field:

* ``dribble``: the ball crossed an end line; the winner is the side attacking that line;
* ``goal`` (the game): the ball went into a goal; the winner is the side attacking it;
* ``ball_out``: the ball crossed a side line (no one dribbled);
* ``fall``: a robot fell (``fallen`` says which, or both);
* ``out``: a robot left the 8 x 6 m area (``left`` says which);
* ``time_limit``: the environment's ``max_steps`` ran out (a truncation, the only time-out).

Teams: with the environment's ``team_size`` n > 1 (``EpisodeRunner({"team_size": n})``,
``soccer-marl tournament --team-size n``) A and B are *lineups*: one policy spec for every
player of the team, or n specs separated by commas (``"scripted,ppo-dribble"``), player 0
first. Each player gets its own policy object (:func:`policy_seed` per player); a policy that
reads the 1v1 observation plays from the 1v1 view against the opponent nearest the ball
(``soccer_marl.rollout`` seats it: ``policies.base.team_player``). A team's outcome is its
players' (:func:`team_outcome`: a team fell when one of its players fell), its return their
mean.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from league.registry import SIDES
from policies import make_policy, policy_names
from soccer_marl.envs.infos import outcome_name
from soccer_marl.rollout import Step, play
from soccer_marl.tasks.falls import cause_name
from soccer_marl.world.world import state_digest

END_KINDS = ("dribble", "goal", "ball_out", "fall", "out", "time_limit")
#: The tasks a tournament plays (the environment's ``task`` setting, default the dribble).
TASKS = ("dribble", "game")
#: The outcomes that win an episode: a dribble over the attacked line, a goal.
WINS = ("dribbled", "goal")


#: What separates the players' policy specs in a team's lineup.
LINEUP_SEPARATOR = ","


def policy_seed(seed: int, side: str, player: int | None = None) -> int:
    """The seed a built-in policy playing ``side`` (in a team, its player ``player``) gets in
    the episode of ``seed``."""
    entropy = [seed, SIDES.index(side)] + ([] if player is None else [player])
    return int(np.random.SeedSequence(entropy).generate_state(1)[0])


def lineup(spec: str, team_size: int) -> tuple[str, ...]:
    """The policy spec of each player of a team: ``spec`` for every one, or the comma-separated
    specs of ``spec``, one per player; ValueError when their number is not the team's."""
    names = tuple(name.strip() for name in spec.split(LINEUP_SEPARATOR))
    if len(names) == 1:
        return names * team_size
    if len(names) != team_size or not all(names):
        raise ValueError(f"lineup {spec!r} names {len(names)} player(s); a team has "
                         f"{team_size} (one spec for all, or {team_size} separated by "
                         f"{LINEUP_SEPARATOR!r}; --team-size sets the size)")
    return names


def team_outcome(outcomes: Sequence[str]) -> str:
    """A team's outcome from its players' (all alike but the one that fell or left): ``fell``
    when one of them fell, ``out`` when one left the area, else theirs."""
    for own, team in (("fell", "teammate_fell"), ("out", "teammate_out")):
        if any(o in (own, team) for o in outcomes):
            return own
    return outcomes[0]


def _side_flag(blue: bool, red: bool) -> str | None:
    return "both" if blue and red else "blue" if blue else "red" if red else None


@dataclass(frozen=True)
class EpisodeSpec:
    """What to play: A (``a``) and B (``b``) are policy specs; A plays ``a_side``."""

    index: int
    seed: int
    a: str
    b: str
    a_side: str = "blue"

    def __post_init__(self) -> None:
        if self.a_side not in SIDES:
            raise ValueError(f"a_side must be one of {SIDES}, got {self.a_side!r}")

    def side_of(self, role: str) -> str:
        """The side ("blue" or "red") that ``role`` ("a" or "b") plays."""
        if role not in ("a", "b"):
            raise ValueError(f"role must be 'a' or 'b', got {role!r}")
        return self.a_side if role == "a" else SIDES[1 - SIDES.index(self.a_side)]

    @property
    def blue(self) -> str:
        return self.a if self.a_side == "blue" else self.b

    @property
    def red(self) -> str:
        return self.b if self.a_side == "blue" else self.a


@dataclass(frozen=True)
class EpisodeResult:
    """How an episode ended: each agent's outcome as the environment reported it."""

    spec: EpisodeSpec
    blue_outcome: str
    red_outcome: str
    steps: int  # policy steps (10 Hz); for a dribble, the dribble's duration
    seconds: float  # simulated seconds
    blue_return: float
    red_return: float
    #: what each robot's fall was put down to (``soccer_marl.tasks.falls.CAUSES``), None
    #: without a fall (and in episodes read back from the database, which keeps no causes)
    blue_fall_cause: str | None = None
    red_fall_cause: str | None = None
    #: the digest of the simulation's state at the end (``soccer_marl.world.world.state_digest``;
    #: None in episodes stored before it was kept)
    final_state: str | None = None

    @property
    def winner_side(self) -> str | None:
        """The side that dribbled the ball over its attacked end line (in a game: scored), if
        any."""
        if self.blue_outcome in WINS:
            return "blue"
        return "red" if self.red_outcome in WINS else None

    @property
    def winner(self) -> str | None:
        """"a", "b" or None."""
        side = self.winner_side
        return None if side is None else ("a" if side == self.spec.a_side else "b")

    @property
    def fallen(self) -> str | None:
        """Who fell: "blue", "red", "both" or None."""
        return _side_flag(self.blue_outcome == "fell", self.red_outcome == "fell")

    @property
    def left(self) -> str | None:
        """Who left the area: "blue", "red", "both" or None."""
        return _side_flag(self.blue_outcome == "out", self.red_outcome == "out")

    @property
    def end(self) -> str:
        """One of :data:`END_KINDS`."""
        if self.winner_side is not None:
            return "goal" if "goal" in (self.blue_outcome, self.red_outcome) else "dribble"
        if self.blue_outcome == "ball_out":
            return "ball_out"
        if self.fallen is not None:
            return "fall"
        if self.left is not None:
            return "out"
        if self.blue_outcome == "time_limit":
            return "time_limit"
        raise ValueError(f"unknown episode end: blue {self.blue_outcome!r}, red "
                         f"{self.red_outcome!r}")

    def fell(self, role: str) -> bool:
        """Whether the robot of ``role`` ("a" or "b") fell."""
        return self.fallen in (self.spec.side_of(role), "both")

    def fall_cause(self, role: str) -> str | None:
        """What the fall of the robot of ``role`` ("a" or "b") was put down to; None when it
        did not fall or the cause was not recorded."""
        if not self.fell(role):
            return None
        return self.blue_fall_cause if self.spec.side_of(role) == "blue" else \
            self.red_fall_cause

    def went_out(self, role: str) -> bool:
        """Whether the robot of ``role`` ("a" or "b") left the area."""
        return self.left in (self.spec.side_of(role), "both")


def task_of(env_config: Mapping[str, Any]) -> str:
    """The task a tournament's environment settings play: their ``task`` (one of
    :data:`TASKS`), the dribble without one; ValueError naming the known ones."""
    task = env_config.get("task", "dribble")
    if task not in TASKS:
        raise ValueError(f"a tournament plays the task {' or '.join(TASKS)}, got {task!r}")
    return str(task)


class EpisodeRunner:
    """Plays episodes in one reusable environment (no model re-compilation per episode).

    ``env_config`` are keyword overrides of the task's configuration (e.g. ``max_steps``), and
    ``task`` among them names the task (:func:`task_of`: the dribble by default); actions are
    passed in physical units, a policy whose ``normalized`` attribute is true having its
    actions scaled by the action limits first.
    """

    def __init__(self, env_config: Mapping[str, Any] | None = None,
                 render_mode: str | None = None, **render_config: Any) -> None:
        from soccer_marl.envs.parallel_env import SoccerEnv

        self.env_config = dict(env_config or {})
        if "normalized_actions" in self.env_config:
            raise ValueError("the tournament passes actions in physical units: do not set "
                             "normalized_actions")
        #: the task played (:func:`task_of`)
        self.task = task_of(self.env_config)
        settings = {k: v for k, v in self.env_config.items() if k != "task"}
        self.env = SoccerEnv(self.task, opponent="external", render_mode=render_mode,
                             **{**settings, **render_config})
        #: players per team (``env_config``'s ``team_size``, 1 by default)
        self.team_size = self.env.task.team_size
        self._loaded: dict[tuple[str, str], Any] = {}

    def policy(self, spec: str, side: str, seed: int, player: int | None = None) -> Any:
        """The policy for ``side`` (in a team, its player ``player``) in the episode of
        ``seed``, reset."""
        if spec.partition("=")[0] in policy_names():
            policy = make_policy(spec, seed=policy_seed(seed, side, player), task=self.task)
        else:
            key = (spec, side, player)  # one object per player: A and B may be the same file
            if key not in self._loaded:
                self._loaded[key] = make_policy(spec, seed=policy_seed(seed, side, player),
                                                task=self.task)
            policy = self._loaded[key]
        policy.reset()
        return policy

    def _players(self, side: str) -> list[str]:
        """The agent names of ``side``'s players, in order (the roster's)."""
        roster = self.env.task.roster
        return [roster.names[r] for r in roster.members(side)]

    def policies(self, spec: EpisodeSpec) -> dict[str, Any]:
        """Each agent's policy in the episode of ``spec``, reset (1v1: seeded per side)."""
        team = self.team_size > 1
        return {name: self.policy(policy, side, spec.seed, i if team else None)
                for side, lineup_spec in (("blue", spec.blue), ("red", spec.red))
                for i, (name, policy) in enumerate(zip(self._players(side),
                                                       lineup(lineup_spec, self.team_size),
                                                       strict=True))}

    def play(self, spec: EpisodeSpec, on_reset: Callable[[Any], None] | None = None,
             on_step: Callable[[Step], Any] | None = None) -> EpisodeResult:
        """Play ``spec`` to its end; ``on_reset(env)`` runs after the reset (video),
        ``on_step(step)`` after every policy step (progress, the viewer's overlay)."""
        env = self.env
        episode = play(env, self.policies(spec), seed=spec.seed, reset_policies=False,
                       on_reset=None if on_reset is None else lambda *_: on_reset(env),
                       on_step=on_step)
        teams = {side: [episode.infos[name] for name in self._players(side)] for side in SIDES}
        first = teams["blue"][0]
        outcomes = {side: team_outcome([outcome_name(i) for i in infos])
                    for side, infos in teams.items()}
        returns = {side: float(np.mean([i["episode_return"] for i in infos]))
                   for side, infos in teams.items()}
        causes = {side: next((cause_name(i["fall_cause"]) for i in infos
                              if outcome_name(i) == "fell"), None)
                  for side, infos in teams.items()}
        return EpisodeResult(spec, outcomes["blue"], outcomes["red"],
                             int(first["episode_steps"]), float(first["episode_seconds"]),
                             returns["blue"], returns["red"], causes["blue"], causes["red"],
                             state_digest(env.world.data))

    def close(self) -> None:
        self.env.close()
