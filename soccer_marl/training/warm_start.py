"""A PPO learner started from a trained policy instead of fresh weights (``init_policy``).

The actor takes the policy's layers and observation normaliser (a TorchScript export of
``soccer-marl train``: a shipped name such as ``ppo-dribble`` or a file), and its exploration
std from the export's recorded ``action_std``; the critic keeps its fresh layers and takes the
normaliser (both see the same observations). An export holds no critic and no optimiser state,
so these start afresh. A residual policy's weights are a correction to its base: the run's
``env.action_base`` must be the policy's.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

import torch

NORMALIZER = "obs_normalizer."
LAYERS = "mlp."


def policy_file(spec: str) -> Path:
    """The export ``spec`` names: a shipped policy's name or a file."""
    from policies.shipped import SHIPPED, shipped_file

    if spec in SHIPPED:
        return shipped_file(spec)
    path = Path(spec)
    if not path.is_file():
        raise FileNotFoundError(f"init_policy {spec!r} is neither a shipped policy "
                                f"({', '.join(sorted(SHIPPED))}) nor a file")
    return path


def read_export(spec: str) -> tuple[dict[str, torch.Tensor], dict[str, Any]]:
    """The state (parameters and buffers) and the metadata of the TorchScript export ``spec``."""
    from policies.loading import PolicyFileError, detect_format, load_policy

    path = policy_file(spec)
    if detect_format(path) != "torchscript":
        raise PolicyFileError(f"init_policy {spec!r}: {path} is not a TorchScript export "
                              f"(what soccer-marl train exports and policies/shipped holds)")
    meta = dict(load_policy(path).metadata)  # checked: finite, a network, its metadata
    with warnings.catch_warnings():  # torch 2.10+ deprecates TorchScript; exports use it
        warnings.simplefilter("ignore", DeprecationWarning)
        module = torch.jit.load(str(path), map_location="cpu")
    return dict(module.state_dict()), meta


def start_from_policy(actor: torch.nn.Module, critic: torch.nn.Module, spec: str,
                      action_base: str | None, activation: str) -> None:
    """Load the export ``spec`` into rsl-rl's ``actor`` (layers, normaliser, std) and its
    normaliser into ``critic``; ValueError naming the mismatch when the networks, their
    activations or the residual bases differ."""
    state, meta = read_export(spec)
    if meta.get("activation", activation) != activation:
        raise ValueError(f"init_policy {spec!r} has {meta['activation']} activations, the "
                         f"configured actor {activation}: give actor.activation "
                         f"{meta['activation']}")
    base = meta.get("action_base")
    if base != action_base:
        raise ValueError(f"init_policy {spec!r} is a policy on action_base {base!r}, the run's "
                         f"env.action_base is {action_base!r}: give them the same base")
    own = actor.state_dict()
    wanted = {k: v for k, v in state.items() if k.startswith((NORMALIZER, LAYERS))}
    missing = sorted(k for k in own if k.startswith((NORMALIZER, LAYERS)) and k not in wanted)
    mismatched = sorted(k for k, v in wanted.items() if k not in own or own[k].shape != v.shape)
    if missing or mismatched:
        raise ValueError(f"init_policy {spec!r} does not fit the configured actor (missing "
                         f"{missing or 'nothing'}, other shapes or names {mismatched or 'none'}): "
                         f"give actor the policy's hidden_dims and obs_normalization")
    std = meta.get("action_std")
    if "distribution.log_std_param" in own and std is not None:
        wanted["distribution.log_std_param"] = torch.log(torch.as_tensor(std, dtype=torch.float32)
                                                         .clamp_min(math.exp(-20.0)))
    elif "distribution.std_param" in own and std is not None:
        wanted["distribution.std_param"] = torch.as_tensor(std, dtype=torch.float32)
    actor.load_state_dict({**own, **wanted})
    normalizer = {k: v for k, v in wanted.items() if k.startswith(NORMALIZER)}
    critic_state = critic.state_dict()
    if normalizer and all(k in critic_state and critic_state[k].shape == v.shape
                          for k, v in normalizer.items()):
        critic.load_state_dict({**critic_state, **normalizer})
