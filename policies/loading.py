"""Learned policies from files: rsl-rl checkpoints, TorchScript and ONNX exports, and
Stable-Baselines3 models.

::

    from policies.loading import load_policy

    policy = load_policy("runs/racing/model_300.pt", task="racing")
    env = soccer_marl.parallel_env(task="racing", normalized_actions=policy.normalized)
    action = policy.act(obs["racer"])          # the network's mean action

The format is told from the file's content, not its name: a TorchScript archive (a zip with
``code/`` and ``constants.pkl``, from ``OnPolicyRunner.export_policy_to_jit``), a ``torch.save``
file (an rsl-rl checkpoint ``model_<it>.pt`` from ``OnPolicyRunner.save``: the actor is rebuilt
from ``actor_state_dict``, or ``model_state_dict`` of rsl-rl 1-3, with its observation
normaliser), an ONNX model (``export_policy_to_onnx``, run with ONNX Runtime), or a
Stable-Baselines3 model (``model.save``: a zip with ``data`` and ``policy.pth``; the
deterministic actor of PPO, A2C, TRPO, DDPG, TD3 or SAC with an ``MlpPolicy`` is rebuilt from
``policy.pth``, read with ``weights_only=True``, and the ``data`` entry is read as JSON only,
never unpickled; a ``soccer_marl.json`` entry, written by ``soccer-marl train --algo ...``,
adds the metadata and ``VecNormalize``'s observation normaliser).

Metadata says what the weights cannot: ``task``, ``normalized_actions`` (whether the network's
actions are fractions of the action limits; default True, this project's training convention),
for checkpoints the MLP's ``activation`` (rsl-rl does not store it; an SB3 model's is read from
its ``policy_kwargs``, else SB3's default), and ``action_base``: the policy spec a residual
learner's network corrects (:func:`policies.load_policy` then plays it as a
:class:`~policies.residual.Residual` on that base). It
is read from the file (a checkpoint's ``infos["soccer_marl"]``, an ONNX ``metadata_props`` entry
``soccer_marl``, a TorchScript extra file ``soccer_marl.json``, an SB3 zip's
``soccer_marl.json`` entry under ``soccer_marl``), else from ``policy_meta.json`` in the file's
folder or the folder above (:func:`write_metadata`); keyword arguments override both.

Everything is checked when the file is loaded, not in the first ``act()``: every tensor a
checkpoint's actor is rebuilt from must be a finite tensor of the right size (weights, biases,
the observation normaliser's mean and std, the Gaussian's std; an SB3 model's actor layers,
LayerNorms and normaliser likewise), TorchScript parameters and buffers and ONNX weights must be
finite, and the network is run once on a zero observation of
the task's size, which must give 3 finite actions. Checkpoints of rsl-rl-lib 5.x and 6.1 are
tested (and the 1-3 layout, ``model_state_dict``).

Errors: a missing file raises FileNotFoundError; a file that is not a policy, is broken, or whose
network does not fit the task (observation size, 3 actions) raises :class:`PolicyFileError` (a
ValueError) in one line naming the file, what was expected and what was found.
"""

from __future__ import annotations

import io
import json
import pickle
import re
import warnings
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from policies.networks import (
    ACTION_SIZE,
    ACTOR_CRITIC,
    MLP_MODEL,
    ActorLayout,
    Forward,
    NetworkPolicy,
    ObservationNormalizer,
    actor_std,
    build_actor,
    build_sb3_actor,
    check_tensor,
    linear_layers,
    onnx_forward,
    sb3_layout,
    torch_forward,
)

FORMATS = ("checkpoint", "torchscript", "onnx", "sb3")
METADATA_KEY = "soccer_marl"
METADATA_FILE = "policy_meta.json"
TORCHSCRIPT_METADATA = "soccer_marl.json"
#: The entry of an SB3 zip that ``soccer-marl train`` adds: JSON with the policy metadata
#: (under :data:`METADATA_KEY`), the observation normaliser and the trainer's state.
SB3_EXTRA = "soccer_marl.json"
#: The entries every Stable-Baselines3 ``model.save`` archive has.
SB3_ENTRIES = ("data", "policy.pth")
METADATA_FIELDS = ("task", "normalized_actions", "activation", "action_base", "action_std")
#: rsl-rl ``MLPModel``'s default activation, assumed (with a warning) when none is recorded.
DEFAULT_ACTIVATION = "elu"
EXPECTED = ("expected an rsl-rl checkpoint (OnPolicyRunner.save, model_<it>.pt), a TorchScript "
            "export (export_policy_to_jit), an ONNX export (export_policy_to_onnx) or a "
            "Stable-Baselines3 model (model.save, .zip)")
