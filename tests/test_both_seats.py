"""Both seats learning (issue 35): seat pairs of training copies play the learner against
itself in one two-agent environment, each seat's transitions reaching the learner once, from
the curriculum's last stage on; their league games count once."""

from __future__ import annotations

import numpy as np
import pytest
import torch

import soccer_marl
from league.registry import Registry
from league.train_config import plan_league_run
from league.trainer import train_league
from soccer_marl.adapters.rsl_rl import RslRlVecEnv
from soccer_marl.envs.opponents import SEAT_PAIR_ID
from soccer_marl.training.config import load_config

KWARGS = {"opponent": "frozen", "max_steps": 8, "normalized_actions": True}


@pytest.mark.parametrize("workers", [0, 2])
def test_a_seat_pair_steps_one_environment_with_both_rows_actions(workers):
    env = RslRlVecEnv("dribble", num_envs=4, workers=workers, seed=3, both_seats=2, **KWARGS)
    try:
        assert env.seat_pairs == (2,)
        env.play_both_seats(True)
        twin = soccer_marl.parallel_env(task="dribble", opponent="external", max_steps=8,
                                        normalized_actions=True)
        obs, _ = twin.reset(seed=3 + 2 + 1_000_003)  # row 2's seed and the pair offset
        first = env.get_observations()["policy"].numpy()
        np.testing.assert_array_equal(first[2], obs["blue"])
        np.testing.assert_array_equal(first[3], obs["red"])
        rng = np.random.default_rng(0)
        ended = []
        for _ in range(8):  # one whole episode of the pair
            actions = rng.uniform(-1, 1, (4, 3)).astype(np.float32)
            o, r, dones, _ = env.step(torch.from_numpy(actions))
            step = twin.step({"blue": actions[2], "red": actions[3]})
            for row, agent in ((2, "blue"), (3, "red")):  # each seat's transition, once
                assert float(r[row]) == pytest.approx(step[1][agent], abs=1e-6)
                assert bool(dones[row]) == (step[2][agent] or step[3][agent])
                if not dones[row]:
                    np.testing.assert_allclose(o["policy"][row].numpy(), step[0][agent],
                                               atol=1e-6)
            ended += env.drain_episodes()
        pair = [e for e in ended if e["copy"] in (2, 3)]
        assert sorted(e["copy"] for e in pair) == [2, 3]
        assert all(e["opponent_id"] == SEAT_PAIR_ID for e in pair)
        assert all(e["opponent_id"] != SEAT_PAIR_ID for e in ended if e["copy"] < 2)
    finally:
        env.close()


def test_seat_pairs_are_checked():
    with pytest.raises(ValueError, match="both_seats must be an even number"):
        RslRlVecEnv("dribble", num_envs=4, both_seats=3, **KWARGS)
    with pytest.raises(ValueError, match="both_seats must be an even number"):
        load_config("train/ppo-dribble.yaml", both_seats=40)
    with pytest.raises(ValueError, match="both_seats needs the PPO trainer and a dribble"):
        load_config("train/ppo-racing.yaml", both_seats=2)


def test_a_league_learner_pairs_its_seats_at_the_league_stage(tmp_path):
    db = tmp_path / "league.sqlite"
    config, run_dir, _ = plan_league_run("league/train-tiny.yaml", {"num_envs": 4,
                                                                    "both_seats": 2},
                                         tmp_path / "pairs", None, registry=db)
    lines: list[str] = []
    train_league(config, run_dir, log=lines.append)
    assert any("2 copies now play the learner against itself" in line for line in lines)
    with Registry(db) as registry:
        keys = [m.key for m in registry.matches() if m.a == m.b == "pairs"]
    copies = {int(k.split(":")[-2]) for k in keys}
    assert 2 in copies and 3 not in copies  # the pair's games once, by its blue row
