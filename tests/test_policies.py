"""The policy interface, the simple policies and the scripted dribbler."""

from __future__ import annotations

import numpy as np
import pytest

import soccer_marl
from policies import (
    BUILT_IN,
    Frozen,
    GoStraight,
    RandomActions,
    ScriptedConfig,
    ScriptedDribbler,
    load_scripted_config,
    make_policy,
)
from soccer_marl.config import to_dict
from soccer_marl.tasks.observations import DRIBBLE


def _obs(**values: float) -> np.ndarray:
    obs = np.zeros(DRIBBLE.size, dtype=np.float32)
    for name, value in values.items():
        obs[DRIBBLE.index(name)] = value
    return obs


def test_simple_policies_and_batches():
    assert Frozen().act(_obs()).tolist() == [0.0, 0.0, 0.0]
    assert GoStraight(0.4).act(np.zeros(7)).tolist() == pytest.approx([0.4, 0.0, 0.0])
    a, b = RandomActions(seed=3), RandomActions(seed=3)
    assert np.array_equal(a.act(None), b.act(None))
    batch = ScriptedDribbler().act_batch(np.stack([_obs(ball_x=0.3), _obs(ball_x=-1.0)]))
    assert batch.shape == (2, 3)
    assert Frozen().act_batch(np.zeros((0, DRIBBLE.size))).shape == (0, 3)
    with pytest.raises(ValueError, match="observations"):
        Frozen().act_batch(np.zeros(3))


def test_make_policy():
    for name in BUILT_IN:
        assert callable(make_policy(name).act)
    assert isinstance(make_policy("policies:Frozen"), Frozen)
    with pytest.raises(ValueError, match="unknown policy 'wizard'"):
        make_policy("wizard")
    with pytest.raises(ValueError, match="cannot load"):
        make_policy("policies:Nothing")
    with pytest.raises(ValueError, match="not a policy"):
        make_policy(3)


def test_scripted_config_file_matches_the_code_defaults():
    assert to_dict(load_scripted_config()) == to_dict(ScriptedConfig())


def test_scripted_dribbler_scores_against_a_frozen_opponent():
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen", max_steps=500)
    p = ScriptedDribbler()
    outcomes = []
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        p.reset()
        while env.agents:
            obs, _, _, _, infos = env.step({"blue": p.act(obs["blue"])})
        outcomes.append(infos["blue"]["outcome"])
    env.close()
    assert "dribbled" in outcomes, outcomes
