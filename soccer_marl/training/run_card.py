"""The run card ``run.yaml``: what ran (config, seed, commit, command), how long, how fast, and
how it ended (the final figures), written atomically at the end of a run."""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any

import yaml

from soccer_marl.files import write_text_atomic

RUN_CARD = "run.yaml"
REPO = Path(__file__).resolve().parent.parent.parent


def git_state(repo: str | Path = REPO) -> dict[str, Any]:
    """The checkout's commit and whether it has uncommitted changes (None outside git)."""
    def git(*args: str) -> str | None:
        try:
            done = subprocess.run(["git", *args], cwd=repo, capture_output=True, text=True,
                                  timeout=20)
        except (OSError, subprocess.SubprocessError):
            return None
        return done.stdout.strip() if done.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    status = git("status", "--porcelain", "--untracked-files=no") if commit else None
    return {"commit": commit, "dirty": None if status is None else bool(status)}


#: The learning stack a run card records the versions of.
STACK = ("rsl-rl-lib", "torch", "mujoco", "numpy")


def versions(packages: tuple[str, ...] = STACK) -> dict[str, str]:
    """The versions of the learning stack (``packages``)."""
    import importlib.metadata as metadata

    out = {}
    for name in packages:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "missing"
    return out


def write_yaml(path: str | Path, data: dict[str, Any]) -> Path:
    """``data`` as YAML at ``path``, atomically (keys in the given order)."""
    write_text_atomic(path, yaml.safe_dump(data, sort_keys=False, default_flow_style=None))
    return Path(path)
