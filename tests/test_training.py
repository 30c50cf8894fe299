"""``soccer-marl train`` and ``soccer-marl plot``: short runs of both tasks write checkpoints,
curves, a run card and exports that act as the checkpoint does; ``--resume`` continues the
iteration count, the optimiser, the normaliser and the curriculum, also after ``kill -9``; bad
configs and checkpoints end the command with one line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from policies.loading import load_policy
from soccer_marl import cli
from soccer_marl.training import checkpoints, curves
from soccer_marl.training.config import ConfigError, load_config, runner_config
from soccer_marl.training.trainer import Trainer, plan_run, train

#: Tiny runs: 2 copies, 8 steps each per iteration, small nets, short episodes.
TINY = {"num_envs": 2, "num_steps_per_env": 8, "save_interval": 1,
        "actor": {"hidden_dims": [16, 16]}, "critic": {"hidden_dims": [16, 16]},
        "algorithm": {"num_learning_epochs": 1, "num_mini_batches": 2}}
#: The dribble curriculum moves at 16, 32 and 48 steps; the opponent runs from step 40.
CURRICULUM = {"spawn_steps": [16, 32, 48], "opponent_steps": [40]}


def _config(tmp_path: Path, task: str, name: str = "tiny.yaml", **extra) -> Path:
    data = {"task": task, "env": {"max_steps": 12}, **TINY, "total_steps": 32, "workers": 0,
            **extra}
    if task == "dribble":
        data["curriculum"] = CURRICULUM
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def _quiet(_: str) -> None:
    pass


def test_shipped_configs_load_and_map_onto_rsl_rl():
    for name in ("ppo-racing", "ppo-dribble", "ppo-dribble-scratch", "ppo-racing-paper",
                 "ppo-dribble-paper"):
        config = load_config(f"train/{name}.yaml")
        cfg = runner_config(config)
        assert cfg["algorithm"]["class_name"] == "PPO"
        assert cfg["actor"]["distribution_cfg"]["class_name"] == "GaussianDistribution"
        assert cfg["actor"]["hidden_dims"] == [64, 64] and cfg["actor"]["activation"] == "tanh"
    paper = load_config("train/ppo-racing-paper.yaml")
    assert paper.batch_size == 2048 and paper.batch_size // paper.algorithm.num_mini_batches == 64
    assert paper.algorithm.schedule == "linear" and runner_config(paper)["algorithm"][
        "schedule"] == "fixed"  # annealed by the trainer
    assert load_config("train/ppo-dribble-paper.yaml").total_steps == 1_700_000


def test_the_run_card_keeps_the_commit_the_run_started_from(tmp_path, monkeypatch):
    """Edits and commits made while a run trains do not change the card's commit: it is read
    when the run starts, and a resumed run keeps its first session's beside its own."""
    from soccer_marl.training import base

    commits = iter(["first", "second"])
    monkeypatch.setattr(base, "git_state", lambda: {"commit": next(commits), "dirty": False})
    config = load_config(_config(tmp_path, "racing", total_steps=16))
    assert train(config, tmp_path / "run", log=_quiet)["git"]["commit"] == "first"
    card = train(load_config(_config(tmp_path, "racing", total_steps=32)), tmp_path / "run",
                 resume=True, log=_quiet)
    assert card["git"]["commit"] == "first" and card["git_last_session"]["commit"] == "second"


def test_no_progress_leaves_out_only_the_line_per_iteration(tmp_path):
    lines: dict[bool, list[str]] = {True: [], False: []}
    for progress in (True, False):
        config = load_config(_config(tmp_path, "racing", total_steps=32))
        train(config, tmp_path / f"run-{progress}", log=lines[progress].append,
              progress=progress)
    per_iteration = [line for line in lines[True] if line.startswith("it ")]
    assert len(per_iteration) == 2
    assert lines[False] and not any(line.startswith("it ") for line in lines[False])
    assert any(line.startswith("done:") for line in lines[False])
    rows = (tmp_path / "run-False" / "progress.jsonl").read_text().splitlines()
    assert len(rows) == 2