#: torch.nn activation classes (an SB3 model's ``policy_kwargs``) by rsl-rl's names for them.
TORCH_ACTIVATIONS = {"ELU": "elu", "SELU": "selu", "ReLU": "relu", "CELU": "crelu",
                     "LeakyReLU": "lrelu", "Tanh": "tanh", "Sigmoid": "sigmoid",
                     "Softplus": "softplus", "GELU": "gelu", "SiLU": "swish", "Mish": "mish",
                     "Identity": "identity"}


class PolicyFileError(ValueError):
    """A file that is not a policy, or whose network does not fit the task's spaces."""


class _Network(NamedTuple):
    forward: Forward
    input_size: int | None
    output_size: int
    fixed_batch: int | None = None
    std: np.ndarray | None = None
    on_reset: Any = None


def load_policy(path: str | Path, task: str | None = None, observation_space: Any = None,
                action_space: Any = None, deterministic: bool = True, *,
                normalized: bool | None = None, activation: str | None = None,
                seed: int | None = None, trusted: bool = False) -> NetworkPolicy:
    """The policy in ``path``, checked against ``task`` (``"racing"`` / ``"dribble"``) or the
    given spaces and run once on a trial observation. ``deterministic=False`` samples from a
    checkpoint's Gaussian (seeded by ``seed``); ``trusted=True`` lets a checkpoint unpickle
    arbitrary objects (its ``infos``). The network as it is: a residual learner's (its
    metadata names an ``action_base``) plays on its base through :func:`policies.load_policy`
    and ``make_policy``."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"policy file not found: {path}")
    if path.is_dir():
        raise PolicyFileError(f"{path} is a directory: {EXPECTED}")
    file_format = detect_format(path)
    overrides = {k: v for k, v in (("normalized_actions", normalized),
                                   ("activation", activation)) if v is not None}
    if file_format == "checkpoint":
        net, meta = _checkpoint(path, overrides, trusted)
    elif file_format == "torchscript":
        net, meta = _torchscript(path, overrides)
    elif file_format == "sb3":
        net, meta = _sb3(path, overrides)
    else:
        net, meta = _onnx(path, overrides)
    task, input_size, actions = _check_fit(path, file_format, net, task, observation_space,
                                           action_space, meta.get("task"))
    std = net.std
    if std is None and "action_std" in meta:  # an export of this project's trainer
        std = np.asarray(meta["action_std"], dtype=np.float32)
        if len(std) != actions:
            raise PolicyFileError(f"{path}: policy metadata 'action_std' has {len(std)} "
                                  f"values for {actions} actions")
    if not deterministic and std is None:
        raise ValueError(f"{path}: a {file_format} file holds only the mean action; sampling "
                         f"(deterministic=False) needs a state-independent Gaussian: an rsl-rl "
                         f"checkpoint, an export recording its action_std, or an SB3 PPO, A2C "
                         f"or TRPO model")
    return NetworkPolicy(net.forward, path=str(path), file_format=file_format,
                         input_size=input_size,
                         normalized=bool(meta.get("normalized_actions", True)), task=task,
                         metadata=meta, fixed_batch=net.fixed_batch,
                         std=None if deterministic else std, seed=seed, on_reset=net.on_reset,
                         action_size=actions)


def detect_format(path: str | Path) -> str:
    """``"checkpoint"``, ``"torchscript"``, ``"onnx"`` or ``"sb3"``, from the file's content."""
    path = Path(path)
    with path.open("rb") as f:
        head = f.read(2)
    if not head:
        raise PolicyFileError(f"{path} is empty: {EXPECTED}")
    if zipfile.is_zipfile(path):
        with zipfile.ZipFile(path) as archive:
            names = set(archive.namelist())
        inner = {name.split("/", 1)[-1] for name in names}
        if "constants.pkl" in inner or any(n.startswith("code/") for n in inner):
            return "torchscript"
        if "data.pkl" in inner:
            return "checkpoint"
        if names.issuperset(SB3_ENTRIES):
            return "sb3"
        raise PolicyFileError(f"{path} is a zip archive but not a torch file: {EXPECTED}")
    if head[:1] == b"\x80":  # a pickle: torch.save's legacy (non-zip) format
        return "checkpoint"
    if _parse_onnx(path.read_bytes()) is not None:
        return "onnx"
    raise PolicyFileError(f"{path} is not a policy file: {EXPECTED}")


