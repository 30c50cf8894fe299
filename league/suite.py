"""A dribble policy against a suite of opponents, judged per episode, the scripted dribbler's
figures against the same opponents beside it.

The paper's M counts decisive episodes only, so it hides stalls, falls and balls out. The
suite plays the policy in a head-to-head tournament (``league.tournament``: pairs of episodes
sharing a spawn, sides swapped) against each opponent of :data:`SUITE` (frozen, the scripted
dribbler, the blocker, random requests, the pursuer and the goal-line guard) and any league
members named, and reports, per opponent, the share of *all* episodes the policy dribbled with
its Wilson interval, M, the shares of time-outs, of the policy's falls (with their causes,
``soccer_marl.tasks.falls``), of its exits from the area and of balls over a side line, and its
mean dribble duration. The reference (:data:`REFERENCE`, the scripted dribbler) plays the same
opponents with the same seeds, so each row compares two dribblers on equal terms; against
itself it is left out.

The suite's figure of merit is the policy's *worst* dribble rate over the opponents
(:attr:`SuiteResult.worst_dribble_rate`), the rule ``benchmarks/suite.py`` ships a seed by.

The game has a suite of its own (``env={"task": "game"}``, :func:`suite_for`): a soccer player
against :data:`GAME_SUITE`, the scripted player's figures beside it; its wins are goals, and
the table adds the goal difference per game.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from league.stats import MatchStats, format_grid
from league.tournament import TournamentConfig, check_environment, check_policies, run
from soccer_marl.console import counted

#: The suite's opponents: every hand-coded one and random requests.
SUITE = ("frozen", "scripted", "blocker", "random", "pursuer", "guard")
#: The policy whose figures against the same opponents stand beside the policy's.
REFERENCE = "scripted"
#: The game's suite (a goal kept by no one, random requests, the hand-coded player) and its
#: reference.
GAME_SUITE = ("frozen", "random", "scripted-player")
GAME_REFERENCE = "scripted-player"


def suite_for(task: str) -> tuple[tuple[str, ...], str]:
    """The default opponents and reference of ``task``'s suite ("dribble" or "game")."""
    if task == "game":
        return GAME_SUITE, GAME_REFERENCE
    if task == "dribble":
        return SUITE, REFERENCE
    raise ValueError(f"a suite plays the task dribble or game, got {task!r}")


@dataclass(frozen=True)
class SuiteConfig:
    """How many episodes per opponent, with which seed, in how many processes."""

    episodes: int = 500  # per opponent, for the policy and for the reference each
    seed: int = 0
    workers: int = 1
    #: the task's config overrides, and ``task`` ("dribble", the default, or "game")
    env: dict[str, Any] = field(default_factory=dict)
    progress: bool = True
    ray: str | None = None

    def tournament(self) -> TournamentConfig:
        """The tournament each opponent is played with."""
        return TournamentConfig(episodes=self.episodes, seed=self.seed, workers=self.workers,
                                env=dict(self.env), progress=self.progress, ray=self.ray)


