"""``soccer-marl train ... --algo trpo|ddpg|sac``: Stable-Baselines3 learners through the trainer's
configs, curriculum, progress rows, checkpoints, resume, run card and exports. Tiny runs of each
algorithm write checkpoints (DDPG's and SAC's with the replay buffer) and a run card; their
exports and checkpoints load through ``policies.loading`` and act as the model does; ``--resume``
continues the step count, the optimisers, the replay buffer, the normaliser and the curriculum,
also after ``kill -9``; bad configs end the command with one line."""

from __future__ import annotations

import io
import json
import re
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

pytest.importorskip("stable_baselines3", reason="stable-baselines3 is optional: pip install -e "
                                                "'.[clients]'")
pytest.importorskip("sb3_contrib", reason="sb3-contrib is optional: pip install -e '.[clients]'")

from stable_baselines3 import PPO, SAC, TD3  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from policies.loading import PolicyFileError, detect_format, load_policy  # noqa: E402
from soccer_marl import cli  # noqa: E402
from soccer_marl.envs.single_agent import SingleAgentEnv  # noqa: E402
from soccer_marl.training import checkpoints, curves  # noqa: E402
from soccer_marl.training.config import ConfigError, load_config  # noqa: E402
from soccer_marl.training.sb3 import Sb3Trainer, latest_checkpoint, read_checkpoint  # noqa: E402
from soccer_marl.training.trainer import plan_run, train  # noqa: E402

#: Tiny settings per algorithm: 16-unit nets, small buffers, updates from the first steps.
TINY = {
    "trpo": {"num_envs": 2, "num_steps_per_env": 12,
             "trpo": {"batch_size": 12, "n_critic_updates": 1, "cg_max_steps": 3}},
    "ddpg": {"num_envs": 1, "num_steps_per_env": 20,
             "ddpg": {"buffer_size": 400, "learning_starts": 10, "batch_size": 16,
                      "layer_norm": True, "critic_l2": 0.01, "learning_rate": 1e-4,
                      "critic_learning_rate": 2e-3, "train_freq": 2, "gradient_steps": 1}},
    "sac": {"num_envs": 1, "num_steps_per_env": 20,
            "sac": {"buffer_size": 400, "learning_starts": 10, "batch_size": 16}},
}
RELU = {"actor": {"hidden_dims": [16, 16], "activation": "relu"},
        "critic": {"hidden_dims": [16, 16], "activation": "relu"}}
TANH = {"actor": {"hidden_dims": [16, 16]}, "critic": {"hidden_dims": [16, 16]}}
#: The dribble curriculum moves at 12, 24 and 36 steps; the opponent runs from step 20.
CURRICULUM = {"spawn_steps": [12, 24, 36], "opponent_steps": [20]}


def _config(tmp_path: Path, algo: str, task: str = "racing", name: str = "tiny.yaml",
            iterations: int = 2, **extra) -> Path:
    data = {"task": task, "algo": algo, "env": {"max_steps": 8}, "workers": 0,
            "save_interval": 1, **(TANH if algo == "trpo" else RELU), **TINY[algo], **extra}
    data["total_steps"] = iterations * data["num_envs"] * data["num_steps_per_env"]
    (tmp_path / name).write_text(yaml.safe_dump(
        {**data, "curriculum": CURRICULUM} if task == "dribble" else data))
    return tmp_path / name


def _quiet(line: str) -> None:
    """Drop the trainer's lines."""


def _observations(task: str, count: int = 12) -> np.ndarray:
    """Real observations: an episode of random requests."""
    env = SingleAgentEnv(task=task, normalized_actions=True)
    obs, _ = env.reset(seed=7)
    env.action_space.seed(7)
    rows = []
    for _ in range(count):
        rows.append(obs)
        obs, *_ = env.step(env.action_space.sample())
    env.close()
    return np.asarray(rows, dtype=np.float32)


def _model_actions(trainer: Sb3Trainer, obs: np.ndarray) -> np.ndarray:
    """The model's deterministic actions, its observation normaliser applied as in training."""
    normalize = getattr(trainer.venv, "normalize_obs", None)
    actions, _ = trainer.model.predict(normalize(obs) if normalize else obs, deterministic=True)
    return actions


