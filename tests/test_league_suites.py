"""The suite each snapshot plays in the background of a league run (``league.suite_jobs``):
its figures in the registry's ``suites`` table (schema 3, an older file migrated), in the
league table, and after a kill the result left on disk recorded or the suite played again."""

from __future__ import annotations

import sqlite3

import pytest

from league.registry import Registry, RegistryError, SuiteFigures
from league.suite_jobs import SuiteJobs, SuiteRunConfig
from league.train_config import load_league_train_config, plan_league_run
from league.trainer import train_league
from soccer_marl import cli
from soccer_marl.config import ConfigError

TINY = "league/train-tiny.yaml"
SHORT = {"episodes": 2, "opponents": ["frozen", "blocker"], "max_steps": 10}


def _figures(rate: float) -> SuiteFigures:
    return SuiteFigures(episodes=2, dribble_rate=rate, fall_rate=0.0, m=None, time_out_rate=1.0,
                        ball_out_rate=0.0)


def test_suite_figures_are_stored_per_member_and_opponent_and_replaced(tmp_path):
    with Registry(tmp_path / "l.sqlite") as registry:
        registry.add_member("a", "scripted")
        registry.record_suite("a", {"frozen": _figures(0.5), "blocker": _figures(0.0)})
        registry.record_suite("a", {"frozen": _figures(1.0)})  # played again: replaced
        assert registry.suites() == {"a": {"blocker": _figures(0.0), "frozen": _figures(1.0)}}
        with pytest.raises(RegistryError, match="unknown member 'b'"):
            registry.record_suite("b", {"frozen": _figures(1.0)})
        with pytest.raises(RegistryError, match="at least one opponent"):
            registry.record_suite("a", {})
        with pytest.raises(sqlite3.IntegrityError):  # a share is in [0, 1]
            registry.record_suite("a", {"frozen": _figures(1.5)})


def test_a_schema_2_registry_gains_the_suites_table(tmp_path):
    path = tmp_path / "l.sqlite"
    with Registry(path) as registry:
        registry.add_member("a", "scripted")
    conn = sqlite3.connect(path)
    conn.execute("DROP TABLE suites")
    conn.execute("PRAGMA user_version = 2")
    conn.commit()
    conn.close()
    with Registry(path) as registry:
        assert registry.suites() == {}
        registry.record_suite("a", {"frozen": _figures(1.0)})
        assert registry.integrity_check() == "ok"
    assert sqlite3.connect(path).execute("PRAGMA user_version").fetchone()[0] == 3


def test_the_suite_config_is_checked():
    assert not SuiteRunConfig().enabled
    for bad, match in (({"episodes": 3}, "even"), ({"opponents": "frozen"}, "a list"),
                       ({"opponents": ["frozen", "frozen"]}, "named twice"),
                       ({"max_steps": 0}, "max_steps"), ({"workers": 0}, "workers")):
        with pytest.raises(ConfigError, match=match):
            load_league_train_config(TINY, suite=bad)
    with pytest.raises(ConfigError, match="episods"):
        load_league_train_config(TINY, suite={"episods": 2})


def test_each_snapshot_plays_the_suite_in_the_background_and_a_resume_finishes_them(
        tmp_path, capsys):
    db, run = tmp_path / "league.sqlite", tmp_path / "tiny"
    config, run_dir, _ = plan_league_run(TINY, {}, run, None, registry=db, suite=SHORT)
    lines: list[str] = []
    train_league(config, run_dir, log=lines.append)
    snapshots = [f"tiny-g{n}" for n in (1, 2, 3, 4)]
    with Registry(db, create=False) as registry:
        suites = registry.suites()
        assert sorted(suites) == snapshots  # the last one waited for at the end
        for figures in suites.values():
            assert list(figures) == ["frozen", "blocker"]
            assert all(f.episodes == 2 and 0 <= f.dribble_rate <= 1 for f in figures.values())
    assert sum(line.startswith("suite of tiny-g") for line in lines) == 4
    assert cli.main(["league", "table", "--league", str(db)]) == 0
    assert "suite worst" in capsys.readouterr().out

    # killed before it took g2's result, and before g3's suite had ended: on resume g2's result
    # on disk is recorded, g3's suite is played again, g5's (new) played too
    jobs = SuiteJobs(run, config.suite)
    jobs.result_path("tiny-g3").unlink()
    conn = sqlite3.connect(db)
    conn.execute("DELETE FROM suites WHERE member_id IN (SELECT id FROM members WHERE name IN "
                 "('tiny-g2', 'tiny-g3'))")
    conn.commit()
    conn.close()
    g2_log = (run / "suites" / "tiny-g2.log").stat().st_mtime_ns
    config, run_dir, resume = plan_league_run(None, {"total_steps": 160}, None, run)
    lines.clear()
    train_league(config, run_dir, resume=True, log=lines.append)
    with Registry(db, create=False) as registry:
        assert sorted(registry.suites()) == [*snapshots, "tiny-g5"]
    assert (run / "suites" / "tiny-g2.log").stat().st_mtime_ns == g2_log  # not played again
    assert jobs.result_path("tiny-g3").is_file()
    assert sorted(line.split()[2] for line in lines if line.startswith("suite of")) == [
        "tiny-g2", "tiny-g3", "tiny-g5"]


def test_a_failed_suite_is_reported_not_recorded(tmp_path):
    jobs = SuiteJobs(tmp_path, SuiteRunConfig(**SHORT), log=(lines := []).append)
    jobs.start("gone", str(tmp_path / "missing.pt"))
    assert jobs.finished(wait=True) == {} and not jobs.running
    assert "the suite of gone failed" in lines[0]
    assert (tmp_path / "suites" / "gone.log").read_text()  # its error kept
