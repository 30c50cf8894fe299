"""benchmarks/algorithms.py: the grid, the records and the table (evaluations faked; the real
ones are league.tournament and soccer_marl.evaluation.racing, tested on their own)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest
import yaml

from soccer_marl.training import curves

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture
def bench(monkeypatch, benchmark_script):
    module = benchmark_script("algorithms")
    monkeypatch.setattr(module, "evaluate_racing", lambda policy, races, seed: {
        "runs": races, "finished": races - 1, "mean_speed_m_s": 0.7 if "ppo" in policy else 0.3,
        "mean_lateral_offset_m": 0.2})
    monkeypatch.setattr(module, "evaluate_dribble", lambda policy, episodes, seed, workers: {
        "episodes": episodes, "m": 0.75, "ci_low": 0.6, "ci_high": 0.85, "decisive": 40,
        "a": {"dribbles": 30, "falls": 50}, "b": {"falls": 25}, "time_out_rate": 0.05})
    return module


def _run(folder: Path, task: str, algo: str, seed: int, slope: float, speed_from: int = 10,
         stage: str = "scripted") -> Path:
    folder.mkdir(parents=True)
    (folder / "policy.pt").write_bytes(b"")
    (folder / "run.yaml").write_text(yaml.safe_dump({
        "task": task, "seed": seed, "config": {"task": task, "algo": algo}, "steps": 20_000,
        "wall_seconds": 600.0 + seed, "wall_clock": "0:10:00", "steps_per_second": 33.3,
        "command": f"soccer-marl train {task}", "git": {"commit": "abc"}}))
    for it in range(20):
        curves.append_row(folder / curves.PROGRESS, {
            "iteration": it, "steps": 1000 * (it + 1), "mean_return": slope * it,
            "mean_length": 100, "speed": 0.1 * it if task == "racing" else None,
            "success_rate": 0.1 * (it - speed_from) if task == "dribble" else 1.0,
            "curriculum": None if task == "racing" else {"opponent_stage": stage}})
    curves.append_row(folder / curves.CURRICULUM_LOG, {"iteration": 4, "steps": 5000,
                                                       "label": "c=0.6"})
    return folder


def test_the_grid_holds_the_issues_runs(bench):
    runs = bench.grid()
    names = {r.name for r in runs}
    assert len(names) == len(runs)
    for algo in ("ppo", "trpo", "ddpg"):
        for variant in ("paper", "tuned"):
            assert sum(r.task == "racing" and r.algo == algo and r.variant == variant
                       for r in runs) >= 3
    assert any(r.task == "racing" and r.algo == "sac" for r in runs)
    for algo, seeds in (("ppo", 2), ("trpo", 2), ("ddpg", 1), ("sac", 1)):
        assert sum(r.task == "dribble" and r.algo == algo and r.variant == "tuned"
                   for r in runs) >= seeds
    for r in runs:
        assert (REPO / r.config).is_file(), r.config
        assert bench.parse_name(r.name) == r
        command = r.command(Path("x"), resume=False)
        assert command[command.index("--steps") + 1] == str(bench.BUDGET[r.task])
    with pytest.raises(ValueError, match="not a run name"):
        bench.parse_name("ppo-racing-seedX")


def test_record_and_report_build_the_table_and_the_figures(bench, tmp_path, capsys):
    results, table = tmp_path / "records", tmp_path / "table.json"
    runs = [_run(tmp_path / f"ppo-racing-paper-seed{s}", "racing", "ppo", s, 1.0 + s)
            for s in range(3)]
    runs.append(_run(tmp_path / "trpo-dribble-seed0", "dribble", "trpo", 0, 2.0))
    common = ["--results", str(results), "--table", str(table), "--figures", str(tmp_path)]
    assert bench.main([*common, "record", *map(str, runs), "--races", "4"]) == 0
    assert sorted(p.name for p in results.iterdir()) == [
        "ppo-racing-paper-seed0.json", "ppo-racing-paper-seed1.json",
        "ppo-racing-paper-seed2.json", "trpo-dribble-seed0.json"]
    record = json.loads((results / "ppo-racing-paper-seed1.json").read_text())
    assert record["threshold_steps"] == 7000  # speed 0.6 at iteration 6
    assert record["final_return"] == pytest.approx(2.0 * (18 + 19) / 2)  # the last 2 of 20
    assert record["evaluation"]["finished_share"] == 0.75 and len(record["curve"]) == 20
    rows = {(r["task"], r["algo"], r["variant"]): r
            for r in json.loads(table.read_text())["table"]}
    racing = rows[("racing", "ppo", "paper")]
    assert racing["seeds"] == [0, 1, 2] and racing["threshold_reached"] == "3/3"
    finals = [(1.0 + s) * 18.5 for s in range(3)]
    assert racing["final_return"]["mean"] == pytest.approx(sum(finals) / 3)
    half = 4.303 * 18.5 / math.sqrt(3)  # t(2) * std / sqrt(n), std of 18.5 * (1, 2, 3) = 18.5
    assert racing["final_return"]["ci_high"] == pytest.approx(2 * 18.5 + half)
    assert racing["speed"]["mean"] == pytest.approx(0.7) and racing["races_per_seed"] == 4
    dribble = rows[("dribble", "trpo", "tuned")]
    assert dribble["threshold_steps"]["mean"] == 16000  # success 0.5 at iteration 15
    assert dribble["m_pooled"]["m"] == 0.75 and dribble["m_per_seed"][0]["decisive"] == 40
    md = table.with_suffix(".md").read_text()
    assert "| PPO | paper | 3 |" in md and "75.0 % [60.0, 85.0] (40)" in md
    falls = dribble["m_per_seed"][0]["falls"]
    assert falls["b"] == pytest.approx(25 / dribble["episodes_per_seed"])
    for task in ("racing", "dribble"):
        assert (tmp_path / f"algorithms_{task}.png").read_bytes()[:4] == b"\x89PNG"
    # the report alone remakes them from the records
    table.unlink()
    assert bench.main([*common, "report"]) == 0 and table.is_file()


def test_the_dribble_threshold_counts_the_scripted_stage_only(bench, tmp_path):
    run = _run(tmp_path / "ppo-dribble-seed0", "dribble", "ppo", 0, 1.0, stage="frozen")
    assert bench.threshold_steps(curves.read_rows(run / curves.PROGRESS), "dribble") is None


def _staged(success: list[float], counted: bool) -> list[dict[str, Any]]:
    """Rows of 1,000 steps and 100-step episodes (10 a row): frozen for 5 rows, then scripted."""
    rows = []
    for it, value in enumerate(success):
        row = {"steps": 1000 * (it + 1), "mean_length": 100, "success_rate": value,
               "curriculum": {"opponent_stage": "frozen" if it < 5 else "scripted"}}
        if counted:
            row["stage_episodes"] = 10 * (it + 1) if it < 5 else 10 * (it - 5)
        rows.append(row)
    return rows


@pytest.mark.parametrize("counted", [True, False])
def test_the_dribble_threshold_waits_for_a_window_of_the_scripted_stage(bench, counted):
    # the rolling window's success still holds the frozen stage's wins for 100 episodes (10 rows)
    # after the change at row 5: the 0.9 at rows 5-9 are not the scripted stage's
    success = [0.9] * 10 + [0.3] * 5 + [0.6] * 5
    assert bench.threshold_steps(_staged(success, counted), "dribble") == 16000
    assert bench.threshold_steps(_staged(success[:15], counted), "dribble") is None


def test_run_trains_only_what_is_not_recorded(bench, tmp_path, monkeypatch, capsys):
    results, runs = tmp_path / "records", tmp_path / "runs"
    common = ["--results", str(results), "--table", str(tmp_path / "t.json"),
              "--figures", str(tmp_path)]
    picked = ["run", "--task", "racing", "--algo", "trpo", "--variant", "paper", "--runs",
              str(runs), "--races", "2"]
    trained = []

    def train(command, check):
        trained.append(command)
        out = Path(command[command.index("--out") + 1])
        _run(out, "racing", "trpo", int(command[command.index("--seed") + 1]), 1.0)

    monkeypatch.setattr(bench.subprocess, "run", train)
    assert bench.main([*common, *picked, "--dry-run"]) == 0
    assert not trained and "--steps 1000000" in capsys.readouterr().out
    assert bench.main([*common, *picked, "--seeds", "1"]) == 0
    assert len(trained) == 1 and (results / "trpo-racing-paper-seed1.json").is_file()
    assert bench.main([*common, *picked]) == 0  # seeds 0 and 2 now; 1 is recorded
    assert [c[c.index("--seed") + 1] for c in trained[1:]] == ["0", "2"]
    # an interrupted folder (a checkpoint, no run card) is resumed
    (results / "trpo-racing-paper-seed0.json").unlink()
    (runs / "trpo-racing-paper-seed0" / "run.yaml").unlink()
    (runs / "trpo-racing-paper-seed0" / "model_3.zip").write_bytes(b"")
    monkeypatch.setattr(bench.subprocess, "run", lambda command, check: trained.append(command))
    with pytest.raises(FileNotFoundError):  # the fake resume writes no run card
        bench.main([*common, *picked])
    assert "--resume" in trained[-1]
    assert bench.main([*common, *picked[:-2], "--seeds", "1", "2"]) == 0
    assert "nothing to do" in capsys.readouterr().out


def _side_by_side_training(slope: Any) -> Any:
    """A fake ``subprocess.run`` for trainings with ``--jobs 2``: each waits for the other
    (a barrier broken unless two run at once), then writes a DDPG racing run of ``slope(command)``
    into its ``--out`` folder, which already holds the training's log."""
    import threading

    together = threading.Barrier(2, timeout=20)

    def train(command, check, stdout=None, stderr=None):
        assert stdout is not None and Path(stdout.name).name == "train.log"
        together.wait()
        out = Path(command[command.index("--out") + 1])
        _run(out / "tmp", "racing", "ddpg", int(command[command.index("--seed") + 1]),
             slope(command))
        for f in (out / "tmp").iterdir():
            f.rename(out / f.name)

    return train


