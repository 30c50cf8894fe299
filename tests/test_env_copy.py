"""Copies of an environment (pickle, deepcopy: what SuperSuit's and Gymnasium's vector
environments make) walk like the original: MuJoCo's arrays are bound into the engines,
perception and trackers as views, which a field-by-field copy would cut loose."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import soccer_marl
from soccer_marl.curriculum import Curriculum


def _walk(env, steps=20):
    obs, _ = env.reset(seed=3)
    start = obs["racer"][0]
    for _ in range(steps):
        obs, *_ = env.step({"racer": np.array([0.5, 0.0, 0.0], dtype=np.float32)})
    return float(obs["racer"][0] - start)


@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_a_copy_walks_as_the_original_does(clone):
    env = soccer_marl.parallel_env(task="racing")
    copied = clone(env)
    assert copied is not env and copied.world is not env.world
    walked = _walk(copied)
    assert walked > 0.3  # 2 s at 0.5 m/s asked: the copy's robot walks
    assert walked == _walk(env)  # and exactly as the original does from the same seed


def test_a_copy_keeps_the_curriculum_as_it_is_now():
    curriculum = Curriculum(mode="steps")
    env = soccer_marl.parallel_env(task="dribble", opponent="curriculum", curriculum=curriculum)
    env.curriculum.advance(steps=700_000)
    copied = pickle.loads(pickle.dumps(env))
    assert copied.curriculum.steps == 700_000 and copied.curriculum.spawn_scale == 1.0


def test_supersuits_vector_environment_walks():
    ss = pytest.importorskip("supersuit")
    env = soccer_marl.parallel_env(task="racing", normalized_actions=True)
    venv = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 2, num_cpus=0,
                                 base_class="gymnasium")
    obs, _ = venv.reset(seed=0)
    start = obs[:, 0].copy()
    for _ in range(20):
        obs, *_ = venv.step(np.tile([0.6, 0.0, 0.0], (2, 1)).astype(np.float32))
    assert np.all(obs[:, 0] - start > 0.3)
    venv.close()