@pytest.mark.parametrize(("task", "workers"), [("racing", 1), ("dribble", 0)])
def test_a_two_iteration_run_writes_checkpoints_a_run_card_and_exports(tmp_path, task, workers):
    config = load_config(_config(tmp_path, task, workers=workers))
    card = train(config, tmp_path / "run", log=_quiet)
    run = tmp_path / "run"
    assert sorted(checkpoints.checkpoints(run)) == [0, 1]
    assert card["iterations"] == 2 and card["steps"] == 32 and card["checkpoint"] == "model_1.pt"
    saved = yaml.safe_load((run / "run.yaml").read_text())
    assert saved["config"]["task"] == task and saved["seed"] == 0
    assert saved["git"]["commit"] and saved["steps_per_second"] > 0
    assert set(saved["results"]) >= {"mean_return", "mean_length", "success_rate"}
    rows = curves.read_rows(run / curves.PROGRESS)
    assert [r["iteration"] for r in rows] == [0, 1] and rows[-1]["steps"] == 32
    for r in rows:  # where each iteration's time went: the environment and PPO's update
        assert 0 < r["env_seconds"] < r["iteration_seconds"]
        assert 0 < r["update_seconds"] < r["iteration_seconds"] - r["env_seconds"] + 1e-3
    assert list(run.glob("events.out.tfevents.*"))
    # the exports act as the checkpoint does (the Gaussian's mean)
    policies = [load_policy(run / name, task=task) for name in ("model_1.pt", "policy.pt",
                                                                 "policy.onnx")]
    rng = np.random.default_rng(0)
    for _ in range(3):
        obs = rng.normal(size=policies[0].input_size).astype(np.float32) * 2
        expected = np.asarray(policies[0].act(obs))
        for policy in policies[1:]:
            np.testing.assert_allclose(np.asarray(policy.act(obs)), expected, atol=1e-5)
    if task == "dribble":
        changes = curves.read_rows(run / curves.CURRICULUM_LOG)
        assert [(c["steps"], c["reason"]) for c in changes] == [(0, "start"), (16, "steps"),
                                                                (32, "steps")]


def test_rows_count_the_episodes_since_the_curriculums_last_change(tmp_path):
    """The rows' figures are over the last 100 episodes, which span a change: each row says how
    many episodes of the window are the current stage's, kept over a checkpoint."""
    from soccer_marl.envs.infos import OUTCOMES
    from soccer_marl.training.base import BaseTrainer

    class Bookkeeping(BaseTrainer):
        def _push_curriculum(self) -> None:
            pass

        def _learning_rate(self) -> float:
            return 0.0

    config = load_config(_config(tmp_path, "dribble"))  # 16 steps an iteration
    episode = {"episode_return": 1.0, "episode_steps": 12, "episode_seconds": 1.2,
               "outcome": OUTCOMES.index("dribbled")}
    lines: list[str] = []
    trainer = Bookkeeping(config, tmp_path / "run", log=lines.append)
    trainer._start_fresh()
    trainer._make_curriculum(None)
    rows = [trainer._end_iteration(it, [episode] * n, None)
            for it, n in enumerate([3, 2, 4, 5, 2])]
    # the progress line says how many of the success rate's episodes are the stage's while
    # the window still mixes stages
    progress = [line for line in lines if line.startswith("it ")]
    assert len(progress) == 5 and all(" this stage)" in line for line in progress)
    assert "success 100% (5 this stage)" in progress[3]
    # the curriculum changes at the ends of the first three iterations (16, 32, 48 steps; the
    # opponent's at 40 with the third), then stays
    assert [r["curriculum"]["spawn_level"] for r in rows] == [1, 2, 3, 3, 3]
    assert [r["stage_episodes"] for r in rows] == [0, 0, 0, 5, 7]
    assert [r["episodes"] for r in rows] == [3, 5, 9, 14, 16]
    resumed = Bookkeeping(config, tmp_path / "run", resume=True, log=_quiet)
    resumed._restore(trainer._training_state())
    assert resumed.stage_episodes == 7


