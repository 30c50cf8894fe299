"""rsl-rl's VecEnv over the environments: its interface, auto-reset, workers, and a short PPO run
whose checkpoint loads back as a policy."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from rsl_rl.runners import OnPolicyRunner
from tensordict import TensorDict

from policies.loading import load_policy, write_metadata
from soccer_marl.adapters.rsl_rl import OBSERVATION_GROUP, RslRlVecEnv
from soccer_marl.tasks.observations import DRIBBLE, RACING

SHORT = 6  # policy steps per episode


def _walk(n: int) -> torch.Tensor:
    return torch.tensor([[0.5, 0.0, 0.2]] * n)


def test_interface_auto_reset_and_time_outs():
    env = RslRlVecEnv("racing", num_envs=3, seed=0, max_steps=SHORT)
    assert (env.num_envs, env.num_actions, env.max_episode_length) == (3, 3, SHORT)
    obs = env.get_observations()
    assert obs[OBSERVATION_GROUP].shape == (3, RACING.size) and obs.batch_size == (3,)
    for step in range(1, SHORT + 1):
        obs, rewards, dones, extras = env.step(_walk(3))
        assert rewards.shape == dones.shape == extras["time_outs"].shape == (3,)
        assert torch.isfinite(obs[OBSERVATION_GROUP]).all() and torch.isfinite(rewards).all()
        if step < SHORT:
            assert env.episode_length_buf.tolist() == [step] * 3
    # every copy hit the time limit together: truncated (bootstrapped), reset, logged
    assert dones.tolist() == [1.0] * 3 and extras["time_outs"].tolist() == [1.0] * 3
    assert env.episode_length_buf.tolist() == [0, 0, 0]
    assert extras["log"]["/episode/length"] == SHORT
    assert extras["log"]["/outcome/time_limit"] == 1.0
    # the returned observation is the next episode's first: the racer is back at the start
    assert obs[OBSERVATION_GROUP][:, RACING.index("x")].abs().max() < 0.05
    env.close()


def test_bad_actions_are_refused():
    env = RslRlVecEnv("racing", num_envs=2)
    with pytest.raises(ValueError, match=r"shape \(2, 3\)"):
        env.step(torch.zeros(3, 3))
    with pytest.raises(ValueError, match="finite"):
        env.step(torch.full((2, 3), float("nan")))
    env.close()
    with pytest.raises(ValueError, match="num_envs"):
        RslRlVecEnv("racing", num_envs=0)


@pytest.mark.parametrize("workers", [0, 1])
def test_a_closed_environment_says_so(workers):
    env = RslRlVecEnv("racing", num_envs=2, workers=workers)
    env.close()
    env.close()  # twice is harmless
    for call in (lambda: env.step(_walk(2)), env.reset_copies,
                 lambda: env.set_opponent("frozen")):
        with pytest.raises(RuntimeError, match="the environment is closed"):
            call()


def test_workers_give_the_same_episodes_as_one_process():
    kwargs = {"task": "dribble", "num_envs": 3, "seed": 5, "opponent": "scripted",
              "max_steps": SHORT}
    local, split = RslRlVecEnv(workers=0, **kwargs), RslRlVecEnv(workers=2, **kwargs)
    assert local.get_observations()[OBSERVATION_GROUP].shape == (3, DRIBBLE.size)
    try:
        for _ in range(SHORT + 2):  # across an auto-reset
            a, b = local.step(_walk(3)), split.step(_walk(3))
            assert torch.equal(a[0][OBSERVATION_GROUP], b[0][OBSERVATION_GROUP])
            assert torch.equal(a[1], b[1]) and torch.equal(a[2], b[2])
    finally:
        local.close()
        split.close()


def _actor(env: RslRlVecEnv) -> torch.nn.Module:
    """An rsl-rl Gaussian actor for ``env``'s observations."""
    from rsl_rl.models import MLPModel

    return MLPModel(env.get_observations(), {"actor": [OBSERVATION_GROUP]}, "actor",
                    env.num_actions, hidden_dims=[16], obs_normalization=True,
                    distribution_cfg={"class_name": "GaussianDistribution", "init_std": 0.5})


@pytest.mark.parametrize("workers", [0, 2])
def test_a_rollout_is_the_steps_its_actions_would_have_given(workers):
    """The workers sample from the actor and step on their own; stepping a second set of
    copies with the rollout's actions gives its observations, rewards and episode ends, and
    the log-probabilities and means are the actor's for those observations."""
    kwargs = {"task": "dribble", "num_envs": 3, "seed": 5, "opponent": "scripted",
              "max_steps": SHORT}
    env, replay = RslRlVecEnv(workers=workers, **kwargs), RslRlVecEnv(**kwargs)
    actor = _actor(env)
    steps = SHORT + 3  # across an auto-reset
    try:
        rollout = env.rollout(actor, steps, seed=1)
        assert rollout.observations.shape == (steps + 1, 3, DRIBBLE.size)
        assert rollout.actions.shape == (steps, 3, 3) and rollout.log_probs.shape == (steps, 3)
        obs = replay.get_observations()
        for t in range(steps):
            assert torch.equal(rollout.observations[t], obs[OBSERVATION_GROUP])
            with torch.inference_mode():
                actor(rollout.group(t), stochastic_output=True)
                torch.testing.assert_close(actor.get_output_log_prob(rollout.actions[t]),
                                           rollout.log_probs[t])
                torch.testing.assert_close(actor.output_mean, rollout.distribution_params[0][t])
            obs, rewards, dones, extras = replay.step(rollout.actions[t])
            assert torch.equal(rollout.rewards[t], rewards)
            assert torch.equal(rollout.dones[t], dones)
            assert torch.equal(rollout.time_outs[t], extras["time_outs"])
            assert rollout.logs[t] == extras["log"]
        assert torch.equal(rollout.observations[-1], obs[OBSERVATION_GROUP])
        assert torch.equal(env.get_observations()[OBSERVATION_GROUP], obs[OBSERVATION_GROUP])
        assert torch.equal(env.episode_length_buf, replay.episode_length_buf)
        assert env.drain_episodes() == replay.drain_episodes() != []
        # seeded rollouts sample the same actions from the same state
        again = RslRlVecEnv(workers=workers, **kwargs)
        try:
            if workers:
                assert torch.equal(again.rollout(actor, 2, seed=1).actions,
                                   rollout.actions[:2])
                # any integer seeds a rollout, as torch.manual_seed takes it
                assert not torch.equal(again.rollout(actor, 2, seed=-1).actions,
                                       again.rollout(actor, 2, seed=1).actions)
        finally:
            again.close()
    finally:
        env.close()
        replay.close()


