"""Opponents set while training runs: ``set_opponent`` through the single-agent view and the
vector of copies (in this process and over a worker process), the episode's opponent id in its
final infos, policy files kept by path and sha256, and one-line errors for unknown specs."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
import torch

from policies import ScriptedDribbler
from policies.loading import TORCHSCRIPT_METADATA
from soccer_marl.adapters.rsl_rl import RslRlVecEnv
from soccer_marl.curriculum import Curriculum
from soccer_marl.envs.single_agent import SingleAgentEnv

SHORT = 4  # policy steps per episode


def _play_out(env: SingleAgentEnv) -> dict:
    while True:
        _, _, term, trunc, info = env.step(np.zeros(3))
        if term or trunc:
            return info


def _torchscript(path, scale: float) -> str:
    """A TorchScript dribble policy whose actions are ``scale`` times a fixed map."""
    module = torch.nn.Linear(17, 3)
    torch.nn.init.constant_(module.weight, 0.01 * scale)
    torch.nn.init.zeros_(module.bias)
    with warnings.catch_warnings():  # torch 2.10+ deprecates TorchScript; loaders still read it
        warnings.simplefilter("ignore", DeprecationWarning)
        scripted = torch.jit.script(module)
    scripted.save(str(path), _extra_files={TORCHSCRIPT_METADATA: json.dumps(
        {"task": "dribble", "normalized_actions": True})})
    return str(path)


def test_single_agent_view_plays_the_set_opponent_from_the_next_reset(tmp_path):
    env = SingleAgentEnv(task="dribble", opponent="frozen", max_steps=SHORT,
                         normalized_actions=True)
    _, info = env.reset(seed=0)
    assert info["opponent_id"] == -1 and env.env.opponent_label == "frozen"
    env.set_opponent("scripted", 7)
    assert env.env.opponent_label == "frozen"  # the episode under way keeps its opponent
    assert _play_out(env)["opponent_id"] == -1
    _, info = env.reset()
    assert info["opponent_id"] == 7 and env.env.opponent_label == "scripted"
    assert _play_out(env)["opponent_id"] == 7  # the final info says who played
    with pytest.raises(ValueError, match="unknown opponent 'nosuch'.*did you mean|unknown "
                                         "opponent 'nosuch'"):
        env.set_opponent("nosuch", 3)
    with pytest.raises(ValueError, match="opponent_id must be an integer"):
        env.set_opponent("frozen", -5)
    with pytest.raises(FileNotFoundError, match="policy file not found"):
        env.set_opponent(tmp_path / "missing.pt", 1)
    _, info = env.reset()  # the failed calls changed nothing
    assert info["opponent_id"] == 7 and env.env.opponent_label == "scripted"
    # the curriculum's league stage plays the member set with league=True
    league = SingleAgentEnv(task="dribble", opponent="curriculum", max_steps=SHORT,
                            curriculum=Curriculum(opponent_steps=(0, 0), steps=1),
                            league_opponent="frozen")
    _, info = league.reset(seed=0)
    assert league.env.opponent_label == "league" and info["opponent_id"] == -1
    league.set_opponent("scripted", 4, league=True)
    _, info = league.reset()
    assert info["opponent_id"] == 4 and isinstance(league.env.opponent.policy, ScriptedDribbler)
    with pytest.raises(ValueError, match="league_opponent 'nosuch' is not a policy"):
        league.set_opponent("nosuch", league=True)


def test_policy_files_are_kept_by_path_and_sha256(tmp_path):
    env = SingleAgentEnv(task="dribble", opponent="frozen", max_steps=SHORT)
    path = _torchscript(tmp_path / "member.pt", 1.0)
    env.set_opponent(path, 2)
    env.reset(seed=0)
    first = env.env.opponent.policy
    env.set_opponent(path, 2)
    env.reset()
    assert env.env.opponent.policy is first  # the same bytes: loaded once
    _torchscript(tmp_path / "member.pt", 3.0)  # rewritten in place
    env.set_opponent(path, 2)
    env.reset()
    assert env.env.opponent.policy is not first
    obs = np.ones(17, dtype=np.float32)
    np.testing.assert_allclose(env.env.opponent.policy.act(obs), 3 * np.asarray(first.act(obs)),
                               rtol=1e-5)


@pytest.mark.parametrize("workers", [0, 1, 2])  # 2: copies split over two workers
def test_vector_copies_take_their_opponents_and_report_them(workers):
    env = RslRlVecEnv("dribble", num_envs=3, workers=workers, seed=0, opponent="frozen",
                      max_steps=SHORT, normalized_actions=True)
    try:
        env.set_opponent("scripted", 5, copies=1)
        env.set_opponents(["frozen", "blocker"], [8, 9], copies=[0, 2])
        episodes = []
        for _ in range(2 * SHORT):
            env.step(torch.zeros(3, 3))
            episodes += env.drain_episodes()
        seen = [(int(e["copy"]), int(e["opponent_id"])) for e in episodes]
        assert seen == [(0, -1), (1, -1), (2, -1), (0, 8), (1, 5), (2, 9)]
        with pytest.raises(ValueError, match="unknown opponent 'nosuch'"):
            env.set_opponent("nosuch", copies=[2])
        with pytest.raises(ValueError, match="policy file not found"):
            env.set_opponent("runs/none/missing.pt")
        with pytest.raises(ValueError, match="copy 3 out of range"):
            env.set_opponent("frozen", copies=3)
        env.set_opponent("blocker", 3)  # the copies still answer, in step with the caller
        for _ in range(2 * SHORT):
            env.step(torch.zeros(3, 3))
        assert {int(e["opponent_id"]) for e in env.drain_episodes()[-3:]} == {3}
    finally:
        env.close()
