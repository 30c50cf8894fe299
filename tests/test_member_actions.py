"""How league members act (issue 35): the trainer's exports record the Gaussian's std, so a
mean-action export can also sample (``load_policy(deterministic=False)``, the
``"sampled=FILE"`` spec); the league's ``member_actions`` picks mean or sample per member kind;
an environment keeps a sampled file under its bytes like any policy file."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch
import yaml

import soccer_marl
from league.config import MemberActions, load_league_config
from league.registry import Member
from policies import make_policy, spec_file
from policies.loading import TORCHSCRIPT_METADATA, PolicyFileError, load_policy
from soccer_marl.config import ConfigError
from soccer_marl.training.config import load_config
from soccer_marl.training.trainer import Trainer


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A two-iteration PPO dribble run: its checkpoint and exports."""
    folder = tmp_path_factory.mktemp("member-actions")
    path = folder / "tiny.yaml"
    path.write_text(yaml.safe_dump({
        "task": "dribble", "env": {"max_steps": 12}, "opponent": "frozen", "num_envs": 2,
        "num_steps_per_env": 8, "save_interval": 1, "workers": 0, "total_steps": 32,
        "actor": {"hidden_dims": [16, 16], "init_std": 0.4}, "critic": {"hidden_dims": [16]},
        "algorithm": {"num_learning_epochs": 1, "num_mini_batches": 2}}))
    with Trainer(load_config(str(path)), folder / "run", log=lambda _: None) as trainer:
        trainer.prepare()
        trainer.run()
    return folder / "run"


def test_exports_record_the_checkpoints_std_and_sample_with_it(run):
    checkpoint = load_policy(run / "model_1.pt", task="dribble", deterministic=False, seed=3)
    obs = np.linspace(-1.0, 1.0, 17).astype(np.float32)
    for name in ("policy.pt", "policy.onnx"):
        mean = load_policy(run / name, task="dribble")
        assert mean.deterministic
        np.testing.assert_allclose(mean.metadata["action_std"], checkpoint.std, rtol=1e-6)
        a = load_policy(run / name, task="dribble", deterministic=False, seed=3)
        b = load_policy(run / name, task="dribble", deterministic=False, seed=3)
        samples = np.stack([a.act(obs) for _ in range(400)])
        np.testing.assert_array_equal(samples[:5], np.stack([b.act(obs) for _ in range(5)]))
        unclipped = samples[(np.abs(samples) < 1).all(axis=1)]
        np.testing.assert_allclose(unclipped.std(axis=0), checkpoint.std, rtol=0.25)
        assert not np.allclose(samples[0], mean.act(obs))


def test_the_sampled_spec_samples_a_file_and_names_what_is_wrong(run, tmp_path):
    path = str(run / "policy.pt")
    policy = make_policy(f"sampled={path}", seed=1, task="dribble")
    assert not policy.deterministic and spec_file(f"sampled={path}") == path
    with pytest.raises(ValueError, match="sampled needs a policy file"):
        make_policy("sampled")
    plain = tmp_path / "plain.pt"
    torch.jit.save(torch.jit.script(torch.nn.Linear(17, 3)), str(plain),
                   _extra_files={TORCHSCRIPT_METADATA: json.dumps({"task": "dribble"})})
    with pytest.raises(ValueError, match="holds only the mean action"):
        make_policy(f"sampled={plain}")


def test_bad_action_std_metadata_is_refused(tmp_path):
    path = tmp_path / "bad.pt"
    torch.jit.save(torch.jit.script(torch.nn.Linear(17, 3)), str(path), _extra_files={
        TORCHSCRIPT_METADATA: json.dumps({"task": "dribble", "action_std": [0.1, -1, 0.2]})})
    with pytest.raises(PolicyFileError, match="'action_std' must be a list of 3 or 5 positive"):
        load_policy(path, task="dribble")
    # five values are a game policy's: a dribble policy's three actions need three
    torch.jit.save(torch.jit.script(torch.nn.Linear(17, 3)), str(path), _extra_files={
        TORCHSCRIPT_METADATA: json.dumps({"task": "dribble", "action_std": [0.1] * 5})})
    with pytest.raises(PolicyFileError, match="'action_std' has 5 values for 3 actions"):
        load_policy(path, task="dribble")


def _member(policy: str, kind: str) -> Member:
    return Member(id=1, name="m", policy=policy, sha256=None, parent=None, steps=0, kind=kind,
                  created="")


def test_member_actions_pick_mean_or_sample_per_kind(run):
    path = str(run / "policy.pt")
    sample = MemberActions(learned="sample")
    assert sample.spec(_member(path, "learned")) == f"sampled={path}"
    assert sample.spec(_member(path, "permanent")) == path
    assert MemberActions().spec(_member(path, "learned")) == path
    assert MemberActions(permanent="sample").spec(_member("scripted", "permanent")) == "scripted"
    assert load_league_config().member_actions == MemberActions()
    with pytest.raises(ConfigError, match="MemberActions.learned: 'samples' is not one of"):
        load_league_config(member_actions={"learned": "samples"})


def test_an_environment_reloads_a_sampled_file_rewritten_in_place(run, tmp_path):
    path = tmp_path / "member.pt"
    shutil.copy(run / "policy.pt", path)
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen")
    first = env.opponent._build(f"sampled={path}")
    assert env.opponent._build(f"sampled={path}") is first
    assert env.opponent._build(str(path)) is not first  # the mean-action member is another
    shutil.copy(run / "model_1.pt", path)
    assert env.opponent._build(f"sampled={path}") is not first