_SCRIPTED_STAGE = {"spawn_scale": 1.0, "opponent_spawn_scale": 1.0, "opponent_stage": "scripted"}


@pytest.mark.parametrize(("stage_episodes", "curriculum", "shown"), [
    (40, _SCRIPTED_STAGE, "success 55% (40 this stage)  speed"),
    (100, _SCRIPTED_STAGE, "success 55%  speed"),
    (40, None, "success 55%  speed")])
def test_progress_line_marks_a_success_rate_that_mixes_stages(stage_episodes, curriculum, shown):
    from soccer_marl.training.console import progress_line

    row = {"iteration": 9, "steps": 10_240, "steps_per_second": 900.0, "mean_return": 1.5,
           "mean_length": 120.0, "success_rate": 0.55, "speed": 0.7, "episodes": 100,
           "stage_episodes": stage_episodes, "curriculum": curriculum}
    assert shown in progress_line(row, 100, 102_400, 60.0)


def test_collection_in_the_workers_stores_what_rsl_rls_own_loop_stores(tmp_path):
    """With the copies in the trainer's process both collections sample from the same torch
    stream: the same actions, so the same storage, updates and weights, across episode ends
    (12-step episodes, 8-step rollouts) and the curriculum's changes."""
    weights = []
    for collection in ("workers", "learner"):
        config = load_config(_config(tmp_path, "dribble", collection=collection))
        card = train(config, tmp_path / collection, log=_quiet)
        assert card["iterations"] == 2
        model = torch.load(tmp_path / collection / "model_1.pt", weights_only=False)
        weights.append(model["actor_state_dict"])
    assert weights[0].keys() == weights[1].keys()
    for key, value in weights[0].items():
        torch.testing.assert_close(value, weights[1][key], msg=key)


def test_overlapped_collection_samples_each_rollout_one_update_behind(tmp_path, monkeypatch):
    """collection: overlapped starts iteration k + 1's rollout before iteration k's update:
    rollouts 0 and 1 come from the first actor, rollout 2 from the actor after update 0, and
    the last iteration starts none; the run still ends with its checkpoints and card."""
    from soccer_marl.adapters.rsl_rl import RslRlVecEnv

    sampled_with = []
    start = RslRlVecEnv.rollout_start

    def recording(self, actor, *args, **kwargs):
        sampled_with.append({k: v.clone() for k, v in actor.state_dict().items()})
        return start(self, actor, *args, **kwargs)

    monkeypatch.setattr(RslRlVecEnv, "rollout_start", recording)
    config = load_config(_config(tmp_path, "dribble", collection="overlapped",
                                 total_steps=48))
    card = train(config, tmp_path / "run", log=_quiet)
    assert card["iterations"] == 3 and len(sampled_with) == 3
    after_update_0 = torch.load(tmp_path / "run" / "model_0.pt",
                                weights_only=False)["actor_state_dict"]
    weight = "mlp.0.weight"
    assert torch.equal(sampled_with[0][weight], sampled_with[1][weight])
    assert not torch.equal(sampled_with[1][weight], after_update_0[weight])
    for key, value in after_update_0.items():
        torch.testing.assert_close(sampled_with[2][key], value, msg=key)


