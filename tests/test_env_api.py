"""PettingZoo's API test on both tasks and every opponent mode, and the registries."""

from __future__ import annotations

import gymnasium
import numpy as np
import pettingzoo
import pytest
from pettingzoo.test import parallel_api_test

import soccer_marl
from policies import Policy, RandomActions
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


# Each case runs pettingzoo's test for up to 1000 policy steps per reset (5000 walking cycles,
# with the default action repeat of 5), repeated until at least 1000 walking cycles have run.
# The test resets with options={"options": 1} to check that reset takes options;
# strict_options=False turns our error for unknown options into a warning for it.
MAX_API_RUNS = 20

CASES = [
    ("racing", None),
    ("dribble", "external"),
    ("dribble", "frozen"),
    ("dribble", "scripted"),
    ("dribble", "curriculum"),
    ("dribble", "policy"),
]


@pytest.mark.filterwarnings("ignore:unknown reset option")
@pytest.mark.parametrize(("task", "opponent"), CASES)
def test_parallel_api(task, opponent):
    spec = Wanderer() if opponent == "policy" else opponent
    env = soccer_marl.parallel_env(task=task, opponent=spec, strict_options=False)
    expected = {"racing": ["racer"], "external": ["blue", "red"]}.get(opponent or task,
                                                                      ["blue"])
    assert env.possible_agents == expected
    for agent in env.possible_agents:
        env.action_space(agent).seed(0)  # pettingzoo's test samples these: make it repeatable
    cycles = [0]
    env.cycle_hook = lambda: cycles.__setitem__(0, cycles[0] + 1)
    # Random racing requests often walk backwards off the start of the track within a couple of
    # seconds, so one run of the test (two episodes) may simulate fewer than 1000 walking cycles:
    # repeat it until 1000 cycles have gone through the API checks.
    for _ in range(MAX_API_RUNS):
        parallel_api_test(env, num_cycles=1000)
        if cycles[0] >= 1000:
            break
    assert cycles[0] >= 1000, f"only {cycles[0]} walking cycles in {MAX_API_RUNS} API test runs"
    if opponent == "policy":
        assert spec.resets >= 2  # reset at every episode start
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
