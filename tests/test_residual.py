"""Residual learners (``policies.residual``, the environment's ``action_base``): a zero
correction plays as the base does, the correction adds to the base's request in both places
(the environment and a loaded policy file), a residual run starts at its base and its exports
load as residuals on it, and bad bases are errors that name them."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
import yaml

import soccer_marl
from policies import Frozen, GoStraight, ScriptedDribbler, load_policy, make_policy
from policies.loading import TORCHSCRIPT_METADATA, PolicyFileError
from policies.residual import Residual
from policies.shipped import shipped_file
from soccer_marl import rollout
from soccer_marl.training.trainer import Trainer
from soccer_marl.walking.params import REQUEST_LIMITS


class Constant:
    """A correction policy with a fixed (normalized) action."""

    normalized = True

    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float32)
        self.resets = 0

    def reset(self):
        self.resets += 1

    def act(self, observation):
        return self.action


def _trajectory(env, policy, seed):
    positions = []
    episode = rollout.play(env, {"blue": policy}, seed=seed,
                           on_step=lambda step: positions.append(env.task.state().copy()))
    return episode, np.asarray(positions)


def test_a_zero_correction_plays_exactly_as_the_base():
    plain = soccer_marl.parallel_env(task="dribble", opponent="pursuer", max_steps=150)
    residual = soccer_marl.parallel_env(task="dribble", opponent="pursuer", max_steps=150,
                                        action_base="scripted", normalized_actions=True)
    a, path_a = _trajectory(plain, ScriptedDribbler(), seed=3)
    b, path_b = _trajectory(residual, Constant([0.0, 0.0, 0.0]), seed=3)
    assert a.steps == b.steps and a.infos["blue"]["outcome"] == b.infos["blue"]["outcome"]
    np.testing.assert_array_equal(path_a, path_b)


def test_the_environment_adds_the_correction_to_the_bases_request():
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen", action_base="go-straight",
                                   normalized_actions=True)
    env.reset(seed=0)
    env.step({"blue": np.array([-0.5, 0.5, 2.0])})  # 2.0: clipped into the limit first
    ux, uy, ut = env._requests[0]
    assert ux == pytest.approx(0.5 - 0.5 * REQUEST_LIMITS[0])
    assert uy == pytest.approx(0.5 * REQUEST_LIMITS[1])
    assert ut == pytest.approx(REQUEST_LIMITS[2])


def test_the_correction_term_is_the_corrections_squared_fractions_and_off_until_weighted():
    from soccer_marl.training.config import load_config

    def first_step(**reward):
        env = soccer_marl.parallel_env(task="dribble", opponent="frozen", action_base="scripted",
                                       normalized_actions=True, **({"reward": reward} if reward
                                                                   else {}))
        env.reset(seed=0)
        info = env.step({"blue": np.array([0.5, -0.5, 2.0])})[4]["blue"]  # 2.0: clipped to 1
        env.close()
        return info

    default = first_step()
    assert default["reward_raw/correction"] == pytest.approx(0.25 + 0.25 + 1.0)
    assert default["reward/correction"] == 0.0
    shipped = load_config("train/ppo-dribble.yaml").env["reward"]
    charged = first_step(**shipped)
    weight = shipped["robust"]["correction"]
    assert weight < 0 and charged["reward/correction"] == pytest.approx(weight * 1.5)
    paper = load_config("train/ppo-dribble-paper.yaml").env["reward"]
    assert first_step(**paper)["reward/correction"] == 0.0
    plain = soccer_marl.parallel_env(task="dribble", opponent="frozen")  # no base: no term
    plain.reset(seed=0)
    assert plain.step({"blue": np.array([0.5, 0.2, 1.0])})[4]["blue"][
        "reward_raw/correction"] == 0.0


def test_residual_act_is_the_sum_clipped_per_part_and_resets_both():
    correction = Constant([0.5, -2.0, 0.1])
    policy = Residual(GoStraight(0.8), correction)
    a = policy.act(np.zeros(17))
    lx, ly, lt = REQUEST_LIMITS
    np.testing.assert_allclose(a, [lx, -ly, 0.1 * lt], rtol=1e-6)  # 0.8 + 0.45: clipped
    policy.reset()
    assert correction.resets == 1
    assert not policy.normalized


def test_residual_act_batch_keeps_one_base_memory_per_row():
    env = soccer_marl.parallel_env(task="dribble", opponent="blocker")
    rows = [env.reset(seed=s)[0]["blue"] for s in range(3)]
    batch = Residual(ScriptedDribbler(), Constant([0.1, 0.0, 0.0])).act_batch(np.stack(rows))
    for row, action in zip(rows, batch, strict=True):
        single = Residual(ScriptedDribbler(), Constant([0.1, 0.0, 0.0]))
        np.testing.assert_allclose(single.act(row), action, rtol=1e-6)


def test_bad_bases_are_errors_that_name_them():
    with pytest.raises(ValueError, match="action_base: unknown policy 'scriptd'"):
        soccer_marl.parallel_env(task="dribble", action_base="scriptd")
    with pytest.raises(ValueError, match="action_base: 3 matches none of str"):
        soccer_marl.parallel_env(task="dribble", action_base=3)
    with pytest.raises(ValueError, match="correction .* is not a policy"):
        Residual(Frozen(), object())
    with pytest.raises(ValueError, match="no correction policy"):
        Residual(Frozen()).act(np.zeros(17))


def _tiny_residual_run(tmp_path, task="dribble", base="scripted"):
    data = {"task": task, "env": {"max_steps": 12, "action_base": base},
            "num_envs": 2, "num_steps_per_env": 8, "save_interval": 1, "workers": 0,
            "total_steps": 16, "opponent": "frozen",
            "actor": {"hidden_dims": [16, 16], "init_std": 0.2},
            "critic": {"hidden_dims": [16, 16]},
            "algorithm": {"num_learning_epochs": 1, "num_mini_batches": 2}}
    path = tmp_path / "residual.yaml"
    path.write_text(yaml.safe_dump(data))
    from soccer_marl.training.config import load_config
    return load_config(str(path))


def test_a_residual_run_starts_at_its_base_and_exports_load_as_residuals(tmp_path):
    config = _tiny_residual_run(tmp_path)
    with Trainer(config, tmp_path / "run", log=lambda _: None) as trainer:
        trainer.prepare()
        actor = trainer.runner.alg.actor
        last = [m for m in actor.mlp.modules() if isinstance(m, torch.nn.Linear)][-1]
        assert not last.weight.any() and not last.bias.any()
        trainer.run()
    meta = json.loads((tmp_path / "run" / "policy_meta.json").read_text())
    assert meta["action_base"] == "scripted"
    for name in ("policy.pt", "policy.onnx", "model_0.pt"):
        policy = make_policy(str(tmp_path / "run" / name), task="dribble")
        assert isinstance(policy, Residual) and isinstance(policy.base, ScriptedDribbler)
        assert policy.input_size == 17  # the network's attributes show through
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen", max_steps=20)
    episode = rollout.play(env, {"blue": policy}, seed=0)
    assert episode.steps > 0


def test_a_policy_file_naming_an_unknown_base_is_refused(tmp_path):
    path = tmp_path / "policy.pt"
    meta = {"task": "dribble", "normalized_actions": True, "action_base": "no-such-base"}
    torch.jit.save(torch.jit.script(torch.nn.Linear(17, 3)), str(path),
                   _extra_files={TORCHSCRIPT_METADATA: json.dumps(meta)})
    with pytest.raises(PolicyFileError, match="action_base 'no-such-base' is not a policy"):
        load_policy(path, task="dribble")


def test_a_residual_config_with_its_own_action_limits_is_refused(tmp_path):
    from soccer_marl.training.config import load_config

    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"task": "dribble", "env": {
        "action_base": "scripted", "action_limits": [0.5, 0.2, 2.0]}}))
    with pytest.raises(ValueError, match="action_base with env.action_limits"):
        load_config(str(path))


def _with(config, **changes):
    import dataclasses

    return dataclasses.replace(config, **changes)


def test_a_run_started_from_the_shipped_dribbler_acts_as_it(tmp_path):
    config = _with(_tiny_residual_run(tmp_path), init_policy="ppo-dribble",
                   actor=_with(_tiny_residual_run(tmp_path).actor, hidden_dims=[64, 64]))
    with Trainer(config, tmp_path / "run", log=lambda _: None) as trainer:
        trainer.prepare()
        actor = trainer.runner.alg.actor
        shipped = torch.jit.load(str(shipped_file("ppo-dribble")))
        obs = torch.randn(5, 17)
        from tensordict import TensorDict

        mean = actor(TensorDict({"policy": obs}, batch_size=[5]), stochastic_output=False)
        assert torch.allclose(mean, shipped(obs), atol=1e-6)
        critic = trainer.runner.alg.critic.state_dict()
        assert torch.equal(critic["obs_normalizer._mean"],
                           shipped.state_dict()["obs_normalizer._mean"])


def _prepare(config, folder):
    with Trainer(config, folder, log=lambda _: None) as trainer:
        trainer.prepare()


def test_a_start_policy_that_does_not_fit_is_refused_by_name(tmp_path):
    config = _tiny_residual_run(tmp_path)  # 16-unit layers: ppo-dribble's are 64
    with pytest.raises(ValueError, match="does not fit the configured actor"):
        _prepare(_with(config, init_policy="ppo-dribble"), tmp_path / "a")
    plain = _with(config, env={"max_steps": 12}, init_policy="ppo-dribble",
                  actor=_with(config.actor, hidden_dims=[64, 64]))
    with pytest.raises(ValueError, match="action_base 'scripted', the run's env.action_base "
                                         "is None"):
        _prepare(plain, tmp_path / "b")
    with pytest.raises(FileNotFoundError, match="neither a shipped policy"):
        _prepare(_with(config, init_policy="ppo-dribbel"), tmp_path / "c")


def test_a_game_residual_corrects_the_walk_and_the_kick_of_its_base():
    from policies import ScriptedPlayer
    from soccer_marl.skills import KickSkill
    from soccer_marl.tasks.game import game_layout

    obs = np.zeros(game_layout(1).size, dtype=np.float32)
    residual = Residual(ScriptedPlayer(), skill=KickSkill())
    base = ScriptedPlayer().act(obs)
    assert base[3] == -1.0  # the scripted player's "no kick", a whole unit below the threshold
    request, kick = residual.command(obs, np.zeros(5), True, "blue")
    assert request == pytest.approx(tuple(base[:3])) and kick is None  # zero: the base's
    residual.reset()
    _, kick = residual.command(obs, [0.0, 0.0, 0.0, 0.5, 0.0], True, "blue")
    assert kick is None  # -1 + 2 x 0.5 = 0: not above the threshold, no kick
    residual.reset()
    _, kick = residual.command(obs, [0.0, 0.0, 0.0, 0.8, 0.4], True, "blue")
    assert kick == pytest.approx(0.4 * KickSkill().max_direction)  # -1 + 1.6: a kick, turned


def test_a_game_residual_run_trains_and_its_export_plays_the_game(tmp_path):
    from policies import ScriptedPlayer

    config = _tiny_residual_run(tmp_path, task="game", base="scripted-player")
    with Trainer(config, tmp_path / "run", log=lambda _: None) as trainer:
        trainer.run()
    policy = make_policy(str(tmp_path / "run" / "policy.pt"), task="game")
    assert isinstance(policy, Residual) and isinstance(policy.base, ScriptedPlayer)
    assert policy.correction.action_size == 5 and policy.act(np.zeros(26)).shape == (5,)
    env = soccer_marl.parallel_env(task="game", opponent="keeper", max_steps=20)
    assert rollout.play(env, {"blue": policy}, seed=0).steps > 0


def test_a_game_residual_keeps_its_bases_kicks_under_a_walk_only_correction():
    from policies import ScriptedPlayer
    from soccer_marl.skills import KickSkill
    from soccer_marl.tasks.game import game_layout

    obs = np.zeros(game_layout(1).size, dtype=np.float32)

    class Kicker(ScriptedPlayer):
        def act(self, observation):
            return np.array([0.1, 0.0, 0.0, 1.0, 0.2], dtype=np.float32)

    residual = Residual(Kicker(), skill=KickSkill())
    request, kick = residual.command(obs, np.zeros(3), True, "blue")  # a walk's correction
    assert kick == pytest.approx(0.2) and request[0] == pytest.approx(0.1)
    rows = np.stack([obs, obs + 0.1])
    played = Residual(Kicker(), Constant([0.5, 0.0, 0.0, -0.25, 0.0]), skill=KickSkill())
    batch = played.act_batch(rows)
    assert batch.shape == (2, 5)
    np.testing.assert_allclose(batch, np.stack([played.act(o) for o in rows]), atol=1e-6)
    assert batch[0, 3] == pytest.approx(0.5)  # 1 + 2 x -0.25
