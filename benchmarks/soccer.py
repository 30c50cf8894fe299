"""Issue 36's figures for a learned soccer player: each trained game seed against an unguarded
goal, a frozen keeper and the scripted player, with the scripted player's figures beside it.
The shipped ``ppo-soccer`` is chosen by a rule fixed before the runs.

Every run folder given (default ``runs/train/ppo-game-seed0``, as ``soccer-marl train game``
makes it) plays its export ``policy.pt`` in head-to-head game tournaments (``league.tournament``
with ``{"task": "game"}``: the 1v1 pitch, the game's random spawns, sides swapped in pairs of
the same spawn, 60 s games). It meets:

* ``frozen``: a robot standing where it spawned near the centre spot, so the goal is unguarded;
* ``keeper``: a frozen keeper that walks into its goal's mouth and stands there;
* ``scripted-player``: the hand-coded player.

The scripted player meets the first two with the same seeds, as the reference.

Aims (issue 36), per seed:

* it scores in at least 80 % of the games against the unguarded goal, and in 70 % against the
  frozen keeper;
* against the scripted player (``--episodes``, 500 by default), its mean goal difference per
  game is above 0, with the 95 % interval above 0;
* it trained in at most 2 hours (its run card).

The shipping rule (fixed before the runs): the seed whose goal difference against the scripted
player has the highest lower bound of its interval (ties: more goals against the keeper).
``--ship-best`` copies it to ``policies/shipped/ppo-soccer.pt`` with its run card.

Results go to ``runs/benchmarks/soccer.json`` (``--record``: the recorded
``benchmarks/results/soccer.json``; ``--json`` any path).

Usage::

    python benchmarks/soccer.py runs/train/ppo-game-seed0 --record --ship-best
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import yaml

from soccer_marl.bench import common

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "results" / "soccer.json"
DEFAULT_OUT = Path("runs") / "benchmarks" / "soccer.json"
DEFAULT_RUNS = [Path("runs") / "train" / "ppo-game-seed0"]
SHIPPED = "ppo-soccer"
SHIPPED_DIR = REPO / "policies" / "shipped"
REFERENCE = "scripted-player"
#: The lowest share of games with a goal against the unguarded goal and the frozen keeper.
GOAL_RATE = {"frozen": 0.80, "keeper": 0.70}
WALL_AIMS = {"wall_minutes": (None, 120.0)}


def goals(stats: Any) -> dict[str, Any]:
    """A game match's figures (A the player), as recorded."""
    return stats.to_dict()


def seed_aims(rows: dict[str, dict[str, Any]], card: dict[str, Any]) -> dict[str, Any]:
    """The aims of one seed, checked."""
    aims = {o: common.check_aims({"goal_rate": rows[o]["a"]["dribble_rate"]},
                                 {"goal_rate": (low, None)})
            for o, low in GOAL_RATE.items()}
    duel = rows[REFERENCE]
    aims[REFERENCE] = common.check_aims(
        {"goal_difference": duel["goal_difference"],
         "goal_difference_ci_low": duel["goal_difference_ci_low"]},
        {"goal_difference": (1e-12, None), "goal_difference_ci_low": (1e-12, None)})
    aims["training"] = common.check_aims({"wall_minutes": card["wall_seconds"] / 60}, WALL_AIMS)
    return aims


def ship_key(seed: dict[str, Any]) -> tuple[float, int]:
    """The shipping rule's key: the goal difference's lower bound against the scripted player,
    then the goals against the keeper."""
    rows = seed["matches"]
    return (rows[REFERENCE]["goal_difference_ci_low"] or -1.0,
            rows["keeper"]["goals_for"])


def main(argv: list[str] | None = None) -> int:
    from league.stats import format_match
    from league.tournament import TournamentConfig, run

    parser = common.training_runs_parser(__doc__.split("\n\n")[0], DEFAULT_RUNS)
    parser.add_argument("--episodes", type=int, default=500,
                        help="games against the scripted player")
    parser.add_argument("--open-episodes", type=int, default=200,
                        help="games against the unguarded goal and against the keeper, each")
    args, out = common.parse_seed_args(parser, argv, RESULTS, DEFAULT_OUT)
    for name in ("episodes", "open_episodes"):
        n = getattr(args, name)
        if n < 2 or n % 2:
            parser.error(f"--{name.replace('_', '-')} must be even and at least 2, got {n}")

    command = " ".join(["python", "benchmarks/soccer.py",
                        *(argv if argv is not None else sys.argv[1:])])
    env = {"task": "game"}
    counts = {"frozen": args.open_episodes, "keeper": args.open_episodes,
              REFERENCE: args.episodes}

    def match(policy: str, opponent: str) -> Any:
        config = TournamentConfig(episodes=counts[opponent], seed=args.seed,
                                  workers=args.workers, env=env, progress=False)
        stats = run([policy, opponent], config).stats
        print(f"\n{policy} (A) against {opponent} (B):\n{format_match(stats)}")
        return stats

    result: dict[str, Any] = {"command": command, "seed": args.seed, "env": env,
                              "episodes": counts,
                              "reference": {o: goals(match(REFERENCE, o))
                                            for o in GOAL_RATE},
                              "seeds": {}}
    for run_dir in args.run_dirs:
        card = yaml.safe_load((run_dir / "run.yaml").read_text())
        policy = str(run_dir / "policy.pt")
        rows = {o: goals(match(policy, o)) for o in counts}
        seed: dict[str, Any] = {"matches": rows, **common.run_card_figures(card),
                                "aims": seed_aims(rows, card)}
        result["seeds"][str(run_dir)] = seed
        duel = rows[REFERENCE]
        print(f"\n{run_dir}: goals in {rows['frozen']['a']['dribble_rate']:.1%} of the games "
              f"on the unguarded goal, {rows['keeper']['a']['dribble_rate']:.1%} against the "
              f"keeper; goal difference against the scripted player "
              f"{duel['goal_difference']:+.3f} [{duel['goal_difference_ci_low']:+.3f}, "
              f"{duel['goal_difference_ci_high']:+.3f}]; "
              + common.aims_line(seed))
    common.choose_and_ship(result, ship_key, args.ship_best, SHIPPED, SHIPPED_DIR, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
