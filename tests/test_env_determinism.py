"""Same seed, same trajectory: PettingZoo's seed test and a 200-step comparison."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from pettingzoo.test import parallel_seed_test

import soccer_marl
from policies import RandomActions, ScriptedDribbler


@pytest.mark.parametrize(("task", "opponent"), [("racing", None), ("dribble", "external"),
                                                ("dribble", "scripted")])
def test_pettingzoo_seed_test(task, opponent):
    parallel_seed_test(lambda: soccer_marl.parallel_env(task=task, opponent=opponent))


def _trajectory(env, seed: int, steps: int) -> list:
    """``steps`` policy steps from reset(seed), resetting without a seed when an episode ends;
    blue scripted (so that the ball moves), red random."""
    blue, red = ScriptedDribbler(), RandomActions(seed=11)
    obs, infos = env.reset(seed=seed)
    out = [(obs, infos)]
    for _ in range(steps):
        if not env.agents:
            obs, infos = env.reset()
            out.append((obs, infos))
        actions = {"blue": blue.act(obs["blue"]), "red": red.act(obs["red"])}
        obs, rewards, terms, truncs, infos = env.step(actions)
        out.append((obs, rewards, terms, truncs, infos, env.state()))
    return out


def test_200_steps_identical_for_the_same_seed():
    a = soccer_marl.parallel_env(task="dribble", opponent="external")
    b = soccer_marl.parallel_env(task="dribble", opponent="external")
    # b first plays some of another episode: nothing of it may leak into the seeded one.
    b.reset(seed=99)
    for _ in range(25):
        if not b.agents:
            b.reset()
        b.step({agent: np.array([0.6, 0.2, 1.0]) for agent in b.agents})
    ta, tb = _trajectory(a, 5, 200), _trajectory(b, 5, 200)
    assert len(ta) == len(tb)
    for i, (x, y) in enumerate(zip(ta, tb, strict=True)):
        assert data_equivalence(x, y, exact=True), f"trajectories differ at entry {i}"
    tc = _trajectory(a, 6, 20)
    assert not data_equivalence(ta[0][0], tc[0][0]), "another seed gives the same spawn"
    a.close()
    b.close()


def test_perception_noise_is_seeded():
    env = soccer_marl.parallel_env(task="racing")
    env.reset(seed=1)
    first = [w.perception.rng.bit_generator.state for w in env.walkers]
    env.reset(seed=1)
    assert [w.perception.rng.bit_generator.state for w in env.walkers] == first
    env.reset(seed=2)
    assert [w.perception.rng.bit_generator.state for w in env.walkers] != first
    env.close()
