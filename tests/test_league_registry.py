"""The league registry: members, idempotent match recording, ratings kept with the matches,
clear errors; several writing processes at once; a writer killed with SIGKILL; tournament
imports."""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from league import episodes as episode_module
from league import ratings as rating_model
from league.db import EpisodeDB
from league.episodes import EpisodeResult, EpisodeSpec
from league.ratings import RatingConfig
from league.registry import END_KINDS, Match, Registry, RegistryError, match_key
from league.tournament_import import import_tournament

REPO = Path(__file__).resolve().parent.parent
#: Generous: the machine may be busy with training runs.
WAIT_S = 90.0


def _win(key: str, a: str = "scripted", b: str = "frozen", outcome: str = "a",
         **extra) -> Match:
    return Match(key, a, b, outcome, "dribble" if outcome != "draw" else "time_limit", **extra)


@pytest.fixture
def registry(tmp_path):
    with Registry(tmp_path / "league.sqlite") as reg:
        reg.add_member("frozen", "frozen", kind="permanent")
        reg.add_member("scripted", "scripted", kind="permanent")
        yield reg


def _consistent(reg: Registry) -> None:
    """integrity_check passes, keys are unique, and the stored ratings are those of rating
    every match again in id order."""
    assert reg.integrity_check() == "ok"
    members, matches, stored = reg.snapshot()
    assert len({m.key for m in matches}) == len(matches)
    replayed = rating_model.replay(reg.rating_config, [m.name for m in members],
                                   [(m.a, m.b, m.outcome) for m in matches])
    assert replayed == stored


def test_members_and_their_policy_files(registry, tmp_path):
    policy = tmp_path / "v1.pt"
    policy.write_bytes(b"weights")
    v1 = registry.add_member("v1", str(policy), steps=1000)
    assert (v1.kind, v1.steps, v1.parent) == ("learned", 1000, None)
    assert v1.sha256 == hashlib.sha256(b"weights").hexdigest()
    v2 = registry.add_member("v2", str(policy), parent="v1", steps=2000)
    assert v2.parent == "v1" and registry.member("v2") == v2
    assert [m.name for m in registry.members()] == ["frozen", "scripted", "v1", "v2"]
    policy.write_bytes(b"trained more")
    moved = registry.update_member("v2", policy=str(policy), steps=3000)
    assert moved.steps == 3000 and moved.sha256 != v2.sha256
    assert registry.add_member("frozen", "frozen", kind="permanent", exist_ok=True).id == 1
    assert registry.rating_history("v1") == [(None, rating_model.initial(RatingConfig()))]


@pytest.mark.parametrize("call, needle", [
    (lambda r: r.add_member("frozen", "random"), "already exists"),
    (lambda r: r.add_member("frozen", "random", exist_ok=True), "already exists"),
    (lambda r: r.add_member(" x", "frozen"), "surrounding spaces"),
    (lambda r: r.add_member("x", "frozen", parent="nosuch"), "unknown member 'nosuch'"),
    (lambda r: r.add_member("x", "frozen", steps=-1), "steps"),
    (lambda r: r.add_member("x", "frozen", kind="fixed"), "kind"),
    (lambda r: r.member("scriptd"), "did you mean 'scripted'"),
    (lambda r: r.record_match(_win("k", a="scriptd")), "did you mean 'scripted'"),
    (lambda r: r.record_match(_win("")), "non-empty key"),
    (lambda r: r.record_match(Match("k", "scripted", "frozen", "a", "fall")), "does not go"),
    (lambda r: r.record_match(_win("k", a_side="green")), "a_side"),
])
def test_bad_calls_are_one_clear_error(registry, call, needle):
    before = registry.members(), registry.matches()
    with pytest.raises(RegistryError) as info:
        call(registry)
    assert needle in str(info.value)
    assert (registry.members(), registry.matches()) == before  # nothing written


