"""Issue #10's dribble figures: each trained seed against the scripted dribbler, and the shipped
``ppo-dribble`` against the scripted dribbler and against Frozen, with each run's wall-clock from
its run card.

Every match is one ``league.tournament.run`` (the learned policy acts with its mean action, the
walking engines keep their perception noise, sides swapped in pairs of the same spawn), stored in
the episode database. For every run folder given (default ``runs/train/ppo-dribble-seed0`` and
``seed1``, as made by ``soccer-marl train dribble --seed S``) its export ``policy.pt`` meets the
scripted dribbler over ``--seed-episodes`` episodes. With ``--ship-best`` the best seed (the one
that dribbles most often, among those whose M meets the aim) is copied to
``policies/shipped/ppo-dribble.pt`` with its run card. Then the shipped ``ppo-dribble`` meets
the scripted dribbler over ``--episodes`` and Frozen over ``--frozen-episodes`` in tournaments,
and the scripted dribbler over ``--paper-episodes`` under the paper's protocol
(``soccer_marl.evaluation.dribble``: the learner attacks +x from the learner's spawn, the
opponent inside the environment and respawned when it falls).

Aims (issue #10): against the scripted dribbler M >= 68.2 % (the paper's Table 5) with at most
10 % time-outs; against Frozen M >= 95 %; each seed M >= 60 % over 500 episodes, trained in at
most 60 minutes.

The results go to ``runs/benchmarks/dribble.json`` (``--record``: the recorded
``benchmarks/results/dribble.json``; ``--json`` any path).

Usage::

    python benchmarks/dribble.py --record --ship-best
    python benchmarks/dribble.py runs/train/my-run --seed-episodes 100 --episodes 200
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import yaml

from soccer_marl import files
from soccer_marl.bench import common

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "results" / "dribble.json"
DEFAULT_OUT = Path("runs") / "benchmarks" / "dribble.json"
DEFAULT_RUNS = [Path("runs") / "train" / f"ppo-dribble-seed{s}" for s in range(2)]
SHIPPED = "ppo-dribble"
SHIPPED_DIR = REPO / "policies" / "shipped"
#: Aims as (low, high) on each match's figures.
SEED_AIMS = {"m": (0.60, None), "wall_minutes": (None, 60.0)}
SCRIPTED_AIMS = {"m": (0.682, None), "time_out_rate": (None, 0.10)}
FROZEN_AIMS = {"m": (0.95, None)}


def match(a: str, b: str, episodes: int, seed: int, workers: int, db: Any,
          command: str) -> dict[str, Any]:
    """``a`` against ``b``: the tournament's figures for the pair, printed as a table."""
    from league.stats import format_match
    from league.tournament import TournamentConfig, run

    config = TournamentConfig(episodes=episodes, seed=seed, workers=workers)
    result = run([a, b], config, db=db, meta={"command": command})
    print(f"\n{a} against {b}: {episodes} episodes in {result.wall_seconds:.0f} s")
    print(format_match(result.stats))
    return {**result.stats.to_dict(), "wall_seconds": result.wall_seconds,
            "tournament_id": result.tournament_id}


def best_seed(seeds: dict[str, dict[str, Any]]) -> str:
    """The run folder whose policy dribbles most often against the scripted dribbler, among
    those whose M meets the aim (else among all). M alone would favour a policy whose episodes
    mostly end undecided (falls, the ball over a side line): it counts decisive episodes only."""
    low = SEED_AIMS["m"][0]
    meeting = [d for d in seeds if (seeds[d]["m"] or 0.0) >= low] or list(seeds)
    return max(meeting, key=lambda d: (seeds[d]["a"]["dribbles"], seeds[d]["m"] or 0.0))


def paper_protocol(episodes: int, seed: int, workers: int) -> dict[str, Any]:
    """The shipped policy against the scripted dribbler under the paper's protocol."""
    from soccer_marl.evaluation.dribble import evaluate, format_summary, summarize

    summary = summarize(evaluate(SHIPPED, "scripted", episodes, seed, workers))
    print("\n" + format_summary(SHIPPED, "scripted", summary))
    return summary


