"""Stable-Baselines3 through SuperSuit as a client: every agent of every copy is one slot of an
SB3 ``VecEnv`` (both dribblers with opponent "external": parameter-shared self-play), and a
short PPO run learns on it, for the dribble and for racing."""

from __future__ import annotations

import pytest

sb3 = pytest.importorskip(
    "stable_baselines3", reason="stable-baselines3 is an optional client: pip install -e "
                                "'.[clients]'")

import numpy as np  # noqa: E402
import supersuit  # noqa: E402
import torch  # noqa: E402
from stable_baselines3.common.vec_env import VecMonitor  # noqa: E402

import soccer_marl  # noqa: E402

SHORT = 20  # policy steps per episode: the run sees episodes end and restart
STEPS = 256  # environment steps PPO collects, over all slots


@pytest.mark.filterwarnings("ignore:The .render_mode. attribute is not defined")  # SuperSuit
@pytest.mark.parametrize(("kwargs", "slots"), [
    ({"task": "dribble", "opponent": "external"}, 2),
    ({"task": "racing"}, 1),
], ids=["dribble-external", "racing"])
def test_sb3_ppo_learns_on_supersuit_slots(kwargs, slots):
    env = soccer_marl.parallel_env(max_steps=SHORT, normalized_actions=True, **kwargs)
    venv = supersuit.pettingzoo_env_to_vec_env_v1(env)
    # SuperSuit's ConcatVecEnv has no seed(): seed torch, not PPO (ecosystem notes)
    venv = supersuit.concat_vec_envs_v1(venv, 1, num_cpus=0, base_class="stable_baselines3")
    venv = VecMonitor(venv)
    assert venv.num_envs == slots
    torch.manual_seed(0)
    model = sb3.PPO("MlpPolicy", venv, n_steps=STEPS // slots, batch_size=64, n_epochs=2,
                    device="cpu", verbose=0)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=STEPS)
    assert model.num_timesteps >= STEPS
    assert any(not torch.equal(a, b) for a, b in zip(before, model.policy.parameters(),
                                                     strict=True))
    episodes = list(model.ep_info_buffer)  # VecMonitor's finished episodes
    assert len(episodes) >= slots * (STEPS // slots // SHORT)
    assert all(e["l"] <= SHORT and np.isfinite(e["r"]) for e in episodes)
    obs = venv.reset()
    actions, _ = model.predict(obs, deterministic=True)
    assert actions.shape == (slots, 3) and np.isfinite(actions).all()
    venv.close()