def test_recording_is_idempotent_and_keeps_the_ratings(registry):
    assert registry.record_match(_win("k1", seed=3)) is True
    after_one = registry.ratings()
    assert after_one["scripted"].mu > 25 > after_one["frozen"].mu
    assert registry.record_match(_win("k1", seed=3)) is False  # a retried write
    assert registry.record_matches([_win("k1", seed=3), _win("k2"), _win("k2")]) == 1
    assert registry.match_count() == 2
    with pytest.raises(RegistryError, match="another result"):
        registry.record_match(_win("k1", outcome="b", seed=3))
    registry.record_match(_win("k3", outcome="draw"))  # stored, not rated (draws left out)
    registry.record_match(_win("k4", a="frozen", b="frozen"))  # stored, never rated
    assert registry.match_count() == 4
    assert len(registry.rating_history("scripted")) == 3  # initial + k1 + k2
    records = registry.records()
    assert (records["scripted"].wins, records["scripted"].draws, records["frozen"].losses) == \
        (2, 1, 2)
    assert [m.key for m in registry.matches(after=2)] == ["k3", "k4"]
    assert [m.key for m in registry.matches(member="scripted")] == ["k1", "k2", "k3"]
    _consistent(registry)


def test_a_failing_batch_writes_nothing_and_nested_blocks_are_savepoints(registry):
    with pytest.raises(RegistryError):
        registry.record_matches([_win("k1"), _win("k2", a="nosuch")])
    assert registry.match_count() == 0 and len(registry.rating_history("scripted")) == 1
    with registry.transaction():
        registry.record_match(_win("k1"))
        with pytest.raises(RegistryError):
            registry.record_match(_win("k2", b="nosuch"))  # undone alone
        registry.record_match(_win("k3"))
    assert [m.key for m in registry.matches()] == ["k1", "k3"]
    _consistent(registry)


def test_rerate_with_another_model(registry, tmp_path):
    for i in range(6):
        registry.record_match(_win(f"k{i}", outcome="ab"[i % 3 == 0]))
    registry.record_match(_win("d", outcome="draw"))
    before = registry.ratings()
    assert registry.rerate() == before
    tie = RatingConfig(draws="tie", tau=0.0)
    changed = registry.rerate(tie)
    assert changed != before and registry.rating_config == tie
    _consistent(registry)
    registry.close()
    with pytest.raises(RegistryError, match="rerate"):
        Registry(registry.path, ratings=RatingConfig())  # not the model it rates with now
    assert Registry(registry.path, ratings=tie).ratings() == changed


def test_files_that_are_not_a_registry(tmp_path):
    (tmp_path / "notes.txt").write_text("not a database\n")
    (tmp_path / "broken.sqlite").write_bytes(b"SQLite format 3\x00" + b"\x07" * 4096)
    EpisodeDB(tmp_path / "episodes.sqlite").close()
    other = sqlite3.connect(tmp_path / "other.sqlite")
    other.execute("CREATE TABLE t (x)")
    other.close()
    (tmp_path / "empty.sqlite").touch()
    cases = {tmp_path: "is a directory", tmp_path / "notes.txt": "not an SQLite file",
             tmp_path / "broken.sqlite": "not a usable league registry",
             tmp_path / "episodes.sqlite": "tournament episode database",
             tmp_path / "other.sqlite": "not a league registry"}
    for path, needle in cases.items():
        with pytest.raises(RegistryError) as info:
            Registry(path)
        assert needle in str(info.value), path
    episodes = sqlite3.connect(tmp_path / "episodes.sqlite")  # left as it was
    assert episodes.execute("PRAGMA journal_mode").fetchone()[0] == "delete"
    episodes.close()
    for path in (tmp_path / "missing.sqlite", tmp_path / "empty.sqlite"):
        with pytest.raises(FileNotFoundError, match="soccer-marl league init"):
            Registry(path, create=False)
    assert not (tmp_path / "missing.sqlite").exists()
    with Registry(tmp_path / "empty.sqlite") as reg:  # an empty file may become one
        assert reg.members() == []


def test_end_kinds_are_the_episodes():
    assert END_KINDS == episode_module.END_KINDS
    assert match_key("league", "run", 12, 3) == "league:run:12:3"


# -- several processes ----------------------------------------------------------------------
WRITER = textwrap.dedent("""
    import sys, time
    from league.registry import Match, Registry
    path, (worker, count), start = sys.argv[1], map(int, sys.argv[2:4]), float(sys.argv[4])
    while time.time() < start:  # every writer starts at once, on a registry not made yet
        time.sleep(0.001)
    reg = Registry(path)
    for name in ("frozen", "scripted"):
        reg.add_member(name, name, kind="permanent", exist_ok=True)
    reg.add_member(f"w{worker}", "frozen", kind="learned")
    for i in range(count):
        a, b = (f"w{worker}", "scripted") if i % 2 else ("frozen", f"w{worker}")
        outcome = "ab"[i % 3 == 0]
        reg.record_match(Match(f"w{worker}:{i}", a, b, outcome, "dribble", seed=i))
        # every writer also records the same shared episodes: each must count once
        reg.record_match(Match(f"shared:{i % 10}", "scripted", "frozen", "a", "dribble"))
    reg.close()
""")


