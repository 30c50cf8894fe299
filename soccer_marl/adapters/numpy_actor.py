"""A NumPy copy of rsl-rl's Gaussian MLP actor, for sampling rollouts in the workers.

A training rollout (:meth:`soccer_marl.adapters.rsl_rl.RslRlVecEnv.rollout`) samples every
vector step's actions in the worker processes. Through torch, one forward pass of a 2 x 64 actor
over a worker's few copies costs far more in per-call overhead (the ``TensorDict``, the module
calls, ``torch.distributions.Normal``) than in arithmetic; the same pass as three NumPy matrix
products costs about a tenth of it. :meth:`GaussianActor.from_model` copies the weights of an
rsl-rl ``MLPModel`` with a state-independent ``GaussianDistribution`` (what the trainer builds),
and :meth:`GaussianActor.sample` gives what ``PPO.act`` stores: the sampled actions, their
log-probabilities and the distribution's (mean, std). Models it cannot copy (another
distribution, a recurrent model, an activation without a NumPy form here) give None, and the
worker samples through torch as before.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["ACTIVATIONS", "GaussianActor"]

#: rsl-rl's activation modules (by class name) with a NumPy form, applied in place.
ACTIVATIONS: dict[str, Callable[[np.ndarray], None]] = {
    "Tanh": lambda x: np.tanh(x, out=x),
    "ReLU": lambda x: np.maximum(x, 0.0, out=x),
    "ELU": lambda x: np.copyto(x, np.expm1(np.minimum(x, 0.0)), where=x < 0.0),
    "Identity": lambda x: None,
}

_LOG_SQRT_2PI = 0.5 * float(np.log(2.0 * np.pi))


@dataclass(frozen=True)
class GaussianActor:
    """``mean = MLP((obs - obs_mean) / obs_scale)``, actions ``mean + std * N(0, 1)``.

    ``layers`` are (weight ``[in, out]``, bias ``[out]``) pairs in float32, ``activations`` the
    names (keys of :data:`ACTIVATIONS`) applied after every layer but the last.
    """

    obs_mean: np.ndarray
    obs_scale: np.ndarray
    layers: tuple[tuple[np.ndarray, np.ndarray], ...]
    activations: tuple[str, ...]
    std: np.ndarray

    @classmethod
    def from_model(cls, model: Any) -> GaussianActor | None:
        """A copy of ``model`` (an rsl-rl ``MLPModel`` with a ``GaussianDistribution``) as it
        is now, or None when ``model`` is anything this class cannot reproduce."""
        import torch

        distribution = getattr(model, "distribution", None)
        mlp = getattr(model, "mlp", None)
        if (getattr(model, "is_recurrent", True) or mlp is None
                or type(distribution).__name__ != "GaussianDistribution"
                or len(getattr(model, "obs_groups", ())) != 1):
            return None
        # linear layers at the even places, activations with a NumPy form between them
        modules = list(mlp)
        linear, between = modules[::2], [type(m).__name__ for m in modules[1::2]]
        if (len(modules) % 2 == 0 or not all(isinstance(m, torch.nn.Linear) for m in linear)
                or any(a not in ACTIVATIONS for a in between)):
            return None
        with torch.no_grad():
            std = _std(distribution)
            if std is None:
                return None
            normalizer = model.obs_normalizer
            size = linear[0].in_features
            if type(normalizer).__name__ == "EmpiricalNormalization":
                mean = normalizer._mean.reshape(-1)
                scale = normalizer._std.reshape(-1) + float(normalizer.eps)
            elif isinstance(normalizer, torch.nn.Identity):
                mean, scale = torch.zeros(size), torch.ones(size)
            else:
                return None
            layers = tuple((_array(m.weight.T), _array(m.bias)) for m in linear)
            return cls(_array(mean), _array(scale), layers, tuple(between), _array(std))

    def mean(self, obs: np.ndarray) -> np.ndarray:
        """The Gaussian's mean (the deterministic action) for observations ``[N, d]``."""
        x = (np.asarray(obs, dtype=np.float32) - self.obs_mean) / self.obs_scale
        for i, (weight, bias) in enumerate(self.layers):
            x = x @ weight
            x += bias
            if i < len(self.activations):
                ACTIVATIONS[self.activations[i]](x)
        return x

    def sample(self, obs: np.ndarray, rng: np.random.Generator
               ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """(actions ``[N, a]``, their log-probabilities ``[N]``, (mean, std) ``[N, a]`` each)
        for observations ``[N, d]``, the noise drawn from ``rng``."""
        mean = self.mean(obs)
        noise = rng.standard_normal(mean.shape, dtype=np.float32)
        actions = mean + self.std * noise
        log_probs = (-0.5 * np.square(noise) - np.log(self.std) - _LOG_SQRT_2PI).sum(axis=-1)
        return actions, log_probs.astype(np.float32), (mean, np.broadcast_to(self.std, mean.shape))


def _std(distribution: Any) -> Any:
    """The state-independent std of an rsl-rl ``GaussianDistribution``, clamped as it clamps
    it; None for a parameterisation this module does not know."""
    import torch

    if getattr(distribution, "std_type", None) == "log":
        low, high = distribution.log_std_range
        return torch.exp(distribution.log_std_param.clamp(low, high))
    if getattr(distribution, "std_type", None) == "scalar":
        low, high = distribution.std_range
        return distribution.std_param.clamp(low, high)
    return None


def _array(tensor: Any) -> np.ndarray:
    return np.ascontiguousarray(tensor.detach().cpu().numpy(), dtype=np.float32)