def main(argv: list[str] | None = None) -> int:
    from league.db import DEFAULT_DB, EpisodeDB, check_database_path
    parser = common.training_runs_parser(__doc__.split("\n\n")[0], DEFAULT_RUNS)
    parser.add_argument("--seed-episodes", type=int, default=500,
                        help="episodes of each seed against the scripted dribbler")
    parser.add_argument("--episodes", type=int, default=2000,
                        help="episodes of the shipped policy against the scripted dribbler")
    parser.add_argument("--frozen-episodes", type=int, default=500,
                        help="episodes of the shipped policy against Frozen")
    parser.add_argument("--paper-episodes", type=int, default=500,
                        help="episodes of the shipped policy under the paper's protocol")
    parser.add_argument("--ship-best", action="store_true",
                        help="copy the best seed to policies/shipped/ppo-dribble.pt first")
    parser.add_argument("--seed", type=int, default=0, help="tournament seed")
    parser.add_argument("--workers", type=int, default=2, help="processes")
    parser.add_argument("--db", type=Path, default=Path(DEFAULT_DB), help="episode database")
    parser.add_argument("--record", action="store_true",
                        help="write the recorded benchmarks/results/dribble.json")
    parser.add_argument("--json", type=Path, help="write the results here instead")
    args = parser.parse_args(argv)
    out = args.json or (RESULTS if args.record else DEFAULT_OUT)
    files.check_output_file(out, (".json",))
    check_database_path(args.db)
    common.check_finished_runs(parser, args.run_dirs)

    command = " ".join(["python", "benchmarks/dribble.py",
                        *(argv if argv is not None else sys.argv[1:])])
    result: dict[str, Any] = {"command": command, "seed": args.seed, "seeds": {}}
    with EpisodeDB(args.db) as db:
        for run_dir in args.run_dirs:
            card = yaml.safe_load((run_dir / "run.yaml").read_text())
            figures = match(str(run_dir / "policy.pt"), "scripted", args.seed_episodes,
                            args.seed, args.workers, db, command)
            figures.update(train_seed=card["seed"], steps=card["steps"],
                           wall_seconds_training=card["wall_seconds"],
                           wall_minutes=card["wall_seconds"] / 60,
                           steps_per_second=card["steps_per_second"],
                           commit=card["git"]["commit"])
            figures["aims"] = common.check_aims(figures, SEED_AIMS)
            result["seeds"][str(run_dir)] = figures
            print(f"{run_dir}: trained {card['steps']:,} steps in {card['wall_clock']} "
                  f"({card['steps_per_second']:.0f} steps/s)")
        if args.ship_best:
            chosen = best_seed(result["seeds"])
            result["shipped_from"] = chosen
            for path in common.ship_run(chosen, SHIPPED, SHIPPED_DIR):
                print(f"shipped {chosen} as {path}")
        scripted = match(SHIPPED, "scripted", args.episodes, args.seed, args.workers, db,
                         command)
        scripted["aims"] = common.check_aims(scripted, SCRIPTED_AIMS)
        frozen = match(SHIPPED, "frozen", args.frozen_episodes, args.seed, args.workers, db,
                       command)
        frozen["aims"] = common.check_aims(frozen, FROZEN_AIMS)
    paper = paper_protocol(args.paper_episodes, args.seed, args.workers)
    result["shipped"] = {"name": SHIPPED, "scripted": scripted, "frozen": frozen,
                         "paper_protocol_scripted": paper}
    result["machine"] = common.machine_info()
    files.write_json_atomic(out, result)
    print(f"\nwrote {out}")
    groups = [*result["seeds"].values(), scripted, frozen]
    unmet = [f"{name} ({aim['value']})" for g in groups for name, aim in g["aims"].items()
             if not aim["met"]]
    print("every aim met" if not unmet else f"aims NOT met: {', '.join(unmet)}")
    return 0 if not unmet else 1


if __name__ == "__main__":
    sys.exit(main())