def _python(script: Path, *args: object) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.Popen([sys.executable, str(script), *map(str, args)], env=env,
                            stderr=subprocess.PIPE, text=True)


def test_concurrent_writers_lose_nothing_and_double_nothing(tmp_path):
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    path, workers, count = tmp_path / "league.sqlite", 4, 30
    start = time.time() + 2.0
    procs = [_python(script, path, w, count, start) for w in range(workers)]
    for proc in procs:
        _, err = proc.communicate(timeout=WAIT_S)
        assert proc.returncode == 0, err
    with Registry(path) as reg:
        keys = [m.key for m in reg.matches()]
        assert len(keys) == workers * count + 10
        assert set(keys) == {f"w{w}:{i}" for w in range(workers) for i in range(count)} | \
            {f"shared:{i}" for i in range(10)}
        assert len(reg.members()) == 2 + workers
        _consistent(reg)
        for w in range(workers):  # the initial rating and one per match it played
            assert len(reg.rating_history(f"w{w}")) == 1 + count


KILLED = textwrap.dedent("""
    import pathlib, sys, time
    from league.registry import Match, Registry
    path, marker, mode, count = sys.argv[1], pathlib.Path(sys.argv[2]), *sys.argv[3:5]
    count = int(count)
    reg = Registry(path)
    for name in ("frozen", "scripted"):
        reg.add_member(name, name, kind="permanent", exist_ok=True)

    def match(i):
        return Match(f"k{i}", *(("scripted", "frozen") if i % 2 else ("frozen", "scripted")),
                     "ab"[i % 3 == 0], "dribble", seed=i)

    for i in range(count):  # committed one at a time
        reg.record_match(match(i))
    if mode == "hold":  # killed inside an open transaction
        with reg.transaction():
            reg.record_matches([match(i) for i in range(count, count + 5)])
            marker.write_text("in the transaction")
            time.sleep(300)
    else:  # killed at a random point of a stream of transactions
        marker.write_text("writing")
        i = count
        while True:
            reg.record_match(match(i))
            i += 1
""")


def _kill_and_check(tmp_path: Path, mode: str, count: int) -> Path:
    script, marker = tmp_path / "killed.py", tmp_path / "marker"
    script.write_text(KILLED)
    path = tmp_path / "league.sqlite"
    proc = _python(script, path, marker, mode, count)
    deadline = time.monotonic() + WAIT_S
    while not marker.exists():
        assert proc.poll() is None, proc.communicate()[1]
        assert time.monotonic() < deadline, "the writer never got there"
        time.sleep(0.02)
    if mode == "stream":
        time.sleep(0.3 + 0.4 * os.urandom(1)[0] / 255)
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=WAIT_S)
    assert proc.returncode == -signal.SIGKILL
    return path


def test_a_writer_killed_inside_a_transaction_leaves_the_finished_matches(tmp_path):
    path = _kill_and_check(tmp_path, "hold", 12)
    with Registry(path) as reg:
        assert [m.key for m in reg.matches()] == [f"k{i}" for i in range(12)]
        _consistent(reg)
    # the run resumes: it records its episodes again from the start, and only the rest count
    script = tmp_path / "resume.py"
    script.write_text(KILLED.replace('marker.write_text("writing")', "sys.exit(0)"))
    proc = _python(script, path, tmp_path / "resumed", "stream", 17)
    assert proc.wait(timeout=WAIT_S) == 0, proc.communicate()[1]
    with Registry(path) as reg:
        assert [m.key for m in reg.matches()] == [f"k{i}" for i in range(17)]
        _consistent(reg)


def test_a_writer_killed_at_a_random_point_resumes(tmp_path):
    path = _kill_and_check(tmp_path, "stream", 5)
    with Registry(path) as reg:
        keys = [m.key for m in reg.matches()]
        assert keys == [f"k{i}" for i in range(len(keys))] and len(keys) >= 5  # a prefix
        _consistent(reg)
    with Registry(path) as reg:
        added = reg.record_matches(Match(f"k{i}", *(("scripted", "frozen") if i % 2 else
                                                     ("frozen", "scripted")),
                                         "ab"[i % 3 == 0], "dribble", seed=i)
                                   for i in range(len(keys) + 3))
        assert added == 3 and reg.match_count() == len(keys) + 3
        _consistent(reg)


