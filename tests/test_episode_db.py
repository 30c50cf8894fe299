"""The episode database: round trip, atomic batches, look-ups, run status, bad paths."""

from __future__ import annotations

import sqlite3

import pytest

from league.db import SCHEMA, EpisodeDB, check_database_path
from league.episodes import EpisodeResult, EpisodeSpec


def result(index: int, blue: str = "dribbled", red: str = "opponent_dribbled",
           steps: int = 120, a_side: str = "blue") -> EpisodeResult:
    return EpisodeResult(EpisodeSpec(index, 1000 + index // 2, "scripted", "frozen", a_side),
                         blue, red, steps, steps / 10, 12.5 + index / 3, -7.25 - index / 7)


RESULTS = [result(0), result(1, "opponent_dribbled", "dribbled", 98, "red"),
           result(2, "fell", "opponent_fell", 40), result(3, "time_limit", "time_limit", 3000,
                                                          "red"),
           result(4, "fell", "fell", 12), result(5, "ball_out", "ball_out", 77, "red")]


@pytest.fixture
def db(tmp_path):
    with EpisodeDB(tmp_path / "sub" / "episodes.sqlite") as db:
        yield db


def test_round_trip(db):
    config = {"env": {"max_steps": 3000}, "command": "soccer-marl tournament scripted frozen"}
    tid = db.create_tournament("match", ["scripted", "frozen"], 7, 6, config)
    db.add_episodes(tid, RESULTS[:4])
    db.add_episodes(tid, RESULTS[4:])
    assert db.episodes(tid) == RESULTS
    row = db.tournament(tid)
    assert row["policies"] == ["scripted", "frozen"] and row["config"] == config
    assert row["seed"] == 7 and row["episodes_per_pair"] == 6 and row["finished"] is None
    db.finish(tid)
    assert db.tournament(tid)["finished"] is not None
    ids = db.episode_ids(tid)
    assert [db.episode(i) for i in ids] == [(tid, r) for r in RESULTS]


def test_derived_columns(db):
    tid = db.create_tournament("match", ["scripted", "frozen"], 0, 6, {})
    db.add_episodes(tid, RESULTS)
    rows = db._conn.execute("SELECT blue, red, winner, end_kind, fallen FROM episodes "
                            "ORDER BY idx").fetchall()
    assert [tuple(r) for r in rows] == [
        ("scripted", "frozen", "blue", "dribble", None),
        ("frozen", "scripted", "red", "dribble", None),
        ("scripted", "frozen", None, "fall", "blue"),
        ("frozen", "scripted", None, "time_limit", None),
        ("scripted", "frozen", None, "fall", "both"),
        ("frozen", "scripted", None, "ball_out", None)]


def test_a_failing_batch_leaves_nothing(db):
    tid = db.create_tournament("match", ["scripted", "frozen"], 0, 6, {})
    db.add_episodes(tid, RESULTS[:2])
    with pytest.raises(sqlite3.IntegrityError):
        db.add_episodes(tid, [RESULTS[2], RESULTS[3], RESULTS[0]])  # index 0 exists already
    assert db.episodes(tid) == RESULTS[:2]
    with pytest.raises(sqlite3.IntegrityError):  # no such tournament
        db.add_episodes(tid + 1, RESULTS[2:])
    assert db.episodes(tid + 1) == []


def test_reopening_keeps_everything(tmp_path):
    path = tmp_path / "episodes.sqlite"
    with EpisodeDB(path) as db:
        tid = db.create_tournament("round_robin", ["a", "b", "c"], 3, 2, {"x": 1})
        db.add_episodes(tid, RESULTS)
    with EpisodeDB(path) as db:
        assert db.episodes(tid) == RESULTS
        assert [t["id"] for t in db.tournaments()] == [tid]


def test_unknown_ids_raise(db):
    with pytest.raises(KeyError, match="no episode 5"):
        db.episode(5)
    with pytest.raises(KeyError, match="no tournament 9"):
        db.tournament(9)
    with pytest.raises(sqlite3.IntegrityError):
        db.create_tournament("league", ["a", "b"], 0, 2, {})


def test_status_follows_the_run(db):
    tid = db.create_tournament("match", ["scripted", "frozen"], 0, 6, {})
    assert (db.tournament(tid)["status"], db.tournament(tid)["error"]) == ("running", None)
    db.interrupt(tid, "KeyboardInterrupt")
    row = db.tournament(tid)
    assert (row["status"], row["error"], row["finished"]) == ("interrupted", "KeyboardInterrupt",
                                                              None)
    other = db.create_tournament("match", ["scripted", "frozen"], 0, 6, {})
    db.finish(other)
    assert db.tournament(other)["status"] == "finished"
    with pytest.raises(sqlite3.IntegrityError):
        db._conn.execute("UPDATE tournaments SET status = 'paused' WHERE id = ?", (tid,))


def test_episode_id_range_when_written_out_of_order(db):
    # workers hand results back in any order: ids follow the writes, not the episode index
    earlier = db.create_tournament("match", ["a", "b"], 0, 2, {})
    db.add_episodes(earlier, RESULTS[:2])
    tid = db.create_tournament("match", ["scripted", "frozen"], 0, 6, {})
    db.add_episodes(tid, RESULTS[3:])
    db.add_episodes(tid, RESULTS[:3])
    ids = db.episode_ids(tid)  # in index order
    assert ids[0] != min(ids) and ids[-1] != max(ids)
    assert db.episode_id_range(tid) == (3, 8) == (min(ids), max(ids))
    assert db.episode_id_range(tid + 1) is None


def test_an_old_database_gains_the_status_and_team_size_columns(tmp_path):
    path = tmp_path / "old.sqlite"
    old_schema = SCHEMA.replace("""    finished TEXT,
    status TEXT NOT NULL DEFAULT 'running'
        CHECK (status IN ('running', 'finished', 'interrupted')),
    error TEXT,
    team_size INTEGER NOT NULL DEFAULT 1 CHECK (team_size >= 1)
""", "    finished TEXT\n")
    assert "status" not in old_schema and "team_size" not in old_schema
    with sqlite3.connect(path) as conn:
        conn.executescript(old_schema)
        for finished in ("2026-01-01T00:00:00", None):
            conn.execute("INSERT INTO tournaments (created, kind, policies, seed, "
                         "episodes_per_pair, config, finished) VALUES ('x', 'match', '[]', 0, "
                         "2, '{}', ?)", (finished,))
    conn.close()
    with EpisodeDB(path) as db:
        assert [t["status"] for t in db.tournaments()] == ["finished", "interrupted"]
        assert [t["team_size"] for t in db.tournaments()] == [1, 1]
        tid = db.create_tournament("match", ["a", "b"], 0, 2, {})
        assert db.tournament(tid)["status"] == "running"
        teams = db.create_tournament("match", ["a", "b"], 0, 2, {"env": {"team_size": 3}})
        assert db.tournament(teams)["team_size"] == 3


def test_paths_that_cannot_hold_a_database(tmp_path):
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(ValueError, match="is a directory"):
        EpisodeDB(tmp_path)
    with pytest.raises(ValueError, match="not an episode database"):
        EpisodeDB(tmp_path / "notes.txt")
    with pytest.raises(ValueError, match="notes.txt is a file"):
        EpisodeDB(tmp_path / "notes.txt" / "t.sqlite")
    with pytest.raises(FileNotFoundError, match="soccer-marl tournament"):
        check_database_path(tmp_path / "none.sqlite", must_exist=True)
    assert check_database_path(tmp_path / "new" / "t.sqlite") == tmp_path / "new" / "t.sqlite"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]
