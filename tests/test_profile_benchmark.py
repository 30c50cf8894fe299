"""benchmarks/profile_env.py: the shares it reads from py-spy's raw samples."""

from __future__ import annotations

import pytest


@pytest.fixture
def profile(benchmark_script):
    return benchmark_script("profile_env")


def test_shares_count_only_the_timed_loop_and_merge_lines_of_a_function(profile):
    loop = "measure (soccer_marl/bench/env.py:78)"
    raw = "\n".join([
        f"<module> (x.py:1);{loop};step (env.py:10);mj_step (world.py:5) 6",
        f"<module> (x.py:1);{loop};step (env.py:12);sense (perception.py:7) 3",
        f"<module> (x.py:1);{loop};step (env.py:12) 1",
        "<module> (x.py:1);import (boot.py:3) 50",  # outside the loop: not counted
        "<module> (x.py:1);measure (soccer_marl/bench/env.py:60);workload (env.py:9) 7",
    ])
    result = profile.shares(raw, top=10, lines=range(70, 80))
    assert result["samples"] == 10
    own = {row["function"]: row["share"] for row in result["own"]}
    assert own == {"mj_step (world.py)": 0.6, "sense (perception.py)": 0.3, "step (env.py)": 0.1}
    inclusive = {row["function"]: row["share"] for row in result["inclusive"]}
    assert inclusive["step (env.py)"] == 1.0
    assert inclusive["measure (soccer_marl/bench/env.py)"] == 1.0
    assert "import (boot.py)" not in inclusive and "workload (env.py)" not in inclusive


def test_the_loop_lines_are_measures_own(profile):
    import inspect

    from soccer_marl.bench.env import measure

    lines = profile.loop_lines()
    source, first = inspect.getsourcelines(measure)
    body = source[lines.start - first:lines.stop - first]
    assert [line.strip() for line in body] == ["stepper.run(steps)"]


def test_no_py_spy_is_a_clear_error(profile, monkeypatch, capsys):
    monkeypatch.setattr(profile.shutil, "which", lambda name: None)
    with pytest.raises(SystemExit):
        profile.main([])
    assert "py-spy is not installed" in capsys.readouterr().err
