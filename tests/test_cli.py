"""The soccer-marl command line."""

from __future__ import annotations

import json

import pytest

from soccer_marl import cli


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


def test_bench_needs_a_subcommand(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["bench"])
    assert exc.value.code == 2


def test_unknown_command(capsys):
    with pytest.raises(SystemExit):
        cli.main(["fly"])
