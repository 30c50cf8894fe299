"""The environments under the vectorisers trainers use: supersuit (both dribble robots as slots
of one vector environment, for parameter-shared self-play) and Gymnasium's vector API."""

from __future__ import annotations

import gymnasium
import numpy as np
import supersuit

import soccer_marl
from soccer_marl.tasks.observations import DRIBBLE

MAX_STEPS = 12


def test_supersuit_puts_both_dribblers_in_one_vector_env():
    env = soccer_marl.parallel_env(task="dribble", opponent="external", max_steps=MAX_STEPS)
    venv = supersuit.pettingzoo_env_to_vec_env_v1(env)
    venv = supersuit.concat_vec_envs_v1(venv, 2, num_cpus=0, base_class="gymnasium")
    assert venv.num_envs == 4  # 2 copies x (blue, red)
    assert venv.observation_space.shape == (DRIBBLE.size,)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (4, DRIBBLE.size) and np.isfinite(obs).all()
    walk = np.tile(np.array([0.4, 0.0, 0.0], dtype=np.float32), (4, 1))
    ended_at = []
    for step in range(2 * MAX_STEPS):
        obs, rewards, terms, truncs, _ = venv.step(walk)
        assert obs.shape == (4, DRIBBLE.size) and np.isfinite(obs).all()
        assert rewards.shape == (4,) and np.isfinite(rewards).all()
        done = terms | truncs
        assert done[0] == done[1] and done[2] == done[3]  # an episode ends for both robots
        if done.any():
            ended_at.append(step + 1)
    # Episodes of at most MAX_STEPS policy steps, auto-reset by the vectoriser: the first ends
    # by the limit, and the next starts fresh.
    assert ended_at and ended_at[0] <= MAX_STEPS
    assert np.isfinite(venv.reset(seed=1)[0]).all()
    venv.close()


def test_gymnasium_vector_env_of_the_single_agent_view():
    venv = gymnasium.vector.SyncVectorEnv([
        lambda: gymnasium.make("SoccerMarl/Dribble-v0", opponent="scripted",
                               normalized_actions=True, max_steps=MAX_STEPS)
        for _ in range(2)])
    obs, _ = venv.reset(seed=[3, 4])
    assert obs.shape == (2, DRIBBLE.size)
    assert not np.array_equal(obs[0], obs[1])  # two seeds, two spawns
    truncated_seen = False
    for _ in range(MAX_STEPS):
        obs, rewards, terms, truncs, _ = venv.step(np.zeros((2, 3), dtype=np.float32))
        assert np.isfinite(obs).all() and np.isfinite(rewards).all()
        truncated_seen |= bool(truncs.any())
        if (terms | truncs).all():
            break
    assert truncated_seen or terms.any()
    venv.close()