def test_jobs_train_runs_side_by_side_and_the_table_says_so(bench, tmp_path, monkeypatch):
    results, runs = tmp_path / "records", tmp_path / "runs"
    monkeypatch.setattr(bench.subprocess, "run", _side_by_side_training(lambda _: 1.0))
    assert bench.main(["--results", str(results), "--table", str(tmp_path / "t.json"),
                       "--figures", str(tmp_path), "run", "--task", "racing", "--algo", "ddpg",
                       "--variant", "paper", "--seeds", "0", "1", "--runs", str(runs),
                       "--races", "2", "--jobs", "2"]) == 0
    records = [json.loads((results / f"ddpg-racing-paper-seed{s}.json").read_text())
               for s in (0, 1)]
    assert [r["side_by_side"] for r in records] == [2, 2]
    assert "(2 side by side)" in (tmp_path / "t.md").read_text()


def test_record_refuses_bad_folders(bench, tmp_path, capsys):
    common = ["--results", str(tmp_path / "r"), "--table", str(tmp_path / "t.json")]
    odd = _run(tmp_path / "my-run", "racing", "ppo", 0, 1.0)
    with pytest.raises(SystemExit):
        bench.main([*common, "record", str(odd)])
    assert "not a run name" in capsys.readouterr().err
    with pytest.raises(ValueError, match="trained with 'ppo', not 'sac'"):
        bench.main([*common, "record", str(odd), "--name", "sac-racing-seed0"])
    with pytest.raises(SystemExit):
        bench.main([*common, "record", str(tmp_path / "missing")])
    assert "no finished training run" in capsys.readouterr().err


