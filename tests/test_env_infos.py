"""Infos that array libraries can carry: flat, numeric, the same keys at reset and every step for
every agent; running episode figures; outcome codes and their names."""

from __future__ import annotations

import numpy as np
import pytest

import soccer_marl
from soccer_marl.curriculum import Curriculum
from soccer_marl.envs.infos import (
    OUTCOMES,
    outcome_code,
    outcome_name,
    reward_terms,
)
from soccer_marl.tasks import TASKS


def _numeric(info):
    return all(isinstance(k, str) and type(v) in (int, float) for k, v in info.items())


@pytest.mark.parametrize("kwargs", [
    {"task": "racing", "max_steps": 8},
    {"task": "dribble", "opponent": "external", "max_steps": 8},
    {"task": "dribble", "opponent": "curriculum", "max_steps": 8, "advance_curriculum": True},
], ids=["racing", "dribble-external", "dribble-curriculum"])
def test_same_numeric_keys_at_reset_and_every_step(kwargs):
    env = soccer_marl.parallel_env(**kwargs)
    terms = env.task.terms
    obs, infos = env.reset(seed=0)
    keys = set(infos[env.possible_agents[0]])
    returns = dict.fromkeys(env.agents, 0.0)
    sums = {a: dict.fromkeys(terms, 0.0) for a in env.agents}
    for a in env.agents:
        assert set(infos[a]) == keys and _numeric(infos[a])
        assert infos[a]["outcome"] == 0 and infos[a]["episode_steps"] == 0
        assert all(v == 0.0 for v in reward_terms(infos[a]).values())
    step = 0
    while env.agents:
        step += 1
        live = list(env.agents)
        obs, rewards, terms_, truncs, infos = env.step({a: np.array([0.3, 0.0, 0.1])
                                                        for a in live})
        for a in live:
            info = infos[a]
            assert set(info) == keys and _numeric(info)
            weighted = reward_terms(info)
            assert tuple(weighted) == terms
            assert rewards[a] == sum(weighted.values())
            returns[a] += rewards[a]
            for t in terms:
                sums[a][t] += weighted[t]
            assert info["episode_steps"] == step
            assert info["episode_seconds"] == pytest.approx(step * env.config.step_seconds)
            assert info["episode_return"] == pytest.approx(returns[a])
            assert reward_terms(info, "episode") == pytest.approx(sums[a])
            raw = reward_terms(info, "raw")
            assert set(raw) == set(terms)
            ended = terms_[a] or truncs[a]
            assert (info["outcome"] != 0) == ended
    assert outcome_name(infos[live[0]]) == "time_limit"
    if kwargs.get("advance_curriculum"):
        assert infos["blue"]["curriculum/steps"] == step
    env.close()


def test_keys_stay_when_a_curriculum_arrives_by_reset_options():
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen")
    _, infos = env.reset(seed=0)
    keys = set(infos["blue"])
    assert [infos["blue"][k] for k in ("curriculum/steps", "curriculum/spawn_level",
                                       "curriculum/opponent_level")] == [-1, -1, -1]
    _, infos = env.reset(options={"curriculum": Curriculum(steps=700_000)})
    assert set(infos["blue"]) == keys
    assert infos["blue"]["curriculum/steps"] == 700_000
    assert infos["blue"]["curriculum/spawn_level"] == 2
    assert infos["blue"]["spawn_scale"] == 1.0
    env.close()


def test_outcome_codes_and_names():
    for task_class, _ in TASKS.values():
        assert set(task_class.outcomes) <= set(OUTCOMES)
    assert OUTCOMES[0] == "none" and outcome_code(None) == 0
    for code, name in enumerate(OUTCOMES):
        assert outcome_code(name) == code
        assert outcome_name(code) == outcome_name(float(code)) == name  # tensors give floats
    assert outcome_name({"outcome": 5}) == "dribbled"
    with pytest.raises(ValueError, match=f"unknown outcome code {len(OUTCOMES)}"):
        outcome_name(len(OUTCOMES))
    with pytest.raises(ValueError, match="unknown outcome code 1.5"):
        outcome_name(1.5)
    with pytest.raises(ValueError, match="unknown outcome 'won'"):
        outcome_code("won")
    with pytest.raises(ValueError, match="kind must be one of"):
        reward_terms({}, "total")
