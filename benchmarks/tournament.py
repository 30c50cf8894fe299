"""The tournament figures of issue #5, recorded in ``benchmarks/results/`` with ``--record``.

Three runs, each one ``league.tournament.run`` with its episodes stored in the episode
database:

* ``throughput``: 2000 episodes of the scripted dribbler against itself with 2 workers; wall
  time and episodes per second against the aim of at most 15 minutes on the project's 2-core
  machine -> ``tournament.json``;
* ``frozen``: 500 episodes of the scripted dribbler against Frozen; aim M >= 90 %
  -> ``tournament_scripted_frozen.json``;
* ``self``: 500 episodes of the scripted dribbler against itself; aims 40 % <= M <= 60 % and
  at most 20 % time-outs -> ``tournament_scripted_scripted.json``.

The machine is shared, so each record holds the load average before and after its run.
Results go to ``runs/benchmarks/`` (not tracked) unless ``--out-dir`` says otherwise; the
recorded results in ``benchmarks/results/`` change only with ``--record``.

Usage::

    python benchmarks/tournament.py                    # all three, into runs/benchmarks/
    python benchmarks/tournament.py --only throughput  # one of them
    python benchmarks/tournament.py --seed 7 --record  # update benchmarks/results/
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

from league.cli import record
from league.db import DEFAULT_DB, EpisodeDB, check_database_path
from league.stats import format_match
from league.tournament import TournamentConfig, run
from soccer_marl.arguments import Parser, non_negative_int, output_dir, positive_int
from soccer_marl.files import write_json_atomic

RESULTS = Path(__file__).resolve().parent / "results"
#: Where a run writes its results unless told otherwise (ignored by git).
DEFAULT_OUT = Path("runs/benchmarks")

#: name: (A, B, episodes, output file, aims as (figure, low, high)).
RUNS: dict[str, tuple[str, str, int, str, list[tuple[str, float, float]]]] = {
    "throughput": ("scripted", "scripted", 2000, "tournament.json",
                   [("wall_seconds", 0.0, 900.0)]),
    "frozen": ("scripted", "frozen", 500, "tournament_scripted_frozen.json",
               [("m", 0.9, 1.0)]),
    "self": ("scripted", "scripted", 500, "tournament_scripted_scripted.json",
             [("m", 0.4, 0.6), ("time_out_rate", 0.0, 0.2)]),
}


def measure(name: str, workers: int, seed: int, db_path: str | Path,
            record_flag: bool = False) -> dict[str, Any]:
    """Run ``name`` of :data:`RUNS` and return its record with the aims checked."""
    a, b, episodes, _, aims = RUNS[name]
    command = " ".join(["python benchmarks/tournament.py", "--only", name, "--workers",
                        str(workers), "--seed", str(seed), *(["--record"] if record_flag else [])])
    config = TournamentConfig(episodes=episodes, seed=seed, workers=workers)
    load_before = os.getloadavg()
    with EpisodeDB(db_path) as db:
        result = run([a, b], config, db=db, meta={"command": command})
    data = record(result, command)
    data["load_average_before"], data["load_average_after"] = load_before, os.getloadavg()
    figures = {**result.stats.to_dict(), "wall_seconds": result.wall_seconds}
    data["aims"] = {figure: {"low": low, "high": high, "value": figures[figure],
                             "met": figures[figure] is not None
                             and low <= figures[figure] <= high}
                    for figure, low, high in aims}
    print(f"{name}: {a} against {b}, {episodes} episodes in {result.wall_seconds:.0f} s "
          f"({len(result.results) / result.wall_seconds:.2f} episodes/s, {workers} workers)")
    print(format_match(result.stats))
    for figure, aim in data["aims"].items():
        label = "m (the paper's M, decisive only)" if figure == "m" else figure
        print(f"aim {label}: {aim['value']:.4g} in [{aim['low']:g}, {aim['high']:g}]: "
              f"{'met' if aim['met'] else 'NOT met'}")
    return data


def main(argv: list[str] | None = None) -> int:
    parser = Parser(description="The tournament figures of issue #5: throughput, the scripted "
                                "dribbler against Frozen and against itself.")
    parser.add_argument("--only", choices=sorted(RUNS), action="append",
                        help="run only these (repeatable); default all")
    parser.add_argument("--workers", type=positive_int, default=2, help="processes")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="tournament seed")
    parser.add_argument("--db", type=Path, default=Path(DEFAULT_DB), help="episode database")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--out-dir", type=output_dir, default=DEFAULT_OUT,
                       help="where the JSON results go")
    where.add_argument("--record", action="store_true",
                       help=f"write them to {RESULTS.relative_to(RESULTS.parent.parent)}/ "
                            f"instead, replacing the recorded results")
    args = parser.parse_args(argv)
    out_dir = RESULTS if args.record else args.out_dir
    check_database_path(args.db)
    met = True
    for name in args.only or list(RUNS):
        data = measure(name, args.workers, args.seed, args.db, args.record)
        path = out_dir / RUNS[name][3]
        write_json_atomic(path, data)
        print(f"wrote {path}\n")
        met = met and all(aim["met"] for aim in data["aims"].values())
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