@pytest.mark.parametrize("algo", ["trpo", "ddpg", "sac"])
def test_a_tiny_run_checkpoints_exports_and_resumes(tmp_path, algo):
    config_file = _config(tmp_path, algo)
    run = tmp_path / "run"
    obs = _observations("racing")
    with Sb3Trainer(load_config(config_file), run, log=_quiet) as trainer:
        trainer.prepare()
        card = trainer.run()
        expected = _model_actions(trainer, obs)
        model = trainer.model
        saved_optimizer = {k: v.clone() for k, v in next(iter(
            model.policy.optimizer.state_dict()["state"].values())).items()} \
            if algo == "trpo" else None
        buffer_pos = None if algo == "trpo" else model.replay_buffer.pos
        mean = trainer.venv.obs_rms.mean.copy()
    steps = 2 * load_config(config_file).batch_size
    assert sorted(checkpoints.checkpoints(run, ".zip")) == [0, 1]
    assert (card["iterations"], card["steps"], card["checkpoint"]) == (2, steps, "model_1.zip")
    saved = yaml.safe_load((run / "run.yaml").read_text())
    assert saved["config"]["algo"] == algo and algo in saved["config"]
    assert "algorithm" not in saved["config"]  # PPO's block: not this run's
    assert saved["versions"]["stable-baselines3"] != "missing" and saved["steps_per_second"] > 0
    rows = curves.read_rows(run / curves.PROGRESS)
    assert [r["iteration"] for r in rows] == [0, 1] and rows[-1]["steps"] == steps
    assert all(0 < r["env_seconds"] < r["iteration_seconds"] and r["update_seconds"] is None
               for r in rows)
    assert rows[0]["learning_rate"] == pytest.approx({"trpo": 1e-3, "ddpg": 1e-4,
                                                      "sac": 3e-4}[algo])
    assert list(run.glob("events.out.tfevents.*"))
    if algo != "trpo":  # the replay buffer of the latest checkpoint only
        assert sorted(p.name for p in run.glob("replay_*.pkl")) == ["replay_1.pkl"]
    # the exports and the checkpoint itself act as the model does, on real observations
    for name in ("policy.pt", "policy.onnx", "model_1.zip"):
        policy = load_policy(run / name, task="racing")
        assert policy.format == detect_format(run / name)
        np.testing.assert_allclose(policy.act_batch(obs), expected, atol=1e-5, err_msg=name)
    # --resume with a larger budget: the step count, optimiser, buffer, normaliser go on
    config, run_dir, resume = plan_run("racing", config_file, {"total_steps": steps * 3 // 2},
                                       None, run)
    assert resume and config.iterations == 3
    with Sb3Trainer(config, run_dir, resume=True, log=_quiet) as trainer:
        trainer.prepare()
        assert trainer.start_iteration == 2 and trainer.steps == steps
        assert trainer.model.num_timesteps == steps
        np.testing.assert_array_equal(trainer.venv.obs_rms.mean, mean)
        if algo == "trpo":
            state = next(iter(trainer.model.policy.optimizer.state_dict()["state"].values()))
            assert torch.equal(state["exp_avg"], saved_optimizer["exp_avg"])
        else:
            assert trainer.model.replay_buffer.pos == buffer_pos > 0
        card = trainer.run()
    assert card["steps"] == steps * 3 // 2 and card["resumes"] == 1
    assert [r["iteration"] for r in curves.read_rows(run / curves.PROGRESS)] == [0, 1, 2]


def test_ddpg_has_the_original_options():
    """Layer norm in actor and critic, the critic's own learning rate, L2 on its hidden weights
    only (SB3 has one learning rate and no layer norm for DDPG)."""
    from soccer_marl.training.sb3 import build_model, make_vec_env

    config = load_config(None, task="racing", algo="ddpg", workers=0, num_envs=1,
                         num_steps_per_env=20, env={"max_steps": 8}, **RELU,
                         ddpg=TINY["ddpg"]["ddpg"])
    venv, _ = make_vec_env(config, {"normalized_actions": True, "max_steps": 8})
    try:
        model = build_model(config, venv)
        model.learn(40)
        policy = model.policy
        assert any(isinstance(m, torch.nn.LayerNorm) for m in policy.actor.mu)
        assert any(isinstance(m, torch.nn.LayerNorm) for m in policy.critic.qf0)
        assert {g["lr"] for g in policy.critic.optimizer.param_groups} == {2e-3}
        assert {g["lr"] for g in policy.actor.optimizer.param_groups} == {1e-4}
        decayed, rest = policy.critic.optimizer.param_groups
        assert decayed["weight_decay"] == 0.01 and rest["weight_decay"] == 0
        assert [tuple(p.shape) for p in decayed["params"]] == [(16, 10), (16, 16)]
    finally:
        venv.close()


def test_dribble_curriculum_over_a_worker_and_resume(tmp_path):
    """TRPO with one copy in a worker process (SubprocVecEnv): the curriculum moves by steps,
    reaches the copy, is logged, and continues after --resume."""
    config_file = _config(tmp_path, "trpo", task="dribble", num_envs=1, workers=1,
                          iterations=2)  # 12 steps per iteration
    run = tmp_path / "run"
    lines: list[str] = []
    with Sb3Trainer(load_config(config_file), run, log=lines.append) as trainer:
        trainer.prepare()
        trainer.run()
        (_, info), = trainer.venv.env_method("reset")  # the copy's curriculum
        assert info["curriculum/spawn_level"] == 2 and info["curriculum/steps"] == 24
    changes = curves.read_rows(run / curves.CURRICULUM_LOG)
    assert [(c["steps"], c["reason"]) for c in changes] == [(0, "start"), (12, "steps"),
                                                            (24, "steps")]
    assert any("curriculum at step 12 (steps): c=0.2 f=1 frozen -> c=0.6" in s for s in lines)
    saved = read_checkpoint(run / "model_1.zip")["training"]["curriculum"]
    lines.clear()
    config, run_dir, resume = plan_run("dribble", None, {"total_steps": 48}, None, run,
                                       algo="trpo")
    card = train(config, run_dir, resume=resume, log=lines.append)
    assert lines[0].startswith(f"resumed {run} from model_1.zip: iteration 3, 24 steps, "
                               f"curriculum c=1 f=0.7 scripted"), lines[0]
    assert saved["steps"] == 24 and card["curriculum"]["steps"] == 48
    rows = curves.read_rows(run / curves.PROGRESS)
    assert [r["curriculum"]["spawn_level"] for r in rows] == [1, 2, 3, 3]
    assert [r["curriculum"]["opponent_stage"] for r in rows] == ["frozen", "scripted",
                                                                 "scripted", "scripted"]


def test_kill_9_mid_run_then_resume_from_the_last_complete_checkpoint(tmp_path, kill_9_when,
                                                                     capsys):
    config_file = _config(tmp_path, "ddpg", iterations=40)  # 20 steps per iteration
    run = tmp_path / "run"
    kill_9_when(["train", "racing", "--algo", "ddpg", "--config", str(config_file), "--out",
                 str(run)], run / "model_2.zip")
    assert not (run / "run.yaml").exists()  # it did not finish
    last, path = latest_checkpoint(run, off_policy=True)
    # what a kill between the replay buffer and its checkpoint leaves is passed over
    (run / f"replay_{last + 1}.pkl").write_bytes(b"torn")
    assert latest_checkpoint(run, off_policy=True) == (last, path)
    budget = 20 * (last + 3)  # two iterations more
    assert cli.main(["train", "racing", "--resume", str(run), "--steps", str(budget)]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert f"from model_{last}.zip: iteration {last + 2}, {20 * (last + 1)} steps" in first
    assert [row["iteration"] for row in curves.read_rows(run / curves.PROGRESS)] == list(
        range(last + 3))  # no gap, no repeat
    assert yaml.safe_load((run / "run.yaml").read_text())["resumes"] == 1
    assert sorted(p.name for p in run.glob("replay_*.pkl")) == [f"replay_{last + 2}.pkl"]


# -- policies.loading on Stable-Baselines3 models -------------------------------------------------
def test_plain_sb3_models_load_with_their_activation(tmp_path):
    """Models saved by SB3 itself (no soccer-marl entry): the actor of PPO, TD3 and SAC, the
    activation from policy_kwargs (else SB3's default), sampling only from PPO's Gaussian."""
    venv = DummyVecEnv([lambda: SingleAgentEnv(task="racing", normalized_actions=True)])
    obs = _observations("racing")
    try:
        models = {"ppo": PPO("MlpPolicy", venv, n_steps=16, batch_size=16, seed=0,
                             policy_kwargs={"activation_fn": torch.nn.ReLU,
                                            "net_arch": [16, 8]}),
                  "td3": TD3("MlpPolicy", venv, buffer_size=10, seed=0,
                             policy_kwargs={"net_arch": [16]}),
                  "sac": SAC("MlpPolicy", venv, buffer_size=10, seed=0,
                             policy_kwargs={"net_arch": [16, 16]})}
        for name, model in models.items():
            model.save(tmp_path / f"{name}.zip")
            policy = load_policy(tmp_path / f"{name}.zip", task="racing")
            assert policy.format == "sb3" and policy.input_size == 7
            expected, _ = model.predict(obs, deterministic=True)
            np.testing.assert_allclose(policy.act_batch(obs), expected, atol=1e-5, err_msg=name)
    finally:
        venv.close()
    sampled = load_policy(tmp_path / "ppo.zip", task="racing", deterministic=False, seed=1)
    assert not np.allclose(sampled.act_batch(obs), load_policy(tmp_path / "ppo.zip").act_batch(obs))
    with pytest.raises(ValueError, match="mean action"):
        load_policy(tmp_path / "sac.zip", deterministic=False)
    with pytest.raises(PolicyFileError, match="takes observations of size 7, expected 17"):
        load_policy(tmp_path / "td3.zip", task="dribble")


def _rewrite(source: Path, target: Path, name: str, data: bytes) -> Path:
    """``source`` with its entry ``name`` replaced by (or added as) ``data``."""
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w") as new:
        for item in old.namelist():
            if item != name:
                new.writestr(item, old.read(item))
        new.writestr(name, data)
    return target


def test_broken_sb3_models_are_refused_at_load(tmp_path):
    venv = DummyVecEnv([lambda: SingleAgentEnv(task="racing", normalized_actions=True)])
    try:
        SAC("MlpPolicy", venv, buffer_size=10, policy_kwargs={"net_arch": [8]}).save(
            tmp_path / "sac.zip")
    finally:
        venv.close()
    with zipfile.ZipFile(tmp_path / "sac.zip") as archive:
        state = torch.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)

    def pth(changed: dict) -> bytes:
        buffer = io.BytesIO()
        torch.save(changed, buffer)
        return buffer.getvalue()

    cases = {
        "nan.zip": ("policy.pth", pth({**state, "actor.mu.weight": state["actor.mu.weight"] *
                                       float("nan")}), "actor.mu.weight holds NaN"),
        "chain.zip": ("policy.pth", pth({**state, "actor.mu.weight": torch.zeros(3, 5)}),
                      "do not chain"),
        "critic.zip": ("policy.pth", pth({k: v for k, v in state.items()
                                          if k.startswith("critic")}), "without a supported actor"),
        "junk.zip": ("policy.pth", b"not torch", "policy.pth cannot be read"),
        "data.zip": ("data", b"{not json", "data entry is not JSON"),
        "normaliser.zip": ("soccer_marl.json", json.dumps({"observation_normalizer": {
            "mean": [float("nan")] * 7, "var": [1.0] * 7, "epsilon": 1e-8, "clip": 5.0}}).encode(),
            "normaliser's mean holds NaN"),
        "short.zip": ("soccer_marl.json", b'{"observation_normalizer": {"mean": [0.0]}}',
                      "observation_normalizer is malformed"),
        "meta.zip": ("soccer_marl.json", b'{"soccer_marl": {"task": "dribble"}}',
                     "is a dribble policy (its metadata), not racing"),
    }
    for name, (entry, data, message) in cases.items():
        path = _rewrite(tmp_path / "sac.zip", tmp_path / name, entry, data)
        with pytest.raises(PolicyFileError, match=re.escape(message)) as err:
            load_policy(path, task="racing")
        assert str(path) in str(err.value) and "\n" not in str(err.value), name


# -- configs and errors ---------------------------------------------------------------------------
def test_shipped_configs_and_the_algo_option(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the default run folders are relative: runs/train/...
    for algo in ("trpo", "ddpg", "sac"):
        for task in ("racing", "dribble"):
            config, run_dir, resume = plan_run(task, None, {}, None, None, algo=algo)
            assert config.algo == algo and config.task == task and not resume
            assert run_dir == Path(f"runs/train/{algo}-{task}-seed0")
    trpo = load_config("train/trpo-racing-paper.yaml")
    assert trpo.batch_size == 2048 and trpo.actor.hidden_dims == (32, 32)
    assert (trpo.trpo.target_kl, trpo.trpo.cg_max_steps, trpo.trpo.cg_damping,
            trpo.trpo.gae_lambda, trpo.trpo.n_critic_updates, trpo.trpo.learning_rate) == (
        0.01, 10, 0.1, 0.98, 5, 1e-3)
    ddpg = load_config("train/ddpg-dribble-paper.yaml")
    d = ddpg.ddpg
    assert ddpg.actor.hidden_dims == (64, 64) and ddpg.actor.activation == "relu" and d.layer_norm
    assert (d.learning_rate, d.critic_learning_rate, d.critic_l2, d.batch_size, d.gamma, d.tau,
            d.buffer_size, d.noise, d.noise_std) == (1e-4, 1e-3, 1e-2, 64, 0.99, 0.01, 10**6,
                                                     "normal", 0.2)
    assert ddpg.total_steps == 1_700_000 and ddpg.curriculum.mode == "steps"
    config, _, _ = plan_run("racing", None, {}, None, None)  # --algo left out: PPO as before
    assert config.algo == "ppo"


def test_bad_configs_give_one_line_errors(tmp_path, cli_error):
    def write(name: str, text: str) -> str:
        (tmp_path / name).write_text(text)
        return str(tmp_path / name)

    typo = write("typo.yaml", "algo: trpo\ntrpo: {target_k: 0.02}\n")
    cli_error(["train", "racing", "--config", typo], "unknown key 'trpo.target_k'",
              "did you mean 'trpo.target_kl'")
    trpo = write("trpo.yaml", "algo: trpo\nworkers: 0\n")
    cli_error(["train", "racing", "--algo", "ddpg", "--config", trpo],
              "is a trpo config, not ddpg (--algo ddpg)")
    cli_error(["train", "racing", "--algo", "sac", "--config", "train/ppo-racing.yaml"],
              "is a ppo config, not sac")
    block = write("block.yaml", "algo: ddpg\nalgorithm: {learning_rate: 0.001}\n")
    cli_error(["train", "racing", "--config", block],
              "'algorithm' holds ppo's settings", "ddpg's go under 'ddpg'")
    cli_error(["train", "racing", "--algo", "trpo", "--envs", "4"],
              "workers (2) must be 0 or num_envs (4)", "one copy per process")
    freq = write("freq.yaml", "algo: sac\nworkers: 0\nnum_steps_per_env: 10\n"
                              "sac: {train_freq: 4}\n")
    cli_error(["train", "racing", "--config", freq], "multiple of sac.train_freq (4)")
    entropy = write("entropy.yaml", "algo: sac\nworkers: 0\nsac: {ent_coef: lots}\n")
    cli_error(["train", "racing", "--config", entropy], "ent_coef must be 'auto'")
    with pytest.raises(ConfigError, match="std_type must be 'log' for trpo"):
        load_config(None, algo="trpo", workers=0, actor={"std_type": "scalar"})
    with pytest.raises(ConfigError, match="actor.activation and critic.activation"):
        load_config(None, algo="ddpg", workers=0, actor={"activation": "relu"})
    run = tmp_path / "run"
    train(load_config(_config(tmp_path, "sac", iterations=1)), run, log=_quiet)
    cli_error(["train", "racing", "--algo", "trpo", "--resume", str(run)],
              "is a sac config, not trpo")
    (run / "replay_0.pkl").unlink()
    cli_error(["train", "racing", "--resume", str(run), "--steps", "40"],
              "no checkpoint (model_<iteration>.zip with its replay_<iteration>.pkl)")


def test_max_minutes_stops_an_sb3_run_at_an_iteration_end(tmp_path):
    """max_minutes ends an SB3 run after the iteration that passes it, checkpointed there."""
    config_file = _config(tmp_path, "sac", iterations=3, max_minutes=1e-6)
    run = tmp_path / "run"
    with Sb3Trainer(load_config(config_file), run, log=_quiet) as trainer:
        trainer.prepare()
        card = trainer.run()
    assert (card["iterations"], card["stopped"], card["checkpoint"]) == (1, "max_minutes",
                                                                         "model_0.zip")
    assert card["steps"] == load_config(config_file).batch_size

