"""Shared helpers of the benchmarks, the tournament runner and the command line: machine
description, atomic JSON results, output-path checks and progress bars (worker pools:
:mod:`soccer_marl.workers`)."""

from __future__ import annotations

import json
import os
import platform
import shutil
import sys
import tempfile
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


def write_json_atomic(path: str | Path, data: dict[str, Any]) -> None:
    """Write ``data`` as JSON to ``path`` through a temporary file and an atomic rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=2, sort_keys=False)
            f.write("\n")
        os.chmod(tmp, 0o644)  # mkstemp makes files private; results are for everyone
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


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
    from soccer_marl.training.checkpoints import atomic_path

    written = []
    for source, target_name in (("policy.pt", f"{name}.pt"), ("run.yaml", f"{name}.run.yaml")):
        target = Path(directory) / target_name
        with atomic_path(target) as tmp:
            shutil.copyfile(Path(run_dir) / source, tmp)
        written.append(target)
    return written


def _check_creatable_dir(directory: Path, what: Path) -> None:
    """``directory`` is a writable folder or can be made: its nearest existing ancestor is a
    writable folder. ValueError naming ``what`` otherwise."""
    existing = directory
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ValueError(f"cannot write {what}: {existing} is a file, not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ValueError(f"cannot write {what}: {existing} is not writable")
    try:  # permissions can pass where files cannot be made (/proc, read-only mounts)
        with tempfile.NamedTemporaryFile(dir=existing, prefix=".soccer-marl-probe-"):
            pass
    except OSError as exc:
        raise ValueError(f"cannot write {what}: {existing} takes no new files "
                         f"({exc.strerror or exc})") from None


def check_output_file(path: str | os.PathLike, suffixes: Sequence[str] = ()) -> Path:
    """``path`` as a Path where a file can be written (before any work is done): it must end in
    one of ``suffixes`` when given, must not be a directory, and its folder must exist or be
    creatable. ValueError naming the problem otherwise."""
    path = Path(path)
    if suffixes and path.suffix.lower() not in suffixes:
        raise ValueError(f"{str(path)!r} must end in {' or '.join(suffixes)}")
    if path.is_dir():
        raise ValueError(f"{path} is a directory, not a file")
    _check_creatable_dir(path.parent, path)
    return path


def check_output_dir(path: str | os.PathLike) -> Path:
    """``path`` as a Path of a folder that exists or can be made, and can be written to."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{path} is a file, not a directory")
    _check_creatable_dir(path, path)
    return path


# -- progress ---------------------------------------------------------------------------------
def progress_bar(total: int | None, description: str, unit: str = "it",
                 enabled: bool = True) -> Any:
    """A tqdm bar on stderr; shown only when ``enabled`` and stderr is a terminal."""
    from tqdm import tqdm

    return tqdm(total=total, desc=description, unit=unit, file=sys.stderr,
                disable=None if enabled else True, dynamic_ncols=True)
