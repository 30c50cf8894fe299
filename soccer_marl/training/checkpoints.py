"""Checkpoints of a training run: written atomically, found, read with one-line errors.

A PPO checkpoint is rsl-rl's ``model_<iteration>.pt`` (``OnPolicyRunner.save``: the actor and
the critic with their observation normalisers, the optimiser, the iteration) whose ``infos``
hold the policy's metadata (``infos["soccer_marl"]``, read by
:func:`policies.loading.load_policy`) and the trainer's state (``infos["training"]``: steps,
wall-clock, curriculum, random state). The Stable-Baselines3 learners write
``model_<iteration>.zip`` instead (:mod:`soccer_marl.training.sb3`). Every file goes through a
temporary file in the same folder and ``os.replace``, so a run killed at any moment (``kill -9``
included) leaves either the previous file or the new one.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from soccer_marl.files import atomic_path

CHECKPOINT = re.compile(r"^model_(\d+)(\.pt|\.zip)$")
#: The checkpoint files' suffixes: rsl-rl's torch files, Stable-Baselines3's zip archives.
SUFFIXES = (".pt", ".zip")


def save_checkpoint(path: str | Path, data: dict[str, Any]) -> None:
    """``torch.save(data)`` to ``path`` atomically."""
    import torch

    with atomic_path(path) as tmp:
        torch.save(data, tmp)


def checkpoint_path(run_dir: str | Path, iteration: int, suffix: str = ".pt") -> Path:
    """Where iteration ``iteration``'s checkpoint goes."""
    return Path(run_dir) / f"model_{iteration}{suffix}"


def checkpoints(run_dir: str | Path, suffix: str = ".pt") -> dict[int, Path]:
    """The run's checkpoints (``model_<iteration><suffix>``) by iteration."""
    found = {}
    for path in Path(run_dir).glob(f"model_*{suffix}"):
        match = CHECKPOINT.match(path.name)
        if match and match.group(2) == suffix:
            found[int(match.group(1))] = path
    return dict(sorted(found.items()))


def latest_checkpoint(run_dir: str | Path, suffix: str = ".pt") -> Path:
    """The checkpoint of the highest iteration; ValueError when there is none."""
    found = checkpoints(run_dir, suffix)
    if not found:
        raise ValueError(f"{run_dir} holds no checkpoint (model_<iteration>{suffix}) to resume "
                         f"from")
    return found[max(found)]


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """The checkpoint's contents, checked to be a trainer's: ValueError in one line if not."""
    import torch

    path = Path(path)
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # corrupt archives fail in many ways
        raise ValueError(f"checkpoint {path} cannot be read: {' '.join(str(exc).split())[:200]}"
                         ) from None
    missing = [k for k in ("actor_state_dict", "critic_state_dict", "optimizer_state_dict",
                           "iter") if not isinstance(data, dict) or k not in data]
    infos = data.get("infos") if isinstance(data, dict) else None
    if not missing and not (isinstance(infos, dict) and isinstance(infos.get("training"), dict)):
        missing = ["infos.training"]
    if missing:
        raise ValueError(f"checkpoint {path} is not a soccer-marl training checkpoint: it lacks "
                         f"{', '.join(missing)}")
    return data