def test_fused_optimizer_is_the_same_update_and_follows_the_config_on_resume(tmp_path):
    """fused_optimizer steps rsl-rl's Adam with torch's fused kernel: the same weights as the
    default kernel up to rounding; a resumed run takes the flag from its config, not from
    the optimiser state it loads."""
    weights = []
    for fused in (False, True):
        config = load_config(_config(tmp_path, "racing", fused_optimizer=fused))
        train(config, tmp_path / f"fused-{fused}", log=_quiet)
        saved = torch.load(tmp_path / f"fused-{fused}" / "model_1.pt", weights_only=False)
        assert [g["fused"] for g in saved["optimizer_state_dict"]["param_groups"]] == \
            [True if fused else None]
        weights.append(saved["actor_state_dict"])
    for key, value in weights[0].items():
        torch.testing.assert_close(weights[1][key], value, atol=1e-5, rtol=1e-4, msg=key)
    config, run_dir, _ = plan_run("racing", None, {"total_steps": 48, "fused_optimizer": False},
                                  None, tmp_path / "fused-True")
    with Trainer(config, run_dir, resume=True, log=_quiet) as trainer:
        trainer.prepare()
        assert [g["fused"] for g in trainer.runner.alg.optimizer.param_groups] == [None]
    sac = tmp_path / "sac.yaml"
    sac.write_text("task: racing\nalgo: sac\nnum_envs: 1\nworkers: 0\nfused_optimizer: true\n")
    with pytest.raises(ConfigError, match="fused_optimizer is the rsl-rl trainer's"):
        load_config(sac)


def test_resume_continues_iterations_optimiser_normaliser_and_curriculum(tmp_path):
    config_file = _config(tmp_path, "dribble")
    run = tmp_path / "run"
    train(load_config(config_file), run, log=_quiet)
    saved = checkpoints.read_checkpoint(run / "model_1.pt")
    config, run_dir, resume = plan_run("dribble", config_file, {"total_steps": 64}, None, run)
    assert resume and run_dir == run
    with Trainer(config, run_dir, resume=True, log=_quiet) as trainer:
        trainer.prepare()
        assert trainer.start_iteration == 2 and trainer.steps == 32
        assert trainer.curriculum.to_dict() == saved["infos"]["training"]["curriculum"]
        alg = trainer.runner.alg
        for key, value in saved["actor_state_dict"].items():  # weights and the normaliser
            assert torch.equal(alg.actor.state_dict()[key], value), key
        state = alg.optimizer.state_dict()["state"]
        for index, moments in saved["optimizer_state_dict"]["state"].items():
            assert torch.equal(state[index]["exp_avg"], moments["exp_avg"])
        card = trainer.run()
    assert card["steps"] == 64 and card["resumes"] == 1
    rows = curves.read_rows(run / curves.PROGRESS)
    assert [r["iteration"] for r in rows] == [0, 1, 2, 3]
    assert [r["curriculum"]["spawn_level"] for r in rows] == [1, 2, 3, 3]
    assert [r["curriculum"]["opponent_stage"] for r in rows] == ["frozen"] * 2 + ["scripted"] * 2


def test_kill_9_mid_run_then_resume_continues_from_the_last_checkpoint(tmp_path, kill_9_when):
    config_file = _config(tmp_path, "dribble", total_steps=16 * 40)
    run = tmp_path / "run"
    kill_9_when(["train", "dribble", "--config", str(config_file), "--out", str(run)],
                run / "model_2.pt")
    assert not (run / "run.yaml").exists()  # it did not finish
    last = max(checkpoints.checkpoints(run))
    saved = checkpoints.read_checkpoint(run / f"model_{last}.pt")
    lines: list[str] = []
    config, run_dir, resume = plan_run("dribble", None, {"total_steps": 16 * (last + 3)}, None,
                                       run)
    train(config, run_dir, resume=resume, log=lines.append)
    assert f"from model_{last}.pt: iteration {last + 2}," in lines[0], lines[0]
    rows = curves.read_rows(run / curves.PROGRESS)
    assert [r["iteration"] for r in rows] == list(range(last + 3))  # no gap, no repeat
    curriculum = saved["infos"]["training"]["curriculum"]
    assert rows[last]["curriculum"]["steps"] == curriculum["steps"] == 16 * (last + 1)
    assert rows[last + 1]["curriculum"]["steps"] == 16 * (last + 2)
    card = yaml.safe_load((run / "run.yaml").read_text())
    assert card["resumes"] == 1 and card["steps"] == 16 * (last + 3)


