"""Exports of a trained policy beside its checkpoint: TorchScript (``policy.pt``) and ONNX
(``policy.onnx``), each holding the policy's metadata (task, normalised actions) so that
:func:`policies.loading.load_policy` needs nothing else, both the actor's mean action with its
observation normaliser (rsl-rl's ``as_jit`` / ``as_onnx`` of the actor, or any torch module
from observations[N, d] to actions[N, 3]: :func:`export_network`). Written atomically."""

from __future__ import annotations

import json
import logging
import tempfile
import warnings
from pathlib import Path
from typing import Any

from policies.loading import METADATA_KEY, TORCHSCRIPT_METADATA
from policies.networks import ACTION_SIZE, MLP_MODEL, actor_std
from soccer_marl.files import atomic_path
from soccer_marl.tasks import ACTION_SIZES

TORCHSCRIPT = "policy.pt"
ONNX = "policy.onnx"


def export_torchscript(actor: Any, path: str | Path, metadata: dict[str, Any]) -> Path:
    """The actor (an rsl-rl ``MLPModel``) as TorchScript with ``metadata`` embedded (and its
    Gaussian's std, :func:`with_std`)."""

    _write_torchscript(actor.as_jit(), path, with_std(actor, metadata))
    return Path(path)


def with_std(actor: Any, metadata: dict[str, Any]) -> dict[str, Any]:
    """``metadata`` with ``action_std``: the actor's state-independent Gaussian std, when it has
    one, so that the mean-action export can also sample (``load_policy(deterministic=False)``,
    the ``sampled=FILE`` policy spec)."""
    std = actor_std(actor.state_dict(), MLP_MODEL,
                    ACTION_SIZES.get(metadata.get("task"), ACTION_SIZE))
    if std is None:
        return dict(metadata)
    return {**metadata, "action_std": [float(v) for v in std]}


def _write_torchscript(module: Any, path: str | Path, metadata: dict[str, Any]) -> None:
    import torch

    module = module.to("cpu").eval()
    with warnings.catch_warnings():  # torch 2.10+ deprecates TorchScript; loaders still read it
        warnings.simplefilter("ignore", DeprecationWarning)
        scripted = torch.jit.script(module)
        with atomic_path(path) as tmp:
            scripted.save(str(tmp), _extra_files={TORCHSCRIPT_METADATA: json.dumps(metadata)})


def export_onnx(actor: Any, path: str | Path, metadata: dict[str, Any]) -> Path:
    """The actor as one self-contained ONNX file with ``metadata`` as a metadata property."""
    module = actor.as_onnx().to("cpu").eval()
    _write_onnx(module, module.get_dummy_inputs(), module.input_names, module.output_names, path,
                with_std(actor, metadata))
    return Path(path)


def _write_onnx(module: Any, inputs: tuple[Any, ...], input_names: list[str],
                output_names: list[str], path: str | Path, metadata: dict[str, Any]) -> None:
    import onnx
    import torch

    with tempfile.TemporaryDirectory() as folder:
        raw = Path(folder) / "policy.onnx"
        onnx_log = logging.getLogger("torch.onnx")
        level = onnx_log.level
        onnx_log.setLevel(logging.ERROR)  # "torchvision is not installed. Skipping ..."
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                torch.onnx.export(module, inputs, str(raw), export_params=True,
                                  opset_version=18, input_names=input_names,
                                  output_names=output_names, verbose=False)
        finally:
            onnx_log.setLevel(level)
        model = onnx.load(str(raw))  # with any external data, saved below as one file
    entry = model.metadata_props.add()
    entry.key, entry.value = METADATA_KEY, json.dumps(metadata)
    with atomic_path(path) as tmp:
        onnx.save(model, str(tmp))


def export_all(actor: Any, folder: str | Path, metadata: dict[str, Any]) -> dict[str, str]:
    """Both exports into ``folder``: {format: file name}."""
    folder = Path(folder)
    export_torchscript(actor, folder / TORCHSCRIPT, metadata)
    export_onnx(actor, folder / ONNX, metadata)
    return {"torchscript": TORCHSCRIPT, "onnx": ONNX}


def export_network(module: Any, input_size: int, folder: str | Path,
                   metadata: dict[str, Any]) -> dict[str, str]:
    """Both exports of a plain torch ``module`` (observations[N, ``input_size``] to actions[N, 3],
    e.g. :func:`policies.networks.build_sb3_actor`'s) into ``folder``: {format: file name}. The
    ONNX model takes a batch of one, as rsl-rl's exports do."""
    import torch

    folder = Path(folder)
    module = module.to("cpu").eval()
    _write_torchscript(module, folder / TORCHSCRIPT, metadata)
    _write_onnx(module, (torch.zeros(1, input_size),), ["obs"], ["actions"], folder / ONNX,
                metadata)
    return {"torchscript": TORCHSCRIPT, "onnx": ONNX}