def test_a_started_rollout_is_the_rollout_and_other_commands_wait_for_it():
    """rollout_start returns while the workers collect; a command in between waits for the
    rollout's end and rollout_finish then gives what rollout gives from the same state."""
    kwargs = {"task": "racing", "num_envs": 3, "seed": 2, "workers": 2, "max_steps": SHORT}
    env, blocking = RslRlVecEnv(**kwargs), RslRlVecEnv(**kwargs)
    actor = _actor(env)
    try:
        with pytest.raises(RuntimeError, match="no rollout is running"):
            env.rollout_finish()
        env.rollout_start(actor, SHORT + 2, seed=3)
        with pytest.raises(RuntimeError, match="already running"):
            env.rollout_start(actor, 1)
        assert len(env.worker_cpu_seconds()) == 2  # answered after the rollout's parts
        started = env.rollout_finish()
        expected = blocking.rollout(actor, SHORT + 2, seed=3)
        for name in ("observations", "actions", "log_probs", "rewards", "dones", "time_outs"):
            assert torch.equal(getattr(started, name), getattr(expected, name)), name
        assert started.logs == expected.logs
        # a step and a rollout in flight: the step waits too, and the rollout is kept
        env.rollout_start(actor, 2, seed=4)
        obs = env.step(_walk(3))[0][OBSERVATION_GROUP]
        assert env.rollout_finish().observations.shape == (3, 3, RACING.size)
        assert torch.isfinite(obs).all()
        env.rollout_start(actor, 2)  # closing with a rollout in flight ends it first
    finally:
        env.close()
        blocking.close()
    assert env._pending is None


def test_a_short_ppo_run_writes_a_checkpoint_that_loads_as_a_policy(tmp_path):
    net = {"class_name": "MLPModel", "hidden_dims": [16, 16], "activation": "elu",
           "obs_normalization": True}
    cfg = {"num_steps_per_env": 8, "save_interval": 1,
           "obs_groups": {"actor": [OBSERVATION_GROUP], "critic": [OBSERVATION_GROUP]},
           "algorithm": {"class_name": "PPO", "learning_rate": 3e-4, "num_learning_epochs": 1,
                         "num_mini_batches": 1, "schedule": "fixed", "entropy_coef": 0.0},
           "actor": {**net, "distribution_cfg": {"class_name": "GaussianDistribution",
                                                 "init_std": 0.3, "std_type": "scalar"}},
           "critic": net}
    env = RslRlVecEnv("racing", num_envs=2, seed=0, max_steps=SHORT)
    runner = OnPolicyRunner(env, cfg, str(tmp_path), "cpu")
    runner.learn(num_learning_iterations=2)
    env.close()
    write_metadata(tmp_path, task="racing", activation="elu")
    checkpoints = sorted(tmp_path.glob("model_*.pt"))
    assert checkpoints
    policy = load_policy(checkpoints[-1], task="racing")
    # a real first observation: the space's samples (+-50 m) saturate every action
    obs = RslRlVecEnv("racing", num_envs=1, seed=3).get_observations()[OBSERVATION_GROUP]
    obs = obs[0].numpy()
    action = np.asarray(policy.act(obs))
    assert action.shape == (3,) and np.isfinite(action).all()
    # the loaded policy is the runner's own inference policy (the Gaussian's mean), clipped
    # into the action box as the environment clips it
    inference = runner.get_inference_policy("cpu")
    with torch.inference_mode():
        expected = inference(TensorDict({OBSERVATION_GROUP: torch.from_numpy(obs)[None]},
                                        batch_size=[1]))
    expected = np.asarray(expected)[0]
    np.testing.assert_allclose(action, np.clip(expected, -1.0, 1.0), rtol=1e-5, atol=1e-6)


def test_finished_episodes_are_drained_with_their_reward_terms_and_memory_is_freed():
    env = RslRlVecEnv("racing", num_envs=2, workers=1, seed=0, max_steps=SHORT)
    name = env._memory.name
    try:
        for _ in range(SHORT):
            _, _, _, extras = env.step(_walk(2))
        episodes = env.drain_episodes()
        assert len(episodes) == 2 and env.drain_episodes() == []
        assert [e["episode_steps"] for e in episodes] == [SHORT, SHORT]
        terms = {k for k in extras["log"] if k.startswith("/episode_reward/")}
        assert "/episode_reward/forward" in terms
        assert extras["log"]["/episode/return"] == pytest.approx(
            np.mean([e["episode_return"] for e in episodes]), rel=1e-6)
        assert len(env.worker_cpu_seconds()) == 1
    finally:
        env.close()
    from multiprocessing import shared_memory

    with pytest.raises(FileNotFoundError):  # the block was unlinked
        shared_memory.SharedMemory(name=name)
