"""What the benchmark scripts share: the machine's description for their records, their aims
checked, training run folders as arguments, and a trained seed shipped as a policy."""

from __future__ import annotations

import os
import platform
import shutil
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")
R = TypeVar("R")


def machine_info() -> dict[str, Any]:
    """What ran the benchmark, so results from different machines are not compared blindly."""
    import mujoco
    import numpy

    return {
        "python": sys.version.split()[0], "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
        "mujoco": mujoco.__version__, "numpy": numpy.__version__,
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


def record_options(parser: Any, progress: bool = True) -> None:
    """A ``soccer-marl bench`` command's ``--json`` (and ``--no-progress``) options, which
    :func:`record` reads."""
    from soccer_marl.arguments import output_file

    parser.add_argument("--json", type=output_file(), help="write the results to this JSON file")
    if progress:
        parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def record(result: dict[str, Any], args: Any) -> int:
    """A ``soccer-marl bench`` command's end: the machine and the command line added to
    ``result``, written atomically to ``args.json`` when given; the command's exit code."""
    from soccer_marl import files
    from soccer_marl.arguments import command_line

    result["machine"] = machine_info()
    result["command"] = command_line(args)
    if args.json:
        files.write_json_atomic(args.json, result)
        print(f"wrote {args.json}")
    return 0


# -- output paths -----------------------------------------------------------------------------
def training_runs_parser(description: str, default_runs: Sequence[Path]) -> Any:
    """An ``argparse`` parser for a benchmark over training run folders: the positional
    ``run_dirs`` (default ``default_runs``), every option's default shown."""
    import argparse

    parser = argparse.ArgumentParser(description=description,
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("run_dirs", nargs="*", type=Path, default=list(default_runs),
                        help="training run folders (each with run.yaml and policy.pt)")
    return parser


def seed_options(parser: Any, recorded: str) -> None:
    """The options every benchmark over training seeds shares: ``--ship-best``, the
    tournaments' ``--seed`` and ``--workers``, ``--record`` (to ``recorded``) and ``--json``."""
    parser.add_argument("--ship-best", action="store_true",
                        help="copy the best seed (the rule above) to policies/shipped/")
    parser.add_argument("--seed", type=int, default=0, help="tournament seed")
    parser.add_argument("--workers", type=int, default=2, help="processes")
    parser.add_argument("--record", action="store_true",
                        help=f"write the recorded {recorded}")
    parser.add_argument("--json", type=Path, help="write the results here instead")


def run_card_figures(card: dict[str, Any]) -> dict[str, Any]:
    """What a benchmark records of a seed's run card: its seed, steps, wall-clock, speed and
    commit."""
    return {"train_seed": card["seed"], "steps": card["steps"],
            "wall_seconds_training": card["wall_seconds"],
            "wall_minutes": card["wall_seconds"] / 60,
            "steps_per_second": card["steps_per_second"], "commit": card["git"]["commit"],
            "dirty": card["git"].get("dirty")}


def parse_seed_args(parser: Any, argv: list[str] | None, recorded: Path,
                    default_out: Path) -> tuple[Any, Path]:
    """The arguments of a benchmark over training seeds (:func:`seed_options` added here) and
    where its result goes (``--json``, else ``recorded`` with ``--record``, else
    ``default_out``), checked with the run folders before any work."""
    from soccer_marl.files import check_output_file

    seed_options(parser, str(recorded.relative_to(recorded.parents[2])))
    args = parser.parse_args(argv)
    out = args.json or (recorded if args.record else default_out)
    check_output_file(out, (".json",))
    check_finished_runs(parser, args.run_dirs)
    return args, out


def unmet(seed: dict[str, Any]) -> list[str]:
    """The aims a seed's record misses (its ``aims``: group -> name -> checked aim), as
    ``group.aim (value)``."""
    return [f"{group}.{name} ({aim['value']})" for group, aims in seed["aims"].items()
            for name, aim in aims.items() if not aim["met"]]


def aims_line(seed: dict[str, Any]) -> str:
    """"every aim met", or the aims the seed misses."""
    missed = unmet(seed)
    return "every aim met" if not missed else f"aims NOT met: {', '.join(missed)}"


def choose_and_ship(result: dict[str, Any], key: Any, ship: bool, name: str,
                    directory: str | Path, out: str | Path) -> str:
    """The seeds' benchmark's end: the seed ``key`` ranks highest (its ``best_seed``), shipped
    as ``name`` into ``directory`` when ``ship``, and the result with the machine written to
    ``out`` atomically; returns the chosen run folder."""
    from soccer_marl.files import write_json_atomic

    chosen = max(result["seeds"], key=lambda d: key(result["seeds"][d]))
    result["best_seed"] = chosen
    if ship:
        result["shipped_from"] = chosen
        for path in ship_run(chosen, name, directory):
            print(f"shipped {chosen} as {path}")
    result["machine"] = machine_info()
    write_json_atomic(out, result)
    print(f"\nwrote {out}")
    return chosen


def check_finished_runs(parser: Any, run_dirs: Sequence[Path]) -> None:
    """End the command (``parser.error``) when a folder holds no finished training run."""
    missing = [str(d) for d in run_dirs if not (Path(d) / "run.yaml").is_file()
               or not (Path(d) / "policy.pt").is_file()]
    if missing:
        parser.error(f"no finished training run (run.yaml and policy.pt) in {missing}")


def check_aims(values: dict[str, Any],
               aims: dict[str, tuple[float | None, float | None]]) -> dict[str, dict[str, Any]]:
    """Each aim ``name: (low, high)`` (either bound None: open) with ``values[name]`` and
    whether it is met; a missing value never is."""
    out = {}
    for name, (low, high) in aims.items():
        value = values.get(name)
        met = value is not None and (low is None or value >= low) and (high is None
                                                                          or value <= high)
        out[name] = {"low": low, "high": high, "value": value, "met": met}
    return out


def ship_run(run_dir: str | Path, name: str, directory: str | Path) -> list[Path]:
    """Copy a finished training run's export and run card into ``directory`` as ``<name>.pt``
    and ``<name>.run.yaml``, each atomically: how a trained seed becomes a shipped policy."""
    from soccer_marl.files import atomic_path

    written = []
    for source, target_name in (("policy.pt", f"{name}.pt"), ("run.yaml", f"{name}.run.yaml")):
        target = Path(directory) / target_name
        with atomic_path(target) as tmp:
            shutil.copyfile(Path(run_dir) / source, tmp)
        written.append(target)
    return written


