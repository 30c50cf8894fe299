"""Ray RLlib as a client: ``ParallelPettingZooEnv`` over default-built environments, a reset/step
rollout through it, and one small PPO iteration on RLlib's new API stack with both dribblers
sharing one policy.

RLlib pins an older gymnasium than the project's other extras, so it runs in a venv of its own
(docs/environment.md, "Using it from other libraries"); elsewhere this module is skipped.
"""

from __future__ import annotations

import pytest

pytest.importorskip("ray.rllib", reason="Ray RLlib pins gymnasium 1.2.x, so it is tested in its "
                                        "own venv: pip install -e . 'ray[rllib]'")

import numpy as np  # noqa: E402
import ray  # noqa: E402
from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv  # noqa: E402

import soccer_marl  # noqa: E402
from soccer_marl.envs.infos import outcome_name, reward_terms  # noqa: E402

SHORT = 20  # policy steps per episode


@pytest.mark.parametrize("kwargs", [
    {"task": "racing"},
    {"task": "dribble", "opponent": "external"},
    {"task": "dribble", "opponent": "scripted"},
], ids=["racing", "dribble-external", "dribble-scripted"])
def test_parallel_pettingzoo_env_rollout(kwargs):
    env = ParallelPettingZooEnv(soccer_marl.parallel_env(max_steps=SHORT, **kwargs))
    agents = set(env.par_env.possible_agents)
    assert set(env.observation_space.keys()) == set(env.action_space.keys()) == agents
    env.action_space.seed(0)
    obs, infos = env.reset(seed=0)
    assert set(obs) == set(infos) == agents
    keys = {a: set(infos[a]) for a in agents}
    steps = 0
    while steps < 3 * SHORT:
        obs, rewards, terms, truncs, infos = env.step(env.action_space.sample())
        steps += 1
        for a in agents:
            assert obs[a] in env.observation_space[a] and np.isfinite(rewards[a])
            assert set(infos[a]) == keys[a]  # the same keys at reset and every step
            assert rewards[a] == pytest.approx(sum(reward_terms(infos[a]).values()))
        if terms["__all__"] or truncs["__all__"]:
            break
    assert terms["__all__"] or truncs["__all__"]
    assert all(outcome_name(infos[a]) != "none" for a in agents)
    assert all(infos[a]["episode_steps"] == steps for a in agents)
    env.close()


@pytest.fixture(scope="module")
def ray_session():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             configure_logging=False)
    yield
    ray.shutdown()


def test_one_ppo_iteration_with_both_dribblers_sharing_a_policy(ray_session):
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.tune.registry import register_env

    register_env("soccer_marl_dribble", lambda _: ParallelPettingZooEnv(
        soccer_marl.parallel_env(task="dribble", opponent="external", max_steps=SHORT,
                                 normalized_actions=True)))
    config = (PPOConfig()
              .environment("soccer_marl_dribble")
              .env_runners(num_env_runners=0, rollout_fragment_length=50)
              .multi_agent(policies={"shared"},
                           policy_mapping_fn=lambda agent_id, *args, **kwargs: "shared")
              .training(train_batch_size_per_learner=100, minibatch_size=50, num_epochs=1)
              .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=[16, 16]))
              .debugging(seed=0))
    algo = config.build_algo()
    try:
        result = algo.train()
    finally:
        algo.stop()
    runners = result["env_runners"]
    assert runners["num_env_steps_sampled_lifetime"] >= 100
    assert runners["num_episodes_lifetime"] >= 1  # episodes of SHORT steps ended and reset
    assert "shared" in result["learners"]
