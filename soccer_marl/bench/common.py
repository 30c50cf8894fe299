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


