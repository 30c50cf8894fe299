"""The soccer-marl command line."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from soccer_marl import cli

REPO = Path(__file__).resolve().parent.parent


def test_bench_physics_writes_json(tmp_path, capsys):
    out = tmp_path / "bench" / "physics.json"
    argv = ["bench", "physics", "--cycles", "200", "--repeats", "1", "--json", str(out)]
    assert cli.main(argv) == 0
    result = json.loads(out.read_text())
    assert result["us_per_physics_step"] > 0
    assert result["us_per_cycle"] > 0
    assert result["us_per_cycle"] == pytest.approx(
        result["us_per_physics_step"] * result["substeps_per_cycle"])
    assert result["cycles"] == 200 and result["repeats"] == 1
    assert result["robots_fallen"] == [False, False]
    assert result["command"] == "soccer-marl " + " ".join(argv)
    assert result["machine"]["mujoco"]
    assert "us per physics step" in capsys.readouterr().out


def test_bench_walk_reports_every_trial_through_its_worker_pool():
    from soccer_marl.bench import walk
    from soccer_marl.walking.params import load_walk_params

    config = walk.WalkBenchConfig(seeds=1, forward_requests=(0.9,), hold_seconds=0.2,
                                  random_minutes=0.005, grid_seconds=0.2, workers=2)
    ticks, lines = [], []
    result = walk.run(load_walk_params("walk/default.yaml"), config, log=lines.append,
                      progress=lambda: ticks.append(1))
    assert len(ticks) == walk.trial_count(config) == 1 * (1 + 3) + len(walk.grid_requests())
    assert len(result["grid"]) == len(walk.grid_requests()) and len(lines) == 4


def test_bench_needs_a_subcommand(capsys):
    assert cli.main(["bench"]) == 2
    assert "required: BENCHMARK" in capsys.readouterr().err


def test_unknown_command(capsys):
    assert cli.main(["fly"]) == 2
    assert "invalid choice: 'fly'" in capsys.readouterr().err


def _parsers(parser: argparse.ArgumentParser, name: str = "soccer-marl"):
    """(command, parser) of the top-level parser and every subcommand, recursively."""
    yield name, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub_name, sub in action.choices.items():
                yield from _parsers(sub, f"{name} {sub_name}")


def test_every_option_of_every_command_has_help_and_shows_its_default():
    commands = dict(_parsers(cli.build_parser()))
    assert {"soccer-marl video", "soccer-marl tournament", "soccer-marl replay",
            "soccer-marl bench walk", "soccer-marl bench env", "soccer-marl walk tune",
            "soccer-marl eval racing", "soccer-marl demo"} <= set(commands)
    for command, parser in commands.items():
        text = parser.format_help()
        assert "``" not in text, command  # no raw RST
        for action in parser._actions:
            if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            name = action.option_strings[-1] if action.option_strings else action.dest
            assert action.help, f"{command} {name} has no help"
            shown = action.default not in (None, False, argparse.SUPPRESS)
            if shown and action.option_strings:
                assert "default" in parser._get_formatter()._expand_help(action) or \
                    "default" in (action.help or ""), f"{command} {name} hides its default"
    tournament = commands["soccer-marl tournament"].format_help()
    assert "(default: 500)" in tournament and "(default: runs/tournaments.sqlite)" in tournament


def test_version(capsys):
    import soccer_marl

    assert soccer_marl.__version__ and soccer_marl.__version__[0].isdigit()
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"soccer-marl {soccer_marl.__version__}"


def test_readme_commands_leave_the_recorded_results_alone():
    readme = (REPO / "README.md").read_text()
    commands = readme.split("## Commands", 1)[1].split("\n## ", 1)[0]
    lines = [line for line in commands.splitlines() if line.startswith("    ")]
    assert lines and not [line for line in lines if "benchmarks/results" in line]
    # every replay reads a database that a command before it writes
    replays = [k for k, line in enumerate(lines) if "soccer-marl replay" in line]
    assert replays
    for k in replays:
        db = lines[k].split("--db ", 1)[1].split()[0]
        assert any(f"--db {db}" in line for line in lines[:k]
                   if "soccer-marl tournament" in line), lines[k]


def test_the_benchmark_script_records_only_when_asked(tmp_path, monkeypatch, benchmark_script):
    bench = benchmark_script("tournament")
    recorded = tmp_path / "recorded"
    monkeypatch.setattr(bench, "RESULTS", recorded)
    calls = []

    def measure(name, workers, seed, db_path, record_flag=False):
        calls.append((name, record_flag))
        return {"name": name, "aims": {}}

    monkeypatch.setattr(bench, "measure", measure)
    monkeypatch.chdir(tmp_path)
    assert bench.main(["--only", "frozen"]) == 0
    written = tmp_path / "runs" / "benchmarks" / "tournament_scripted_frozen.json"
    assert json.loads(written.read_text())["name"] == "frozen" and not recorded.exists()
    assert bench.main(["--only", "self", "--out-dir", str(tmp_path / "mine")]) == 0
    assert (tmp_path / "mine" / "tournament_scripted_scripted.json").exists()
    assert bench.main(["--only", "frozen", "--record"]) == 0
    assert (recorded / "tournament_scripted_frozen.json").exists()
    assert calls == [("frozen", False), ("self", False), ("frozen", True)]
    with pytest.raises(SystemExit):  # one place or the other
        bench.main(["--record", "--out-dir", str(tmp_path)])


def test_the_stability_benchmark_records_only_when_asked(tmp_path, monkeypatch,
                                                         benchmark_script):
    bench = benchmark_script("physics_stability")
    recorded = tmp_path / "recorded.json"
    monkeypatch.setattr(bench, "RESULTS", recorded)
    monkeypatch.setattr(bench, "cases", lambda: [("defaults", {})])
    monkeypatch.setattr(bench, "run_case", lambda label, overrides: {
        "label": label, **{scene: {"nan": False} for scene in bench.SCENES}})
    monkeypatch.chdir(tmp_path)
    assert bench.main([]) == 0
    assert json.loads((tmp_path / "runs" / "benchmarks" / "physics_stability.json").read_text()
                      )["cases"][0]["label"] == "defaults"
    assert not recorded.exists()
    assert bench.main(["--record"]) == 0 and recorded.exists()


def test_the_dribble_benchmark_checks_its_aims_and_records_only_when_asked(
        tmp_path, monkeypatch, benchmark_script):
    bench = benchmark_script("dribble")
    recorded = tmp_path / "recorded.json"
    monkeypatch.setattr(bench, "RESULTS", recorded)
    run = tmp_path / "run"
    run.mkdir()
    (run / "policy.pt").write_bytes(b"")
    (run / "run.yaml").write_text("seed: 3\nsteps: 1000\nwall_seconds: 4000\n"
                                  "wall_clock: '1:06:40'\nsteps_per_second: 0.25\n"
                                  "git: {commit: abc}\n")
    figures = {"frozen": 0.99, "scripted": 0.7}
    calls = []

    def match(a, b, episodes, seed, workers, db, command):
        calls.append((a, b, episodes))
        return {"m": figures[b], "time_out_rate": 0.05, "a": {"dribbles": 7}}

    monkeypatch.setattr(bench, "match", match)
    monkeypatch.setattr(bench, "paper_protocol", lambda episodes, seed, workers: {"m": 0.5})
    monkeypatch.chdir(tmp_path)
    # the seed took 66:40 > 60 minutes: one aim not met, so the exit status is 1
    assert bench.main([str(run), "--db", str(tmp_path / "t.sqlite")]) == 1
    result = json.loads((tmp_path / "runs" / "benchmarks" / "dribble.json").read_text())
    seed = result["seeds"][str(run)]
    assert seed["aims"]["m"]["met"] and not seed["aims"]["wall_minutes"]["met"]
    assert result["shipped"]["scripted"]["aims"]["m"]["met"]
    assert calls == [(str(run / "policy.pt"), "scripted", 500), ("ppo-dribble", "scripted", 2000),
                     ("ppo-dribble", "frozen", 500)]
    assert result["shipped"]["paper_protocol_scripted"] == {"m": 0.5}
    assert not recorded.exists()
    shipped = tmp_path / "shipped"
    shipped.mkdir()
    monkeypatch.setattr(bench, "SHIPPED_DIR", shipped)
    monkeypatch.setattr(bench, "REPO", tmp_path)
    assert bench.main([str(run), "--db", str(tmp_path / "t.sqlite"), "--ship-best",
                       "--json", str(tmp_path / "mine.json")]) == 1
    assert sorted(p.name for p in shipped.iterdir()) == ["ppo-dribble.pt", "ppo-dribble.run.yaml"]
    assert json.loads((tmp_path / "mine.json").read_text())["shipped_from"] == str(run)
    with pytest.raises(SystemExit):  # a folder without a finished run
        bench.main([str(tmp_path), "--db", str(tmp_path / "t.sqlite")])


def test_the_racing_benchmark_ships_the_seed_closest_to_the_line(tmp_path, monkeypatch,
                                                                benchmark_script):
    bench = benchmark_script("racing")
    figures = {}  # policy file: (mean |y| at the finish, mean speed)
    for name, offset, speed in (("wide", 0.30, 0.75), ("close", 0.05, 0.76),
                                ("slow", 0.01, 0.55)):  # "slow" misses the speed aim
        run = tmp_path / name
        run.mkdir()
        (run / "policy.pt").write_bytes(name.encode())
        (run / "run.yaml").write_text(f"seed: 0\nsteps: 300000\nwall_seconds: 200\n"
                                      f"wall_clock: '3:20'\nsteps_per_second: 1500\n"
                                      f"git: {{commit: abc}}\n# {name}\n")
        figures[str(run / "policy.pt")] = (offset, speed)

    class Comparison:
        def to_dict(self):
            return {}

        def table(self):
            return ""

    def race(spec, n, seed):
        offset, speed = figures.get(spec, (0.1, 0.7))  # the shipped name: any fine figures
        return Comparison(), {"runs": n, "finished": n, "finished_share": 1.0,
                              "mean_speed_m_s": speed, "mean_lateral_offset_m": offset}

    monkeypatch.setattr(bench, "race", race)
    shipped = tmp_path / "shipped"
    shipped.mkdir()
    monkeypatch.setattr(bench, "SHIPPED_DIR", shipped)
    monkeypatch.chdir(tmp_path)
    dirs = [str(Path(f).parent) for f in figures]
    assert bench.main([*dirs, "--json", str(tmp_path / "r.json")]) == 1  # "slow" misses one
    assert not any(shipped.iterdir())
    assert bench.main([*dirs[:2], "--ship-best", "--json", str(tmp_path / "r.json")]) == 0
    assert json.loads((tmp_path / "r.json").read_text())["shipped_from"] == dirs[1]
    assert (shipped / "ppo-racing.pt").read_bytes() == b"close"
    assert "# close" in (shipped / "ppo-racing.run.yaml").read_text()
    # among all three, "slow" is closest to the line but misses an aim: "close" still ships
    bench.main([*dirs, "--ship-best", "--json", str(tmp_path / "r.json")])
    assert json.loads((tmp_path / "r.json").read_text())["shipped_from"] == dirs[1]
