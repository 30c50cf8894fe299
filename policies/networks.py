"""Policies backed by a network: one class behind every file format, and its back ends.

:class:`NetworkPolicy` wraps a function from a float32 batch ``[N, d]`` to actions ``[N, 3]``
(a torch module, an ONNX Runtime session); ``act`` and ``act_batch`` check the observation's size
and run the network once per call. The back ends here only build such functions; finding and
checking the files is :mod:`policies.loading`'s work.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from policies.base import Policy

#: The walking request every policy returns: (ux, uy, utheta).
ACTION_SIZE = 3  # a walking request; the game's actions have 5 (soccer_marl.tasks.ACTION_SIZES)
#: ``rsl_rl.modules.EmpiricalNormalization``'s default eps (not stored in its state dict).
NORMALIZER_EPS = 1e-2

Forward = Callable[[np.ndarray], np.ndarray]


class NetworkPolicy(Policy):
    """A learned policy: a network's action for each observation.

    Deterministic by default (the network's output, for rsl-rl the Gaussian's mean); with
    ``std`` set it samples ``mean + std * N(0, 1)`` from its own generator seeded by ``seed``.
    ``fixed_batch`` = 1 means the network takes one observation at a time (ONNX exports traced
    with a batch of one): ``act_batch`` then runs it row by row. Normalized actions are clipped
    into ``[-1, 1]`` (a Gaussian policy's mean is unbounded); actions in m/s and rad/s are
    returned as the network gives them, for the environment's skill to clip into its own
    ``action_limits`` (``soccer_marl.skills.WalkSkill``).
    """

    def __init__(self, forward: Forward, *, path: str, file_format: str, input_size: int,
                 normalized: bool, task: str | None = None,
                 metadata: Mapping[str, Any] | None = None, fixed_batch: int | None = None,
                 std: np.ndarray | None = None, seed: int | None = None,
                 on_reset: Callable[[], None] | None = None,
                 action_size: int = ACTION_SIZE) -> None:
        self._forward = forward
        #: the values of its action: 3, a walking request; 5 in the game, a kick beside it
        self.action_size = int(action_size)
        self.path = path
        self.format = file_format
        self.input_size = int(input_size)
        self.normalized = bool(normalized)
        self.task = task
        self.metadata = dict(metadata or {})
        self.fixed_batch = fixed_batch
        self.std = None if std is None else np.asarray(std, dtype=np.float32)
        self.rng = np.random.default_rng(seed)
        self._on_reset = on_reset

    @property
    def deterministic(self) -> bool:
        """Whether ``act`` returns the network's output as it is (no sampling)."""
        return self.std is None

    def reset(self) -> None:
        """Clear a recurrent export's hidden state (a no-op for feed-forward networks)."""
        if self._on_reset is not None:
            self._on_reset()

    def act(self, observation: np.ndarray) -> np.ndarray:
        obs = np.asarray(observation, dtype=np.float32)
        if obs.shape != (self.input_size,):
            raise ValueError(f"policy {self.path} expects an observation of shape "
                             f"({self.input_size},), got shape {obs.shape}")
        return self._run(obs[None, :])[0]

    def act_batch(self, observations: np.ndarray) -> np.ndarray:
        obs = np.asarray(observations, dtype=np.float32)
        if obs.ndim != 2 or obs.shape[1] != self.input_size:
            raise ValueError(f"policy {self.path} expects observations[N, {self.input_size}], "
                             f"got shape {obs.shape}")
        if len(obs) == 0:
            return np.zeros((0, self.action_size), dtype=np.float32)
        if self.fixed_batch == 1 and len(obs) > 1:
            return np.concatenate([self._run(row[None, :]) for row in obs])
        return self._run(obs)

    def _run(self, obs: np.ndarray) -> np.ndarray:
        actions = np.asarray(self._forward(np.ascontiguousarray(obs)), dtype=np.float32)
        actions = actions.reshape(len(obs), self.action_size)
        if self.std is not None:
            actions = actions + self.std * self.rng.standard_normal(actions.shape,
                                                                    dtype=np.float32)
        return np.clip(actions, -1.0, 1.0) if self.normalized else actions

    def __repr__(self) -> str:
        return (f"NetworkPolicy({self.path!r}, format={self.format!r}, "
                f"input_size={self.input_size}, normalized={self.normalized})")


# -- torch back ends ---------------------------------------------------------------------------
def torch_forward(module: Any) -> Forward:
    """A :data:`Forward` running a torch module (or TorchScript module) on CPU, no gradients."""
    import torch

    def forward(obs: np.ndarray) -> np.ndarray:
        with torch.inference_mode():
            return module(torch.from_numpy(obs)).numpy()

    return forward


@dataclass(frozen=True)
class ActorLayout:
    """Where an rsl-rl actor's tensors sit in a state dict: the MLP's linear layers (key
    prefix), the observation normaliser (prefix) and the Gaussian's state-independent std."""

    mlp: str
    normalizer: str
    std_keys: tuple[str, ...]
    log_std_keys: tuple[str, ...]


#: rsl-rl 4.x/5.x ``MLPModel`` (checkpoint key ``actor_state_dict``).
MLP_MODEL = ActorLayout("mlp.", "obs_normalizer.", ("distribution.std_param",),
                        ("distribution.log_std_param",))
#: rsl-rl 1.x-3.x ``ActorCritic`` (checkpoint key ``model_state_dict``).
ACTOR_CRITIC = ActorLayout("actor.", "actor_obs_normalizer.", ("std",), ("log_std",))


def check_tensor(name: str, value: Any, size: int | None = None) -> Any:
    """``value`` if it is a torch tensor with finite values (and ``size`` elements, when given);
    else ValueError naming ``name`` and what is wrong."""
    import torch

    if not isinstance(value, torch.Tensor):
        raise ValueError(f"{name} is a {type(value).__name__}, not a tensor")
    if size is not None and value.numel() != size:
        raise ValueError(f"{name} has {value.numel()} values (shape {tuple(value.shape)}), "
                         f"expected {size}")
    if (value.is_floating_point() or value.is_complex()) and not bool(
            torch.isfinite(value).all()):
        raise ValueError(f"{name} holds NaN or infinite values")
    return value


def linear_layers(state: Mapping[str, Any], prefix: str) -> list[tuple[Any, Any]]:
    """The (weight, bias) pairs of the linear layers ``<prefix><index>.weight`` in index order,
    each checked by :func:`check_tensor`; raises ValueError when one is not a finite tensor, a
    bias does not fit its weight or the layers do not chain into one network."""
    pattern = re.compile(re.escape(prefix) + r"(\d+)\.weight")
    found = sorted((int(m.group(1)), key) for key in state
                   if (m := pattern.fullmatch(key)) is not None
                   and check_tensor(key, state[key]).ndim == 2)
    layers = []
    for _, key in found:
        bias_key = key[:-len("weight")] + "bias"
        if bias_key not in state:
            raise ValueError(f"layer {key} has no bias {bias_key}")
        weight = state[key]
        bias = check_tensor(bias_key, state[bias_key], int(weight.shape[0]))
        if bias.ndim != 1:
            raise ValueError(f"{bias_key} has shape {tuple(bias.shape)}, expected "
                             f"({weight.shape[0]},)")
        layers.append((weight, bias))
    for (w0, _), (w1, _) in zip(layers, layers[1:], strict=False):
        if w0.shape[0] != w1.shape[1]:
            raise ValueError(f"the layers under {prefix!r} do not chain: an output of "
                             f"{w0.shape[0]} feeds an input of {w1.shape[1]}")
    return layers


def build_actor(layers: list[tuple[Any, Any]], activation: str,
                normalizer: tuple[Any, Any] | None) -> Any:
    """A torch module: ``(x - mean) / (std + eps)`` (when ``normalizer`` = (mean, std) is
    given), then the linear ``layers`` with ``activation`` between them (rsl-rl's names)."""
    import torch
    from rsl_rl.utils import resolve_nn_activation

    modules: list[torch.nn.Module] = []
    for i, (weight, bias) in enumerate(layers):
        modules.append(_filled(torch.nn.Linear(weight.shape[1], weight.shape[0]), weight, bias))
        if i < len(layers) - 1:
            modules.append(resolve_nn_activation(activation))
    mlp = torch.nn.Sequential(*modules).eval()
    if normalizer is None:
        return mlp
    mean, std = (torch.as_tensor(t, dtype=torch.float32).reshape(1, -1) for t in normalizer)

    def actor(x: torch.Tensor) -> torch.Tensor:
        return mlp((x - mean) / (std + NORMALIZER_EPS))

    return actor


def _filled(module: Any, weight: Any, bias: Any) -> Any:
    """``module`` (a linear layer or a LayerNorm) with ``weight`` and ``bias`` copied in."""
    import torch

    with torch.no_grad():
        module.weight.copy_(torch.as_tensor(weight))
        module.bias.copy_(torch.as_tensor(bias))
    return module


def actor_std(state: Mapping[str, Any], layout: ActorLayout, size: int
              ) -> np.ndarray | None:
    """The Gaussian's state-independent standard deviation, if the state dict has one; raises
    ValueError unless it is a tensor of ``size`` (the action count) positive, finite values."""
    for key in (*layout.std_keys, *layout.log_std_keys):
        if key in state:
            values = check_tensor(key, state[key], size).detach().double().numpy().reshape(-1)
            std = np.exp(values) if key in layout.log_std_keys else values
            if not (np.isfinite(std).all() and (std > 0).all()):
                raise ValueError(f"{key} gives a standard deviation {std.tolist()}: expected "
                                 f"positive, finite values")
            return std.astype(np.float32)
    return None


# -- Stable-Baselines3 actors ------------------------------------------------------------------
@dataclass(frozen=True)
class Sb3Layout:
    """Where a Stable-Baselines3 policy's deterministic actor sits in its state dict
    (``policy.pth``): the hidden layers (a ``Sequential`` under ``trunk``: linear layers, each
    with an optional LayerNorm, then the activation), the output layer (``head``; None: the
    trunk's last linear layer), whether the output is squashed by tanh, SB3's default activation
    and the state-independent log-std (None: none)."""

    algorithms: str
    trunk: str
    head: str | None
    squash: bool
    default_activation: str
    log_std: str | None


#: ``ActorCriticPolicy`` (PPO, A2C, TRPO): the Gaussian's mean from ``action_net``.
SB3_ON_POLICY = Sb3Layout("PPO, A2C, TRPO", "mlp_extractor.policy_net.", "action_net.", False,
                          "tanh", "log_std")
#: ``TD3Policy`` (TD3, DDPG): the actor ``mu``, tanh-squashed.
SB3_TD3 = Sb3Layout("TD3, DDPG", "actor.mu.", None, True, "relu", None)
#: ``SACPolicy``: ``latent_pi`` then ``mu``, the tanh-squashed mean.
SB3_SAC = Sb3Layout("SAC", "actor.latent_pi.", "actor.mu.", True, "relu", None)
SB3_LAYOUTS = (SB3_ON_POLICY, SB3_TD3, SB3_SAC)


@dataclass(frozen=True)
class ObservationNormalizer:
    """``VecNormalize``'s observation normaliser: ``clip((x - mean) / sqrt(var + epsilon),
    -clip, clip)``."""

    mean: np.ndarray
    var: np.ndarray
    epsilon: float
    clip: float

    def check(self, size: int) -> None:
        """ValueError unless it holds ``size`` finite means and non-negative variances and a
        positive epsilon and clip."""
        for name in ("mean", "var"):
            values = getattr(self, name)
            if values.shape != (size,):
                raise ValueError(f"the observation normaliser's {name} has shape "
                                 f"{values.shape}, expected ({size},)")
            if not np.isfinite(values).all():
                raise ValueError(f"the observation normaliser's {name} holds NaN or infinite "
                                 f"values")
        if (self.var < 0).any() or not self.epsilon > 0 or not self.clip > 0:
            raise ValueError("the observation normaliser needs non-negative variances and a "
                             "positive epsilon and clip")


def sb3_layout(state: Mapping[str, Any]) -> Sb3Layout | None:
    """The SB3 actor layout ``state`` (a policy's state dict) holds, if any."""
    for layout in SB3_LAYOUTS:
        if (f"{layout.head}weight" if layout.head else f"{layout.trunk}0.weight") in state:
            return layout
    return None


def _linear(state: Mapping[str, Any], prefix: str, inputs: int | None) -> tuple[Any, Any]:
    """The checked (weight, bias) of the linear layer ``prefix``; ``inputs``: its input size."""
    weight = check_tensor(f"{prefix}weight", state.get(f"{prefix}weight"))
    if weight.ndim != 2:
        raise ValueError(f"{prefix}weight has shape {tuple(weight.shape)}, expected 2 dimensions")
    bias = check_tensor(f"{prefix}bias", state.get(f"{prefix}bias"), int(weight.shape[0]))
    if inputs is not None and weight.shape[1] != inputs:
        raise ValueError(f"the layers do not chain: an output of {inputs} feeds {prefix}weight, "
                         f"which takes {weight.shape[1]}")
    return weight, bias


def build_sb3_actor(state: Mapping[str, Any], layout: Sb3Layout, activation: str,
                    normalizer: ObservationNormalizer | None = None) -> tuple[Any, int, int]:
    """SB3's deterministic actor as one ``torch.nn.Sequential`` (scriptable, exportable):
    the observation normaliser (as a diagonal linear layer and a clip), the hidden layers, the
    output layer and, for squashed policies, tanh. Returns (module, input size, output size);
    ValueError when a tensor is missing, not finite or does not fit."""
    import torch
    from rsl_rl.utils import resolve_nn_activation

    pattern = re.compile(re.escape(layout.trunk) + r"(\d+)\.weight")
    indices = sorted(int(m.group(1)) for key in state if (m := pattern.fullmatch(key)))
    blocks: list[list[Any]] = []  # [weight, bias, LayerNorm (weight, bias) or None]
    for index in indices:
        prefix = f"{layout.trunk}{index}."
        tensor = check_tensor(f"{prefix}weight", state[f"{prefix}weight"])
        if tensor.ndim == 2:
            blocks.append([*_linear(state, prefix, blocks[-1][0].shape[0] if blocks else None),
                           None])
        elif tensor.ndim == 1 and blocks and blocks[-1][2] is None:
            size = int(blocks[-1][0].shape[0])
            blocks[-1][2] = (check_tensor(f"{prefix}weight", tensor, size),
                             check_tensor(f"{prefix}bias", state.get(f"{prefix}bias"), size))
        else:
            raise ValueError(f"{prefix}weight (shape {tuple(tensor.shape)}) is neither a linear "
                             f"layer nor the LayerNorm of one")
    if layout.head is not None:
        blocks.append([*_linear(state, layout.head, blocks[-1][0].shape[0] if blocks else None),
                       None])
    if not blocks:
        raise ValueError(f"no actor layers under {layout.trunk!r}")
    inputs, outputs = int(blocks[0][0].shape[1]), int(blocks[-1][0].shape[0])
    modules: list[torch.nn.Module] = []
    if normalizer is not None:
        normalizer.check(inputs)
        scale = 1.0 / np.sqrt(normalizer.var.astype(np.float64) + normalizer.epsilon)
        modules += [_filled(torch.nn.Linear(inputs, inputs), np.diag(scale),
                            -normalizer.mean * scale),
                    torch.nn.Hardtanh(-normalizer.clip, normalizer.clip)]
    for i, (weight, bias, norm) in enumerate(blocks):
        modules.append(_filled(torch.nn.Linear(weight.shape[1], weight.shape[0]), weight, bias))
        if i < len(blocks) - 1:
            if norm is not None:
                modules.append(_filled(torch.nn.LayerNorm(int(weight.shape[0])), *norm))
            modules.append(resolve_nn_activation(activation))
    if layout.squash:
        modules.append(torch.nn.Tanh())
    return torch.nn.Sequential(*modules).eval(), inputs, outputs


# -- ONNX back end -----------------------------------------------------------------------------
def onnx_forward(path: str, input_name: str, output_name: str, dtype: np.dtype) -> Forward:
    """A :data:`Forward` running the ONNX model in ``path`` with ONNX Runtime on the CPU (from
    the path, so that weights in an external ``<name>.data`` file beside it are found)."""
    try:
        import onnxruntime
    except ImportError as exc:  # a dependency of soccer-marl; say what to install if missing
        raise ImportError("running ONNX policies needs onnxruntime: pip install onnxruntime"
                          ) from exc
    options = onnxruntime.SessionOptions()
    options.intra_op_num_threads = 1  # tiny networks: threads cost more than they save
    options.log_severity_level = 4  # fatal only: errors reach the caller as exceptions
    session = onnxruntime.InferenceSession(path, options, providers=["CPUExecutionProvider"])

    def forward(obs: np.ndarray) -> np.ndarray:
        return session.run([output_name], {input_name: obs.astype(dtype, copy=False)})[0]

    return forward
