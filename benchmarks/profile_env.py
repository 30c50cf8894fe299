"""Where an environment's time goes: a sampling profile of `soccer-marl bench env`'s workload.

Runs the bench's workload (``soccer_marl.bench.env.measure``: the dribble with the scripted
dribbler on both sides, or racing with GoStraight) under py-spy (``pip install py-spy``) and
reports each function's share of the samples taken inside the timed loop: its own time and its
inclusive time (with what it calls). Shares, not seconds, are the result: they hold on a loaded
machine, where seconds do not.

    python benchmarks/profile_env.py --task dribble --json benchmarks/results/profile_dribble.json
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

#: The frame every sample of the timed steps passes through: ``measure`` at the line that
#: runs them (``loop_lines``).
_LOOP = "measure (soccer_marl/bench/env.py:"
_CHILD = ("from soccer_marl.bench.env import measure, workload\n"
          "workload({task!r})  # the imports, outside the profiled calls\n"
          "for _ in range({repeats}): measure({task!r}, {steps})\n")


def loop_lines() -> range:
    """The line of ``soccer_marl.bench.env.measure`` that runs its timed steps
    (``stepper.run(steps)``; the warm-up's line is not counted), in the checkout being
    profiled, as a range."""
    import inspect

    from soccer_marl.bench.env import measure

    lines, first = inspect.getsourcelines(measure)
    at = next(i for i, line in enumerate(lines) if line.strip() == "stepper.run(steps)")
    return range(first + at, first + at + 1)


def _in_loop(frame: str, lines: range) -> bool:
    if not frame.startswith(_LOOP):
        return False
    number = frame[len(_LOOP):].rstrip(")")
    return number.isdigit() and int(number) in lines


def shares(raw: str, top: int, lines: range) -> dict[str, object]:
    """Own and inclusive shares of the functions in py-spy's ``raw`` output (one line per
    stack: frames joined by ';', then the sample count), counting only the samples inside the
    bench's timed loop (``measure`` at one of ``lines``)."""
    own: collections.Counter[str] = collections.Counter()
    inclusive: collections.Counter[str] = collections.Counter()
    total = 0
    for line in raw.splitlines():
        stack, _, count = line.rpartition(" ")
        frames = stack.split(";")
        inside = [i for i, frame in enumerate(frames) if _in_loop(frame, lines)]
        if not inside or not count.isdigit():
            continue
        n = int(count)
        names = [re.sub(r":\d+\)$", ")", frame) for frame in frames[inside[0]:]]
        total += n
        own[names[-1]] += n
        for name in set(names):
            inclusive[name] += n

    def table(counter: collections.Counter[str]) -> list[dict[str, object]]:
        return [{"function": name, "share": round(n / total, 4)}
                for name, n in counter.most_common(top)]

    return {"samples": total, "own": table(own), "inclusive": table(inclusive)}


def _profiled_checkout() -> Path:
    """The checkout whose ``soccer_marl`` the profiled child imports (PYTHONPATH, the working
    directory and the installed package decide, as for any ``python -c``)."""
    probe = "import soccer_marl; print(soccer_marl.__file__)"
    where = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                           check=True).stdout.strip()
    return Path(where).resolve().parent.parent


def _commit(root: Path) -> str:
    """The commit of the checkout at ``root`` (with "+changes" where its ``soccer_marl``
    differs from it)."""
    def git(*words: str) -> str:
        return subprocess.run(["git", *words], capture_output=True, text=True,
                              cwd=root).stdout.strip()
    return git("rev-parse", "--short", "HEAD") + ("+changes" if git("status", "--porcelain",
                                                                   "soccer_marl") else "")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", choices=("dribble", "racing"), default="dribble")
    parser.add_argument("--steps", type=int, default=2000, help="policy steps per repeat")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rate", type=int, default=500, help="py-spy samples per second")
    parser.add_argument("--top", type=int, default=25, help="functions listed")
    parser.add_argument("--json", type=Path, help="write the shares to this file")
    args = parser.parse_args(argv)
    if shutil.which("py-spy") is None:
        parser.error("py-spy is not installed: pip install py-spy")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "samples.txt"
        child = _CHILD.format(repeats=args.repeats, task=args.task, steps=args.steps)
        subprocess.run(["py-spy", "record", "-r", str(args.rate), "-f", "raw", "-o", str(out),
                        "--", sys.executable, "-c", child], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        result = shares(out.read_text(), args.top, loop_lines())
    command = ["python", "benchmarks/profile_env.py", *(sys.argv[1:] if argv is None else argv)]
    root = _profiled_checkout()
    result |= {"task": args.task, "steps": args.steps, "repeats": args.repeats,
               "checkout": str(root), "code": _commit(root), "command": " ".join(command)}
    for kind in ("own", "inclusive"):
        print(f"{kind} time, share of {result['samples']} samples in the timed loop:")
        for row in result[kind]:  # type: ignore[attr-defined]
            print(f"  {row['share']:6.1%}  {row['function']}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        tmp_path = args.json.with_suffix(args.json.suffix + ".tmp")
        tmp_path.write_text(json.dumps(result, indent=1) + "\n")
        os.replace(tmp_path, args.json)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