# -- errors -----------------------------------------------------------------------------------
def test_bad_configs_and_resume_folders_give_one_line_errors(tmp_path, cli_error):
    typo = tmp_path / "typo.yaml"
    typo.write_text("task: racing\nalgorithm: {learning_rat: 0.001}\n")
    cli_error(["train", "racing", "--config", str(typo)], "unknown key",
              "'algorithm.learning_rat'", "did you mean 'algorithm.learning_rate'")
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("task: racing\nnum_envs: many\n")
    cli_error(["train", "racing", "--config", str(wrong)], "num_envs", "integer")
    cli_error(["train", "dribble", "--config", str(wrong.with_name("typo.yaml"))],
              "unknown key")
    racing = _config(tmp_path, "racing", name="racing.yaml")
    cli_error(["train", "dribble", "--config", str(racing)], "racing config, not dribble")
    cli_error(["train", "racing", "--resume", str(tmp_path / "nowhere")], "not a folder")
    cli_error(["train", "racing", "--resume", str(tmp_path)], "holds no training run")
    with pytest.raises(ConfigError, match="workers"):
        load_config(racing, workers=3)  # more workers than copies


def test_resume_refuses_a_different_config_and_a_broken_checkpoint(tmp_path, cli_error):
    config_file = _config(tmp_path, "racing", total_steps=16)
    run = tmp_path / "run"
    train(load_config(config_file), run, log=_quiet)
    other = _config(tmp_path, "racing", name="other.yaml", total_steps=16, seed=3)
    cli_error(["train", "racing", "--config", str(other), "--resume", str(run)],
              "different config", "seed: 0 != 3")
    lagged = _config(tmp_path, "racing", name="lagged.yaml", total_steps=16,
                     collection="overlapped")  # one update of lag changes what is learned
    cli_error(["train", "racing", "--config", str(lagged), "--resume", str(run)],
              "different config", "collection: 'workers' != 'overlapped'")
    cli_error(["train", "racing", "--config", str(config_file), "--out", str(run)],
              "already holds a training run", "--resume")
    (run / "model_0.pt").write_bytes(b"not a checkpoint")
    cli_error(["train", "racing", "--resume", str(run), "--steps", "32"],
              "model_0.pt cannot be read")


# -- plot ---------------------------------------------------------------------------------------
def _fake_run(folder: Path, seed: int, slope: float) -> Path:
    folder.mkdir()
    (folder / curves.CONFIG).write_text(yaml.safe_dump({"task": "dribble", "seed": seed}))
    for it in range(20):
        curves.append_row(folder / curves.PROGRESS, {
            "iteration": it, "steps": 512 * (it + 1), "mean_return": slope * it,
            "mean_length": 100 + it, "success_rate": 0.1})
    curves.append_row(folder / curves.CURRICULUM_LOG, {"iteration": 9, "steps": 5120,
                                                       "label": "c=0.6 f=0.85 frozen"})
    return folder


