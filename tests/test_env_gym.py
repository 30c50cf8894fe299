"""The Gymnasium single-agent view: gymnasium's env checker, and what it hands through."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from policies import Frozen
from soccer_marl.envs.infos import reward_terms
from soccer_marl.envs.single_agent import SingleAgentEnv
from soccer_marl.tasks.observations import DRIBBLE


@pytest.mark.filterwarnings("ignore:.*symmetric and normalized space")
@pytest.mark.parametrize(("env_id", "kwargs"), [
    ("SoccerMarl/Racing-v0", {}),
    ("SoccerMarl/Dribble-v0", {"opponent": "frozen"}),
    ("SoccerMarl/Dribble-v0", {"opponent": "scripted", "normalized_actions": True}),
])
def test_gymnasium_env_checker(env_id, kwargs):
    env = gymnasium.make(env_id, render_mode="rgb_array", **kwargs)
    check_env(env.unwrapped)
    env.close()


def test_single_agent_view_hands_the_learner_through():
    env = SingleAgentEnv(task="dribble", opponent=Frozen(), normalized_actions=True)
    assert env.agent == "blue"
    assert env.observation_names() == DRIBBLE.names
    assert env.action_space.high.tolist() == [1.0, 1.0, 1.0]
    obs, info = env.reset(seed=0)
    assert env.env.opponent_label == "Frozen"
    obs, reward, terminated, truncated, info = env.step(np.array([0.5, 0.0, 0.0]))
    assert isinstance(reward, float) and terminated is False and truncated is False
    assert reward == sum(reward_terms(info).values())
    env.close()


def test_single_agent_view_needs_an_internal_opponent():
    with pytest.raises(ValueError, match="internal opponent"):
        SingleAgentEnv(task="dribble", opponent="external")
