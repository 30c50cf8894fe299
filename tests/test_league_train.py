"""``soccer-marl league train``: a tiny run (the curriculum's stages, then league opponents)
writes matches and snapshot members, resumes in a new session, and after ``kill -9`` mid-run
resumes with the registry intact, no match lost or counted twice and no half-written
snapshot."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from league import ratings
from league.registry import Match, Registry, file_sha256
from league.train_config import load_league_train_config, plan_league_run
from league.trainer import LATEST, LeagueTrainer, train_league
from policies.loading import load_policy
from soccer_marl.config import ConfigError
from soccer_marl.curriculum import Curriculum
from soccer_marl.training import checkpoints, curves

TINY = "league/train-tiny.yaml"  # 16 steps an iteration, league from the third, 8 iterations


def _quiet(_: str) -> None:
    pass


def _key_parts(key: str) -> tuple[int, int, int, int]:
    """(session, iteration, copy, k) of ``league:<learner>:<session>:<it>:<copy>:<k>``."""
    return tuple(int(p) for p in key.split(":")[-4:])  # type: ignore[return-value]


def _check_consistent(registry: Registry, learner: str) -> None:
    """Integrity, ratings that replay from the matches, members whose files are whole."""
    assert registry.integrity_check() == "ok"
    members, matches, stored = registry.snapshot()
    replayed = ratings.replay(registry.rating_config, [m.name for m in members],
                              [(m.a, m.b, m.outcome) for m in matches])
    for name, rating in stored.items():
        assert rating.mu == pytest.approx(replayed[name].mu)
        assert rating.sigma == pytest.approx(replayed[name].sigma)
    for m in members:
        if m.kind == "learned":
            assert file_sha256(m.policy) == m.sha256 or m.name == learner
            load_policy(m.policy, task="dribble")  # complete and loadable


def test_a_tiny_league_run_records_matches_and_snapshots_and_resumes(tmp_path):
    db, run = tmp_path / "league.sqlite", tmp_path / "tiny"
    config, run_dir, resume = plan_league_run(TINY, {}, run, None, registry=db)
    assert not resume and config.name == "tiny" and Path(config.registry).is_absolute()
    lines: list[str] = []
    card = train_league(config, run_dir, log=lines.append)
    assert card["steps"] == 128 and card["league"]["matches"] > 0
    assert any("snapshot tiny-g1 joined the league at step 32" in line for line in lines)
    progress = [line for line in lines if line.startswith("it ")]
    assert "pool 5" in progress[-1] and "latest tiny-g3" in progress[-1]  # g4 joins after it
    with Registry(db, create=False) as registry:
        members = {m.name: m for m in registry.members()}
        assert list(members) == ["frozen", "scripted", "tiny", "tiny-g1", "tiny-g2", "tiny-g3",
                                 "tiny-g4"]
        assert [members[f"tiny-g{n}"].parent for n in (1, 2, 3, 4)] == ["tiny", "tiny-g1",
                                                                        "tiny-g2", "tiny-g3"]
        assert [members[f"tiny-g{n}"].steps for n in (1, 2, 3, 4)] == [32, 64, 96, 128]
        assert members["tiny"].steps == 128 and members["tiny"].policy == str(
            (run / LATEST).resolve())
        matches = registry.matches()
        assert matches and all(m.a == "tiny" and m.source == "league" for m in matches)
        parts = [_key_parts(m.key) for m in matches]
        assert {p[0] for p in parts} == {1} and min(p[1] for p in parts) >= 2  # league stage
        assert {m.b for m in matches} <= set(members)
        _check_consistent(registry, "tiny")
        first = {m.key: m for m in matches}
    rows = curves.read_rows(run / curves.PROGRESS)
    assert [r["league"]["stage"] for r in rows[:3]] == ["scripted", "league", "league"]
    assert yaml.safe_load((run / "run.yaml").read_text())["league"]["snapshots"] == 4
    # a changed config is refused; a fresh run in the same folder too
    with pytest.raises(ValueError, match="train.seed: 0 != 3"):
        plan_league_run(None, {"seed": 3}, None, run)
    with pytest.raises(ValueError, match="already holds a league training run"):
        plan_league_run(TINY, {}, run, None, registry=db)
    # resumed with a larger budget: a new session, the old matches kept
    config, run_dir, resume = plan_league_run(None, {"total_steps": 176}, None, run)
    assert resume and config.train.total_steps == 176
    card = train_league(config, run_dir, resume=True, log=_quiet)
    assert card["steps"] == 176 and card["resumes"] == 1
    with Registry(db, create=False) as registry:
        matches = registry.matches()
        assert all(first[key].same_result(m) for key, m in ((m.key, m) for m in matches)
                   if key in first) and set(first) <= {m.key for m in matches}
        later = [_key_parts(m.key) for m in matches if m.key not in first]
        assert later and {p[0] for p in later} == {2} and min(p[1] for p in later) >= 8
        assert registry.member("tiny-g5").parent == "tiny-g4"
        _check_consistent(registry, "tiny")


def test_a_snapshot_joins_once_the_learner_beats_its_pool_by_the_margin(tmp_path):
    config = load_league_train_config(TINY, registry=str(tmp_path / "l.sqlite"), snapshots={
        "every_steps": 0, "margin": 0.2, "min_games": 3})
    trainer = LeagueTrainer(config, tmp_path / "learner")
    trainer.curriculum = Curriculum(opponent_steps=(0, 0), steps=1)  # the league stage
    with Registry(config.registry) as registry:
        trainer.registry = registry
        for name in ("frozen", "scripted"):
            registry.add_member(name, name, kind="permanent")
        registry.add_member("learner", "straight", kind="learned")

        def win(n: int, b: str) -> None:
            start = registry.match_count()
            registry.record_matches(Match(f"k{start + i}", "learner", b, "a", "dribble")
                                    for i in range(n))
            trainer.payoff.add_matches(registry.matches(after=trainer.payoff.last_id))

        win(3, "frozen")
        win(2, "scripted")
        assert trainer._snapshot_reason() is None  # 2 games against scripted: too few
        win(1, "scripted")
        assert trainer._snapshot_reason() == "x >= 0.7 against all 2 of its pool"
        trainer.curriculum = Curriculum(opponent_steps=(0, 10), steps=1)  # scripted stage
        assert trainer._snapshot_reason() is None
        trainer.registry = None


def test_periodic_snapshots_only_in_the_periodic_stages(tmp_path):
    config = load_league_train_config(TINY, registry=str(tmp_path / "l.sqlite"), snapshots={
        "every_steps": 32, "periodic_stages": ["frozen", "scripted"]})
    assert config.snapshots.periodic_stages == ("frozen", "scripted")
    assert load_league_train_config(TINY, snapshots=config.to_dict()["snapshots"]).snapshots \
        == config.snapshots  # as a run folder's league.yaml keeps it
    trainer = LeagueTrainer(config, tmp_path / "learner")
    trainer.steps = 64
    trainer.curriculum = Curriculum(opponent_steps=(0, 10), steps=1)  # scripted stage
    assert trainer._snapshot_reason() == "every 32 steps"
    trainer.curriculum = Curriculum(opponent_steps=(0, 0), steps=1)  # the league stage
    assert trainer._snapshot_reason() is None  # margin 0: none
    with pytest.raises(ConfigError, match="periodic_stages: unknown stage 'legue'"):
        load_league_train_config(TINY, snapshots={"periodic_stages": ["legue"]})


def test_the_default_league_run_gates_its_league_stage_snapshots(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the default run folder is relative: not this checkout's runs/
    config, run_dir, resuming = plan_league_run(None, {}, None, None,
                                                registry=str(tmp_path / "l.sqlite"))
    assert not resuming and run_dir == Path("runs/league/train-gated-seed0")
    assert config.snapshots.periodic_stages == ("frozen", "scripted")
    assert config.snapshots.margin == pytest.approx(0.2)
    assert config.train.curriculum.opponent_stages[-1] == "league"
    periodic = load_league_train_config("league/train.yaml")  # every 400k steps throughout
    assert periodic.snapshots.periodic_stages == ()
    assert periodic.train == config.train


def _kill_when_matches_pass_the_checkpoint(argv: list[str], run: Path, db: Path) -> None:
    """Run ``soccer-marl ARGV`` and ``kill -9`` it once the registry holds a match of an
    iteration after the run's latest checkpoint and a snapshot member (or fail after 120 s)."""
    process = subprocess.Popen([sys.executable, "-m", "soccer_marl.cli", *argv],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    try:
        while True:
            assert process.poll() is None, process.stderr.read().decode()
            assert time.monotonic() < deadline, "the run did not get there in 120 s"
            time.sleep(0.05)
            found = checkpoints.checkpoints(run)
            if not found or not db.exists():
                continue
            with Registry(db, create=False) as registry:
                iterations = [_key_parts(k)[1] for k in registry.match_keys("league:")]
                snapshot = any(m.name.endswith("-g1") for m in registry.members())
            if snapshot and iterations and max(iterations) > max(found):
                return
    finally:
        if process.poll() is None:
            os.kill(process.pid, signal.SIGKILL)
        process.wait()
        process.stderr.close()


def test_kill_9_mid_run_then_resume_loses_and_doubles_nothing(tmp_path):
    config = {**load_league_train_config(TINY).to_dict(), "registry": str(tmp_path / "l.sqlite")}
    config["train"]["save_interval"] = 4  # checkpoints at 0, 4, 8, ... and at each snapshot
    config["snapshots"]["every_steps"] = 48  # iterations 2, 5, 8, ...
    path = tmp_path / "kill.yaml"
    path.write_text(yaml.safe_dump(config))
    db, run = tmp_path / "l.sqlite", tmp_path / "run"
    _kill_when_matches_pass_the_checkpoint(
        ["league", "train", "--config", str(path), "--out", str(run), "--steps", "1600",
         "--workers", "1"], run, db)  # opponents go to the copies over a worker's pipe
    assert not (run / "run.yaml").exists()  # it did not finish
    with Registry(db, create=False) as registry:
        assert registry.integrity_check() == "ok"
        before = {m.key: m for m in registry.matches()}
        members_before = {m.name for m in registry.members()}
    last = max(checkpoints.checkpoints(run))
    assert max(_key_parts(k)[1] for k in before) > last  # matches after the checkpoint
    config, run_dir, resume = plan_league_run(None, {"total_steps": 16 * (last + 4),
                                                     "workers": 0}, None, run)
    assert resume and config.train.workers == 0
    train_league(config, run_dir, resume=True, log=_quiet)
    with Registry(db, create=False) as registry:
        matches = registry.matches()
        keys = [m.key for m in matches]
        assert len(keys) == len(set(keys))
        assert set(before) <= set(keys)  # none lost ...
        assert all(before[m.key].same_result(m) for m in matches if m.key in before)
        resumed = [_key_parts(k) for k in keys if k not in before]  # ... none counted twice:
        assert resumed and {p[0] for p in resumed} == {2}  # the redone iterations, new keys
        assert min(p[1] for p in resumed) == last + 1
        assert members_before <= {m.name for m in registry.members()}
        _check_consistent(registry, run.name)
    assert not list(run.rglob(".*.tmp"))  # no half-written file left
    for found in checkpoints.checkpoints(run).values():
        checkpoints.read_checkpoint(found)
