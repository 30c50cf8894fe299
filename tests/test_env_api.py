"""The environments' API: a policy object as opponent, the registries, the AEC form, the state."""

from __future__ import annotations

import gymnasium
import numpy as np
import pettingzoo
import pytest
from pettingzoo.test import parallel_api_test

import soccer_marl
from policies import Policy, RandomActions, policy_entry, policy_names
from soccer_marl.envs.registration import IDS


class Wanderer(Policy):
    """A policy object as an opponent: a league member would look like this."""

    def __init__(self) -> None:
        self.resets = 0

    def reset(self) -> None:
        self.resets += 1

    def act(self, observation: np.ndarray) -> np.ndarray:
        return np.array([0.3, 0.0, 0.5], dtype=np.float32)


class NormalizedWanderer(Wanderer):
    normalized = True


@pytest.mark.filterwarnings("ignore:unknown reset option")
def test_a_policy_object_opponent_passes_the_api_test_and_is_reset_each_episode():
    # The named modes run PettingZoo's whole battery in tests/test_pettingzoo_battery.py.
    wanderer = Wanderer()
    env = soccer_marl.parallel_env(task="dribble", opponent=wanderer)
    assert env.possible_agents == ["blue"]
    parallel_api_test(env, num_cycles=50)
    assert wanderer.resets >= 2  # reset at every episode start
    assert env.opponent_label == "Wanderer"
    env.close()


def test_normalized_policy_opponent_is_scaled():
    env = soccer_marl.parallel_env(task="dribble", opponent=NormalizedWanderer())
    obs, _ = env.reset(seed=0)
    env.step({"blue": np.zeros(3)})
    assert env._requests[1] == pytest.approx((0.3 * 0.9, 0.0, 0.5 * 5.235987755982989))
    env.close()


def test_registries_make_every_environment():
    for task, env_id in IDS.items():
        par = pettingzoo.make("parallel", env_id)
        aec = pettingzoo.make("aec", env_id)
        assert par.task_name == task
        obs, _ = par.reset(seed=1)
        actions = {a: par.action_space(a).sample() for a in par.agents}
        obs, rewards, *_ = par.step(actions)
        for a in actions:
            assert np.isfinite(obs[a]).all() and np.isfinite(rewards[a])
        aec.reset(seed=1)
        assert aec.agent_selection in aec.possible_agents
        par.close()
        aec.close()
        assert pettingzoo.make("parallel", env_id, max_cycles=7).config.max_steps == 7
        single = gymnasium.make(env_id, **({"opponent": "frozen"} if task == "dribble" else {}))
        o, _ = single.reset(seed=2)
        assert o in single.observation_space
        single.close()


def test_aec_form_and_raw_env():
    aec = soccer_marl.env(task="dribble", opponent="external")
    aec.reset(seed=3)
    policy = RandomActions(seed=0)
    for _agent in aec.agent_iter(max_iter=6):
        _, _, term, trunc, _ = aec.last()
        aec.step(None if term or trunc else policy.act(None))
    aec.close()
    assert soccer_marl.raw_env is soccer_marl.SoccerEnv


def test_state_is_global_and_finite():
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen")
    env.reset(seed=4)
    state = env.state()
    assert state.shape == env.state_space.shape == (10,)
    assert state in env.state_space
    env.close()


def test_every_registered_dribble_policy_is_an_opponent():
    # One registry: whatever make_policy knows for the dribble, the environment takes.
    names = [n for n in policy_names() if "dribble" in policy_entry(n).tasks]
    assert {"frozen", "scripted", "random", "blocker"} <= set(names)
    for name in [*names, "go-straight=0.7"]:
        env = soccer_marl.parallel_env(task="dribble", opponent=name)
        env.reset(seed=0)
        env.step({"blue": np.zeros(3)})
        assert env.opponent_label == name
        env.close()
    env = soccer_marl.parallel_env(task="dribble", opponent="random")
    env.reset(seed=0)
    env.step({"blue": np.zeros(3)})
    assert env._requests[1] != (0.0, 0.0, 0.0)  # the random policy drives red
    env.reset(options={"opponent": "blocker"})
    assert env.opponent_label == "blocker"
    env.close()