def write_metadata(directory: str | Path, task: str | None = None,
                   normalized_actions: bool = True, activation: str | None = None,
                   action_base: str | None = None) -> Path:
    """Write ``policy_meta.json`` into ``directory`` (a training run's log folder), for every
    checkpoint and export in it or in a folder below."""
    meta = {"task": task, "normalized_actions": normalized_actions, "activation": activation,
            "action_base": action_base}
    path = Path(directory) / METADATA_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({k: v for k, v in meta.items() if v is not None}, indent=2) + "\n")
    return path


# -- metadata ----------------------------------------------------------------------------------
def _metadata(path: Path, embedded: Any, overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Embedded metadata over the folder's ``policy_meta.json``, keyword overrides over both."""
    meta: dict[str, Any] = {}
    for folder in (path.parent, path.parent.parent):
        sidecar = folder / METADATA_FILE
        if sidecar.is_file():
            try:
                meta = _checked_metadata(sidecar, json.loads(sidecar.read_text()))
            except json.JSONDecodeError as exc:
                raise PolicyFileError(f"{sidecar} is not valid JSON: {exc}") from exc
            break
    if isinstance(embedded, str | bytes):
        try:
            embedded = json.loads(embedded)
        except json.JSONDecodeError as exc:
            raise PolicyFileError(f"{path}: its {METADATA_KEY} metadata is not JSON: {exc}"
                                  ) from exc
    if embedded is not None:
        meta.update(_checked_metadata(path, embedded))
    meta.update(overrides)
    return meta


def _checked_metadata(source: Path, meta: Any) -> dict[str, Any]:
    if not isinstance(meta, Mapping):
        raise PolicyFileError(f"{source}: policy metadata must be a mapping, got {meta!r}")
    unknown = sorted(set(meta) - set(METADATA_FIELDS))
    if unknown:
        raise PolicyFileError(f"{source}: unknown policy metadata {unknown}; known fields are "
                              f"{list(METADATA_FIELDS)}")
    meta = {k: v for k, v in meta.items() if v is not None}
    for key, value in meta.items():
        if key == "action_std":
            _check_std(source, value)
            continue
        kind = bool if key == "normalized_actions" else str
        if not isinstance(value, kind):
            raise PolicyFileError(f"{source}: policy metadata {key!r} must be a "
                                  f"{kind.__name__}, got {value!r}")
    return meta


def _check_std(source: Path, value: Any) -> None:
    """``action_std`` metadata: one positive, finite number per action (3, or the game's 5;
    :func:`load_policy` checks the count against the task's)."""
    sizes = sorted(set(_action_sizes().values()))
    if (not isinstance(value, list) or len(value) not in sizes
            or not all(isinstance(v, int | float) and not isinstance(v, bool)
                       and np.isfinite(v) and v > 0 for v in value)):
        raise PolicyFileError(f"{source}: policy metadata 'action_std' must be a list of "
                              f"{' or '.join(map(str, sizes))} positive numbers (the "
                              f"Gaussian's std), got {value!r}")


def _action_sizes() -> dict[str, int]:
    from soccer_marl.tasks import ACTION_SIZES

    return ACTION_SIZES


def _action_names(size: int) -> str:
    return "(ux, uy, utheta, kick, direction)" if size == 5 else "(ux, uy, utheta)"


# -- formats -----------------------------------------------------------------------------------
def _torch_load(path: Path, trusted: bool) -> Any:
    import torch

    try:
        return torch.load(path, map_location="cpu", weights_only=not trusted)
    except pickle.UnpicklingError as exc:
        raise PolicyFileError(f"{path} holds Python objects beyond tensors and plain "
                              f"containers; load it with trusted=True only if you trust it "
                              f"({exc})") from exc
    except Exception as exc:  # corrupt archives and foreign pickles fail in many ways
        raise PolicyFileError(f"{path} cannot be read as a torch file ({exc}): {EXPECTED}"
                              ) from exc


def _checkpoint(path: Path, overrides: Mapping[str, Any], trusted: bool
                ) -> tuple[_Network, dict[str, Any]]:
    data = _torch_load(path, trusted)
    if not isinstance(data, Mapping):
        raise PolicyFileError(f"{path} holds a {type(data).__name__}, not a checkpoint dict: "
                              f"{EXPECTED}")
    if "actor_state_dict" in data:
        state, layout = data["actor_state_dict"], MLP_MODEL
    elif "model_state_dict" in data:
        state, layout = data["model_state_dict"], ACTOR_CRITIC
    elif f"{MLP_MODEL.mlp}0.weight" in data:  # a bare MLPModel state dict
        state, layout = data, MLP_MODEL
    else:
        raise PolicyFileError(f"{path} is a torch file without an actor: expected the key "
                              f"'actor_state_dict' (rsl-rl 4-5) or 'model_state_dict' (rsl-rl "
                              f"1-3), found keys {sorted(map(str, data))[:8]}")
    if not isinstance(state, Mapping):
        raise PolicyFileError(f"{path}: the actor's state dict is a {type(state).__name__}")
    try:
        layers = linear_layers(state, layout.mlp)
    except ValueError as exc:
        raise PolicyFileError(f"{path}: {exc}") from exc
    if not layers:
        raise PolicyFileError(f"{path}: the actor has no MLP layers '{layout.mlp}<i>.weight' "
                              f"(recurrent or convolutional actors: load their TorchScript or "
                              f"ONNX export)")
    infos = data.get("infos")
    meta = _metadata(path, infos.get(METADATA_KEY) if isinstance(infos, Mapping) else None,
                     overrides)
    if "activation" not in meta:
        warnings.warn(f"{path} records no activation; assuming {DEFAULT_ACTIVATION!r} "
                      f"(rsl-rl's default). Pass activation=... or write {METADATA_FILE}",
                      stacklevel=3)
    activation = str(meta.get("activation", DEFAULT_ACTIVATION))
    input_size, output_size = int(layers[0][0].shape[1]), int(layers[-1][0].shape[0])
    try:
        normalizer = _normalizer(data, state, layout.normalizer, input_size)
        std = actor_std(state, layout, output_size)
        actor = build_actor(layers, activation, normalizer)
    except ValueError as exc:  # a broken normaliser or std, an unknown activation name
        raise PolicyFileError(f"{path}: {exc}") from exc
    return _Network(torch_forward(actor), input_size, output_size, std=std), meta


def _normalizer(data: Mapping[str, Any], state: Mapping[str, Any], prefix: str, size: int
                ) -> tuple[Any, Any] | None:
    """The observation normaliser's (mean, std): inside the actor (rsl-rl 3-6), or in the
    checkpoint's ``obs_norm_state_dict`` (rsl-rl 2); ValueError unless both are finite tensors
    of ``size`` (the network's input size) values and the std is not negative."""
    legacy = data.get("obs_norm_state_dict")
    if f"{prefix}_mean" in state:
        where, source, keys = "", state, (f"{prefix}_mean", f"{prefix}_std")
    elif isinstance(legacy, Mapping) and "_mean" in legacy:
        where, source, keys = "obs_norm_state_dict ", legacy, ("_mean", "_std")
    else:
        return None
    mean, std = (check_tensor(f"the observation normaliser's {where}{key}", source.get(key),
                              size) for key in keys)
    if bool((std < 0).any()):
        raise ValueError(f"the observation normaliser's {where}{keys[1]} has negative values")
    return mean, std


def _torchscript(path: Path, overrides: Mapping[str, Any]) -> tuple[_Network, dict[str, Any]]:
    import torch

    extra = {TORCHSCRIPT_METADATA: ""}
    try:
        with warnings.catch_warnings():  # torch 2.10+ deprecates TorchScript; exports use it
            warnings.simplefilter("ignore", DeprecationWarning)
            module = torch.jit.load(str(path), map_location="cpu", _extra_files=extra)
    except Exception as exc:
        raise PolicyFileError(f"{path} cannot be loaded as TorchScript ({exc}): {EXPECTED}"
                              ) from exc
    module.eval()
    for name, tensor in (*module.named_parameters(), *module.named_buffers()):
        try:
            check_tensor(name, tensor)
        except ValueError as exc:
            raise PolicyFileError(f"{path}: {exc}") from exc
    meta = _metadata(path, extra[TORCHSCRIPT_METADATA] or None, overrides)
    size = next((b.shape[-1] for name, b in module.named_buffers()
                 if name.endswith("obs_normalizer._mean")), None)
    if size is None:
        size = next((p.shape[1] for _, p in module.named_parameters() if p.ndim == 2), None)
    on_reset = getattr(module, "reset", None)
    return _Network(torch_forward(module), None if size is None else int(size), -1,
                    on_reset=on_reset if callable(on_reset) else None), meta


def _sb3(path: Path, overrides: Mapping[str, Any]) -> tuple[_Network, dict[str, Any]]:
    """A Stable-Baselines3 zip: the deterministic actor from ``policy.pth``, the activation from
    the metadata, else ``data``'s ``policy_kwargs`` (JSON, never unpickled), else SB3's
    default; the observation normaliser from the ``soccer_marl.json`` entry, if any."""
    import torch

    try:
        with zipfile.ZipFile(path) as archive:
            data = _zip_json(path, archive, "data")
            extra = (_zip_json(path, archive, SB3_EXTRA) if SB3_EXTRA in archive.namelist()
                     else {})
            with archive.open("policy.pth") as entry:
                state = torch.load(io.BytesIO(entry.read()), map_location="cpu",
                                   weights_only=True)
    except PolicyFileError:
        raise
    except Exception as exc:  # a broken zip or torch file fails in many ways
        raise PolicyFileError(f"{path}: the Stable-Baselines3 model's policy.pth cannot be read "
                              f"({_first_line(exc)})") from exc
    if not isinstance(state, Mapping):
        raise PolicyFileError(f"{path}: the Stable-Baselines3 model's policy.pth holds a "
                              f"{type(state).__name__}, not a state dict")
    layout = sb3_layout(state)
    if layout is None:
        raise PolicyFileError(f"{path} is a Stable-Baselines3 model without a supported actor "
                              f"(an MlpPolicy of PPO, A2C, TRPO, DDPG, TD3 or SAC): found keys "
                              f"{sorted(map(str, state))[:8]}")
    meta = _metadata(path, extra.get(METADATA_KEY), overrides)
    activation = meta.get("activation") or _sb3_activation(path, data) or \
        layout.default_activation
    try:
        spec = extra.get("observation_normalizer")
        normalizer = None if spec is None else ObservationNormalizer(
            np.asarray(spec["mean"], dtype=np.float64), np.asarray(spec["var"], dtype=np.float64),
            float(spec["epsilon"]), float(spec["clip"]))
        actor, input_size, output_size = build_sb3_actor(state, layout, activation, normalizer)
        log_std = state.get(layout.log_std) if layout.log_std else None
        std = (actor_std(state, ActorLayout(layout.trunk, "", (), (str(layout.log_std),)),
                         output_size)
               if log_std is not None and getattr(log_std, "ndim", 0) == 1 else None)
    except (KeyError, TypeError) as exc:
        raise PolicyFileError(f"{path}: its {SB3_EXTRA} observation_normalizer is malformed "
                              f"({exc!r})") from exc
    except ValueError as exc:
        raise PolicyFileError(f"{path}: {exc}") from exc
    return _Network(torch_forward(actor), input_size, output_size, std=std), meta


def _zip_json(path: Path, archive: zipfile.ZipFile, name: str) -> dict[str, Any]:
    """The JSON mapping in entry ``name``; PolicyFileError when it is not one."""
    try:
        value = json.loads(archive.read(name).decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PolicyFileError(f"{path}: its {name} entry is not JSON ({exc})") from exc
    if not isinstance(value, dict):
        raise PolicyFileError(f"{path}: its {name} entry is not a JSON mapping")
    return value


def _sb3_activation(path: Path, data: Mapping[str, Any]) -> str | None:
    """The activation an SB3 model's ``policy_kwargs`` name (``"<class '...Tanh'>"``), if any."""
    kwargs = data.get("policy_kwargs")
    text = kwargs.get("activation_fn") if isinstance(kwargs, Mapping) else None
    if not isinstance(text, str):
        return None
    match = re.search(r"(\w+)'>$", text)
    if match is None or match.group(1) not in TORCH_ACTIVATIONS:
        raise PolicyFileError(f"{path}: its activation {text} is not one of "
                              f"{sorted(TORCH_ACTIVATIONS)}; pass activation=...")
    return TORCH_ACTIVATIONS[match.group(1)]


def _parse_onnx(data: bytes) -> Any:
    """The ONNX model in ``data``, or None when it is not one."""
    import onnx
    from google.protobuf.message import DecodeError

    try:
        model = onnx.load_model_from_string(data)
    except (DecodeError, ValueError, RuntimeError):
        return None
    return model if model.ir_version > 0 and len(model.graph.node) > 0 else None


def _onnx(path: Path, overrides: Mapping[str, Any]) -> tuple[_Network, dict[str, Any]]:
    from onnx.helper import tensor_dtype_to_np_dtype

    data = path.read_bytes()
    model = _parse_onnx(data)
    props = {p.key: p.value for p in model.metadata_props}
    meta = _metadata(path, props.get(METADATA_KEY), overrides)
    initializers = {i.name for i in model.graph.initializer}
    inputs = [i for i in model.graph.input if i.name not in initializers]
    if len(inputs) != 1 or not model.graph.output:
        raise PolicyFileError(f"{path}: expected an ONNX policy with one input (observations) "
                              f"and an output (actions), found inputs "
                              f"{[i.name for i in inputs]} (recurrent exports are not "
                              f"supported)")
    dims_in, dims_out = (_dims(v) for v in (inputs[0], model.graph.output[0]))
    if len(dims_in) != 2 or len(dims_out) != 2:
        raise PolicyFileError(f"{path}: expected observations[N, d] -> actions[N, 3], found "
                              f"shapes {dims_in} -> {dims_out}")
    if dims_in[0] not in (None, 1):
        raise PolicyFileError(f"{path}: the ONNX model takes a fixed batch of {dims_in[0]} "
                              f"observations; export it with a batch of 1 or a dynamic batch")
    dtype = tensor_dtype_to_np_dtype(inputs[0].type.tensor_type.elem_type)
    try:
        forward = onnx_forward(str(path), inputs[0].name, model.graph.output[0].name, dtype)
    except ImportError:
        raise
    except Exception as exc:  # e.g. its external weights file is missing
        raise PolicyFileError(f"{path}: ONNX Runtime cannot load it ({_first_line(exc)})"
                              ) from exc
    _check_onnx_weights(path)
    out = dims_out[1] if dims_out[1] is not None else -1
    return _Network(forward, dims_in[1], out, fixed_batch=dims_in[0]), meta


def _check_onnx_weights(path: Path) -> None:
    """Raise PolicyFileError when a floating-point weight (initializer) of the ONNX model in
    ``path``, its external data file included, is NaN or infinite."""
    import onnx
    from onnx import numpy_helper

    for initializer in onnx.load(str(path)).graph.initializer:  # with the external data
        values = numpy_helper.to_array(initializer)
        if np.issubdtype(values.dtype, np.inexact) and not np.isfinite(values).all():
            raise PolicyFileError(f"{path}: the ONNX weight {initializer.name!r} holds NaN or "
                                  f"infinite values")


def _dims(value: Any) -> list[int | None]:
    return [d.dim_value if d.HasField("dim_value") else None
            for d in value.type.tensor_type.shape.dim]


# -- fitting the task --------------------------------------------------------------------------
def _check_fit(path: Path, file_format: str, net: _Network, task: str | None,
               observation_space: Any, action_space: Any, meta_task: str | None
               ) -> tuple[str | None, int, int]:
    """Check the network against the task's spaces (raising PolicyFileError) and run it once
    on a trial observation. Returns the task, the observation size and the action size."""
    from soccer_marl.tasks import POLICY_LAYOUTS as LAYOUTS

    if task is not None and meta_task is not None and task != meta_task:
        raise PolicyFileError(f"{path} is a {meta_task} policy (its metadata), not {task}")
    task = task or meta_task
    if task is not None and task not in LAYOUTS:
        raise ValueError(f"unknown task {task!r}; choose one of {sorted(LAYOUTS)}")
    expected, what = None, ""
    if observation_space is not None:
        if len(observation_space.shape) != 1:
            raise ValueError(f"policies take flat observations; the observation space has "
                             f"shape {observation_space.shape}")
        expected, what = int(observation_space.shape[0]), "the observation space's"
    elif task is not None:
        expected, what = LAYOUTS[task].size, f"the {task} task's"
    actions = _action_sizes()[task] if task is not None else ACTION_SIZE
    if action_space is not None:
        if task is None and tuple(action_space.shape) in {(n,) for n in
                                                          _action_sizes().values()}:
            actions = int(action_space.shape[0])
        if tuple(action_space.shape) != (actions,):
            raise ValueError(f"policies output {actions} actions {_action_names(actions)}; "
                             f"the action space has shape {action_space.shape}")
    size = net.input_size if net.input_size is not None else expected
    if size is None:
        raise PolicyFileError(f"{path}: cannot tell the observation size this {file_format} "
                              f"network takes; pass task=... or observation_space=...")
    if expected is not None and size != expected:
        raise PolicyFileError(f"{path} does not fit: its network takes observations of size "
                              f"{size}, expected {expected} ({what} observation)")
    output = _trial(path, net, size, f"{what} observation size" if what
                    else "the input size of its weights")
    if output != actions:
        hint = (" (a distribution with state-dependent parameters: export the policy to "
                "TorchScript or ONNX, which output its mean)"
                if output == 2 * actions and file_format == "checkpoint" else "")
        raise PolicyFileError(f"{path} does not fit: its network outputs {output} values, "
                              f"expected {actions} {_action_names(actions)}{hint}")
    return task, size, actions


def _trial(path: Path, net: _Network, size: int, what: str) -> int:
    """Run the network once on a zero observation[1, ``size``] and return its output size;
    PolicyFileError when it does not run or its output is not one finite row."""
    try:
        out = np.asarray(net.forward(np.zeros((1, size), dtype=np.float32)))
    except Exception as exc:  # torch and ONNX Runtime fail in many ways
        raise PolicyFileError(f"{path}: the network does not run on observations[1, {size}] "
                              f"({what}): {_first_line(exc)}") from exc
    finally:
        if net.on_reset is not None:
            net.on_reset()
    if out.ndim != 2 or out.shape[0] != 1:
        raise PolicyFileError(f"{path}: expected actions[1, n] for one observation, "
                              f"got shape {out.shape}")
    if not np.isfinite(out).all():
        raise PolicyFileError(f"{path}: the network's actions for a zero observation are not "
                              f"finite ({out[0].tolist()}): NaN or infinite weights?")
    if 0 <= net.output_size != out.shape[1]:
        raise PolicyFileError(f"{path}: the network declares {net.output_size} outputs but "
                              f"returns {out.shape[1]}")
    return int(out.shape[1])


def _first_line(exc: BaseException, limit: int = 300) -> str:
    """An exception's message as one line of at most ``limit`` characters."""
    lines = str(exc).strip().splitlines()
    text = lines[0] if lines else type(exc).__name__
    return text if len(text) <= limit else text[:limit - 3] + "..."
