"""The scripted dribbler (A) against Frozen, itself and the blocker: issue #8's acceptance runs.

Each run is one ``league.tournament.run`` match of ``--episodes`` dribble episodes (default 500)
in the environment's defaults: perception noise on, sides and spawns balanced in pairs, the
episode cap ``max_steps`` of ``configs/env/dribble.yaml`` (3000 policy steps, 300 s); a
*time-out* is an episode that reached that cap (truncated, no one dribbled). Aims:

* ``frozen``: M >= 95 % and time-outs <= 2 %;
* ``self``: 40 % <= M <= 60 % and time-outs <= 20 %;
* ``blocker``: the dribbler's dribbles >= 50 % of *all* episodes and time-outs <= 30 %
  (M alone counts decisive episodes only, and would read 100 % however many time out).

The results (with the command and the machine) go to ``runs/benchmarks/scripted_dribbler.json``;
``--record`` writes the recorded ``benchmarks/results/scripted_dribbler.json`` instead, ``--json``
any path. The output path is checked before anything is played.

Usage::

    python benchmarks/scripted_dribbler.py --workers 2 --record  # the recorded run
    python benchmarks/scripted_dribbler.py --only blocker --episodes 60  # a quick look
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

RESULTS = Path(__file__).resolve().parent / "results" / "scripted_dribbler.json"
DEFAULT_OUT = Path("runs") / "benchmarks" / "scripted_dribbler.json"
DRIBBLER = "scripted"

#: run name: (opponent B, aims as (figure, low, high)).
RUNS: dict[str, tuple[str, list[tuple[str, float, float]]]] = {
    "frozen": ("frozen", [("m", 0.95, 1.0), ("time_out_rate", 0.0, 0.02)]),
    "self": ("scripted", [("m", 0.4, 0.6), ("time_out_rate", 0.0, 0.2)]),
    "blocker": ("blocker", [("dribble_rate", 0.5, 1.0), ("time_out_rate", 0.0, 0.3)]),
}


def figures(stats: Any) -> dict[str, Any]:
    """The match figures (``league.stats.MatchStats.to_dict``) with A's share of all episodes
    (``dribble_rate``) added."""
    data = stats.to_dict()
    data["dribble_rate"] = stats.a.dribbles / stats.episodes if stats.episodes else None
    return data


def check_aims(values: dict[str, Any], aims: list[tuple[str, float, float]]
               ) -> dict[str, dict[str, Any]]:
    """Each aim with its value and whether it is met (None never is)."""
    return {name: {"low": low, "high": high, "value": values[name],
                   "met": values[name] is not None and low <= values[name] <= high}
            for name, low, high in aims}


def measure(name: str, episodes: int, workers: int, seed: int, command: str,
            db: str | None) -> dict[str, Any]:
    """Play run ``name`` of :data:`RUNS` and return its record with the aims checked."""
    from league.cli import record
    from league.stats import format_match
    from league.tournament import TournamentConfig, run

    opponent, aims = RUNS[name]
    config = TournamentConfig(episodes=episodes, seed=seed, workers=workers)
    load_before = os.getloadavg()
    result = run([DRIBBLER, opponent], config, db=db, meta={"command": command, "run": name})
    data = record(result, command)
    data["load_average_before"], data["load_average_after"] = load_before, os.getloadavg()
    values = figures(result.stats)
    data["figures"] = values
    data["aims"] = check_aims(values, aims)
    print(f"\n{name}: {DRIBBLER} against {opponent}, {episodes} episodes in "
          f"{result.wall_seconds:.0f} s ({workers} workers)")
    print(format_match(result.stats))
    return data


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.1f} %"


def table(runs: dict[str, dict[str, Any]]) -> str:
    """The summary: one Markdown row per run, as in ``benchmarks/README.md``."""
    rows = ["| run | episodes | M, 95 % CI | A's dribbles of all | time-outs | falls / outs / "
            "ball out | mean dribble | wall time | aims |", "|" + "---|" * 9]
    for name, data in runs.items():
        f = data["figures"]
        ci = "" if f["ci_low"] is None else f" [{100 * f['ci_low']:.1f}, {100 * f['ci_high']:.1f}]"
        steps = f["a"]["mean_dribble_steps"]
        aims = ", ".join(f"{k} {'met' if a['met'] else 'NOT met'}" for k, a in data["aims"].items())
        rows.append(f"| {name} ({DRIBBLER} vs {RUNS[name][0]}) | {f['episodes']} | "
                    f"{_pct(f['m'])}{ci} | {_pct(f['dribble_rate'])} | {f['time_outs']} "
                    f"({_pct(f['time_out_rate'])}) | {f['falls']} / {f['outs']} / "
                    f"{f['ball_outs']} | {'-' if steps is None else f'{steps:.1f} steps'} | "
                    f"{data['wall_seconds']:.0f} s | {aims} |")
    return "\n".join(rows)


def check_output(path: Path) -> None:
    """Fail now, not after the runs, when ``path`` cannot be written (OSError naming it)."""
    for parent in (path.parent, *path.parent.parents):
        if parent.exists():
            if not parent.is_dir():
                raise OSError(f"cannot write {path}: {parent} is not a directory")
            if not os.access(parent, os.W_OK):
                raise OSError(f"cannot write {path}: {parent} is not writable")
            break
    if path.is_dir():
        raise OSError(f"cannot write {path}: it is a directory")


def parse(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", choices=sorted(RUNS), action="append",
                        help="run only these (repeatable); default all three")
    parser.add_argument("--episodes", type=int, default=500,
                        help="episodes per run, even (default 500)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--seed", type=int, default=7, help="tournament seed (default 7)")
    parser.add_argument("--db", default=None,
                        help="store the episodes in this episode database (default: none)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--record", action="store_true",
                       help="write the recorded results, benchmarks/results/"
                            "scripted_dribbler.json")
    where.add_argument("--json", type=Path, default=None,
                       help=f"write the results here (default {DEFAULT_OUT})")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    out = RESULTS if args.record else (args.json or DEFAULT_OUT)
    command = " ".join(["python benchmarks/scripted_dribbler.py",
                        *(sys.argv[1:] if argv is None else argv)])
    try:
        check_output(out)
    except OSError as exc:
        print(f"scripted_dribbler: error: {exc}", file=sys.stderr)
        return 2
    from soccer_marl.config import load
    from soccer_marl.files import write_json_atomic
    from soccer_marl.tasks.dribble import DribbleConfig

    runs = {name: measure(name, args.episodes, args.workers, args.seed, command, args.db)
            for name in args.only or list(RUNS)}
    data = {"command": command, "dribbler": DRIBBLER, "seed": args.seed,
            "max_steps": load(DribbleConfig, "env/dribble.yaml").max_steps, "runs": runs}
    write_json_atomic(out, data)
    print("\n" + table(runs))
    print(f"\nwrote {out}\ncommand: {command}")
    return 0 if all(a["met"] for r in runs.values() for a in r["aims"].values()) else 1


if __name__ == "__main__":
    sys.exit(main())
