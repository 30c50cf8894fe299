"""benchmarks/soccer.py: a tiny game run judged against the unguarded goal, the keeper and the
scripted player, with its aims checked and the shipping rule's choice shipped."""

from __future__ import annotations

import json

import yaml

from soccer_marl.training.config import load_config
from soccer_marl.training.trainer import Trainer


def test_the_soccer_benchmark_judges_and_ships_a_game_run(tmp_path, benchmark_script,
                                                           monkeypatch):
    data = {"task": "game", "env": {"max_steps": 12, "action_base": "scripted-player"},
            "num_envs": 2, "num_steps_per_env": 8, "save_interval": 1, "workers": 0,
            "total_steps": 16, "opponent": "frozen",
            "actor": {"hidden_dims": [16, 16], "init_std": 0.2},
            "critic": {"hidden_dims": [16, 16]},
            "algorithm": {"num_learning_epochs": 1, "num_mini_batches": 2}}
    (tmp_path / "game.yaml").write_text(yaml.safe_dump(data))
    run = tmp_path / "run"
    with Trainer(load_config(str(tmp_path / "game.yaml")), run, log=lambda _: None) as trainer:
        trainer.run()
    module = benchmark_script("soccer")
    monkeypatch.setattr(module, "SHIPPED_DIR", tmp_path / "shipped")
    out = tmp_path / "soccer.json"
    argv = [str(run), "--episodes", "2", "--open-episodes", "2", "--workers", "1",
            "--json", str(out), "--ship-best"]
    assert module.main(argv) == 0
    result = json.loads(out.read_text())
    assert result["command"] == "python benchmarks/soccer.py " + " ".join(argv)
    seed = result["seeds"][str(run)]
    assert set(seed["matches"]) == {"frozen", "keeper", "scripted-player"}
    assert set(seed["aims"]) == {"frozen", "keeper", "scripted-player", "training"}
    duel = seed["matches"]["scripted-player"]
    assert duel["task"] == "game" and duel["episodes"] == 2
    assert seed["aims"]["scripted-player"]["goal_difference"]["value"] == duel["goal_difference"]
    assert set(result["reference"]) == {"frozen", "keeper"}
    assert result["shipped_from"] == str(run)
    assert (tmp_path / "shipped" / "ppo-soccer.pt").is_file()
    assert (tmp_path / "shipped" / "ppo-soccer.run.yaml").is_file()
