"""Is the environment as fast as it was? ``soccer-marl bench env``'s one-process measurement of
this checkout and of an earlier commit, side by side in one run, and this checkout's share of
its MuJoCo-alone bound.

The earlier commit (``--base``, default the commit before issue 34's restructuring) is checked
out into a temporary git worktree. Each round times both checkouts in turn, each in a fresh
process (``soccer_marl.bench.env.measure``: the dribble with the scripted dribbler on both
sides, racing with GoStraight), alternating which goes first, so that the machine's drift
falls on both alike; the figure is the median over rounds of the ratio of their steps per
second. The bound (``soccer_marl.bench.physics.task_bound``: MuJoCo alone replaying the same
scene and trajectory) is measured in each round too, and this checkout's steps per second are
given as a share of it (the aim of issue 34: 80 %).

Usage::

    python benchmarks/env_compare.py --record
    python benchmarks/env_compare.py --base HEAD~3 --rounds 3
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "results" / "env_compare.json"
DEFAULT_OUT = Path("runs") / "benchmarks" / "env_compare.json"
#: The commit before issue 34's restructuring (the rollout driver, the skill layer, ...).
BASE = "d2d8996"
TASKS = ("dribble", "racing")
_MEASURE = ("import json, sys; from soccer_marl.bench.env import measure; "
            "print(json.dumps(measure(sys.argv[1], int(sys.argv[2]))))")
_BOUND = ("import json, sys; from soccer_marl.bench.physics import task_bound; "
          "print(json.dumps(task_bound(sys.argv[1], int(sys.argv[2]), 1, 0)))")


def _run(checkout: Path, code: str, *args: str) -> dict[str, Any]:
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    out = subprocess.run([sys.executable, "-c", code, *args], cwd=checkout, env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def compare(base: str, rounds: int, steps: int, cycles: int) -> dict[str, Any]:
    """Time this checkout and ``base`` side by side; the figures."""
    with tempfile.TemporaryDirectory(prefix="env-compare-") as tmp:
        tree = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), base],
                       check=True, capture_output=True)
        try:
            sides = {"head": REPO, "base": tree}
            rows: dict[str, list[dict[str, Any]]] = {t: [] for t in TASKS}
            for k in range(rounds):
                for task in TASKS:
                    order = ("head", "base") if k % 2 == 0 else ("base", "head")
                    measured = {side: _run(sides[side], _MEASURE, task, str(steps))
                                for side in order}
                    bound = _run(REPO, _BOUND, task, str(cycles))
                    row = {side: measured[side]["steps_per_second"] for side in sides}
                    # the bound in policy steps: its cycles over the cycles a step takes
                    row["bound"] = (bound["cycles_per_second"]
                                    / measured["head"]["cycles_per_step"])
                    rows[task].append(row)
                    print(f"round {k + 1}/{rounds} {task}: head {row['head']:.0f}, base "
                          f"{row['base']:.0f} steps/s, bound {row['bound']:.0f}", flush=True)
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)],
                           capture_output=True)
    figures = {}
    for task, task_rows in rows.items():
        figures[task] = {
            "rounds": task_rows,
            "head_over_base": statistics.median(r["head"] / r["base"] for r in task_rows),
            "head_over_bound": statistics.median(r["head"] / r["bound"] for r in task_rows),
            "base_over_bound": statistics.median(r["base"] / r["bound"] for r in task_rows)}
    return figures


def main(argv: list[str] | None = None) -> int:
    from soccer_marl.bench.common import machine_info
    from soccer_marl.files import write_json_atomic

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default=BASE, help="the earlier commit")
    parser.add_argument("--rounds", type=int, default=5, help="rounds of both checkouts")
    parser.add_argument("--steps", type=int, default=2000, help="policy steps per measurement")
    parser.add_argument("--cycles", type=int, default=3000, help="cycles of the bound's replay")
    parser.add_argument("--record", action="store_true", help=f"write {RESULTS.name} in "
                                                               f"benchmarks/results/")
    args = parser.parse_args(argv)
    head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True).stdout.strip()
    figures = compare(args.base, args.rounds, args.steps, args.cycles)
    for task, f in figures.items():
        print(f"{task}: head/base {f['head_over_base']:.3f}, head/bound "
              f"{f['head_over_bound']:.3f} (base/bound {f['base_over_bound']:.3f})")
    out = RESULTS if args.record else DEFAULT_OUT
    write_json_atomic(out, {"command": " ".join(["python", "benchmarks/env_compare.py",
                                                 *(argv if argv is not None else sys.argv[1:])]),
                            "head": head, "base": args.base, "tasks": figures,
                            "machine": machine_info()})
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