# -- tournaments ------------------------------------------------------------------------------
def _episodes(path: Path, outcomes: list[tuple[str, str]], status: str = "finish") -> int:
    """An episode database with one tournament of scripted (A) against frozen (B)."""
    with EpisodeDB(path) as db:
        tid = db.create_tournament("match", ["scripted", "frozen"], 0, len(outcomes), {})
        db.add_episodes(tid, [EpisodeResult(EpisodeSpec(i, 100 + i // 2, "scripted", "frozen",
                                                        ("blue", "red")[i % 2]),
                                            blue, red, 50 + i, 5.0 + i / 10, 0.0, 0.0)
                              for i, (blue, red) in enumerate(outcomes)])
        if status == "finish":
            db.finish(tid)
    return tid


DRIBBLES = [("dribbled", "opponent_dribbled"), ("opponent_dribbled", "dribbled"),
            ("time_limit", "time_limit"), ("fell", "opponent_fell")]


def test_a_tournament_imports_once(registry, tmp_path):
    tid = _episodes(tmp_path / "episodes.sqlite", DRIBBLES)
    summary = import_tournament(registry, tmp_path / "episodes.sqlite")
    assert (summary.tournaments, summary.added, summary.present) == ([tid], 4, 0)
    matches = registry.matches()
    assert [(m.a, m.b, m.outcome, m.end_kind, m.a_side) for m in matches] == [
        ("scripted", "frozen", "a", "dribble", "blue"),
        ("scripted", "frozen", "a", "dribble", "red"),  # A played red and dribbled
        ("scripted", "frozen", "draw", "time_limit", "blue"),
        ("scripted", "frozen", "draw", "fall", "red")]
    assert matches[1].seed == 100 and matches[1].steps == 51 and matches[1].source == "tournament"
    assert registry.records()["scripted"].wins == 2
    # again, and from a copy elsewhere: nothing counts twice
    shutil.copy(tmp_path / "episodes.sqlite", tmp_path / "moved.sqlite")
    for source in ("episodes.sqlite", "moved.sqlite"):
        again = import_tournament(registry, tmp_path / source)
        assert (again.added, again.present) == (0, 4)
    _consistent(registry)


def test_import_maps_policies_to_members(registry, tmp_path):
    with EpisodeDB(tmp_path / "episodes.sqlite") as db:
        tid = db.create_tournament("match", ["blocker", "frozen"], 0, 2, {})
        db.add_episodes(tid, [EpisodeResult(EpisodeSpec(0, 1, "blocker", "frozen"), "dribbled",
                                            "opponent_dribbled", 9, 0.9, 0.0, 0.0)])
    with pytest.raises(RegistryError, match="--add-missing"):
        import_tournament(registry, tmp_path / "episodes.sqlite")
    assert registry.match_count() == 0
    mapped = import_tournament(registry, tmp_path / "episodes.sqlite",
                               names={"blocker": "scripted"})
    assert mapped.added == 1 and registry.matches()[0].a == "scripted"
    added = import_tournament(Registry(tmp_path / "other.sqlite"), tmp_path / "episodes.sqlite",
                              add_missing=True)
    assert added.members_added == ["blocker", "frozen"]
    with pytest.raises(RegistryError, match="no tournament 7"):
        import_tournament(registry, tmp_path / "episodes.sqlite", [7])
    with pytest.raises(FileNotFoundError):
        import_tournament(registry, tmp_path / "missing.sqlite")


def test_an_unfinished_tournament_imports_the_rest_later(registry, tmp_path):
    path = tmp_path / "episodes.sqlite"
    tid = _episodes(path, DRIBBLES[:2], status="running")
    assert import_tournament(registry, path).added == 2
    with EpisodeDB(path) as db:
        db.add_episodes(tid, [EpisodeResult(EpisodeSpec(2, 101, "scripted", "frozen"),
                                            "opponent_dribbled", "dribbled", 70, 7.0, 0.0, 0.0)])
    summary = import_tournament(registry, path)
    assert (summary.added, summary.present) == (1, 2)
    assert registry.matches()[-1].outcome == "b"