def test_plot_draws_seeds_as_mean_and_spread(tmp_path, cli_error):
    a, b = _fake_run(tmp_path / "a", 0, 1.0), _fake_run(tmp_path / "b", 1, 2.0)
    steps, mean, std = curves.mean_and_spread([curves.curve(curves.read_rows(d / curves.PROGRESS),
                                                            "mean_return") for d in (a, b)])
    np.testing.assert_allclose(mean[-1], 1.5 * 19) and np.testing.assert_allclose(std[-1], 9.5)
    out = tmp_path / "curves.png"
    assert cli.main(["plot", str(a), str(b), "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    empty = tmp_path / "empty"
    empty.mkdir()
    cli_error(["plot", str(empty)], "holds no training progress")
    json.dumps(curves.read_rows(a / curves.PROGRESS))  # plain rows


def test_the_mixture_plays_snapshots_of_the_learner_and_resumes(tmp_path):
    """A mixture naming "self": the learner's snapshot is written before the first rollout and
    every ``self_snapshot_every`` iterations, plays as the league member, and a resumed run
    keeps the mixture (the curriculum from the checkpoint) and writes the snapshot afresh."""
    mixture = {"mode": "steps", "spawn_steps": [16, 32, 48], "opponent_stages":
               ["frozen", "mixture"], "opponent_steps": [16],
               "mixture": {"self": 2.0, "blocker": 1.0}}
    config_file = _config(tmp_path, "dribble", self_snapshot_every=2)
    data = yaml.safe_load(config_file.read_text())
    data["curriculum"] = mixture
    config_file.write_text(yaml.safe_dump(data))
    config = load_config(config_file)
    assert config.plays_self
    run = tmp_path / "run"
    train(config, run, log=_quiet)
    snapshot = run / "snapshots" / "self.pt"
    assert snapshot.is_file()
    from policies import make_policy

    assert make_policy(str(snapshot), task="dribble").act(np.zeros(17)).shape == (3,)
    stages = [r["curriculum"]["opponent_stage"] for r in curves.read_rows(run / curves.PROGRESS)]
    assert stages[-1] == "mixture"
    before = snapshot.stat().st_mtime_ns
    config, run_dir, resume = plan_run("dribble", config_file, {"total_steps": 64}, None, run)
    with Trainer(config, run_dir, resume=True, log=_quiet) as trainer:
        trainer.prepare()
        assert trainer.curriculum.mixture == {"self": 2.0, "blocker": 1.0}
        assert trainer.curriculum.opponent_stage == "mixture"
        assert snapshot.stat().st_mtime_ns > before  # written afresh from the restored actor
        card = trainer.run()
    assert card["steps"] == 64


def test_a_mixture_naming_self_is_refused_for_the_sb3_learners(tmp_path):
    config_file = _config(tmp_path, "dribble", algo="sac", workers=2)
    data = yaml.safe_load(config_file.read_text())
    data.pop("algorithm")  # PPO's settings: not the SAC config's
    data["curriculum"] = {"opponent_stages": ["frozen", "mixture"], "opponent_steps": [16],
                          "mixture": {"self": 1.0}}
    config_file.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match="only the PPO trainer"):
        load_config(config_file)


@pytest.mark.parametrize("collection", ["workers", "overlapped"])
def test_max_minutes_stops_the_run_after_the_iteration_that_passes_it(tmp_path, collection):
    """A run out of its max_minutes ends after that iteration with a checkpoint, exports and
    a card that says so; resumed with a larger budget it goes on to its steps."""
    config_file = _config(tmp_path, "dribble", collection=collection, total_steps=64,
                          max_minutes=1e-6)  # spent by the end of the first iteration
    run = tmp_path / "run"
    lines: list[str] = []
    card = train(load_config(config_file), run, log=lines.append)
    assert (card["iterations"], card["steps"], card["stopped"]) == (1, 16, "max_minutes")
    assert card["checkpoint"] == "model_0.pt" and (run / "policy.pt").is_file()
    assert any("max_minutes (1e-06) reached" in line for line in lines)
    config, run_dir, resume = plan_run("dribble", config_file, {"max_minutes": 60.0}, None, run)
    card = train(config, run_dir, resume=resume, log=_quiet)
    assert (card["steps"], card["stopped"], card["resumes"]) == (64, "total_steps", 1)
    with pytest.raises(ConfigError, match="max_minutes must be positive"):
        load_config(config_file, max_minutes=0)
    with pytest.raises(ConfigError, match="max_minutes needs collection"):
        load_config(config_file, collection="learner")