def test_search_trains_one_pilot_per_combination_and_ranks_them(bench, tmp_path, monkeypatch,
                                                               capsys):
    results, runs = tmp_path / "records", tmp_path / "runs"
    common = ["--results", str(results), "--table", str(tmp_path / "t.json")]
    trained = []

    def train(command, check):
        trained.append(command)
        config = yaml.safe_load(Path(command[command.index("--config") + 1]).read_text())
        slope = 1.0 / config["trpo"]["target_kl"] + len(config["actor"]["hidden_dims"])
        _run(Path(command[command.index("--out") + 1]), "racing", "trpo", 0, slope)

    monkeypatch.setattr(bench.subprocess, "run", train)
    search = ["search", "--task", "racing", "--algo", "trpo", "--steps", "20000", "--runs",
              str(runs), "--races", "2", "--set", "trpo.target_kl=0.01|0.05",
              "--set", "actor.hidden_dims=[32, 32]|[64, 64, 64]"]
    assert bench.main([*common, *search]) == 0
    assert len(trained) == 4
    out = json.loads((results / "search" / "trpo-racing.json").read_text())
    best = out["pilots"][0]
    assert best["settings"] == {"trpo.target_kl": 0.01, "actor.hidden_dims": [64, 64, 64]}
    returns = [p["final_return"] for p in out["pilots"]]
    assert returns == sorted(returns, reverse=True) and out["base_config"].endswith(
        "trpo-racing.yaml")
    assert bench.main([*common, *search]) == 0 and len(trained) == 4  # all recorded
    assert capsys.readouterr().out.count("(recorded)") == 4
    for bad in ("trpo.target_kl", "trpo.no_such_key=1", "seed.x=1"):
        monkeypatch.setattr(bench.subprocess, "run", train)
        with pytest.raises(SystemExit):
            bench.main([*common, "search", "--task", "racing", "--algo", "trpo", "--steps",
                        "100", "--runs", str(runs), "--set", bad])
        assert bad.split("=")[0].split(".")[-1] in capsys.readouterr().err


