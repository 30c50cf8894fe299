"""``soccer-marl eval suite``: a dribbler against the suite's opponents, per episode, with the
reference's figures beside it; on a handful of short episodes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from league.episodes import EpisodeResult, EpisodeSpec
from league.stats import MatchStats
from league.suite import SUITE, SuiteConfig, format_suite, run_suite
from soccer_marl.cli import main

SHORT = SuiteConfig(episodes=2, workers=1, env={"max_steps": 25}, progress=False)


def test_the_suite_names_every_hand_coded_opponent_and_random():
    assert set(SUITE) == {"frozen", "scripted", "blocker", "random", "pursuer", "guard"}


def test_a_short_suite_gives_each_opponents_row_and_the_worst():
    result = run_suite("random", SHORT, ["frozen", "blocker"])
    assert result.opponents == ["frozen", "blocker"]
    for opponent in ("frozen", "blocker"):
        match, reference = result.matches[opponent], result.references[opponent]
        assert match.episodes == reference.episodes == 2
        assert (match.a.policy, match.b.policy) == ("random", opponent)
        assert reference.a.policy == "scripted"
        ends = match.time_outs + match.falls + match.outs + match.ball_outs + match.decisive
        assert ends == 2  # every episode ended one way
    worst, rate = result.worst
    assert rate == min(result.matches[o].a.dribble_rate for o in result.opponents)
    assert result.matches[worst].a.dribble_rate == rate
    data = json.loads(json.dumps(result.to_dict()))
    row = data["opponents"]["blocker"]
    assert row["policy"]["player"]["policy"] == "random"
    assert row["reference"]["player"]["policy"] == "scripted"
    for key in ("dribble_rate", "dribble_rate_ci_low", "fall_rate", "out_rate", "fall_causes"):
        assert key in row["policy"]["player"]
    for key in ("m", "time_out_rate", "ball_out_rate"):
        assert key in row["policy"]
    text = format_suite(result)
    assert "random dribbles" in text and "scripted dribbles" in text and "worst" in text


def test_the_reference_is_left_out_against_itself_and_on_request():
    result = run_suite("blocker", SHORT, ["scripted"])
    assert result.references == {}  # the scripted dribbler against itself: no reference row
    alone = run_suite("blocker", SHORT, ["frozen"], reference=None)
    assert alone.references == {} and alone.to_dict()["opponents"]["frozen"]["reference"] is None


def test_bad_suites_fail_before_any_episode():
    with pytest.raises(ValueError, match="named twice"):
        run_suite("scripted", SHORT, ["frozen", "frozen"])
    with pytest.raises(ValueError, match="at least one"):
        run_suite("scripted", SHORT, [])
    with pytest.raises(ValueError, match="did you mean"):
        run_suite("scripted", SHORT, ["blokcer"])


def test_fall_causes_are_counted_per_side():
    spec = EpisodeSpec(0, 1, "A", "B", "blue")
    results = [EpisodeResult(spec, "fell", "opponent_fell", 10, 1.0, 0.0, 0.0, "opponent"),
               EpisodeResult(EpisodeSpec(1, 1, "A", "B", "red"), "opponent_fell", "fell", 10,
                             1.0, 0.0, 0.0, None, "request"),
               EpisodeResult(spec, "fell", "opponent_fell", 10, 1.0, 0.0, 0.0)]  # from a db
    stats = MatchStats.from_results("A", "B", results)
    assert stats.a.fall_causes == {"opponent": 1, "ball": 0, "request": 1, "other": 0,
                                   "unrecorded": 1}
    assert sum(stats.b.fall_causes.values()) == 0


def test_the_command_prints_and_writes_the_suite(tmp_path, capsys):
    out = tmp_path / "suite.json"
    assert main(["eval", "suite", "scripted", "--opponents", "frozen", "--episodes", "2",
                 "--max-steps", "20", "--no-progress", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "worst dribble rate" in printed
    data = json.loads(out.read_text())
    assert data["command"].startswith("soccer-marl eval suite")
    assert data["opponents"]["frozen"]["policy"]["episodes"] == 2
    assert data["worst_opponent"] == "frozen"


def test_the_suite_benchmark_checks_its_aims_and_ships_by_the_worst_rate(
        tmp_path, monkeypatch, benchmark_script):
    import shutil

    bench = benchmark_script("suite")
    recorded = tmp_path / "recorded.json"
    monkeypatch.setattr(bench, "RESULTS", recorded)
    shipped = tmp_path / "shipped"
    shipped.mkdir()
    monkeypatch.setattr(bench, "SHIPPED_DIR", shipped)
    runs = []
    for seed, policy in ((0, "ppo-dribble.pt"), (1, "ppo-dribble.pt")):
        run = tmp_path / f"run{seed}"
        run.mkdir()
        shutil.copyfile(Path(bench.REPO) / "policies" / "shipped" / policy, run / "policy.pt")
        (run / "run.yaml").write_text(f"seed: {seed}\nsteps: 1000\nwall_seconds: 4000\n"
                                      "wall_clock: '1:06:40'\nsteps_per_second: 0.25\n"
                                      "git: {commit: abc}\n")
        runs.append(str(run))
    monkeypatch.chdir(tmp_path)
    # 66:40 of training > 60 minutes: an aim missed by both seeds, so the exit status is 1
    assert bench.main([*runs, "--episodes", "2", "--paper-episodes", "2", "--max-steps", "20",
                       "--workers", "1", "--ship-best"]) == 1
    result = json.loads((tmp_path / "runs" / "benchmarks" / "suite.json").read_text())
    assert not recorded.exists()
    assert set(result["reference"]["opponents"]) == set(SUITE) - {"scripted"}
    for run in runs:
        seed = result["seeds"][run]
        assert set(seed["suite"]["opponents"]) == set(SUITE)
        assert not seed["aims"]["training"]["wall_minutes"]["met"]
        assert set(seed["aims"]["frozen"]) == {"dribble_rate", "time_out_rate", "fall_rate",
                                               "below_reference"}
        assert set(seed["aims"]["scripted"]) == {"m", "dribble_rate", "fall_rate"}
        assert "m" in seed["aims"]["paper_protocol"]
    assert result["shipped_from"] == result["best_seed"] == max(
        runs, key=lambda r: bench.worst_key(result["seeds"][r]))
    assert sorted(p.name for p in shipped.iterdir()) == ["ppo-dribble.pt", "ppo-dribble.run.yaml"]


def test_the_suite_benchmarks_aims_follow_the_issue(benchmark_script):
    bench = benchmark_script("suite")
    row = {"player": {"dribble_rate": 0.9, "fall_rate": 0.06}, "time_out_rate": 0.0,
           "m": 1.0}
    ref = {"player": {"dribble_rate": 0.96}}
    aims = bench.opponent_aims("blocker", row, ref)
    assert aims["dribble_rate"]["met"] and aims["fall_rate"]["met"]
    assert not aims["below_reference"]["met"]  # 6 points below the reference's 96 %
    frozen = bench.opponent_aims("frozen", row, {"player": {"dribble_rate": 0.9}})
    assert not frozen["dribble_rate"]["met"] and not frozen["fall_rate"]["met"]  # 95 %, 5 %
    scripted = bench.opponent_aims("scripted", {**row, "m": 0.96}, None)
    assert scripted["m"]["met"] and scripted["dribble_rate"]["met"]
    assert scripted["fall_rate"]["met"] is True  # 6 % <= 7 %


def test_the_game_suite_plays_goals_beside_the_scripted_player(tmp_path, capsys):
    from soccer_marl import cli

    out = tmp_path / "suite.json"
    argv = ["eval", "suite", "frozen", "--task", "game", "--episodes", "2", "--max-steps", "20",
            "--workers", "1", "--json", str(out), "--no-progress"]
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "frozen goals [95% CI]" in text and "scripted-player goals" in text
    assert "goal difference" in text and "worst goal rate" in text
    data = json.loads(out.read_text())
    assert list(data["opponents"]) == ["frozen", "random", "scripted-player"]
    row = data["opponents"]["scripted-player"]
    assert row["policy"]["task"] == "game" and "goal_difference" in row["policy"]
    assert row["reference"] is None  # the reference against itself is left out
    assert data["opponents"]["random"]["reference"]["player"]["policy"] == "scripted-player"
