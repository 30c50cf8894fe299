"""The NumPy copy of rsl-rl's Gaussian actor that the workers sample rollouts with: the same
means, stds and log-probabilities as the torch model, and None for models it cannot copy."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from rsl_rl.models import MLPModel
from tensordict import TensorDict

from soccer_marl.adapters.numpy_actor import GaussianActor
from soccer_marl.adapters.rsl_rl import OBSERVATION_GROUP
from soccer_marl.training.config import load_config

OBS, ACT = 7, 3


def _model(activation: str = "tanh", std_type: str = "log", normalization: bool = True,
           distribution: str = "GaussianDistribution", hidden=(32, 16)) -> MLPModel:
    torch.manual_seed(0)
    obs = TensorDict({OBSERVATION_GROUP: torch.zeros(2, OBS)}, batch_size=[2])
    model = MLPModel(obs, {"actor": [OBSERVATION_GROUP]}, "actor", ACT, hidden_dims=list(hidden),
                     activation=activation, obs_normalization=normalization,
                     distribution_cfg={"class_name": distribution, "init_std": 0.4,
                                       "std_type": std_type})
    with torch.no_grad():  # weights and a normaliser away from their initial values
        for p in model.parameters():
            p.add_(0.3 * torch.randn_like(p))
    if normalization:
        data = torch.randn(500, OBS) * torch.arange(1, OBS + 1) + 2.0
        model.update_normalization(TensorDict({OBSERVATION_GROUP: data}, batch_size=[500]))
    return model


@pytest.mark.parametrize(("activation", "std_type", "normalization"), [
    ("tanh", "log", True), ("elu", "scalar", True), ("relu", "log", False),
    ("identity", "scalar", False)])
def test_the_copy_gives_the_models_distribution(activation, std_type, normalization):
    model = _model(activation, std_type, normalization)
    copy = GaussianActor.from_model(model)
    assert copy is not None
    obs = np.random.default_rng(1).normal(2.0, 3.0, (64, OBS)).astype(np.float32)
    actions, log_probs, (mean, std) = copy.sample(obs, np.random.default_rng(2))
    assert actions.shape == mean.shape == std.shape == (64, ACT) and log_probs.shape == (64,)
    assert actions.dtype == log_probs.dtype == mean.dtype == np.float32
    with torch.inference_mode():
        group = TensorDict({OBSERVATION_GROUP: torch.from_numpy(obs)}, batch_size=[64])
        model(group, stochastic_output=True)
        np.testing.assert_allclose(mean, model.output_mean.numpy(), rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(std, model.output_std.numpy(), rtol=1e-6)
        torch_log_probs = model.get_output_log_prob(torch.from_numpy(actions)).numpy()
    np.testing.assert_allclose(log_probs, torch_log_probs, rtol=1e-5, atol=1e-4)
    np.testing.assert_allclose(copy.mean(obs), mean)
    # the noise is the generator's: the same seed, the same actions; another, others
    again = copy.sample(obs, np.random.default_rng(2))[0]
    np.testing.assert_array_equal(again, actions)
    assert not np.allclose(copy.sample(obs, np.random.default_rng(3))[0], actions)
    # a copy, not a view: training the model on does not change it
    with torch.no_grad():
        next(model.mlp.parameters()).add_(1.0)
    np.testing.assert_array_equal(copy.mean(obs), mean)


def test_the_sampled_actions_spread_as_the_gaussian():
    copy = GaussianActor.from_model(_model())
    assert copy is not None
    obs = np.zeros((20_000, OBS), dtype=np.float32)
    actions, _, (mean, std) = copy.sample(obs, np.random.default_rng(0))
    np.testing.assert_allclose((actions - mean).std(axis=0), std[0], rtol=0.03)
    np.testing.assert_allclose((actions - mean).mean(axis=0), 0.0, atol=0.02)


@pytest.mark.parametrize("model", [
    _model(activation="gelu"),  # no NumPy form here
    _model(distribution="HeteroscedasticGaussianDistribution"),  # a state-dependent std
    torch.nn.Linear(OBS, ACT),
])
def test_models_it_cannot_reproduce_give_none(model):
    assert GaussianActor.from_model(model) is None


@pytest.mark.parametrize("config", ["train/ppo-racing.yaml", "train/ppo-dribble.yaml",
                                    "train/ppo-racing-paper.yaml"])
def test_the_shipped_configs_actors_are_copied(config):
    """The trainer's own actors take the NumPy path in the workers (else they would silently
    fall back to the slower torch sampling)."""
    actor = load_config(config).actor
    model = _model(activation=actor.activation, std_type=actor.std_type,
                   normalization=actor.obs_normalization, hidden=actor.hidden_dims)
    assert GaussianActor.from_model(model) is not None