def test_search_jobs_train_pilots_side_by_side(bench, tmp_path, monkeypatch):
    results, runs = tmp_path / "records", tmp_path / "runs"

    def slope(command):
        config = yaml.safe_load(Path(command[command.index("--config") + 1]).read_text())
        return 100 * config["ddpg"]["learning_rate"]

    monkeypatch.setattr(bench.subprocess, "run", _side_by_side_training(slope))
    assert bench.main(["--results", str(results), "--table", str(tmp_path / "t.json"),
                       "search", "--task", "racing", "--algo", "ddpg", "--steps", "20000",
                       "--runs", str(runs), "--races", "2", "--jobs", "2",
                       "--set", "ddpg.learning_rate=0.001|0.01"]) == 0
    pilots = json.loads((results / "search" / "ddpg-racing.json").read_text())["pilots"]
    assert sorted(p["name"] for p in pilots) == ["ddpg-racing-p0", "ddpg-racing-p1"]
    assert pilots[0]["settings"] == {"ddpg.learning_rate": 0.01}
    assert [p["side_by_side"] for p in pilots] == [2, 2]


def test_intervals_stay_inside_the_range_a_figure_can_take(bench):
    shares = bench.mean_interval([1.0, 1.0, 0.6], 0.0, 1.0)  # 20/20, 20/20, 12/20 finished
    assert shares["mean"] == pytest.approx(13 / 15)
    assert shares["ci_high"] == 1.0 and 0.0 <= shares["ci_low"] < shares["mean"]
    free = bench.mean_interval([1.0, 1.0, 0.6])
    assert free["ci_high"] > 1.0 and free["std"] == shares["std"]
    assert bench.mean_interval([17_000, 204_000], low=0.0)["ci_low"] == 0.0