@dataclass
class SuiteResult:
    """The policy's and the reference's matches against each opponent."""

    policy: str
    reference: str | None
    opponents: list[str]
    config: SuiteConfig
    matches: dict[str, MatchStats]  # opponent -> the policy (A) against it (B)
    references: dict[str, MatchStats]  # opponent -> the reference (A) against it
    wall_seconds: float

    @property
    def worst(self) -> tuple[str, float]:
        """The opponent the policy dribbles past least often, and that dribble rate."""
        rates = {o: s.a.dribble_rate or 0.0 for o, s in self.matches.items()}
        opponent = min(rates, key=rates.__getitem__)
        return opponent, rates[opponent]

    @property
    def worst_dribble_rate(self) -> float:
        """The policy's lowest dribble rate over the opponents: the suite's figure of merit."""
        return self.worst[1]

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON: per opponent the policy's match and the reference's."""
        return {"policy": self.policy, "reference": self.reference,
                "opponents": {o: {"policy": _figures(self.matches[o]),
                                  "reference": (_figures(self.references[o])
                                                if o in self.references else None)}
                              for o in self.opponents},
                "worst_opponent": self.worst[0], "worst_dribble_rate": self.worst_dribble_rate,
                "config": asdict(self.config), "wall_seconds": self.wall_seconds}


def _figures(stats: MatchStats) -> dict[str, Any]:
    """A match's figures, the side playing the suite's opponent as ``opponent``."""
    data = stats.to_dict()
    data["player"] = data.pop("a")
    data["opponent"] = data.pop("b")
    return data


def check_opponents(opponents: Sequence[str]) -> list[str]:
    """The opponents, checked: at least one, none twice; ValueError otherwise."""
    opponents = list(opponents)
    if not opponents:
        raise ValueError("the suite needs at least one opponent")
    twice = sorted({o for o in opponents if opponents.count(o) > 1})
    if twice:
        raise ValueError(f"opponent(s) {twice} named twice")
    return opponents


def run_suite(policy: str, config: SuiteConfig, opponents: Sequence[str] = SUITE,
              reference: str | None = REFERENCE,
              played: dict[str, MatchStats] | None = None) -> SuiteResult:
    """Play ``policy`` against each of ``opponents``, and ``reference`` (None: no reference)
    against the same ones but itself, unless ``played`` already holds the reference's match
    against an opponent (on the same config: several policies judged beside one reference).
    Every policy and the environment are checked before the first episode."""
    opponents = check_opponents(opponents)
    tournament = config.tournament()
    tournament.validate()
    team_size, task = check_environment(tournament.env)
    check_policies([policy, *opponents, *([reference] if reference else [])], team_size, task)
    start = time.perf_counter()
    matches, references = {}, {}
    for opponent in opponents:
        matches[opponent] = run([policy, opponent], tournament).stats
        if reference is not None and opponent != reference:
            if played is not None and opponent in played:
                references[opponent] = played[opponent]
            elif reference == policy:
                references[opponent] = matches[opponent]
            else:
                references[opponent] = run([reference, opponent], tournament).stats
    return SuiteResult(policy, reference, opponents, config, matches, references,
                       time.perf_counter() - start)


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.1f}%"


def _rate(stats: MatchStats | None) -> str:
    if stats is None:
        return "-"
    side = stats.a
    ci = side.dribble_rate_ci
    interval = "" if ci is None else f" [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"
    return f"{_pct(side.dribble_rate)}{interval}"


def _causes(stats: MatchStats) -> str:
    named = [f"{cause} {n}" for cause, n in stats.a.fall_causes.items() if n]
    return ", ".join(named) if named else "-"


def _goal_difference(stats: MatchStats) -> str:
    ci = stats.goal_difference_ci
    interval = "" if ci is None else f" [{ci[0]:+.2f}, {ci[1]:+.2f}]"
    return f"{stats.goal_difference:+.2f}{interval}"


def format_suite(result: SuiteResult) -> str:
    """One row per opponent: the policy's dribble rate (with the reference's beside it), M,
    time-outs, the policy's falls and their causes, outs, balls out, mean dribble; in the
    game its goals per game and the goal difference per game in M's place."""
    ref = result.reference or "reference"
    game = any(s.task == "game" for s in result.matches.values())
    wins = "goals" if game else "dribbles"
    rows = [["opponent", f"{result.policy} {wins} [95% CI]", f"{ref} {wins}",
             "goal difference" if game else "paper's M", "time-outs", "falls", "fall causes",
             "outs", "balls out", "time to goal" if game else "mean dribble"]]
    for o in result.opponents:
        s = result.matches[o]
        rows.append([o, _rate(s), _rate(result.references.get(o)),
                     _goal_difference(s) if game else _pct(s.m),
                     _pct(s.time_out_rate), _pct(s.a.fall_rate), _causes(s),
                     _pct(s.a.out_rate), _pct(s.ball_out_rate),
                     "-" if s.a.mean_dribble_steps is None else f"{s.a.mean_dribble_steps:.0f}"])
    worst, rate = result.worst
    what = ("goals per game; the goal difference per game with its 95% CI; time to goal in "
            "policy steps.\nworst goal rate" if game else
            "M over the decisive ones only (the paper's figure); mean dribble in policy "
            "steps.\nworst dribble rate")
    return (format_grid(rows) + "\n" +
            f"{counted(result.config.episodes, 'episode')} per opponent; shares of all episodes; "
            f"{what}: {_pct(rate)} (against {worst})")


# -- the command ------------------------------------------------------------------------------
def member_specs(names: Sequence[str], registry: str) -> list[str]:
    """The policy specs of league members ``names`` in the registry at ``registry``."""
    from league.registry import Registry

    with Registry(registry, create=False) as league:
        return [league.member(name).policy for name in names]


def _main(args: Any) -> int:
    from pathlib import Path

    from soccer_marl.arguments import command_line
    from soccer_marl.bench.common import machine_info
    from soccer_marl.files import write_json_atomic

    suite, reference = suite_for(args.task)
    opponents = list(suite if args.opponents is None else args.opponents)
    if args.members:
        opponents += member_specs(args.members, args.league)
    env: dict[str, Any] = {} if args.max_steps is None else {"max_steps": args.max_steps}
    if args.task != "dribble":
        env["task"] = args.task
    config = SuiteConfig(episodes=args.episodes, seed=args.seed, workers=args.workers, env=env,
                         progress=not args.no_progress)
    result = run_suite(args.policy, config, opponents,
                       None if args.no_reference else args.reference or reference)
    print(format_suite(result))
    out = args.json or Path(args.out) / f"suite_{Path(args.policy).stem}.json"
    write_json_atomic(out, {"command": command_line(args), **result.to_dict(),
                            "machine": machine_info()})
    print(f"wrote {out}")
    return 0


def add_parser(sub: Any) -> None:
    """``eval suite`` under the ``eval`` command's subparsers."""
    from soccer_marl.arguments import non_negative_int, positive_int
    from soccer_marl.evaluation.dribble import add_run_options

    p = sub.add_parser("suite", help="a dribble (or game) policy against a suite of opponents, "
                                     "per episode, the scripted dribbler's (player's) figures "
                                     "beside it")
    p.add_argument("policy", help="the dribbler: a policy name (ppo-dribble, ...) or a policy "
                                  "file")
    p.add_argument("--task", choices=("dribble", "game"), default="dribble",
                   help=f"the task played: the dribble's suite, or the game's "
                        f"({' '.join(GAME_SUITE)}; "
                        f"reference {GAME_REFERENCE})")
    p.add_argument("--opponents", nargs="+", metavar="OPPONENT",
                   help=f"the suite (default: the task's; the dribble's {' '.join(SUITE)})")
    p.add_argument("--members", nargs="+", default=[], metavar="MEMBER",
                   help="league members to add to the suite, by name (see --league)")
    p.add_argument("--league", default="runs/league.sqlite",
                   help="the league registry (SQLite) --members are read from")
    p.add_argument("--reference",
                   help=f"the policy whose figures stand beside the policy's (default: the "
                        f"task's; the dribble's {REFERENCE})")
    p.add_argument("--no-reference", action="store_true", help="play the policy alone")
    p.add_argument("--episodes", type=positive_int, default=500,
                   help="episodes per opponent (even: sides swapped in pairs)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="the tournaments' seed")
    add_run_options(p)
    p.set_defaults(func=_main)
