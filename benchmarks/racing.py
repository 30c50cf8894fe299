"""Issue #10's racing figures: each trained seed and the shipped ``ppo-racing`` against
GoStraight, 20 runs each on the same seeds, with each run's wall-clock from its run card.

For every run folder given (default ``runs/train/ppo-racing-seed0`` .. ``seed2``, as made by
``soccer-marl train racing --seed S``) its export ``policy.pt`` is raced with
``soccer_marl.evaluation.racing.compare`` (mean actions, perception noise on, seeds
``--seed ...``), and the run card's steps, wall-clock and steps/s are read beside the figures;
then the shipped ``ppo-racing`` is raced the same way and its Fig. 9 plot written. With
``--ship-best`` the seed meeting every aim with the smallest offset at the finish is first
copied to ``policies/shipped/ppo-racing.pt`` with its run card. Aims:
mean speed >= 0.6 m/s, mean |y| at the finish <= 0.47 m, every run finished inside the track,
wall-clock <= 10 minutes.

The results go to ``runs/benchmarks/racing.json`` (``--record``: the recorded
``benchmarks/results/racing.json`` and ``docs/figures/racing_ppo.png``; ``--json`` any path).

Usage::

    python benchmarks/racing.py --record --ship-best
    python benchmarks/racing.py runs/train/my-run --runs 5
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import yaml

from soccer_marl import files
from soccer_marl.bench import common

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "results" / "racing.json"
FIGURE = REPO / "docs" / "figures" / "racing_ppo.png"
DEFAULT_OUT = Path("runs") / "benchmarks" / "racing.json"
DEFAULT_RUNS = [Path("runs") / "train" / f"ppo-racing-seed{s}" for s in range(3)]
SHIPPED = "ppo-racing"
SHIPPED_DIR = REPO / "policies" / "shipped"
AIMS = {"mean_speed_m_s": (0.6, None), "mean_lateral_offset_m": (None, 0.47),
        "finished_share": (1.0, None), "wall_minutes": (None, 10.0)}


def race(spec: str, runs: int, seed: int) -> tuple[Any, dict[str, Any]]:
    """``spec`` against GoStraight: the comparison and the policy's figures."""
    from soccer_marl.evaluation.racing import compare

    comparison = compare(spec, runs=runs, seed=seed)
    summary = comparison.to_dict()["policy"]["summary"]
    summary["finished_share"] = summary["finished"] / summary["runs"]
    return comparison, summary


def best_seed(seeds: dict[str, dict[str, Any]]) -> str:
    """The run folder whose policy keeps closest to the centre line at the finish, among those
    meeting every aim (else among all): speed is easy, keeping the line is the work."""
    meeting = [d for d in seeds if all(a["met"] for a in seeds[d]["aims"].values())]
    return min(meeting or list(seeds), key=lambda d: (seeds[d]["mean_lateral_offset_m"]
                                                      if seeds[d]["finished"] else float("inf")))


def main(argv: list[str] | None = None) -> int:
    parser = common.training_runs_parser(__doc__.split("\n\n")[0], DEFAULT_RUNS)
    parser.add_argument("--runs", type=int, default=20, help="races per policy")
    parser.add_argument("--seed", type=int, default=0, help="first race seed")
    parser.add_argument("--record", action="store_true",
                        help=f"write {RESULTS.relative_to(REPO)} and the figure")
    parser.add_argument("--json", type=Path, help="write the results here instead")
    parser.add_argument("--ship-best", action="store_true",
                        help="copy the best seed to policies/shipped/ppo-racing.pt first")
    args = parser.parse_args(argv)
    out = args.json or (RESULTS if args.record else DEFAULT_OUT)
    files.check_output_file(out, (".json",))
    common.check_finished_runs(parser, args.run_dirs)

    result: dict[str, Any] = {"command": " ".join(["python", "benchmarks/racing.py",
                                                   *(argv if argv is not None else sys.argv[1:])]),
                              "runs_per_policy": args.runs, "seed": args.seed, "seeds": {}}
    for run_dir in args.run_dirs:
        card = yaml.safe_load((run_dir / "run.yaml").read_text())
        _, summary = race(str(run_dir / "policy.pt"), args.runs, args.seed)
        summary.update(train_seed=card["seed"], steps=card["steps"],
                       wall_seconds=card["wall_seconds"], wall_minutes=card["wall_seconds"] / 60,
                       steps_per_second=card["steps_per_second"], commit=card["git"]["commit"])
        summary["aims"] = common.check_aims(summary, AIMS)
        result["seeds"][str(run_dir)] = summary
        print(f"{run_dir}: {summary['finished']}/{summary['runs']} finished, "
              f"{summary['mean_speed_m_s']:.3f} m/s, |y| {summary['mean_lateral_offset_m']:.3f} m, "
              f"trained {card['steps']:,} steps in {card['wall_clock']} "
              f"({card['steps_per_second']:.0f} steps/s)")
    if args.ship_best:
        chosen = best_seed(result["seeds"])
        result["shipped_from"] = chosen
        for path in common.ship_run(chosen, SHIPPED, SHIPPED_DIR):
            print(f"shipped {chosen} as {path}")
    comparison, shipped = race(SHIPPED, args.runs, args.seed)
    result["shipped"] = {"name": SHIPPED, **comparison.to_dict()}
    print(f"\nshipped {SHIPPED}:\n{comparison.table()}")
    if args.record:
        comparison.plot(FIGURE)
        print(f"wrote {FIGURE.relative_to(REPO)}")
    result["machine"] = common.machine_info()
    files.write_json_atomic(out, result)
    print(f"wrote {out}")
    met = all(a["met"] for s in result["seeds"].values() for a in s["aims"].values())
    print("every seed meets every aim" if met else "some aim NOT met (see the JSON)")
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
