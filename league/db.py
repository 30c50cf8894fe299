"""The episode database (SQLite, stdlib ``sqlite3``): every tournament episode with its seed.

Two tables (``docs/tournament.md``):

* ``tournaments``: one row per ``soccer-marl tournament`` run: its kind (``match`` or
  ``round_robin``), the policy specs (lineups in matches of teams), the players per team
  (``team_size``), the tournament seed, episodes per pair, the configuration
  (environment overrides, workers, command, package versions) as JSON, its ``status``
  (``running``, ``finished``, or ``interrupted`` when it ended early by any cause, with the
  cause in ``error``) and ``finished`` (the time it finished, else NULL);
* ``episodes``: one row per episode: its index in the tournament, seed, the policies of A and B
  and A's side (so that blue's and red's policies follow), each side's outcome as the
  environment reported it, and the derived winner, end kind and fallen side, the length in
  policy steps and simulated seconds, each side's return, and the digest of the simulation's
  state at its end (``final_state``, ``soccer_marl.world.world.state_digest``).

Episodes are written in batches, each batch one transaction: a batch that fails leaves nothing
behind. Together with the tournament's environment overrides, a row holds all that is needed to
replay its episode (``league.replay``). A database written before ``status`` existed gains the
column when opened (its unfinished tournaments become ``interrupted``), one written before
``team_size`` gains it as 1, one before ``final_state`` gains it empty (NULL).
"""

from __future__ import annotations

import json
import os
import sqlite3
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from league.episodes import EpisodeResult, EpisodeSpec
from league.sqlite_files import check_sqlite_path

DEFAULT_DB = "runs/tournaments.sqlite"

SCHEMA = """
CREATE TABLE IF NOT EXISTS tournaments (
    id INTEGER PRIMARY KEY,
    created TEXT NOT NULL,
    kind TEXT NOT NULL CHECK (kind IN ('match', 'round_robin')),
    policies TEXT NOT NULL,
    seed INTEGER NOT NULL,
    episodes_per_pair INTEGER NOT NULL,
    config TEXT NOT NULL,
    finished TEXT,
    status TEXT NOT NULL DEFAULT 'running'
        CHECK (status IN ('running', 'finished', 'interrupted')),
    error TEXT,
    team_size INTEGER NOT NULL DEFAULT 1 CHECK (team_size >= 1)
);
CREATE TABLE IF NOT EXISTS episodes (
    id INTEGER PRIMARY KEY,
    tournament_id INTEGER NOT NULL REFERENCES tournaments (id) ON DELETE CASCADE,
    idx INTEGER NOT NULL,
    seed INTEGER NOT NULL,
    a TEXT NOT NULL,
    b TEXT NOT NULL,
    a_side TEXT NOT NULL CHECK (a_side IN ('blue', 'red')),
    blue TEXT NOT NULL,
    red TEXT NOT NULL,
    blue_outcome TEXT NOT NULL,
    red_outcome TEXT NOT NULL,
    winner TEXT CHECK (winner IN ('blue', 'red')),
    end_kind TEXT NOT NULL,
    fallen TEXT CHECK (fallen IN ('blue', 'red', 'both')),
    steps INTEGER NOT NULL CHECK (steps >= 0),
    seconds REAL NOT NULL,
    blue_return REAL NOT NULL,
    red_return REAL NOT NULL,
    final_state TEXT,
    UNIQUE (tournament_id, idx)
);
"""

_EPISODE_COLUMNS = ("tournament_id", "idx", "seed", "a", "b", "a_side", "blue", "red",
                    "blue_outcome", "red_outcome", "winner", "end_kind", "fallen", "steps",
                    "seconds", "blue_return", "red_return", "final_state")


STATUSES = ("running", "finished", "interrupted")
_MAKE_ONE = "a tournament writes one: soccer-marl tournament scripted frozen --episodes 2 --db {}"


def check_database_path(path: str | os.PathLike, must_exist: bool = False) -> Path:
    """``path`` as a Path that can hold an episode database: not a directory, an SQLite file
    (or empty) when it exists, in a folder that exists or can be made. FileNotFoundError (when
    ``must_exist`` and it is missing, saying how to make one) or ValueError otherwise."""
    return check_sqlite_path(path, must_exist, "an episode database", _MAKE_ONE.format(path))


def _row(tournament_id: int, r: EpisodeResult) -> tuple[Any, ...]:
    s = r.spec
    return (tournament_id, s.index, s.seed, s.a, s.b, s.a_side, s.blue, s.red, r.blue_outcome,
            r.red_outcome, r.winner_side, r.end, r.fallen, r.steps, r.seconds, r.blue_return,
            r.red_return, r.final_state)


def _result(row: sqlite3.Row) -> EpisodeResult:
    spec = EpisodeSpec(row["idx"], row["seed"], row["a"], row["b"], row["a_side"])
    return EpisodeResult(spec, row["blue_outcome"], row["red_outcome"], row["steps"],
                         row["seconds"], row["blue_return"], row["red_return"],
                         final_state=row["final_state"])


class EpisodeDB:
    """An open episode database (created with its schema when missing)."""

    def __init__(self, path: str | Path = DEFAULT_DB) -> None:
        self.path = check_database_path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._conn = sqlite3.connect(self.path)
        self._conn.row_factory = sqlite3.Row
        try:
            self._conn.execute("PRAGMA foreign_keys = ON")
            with self._conn:
                self._conn.executescript(SCHEMA)
                self._migrate()
        except sqlite3.DatabaseError as exc:
            self._conn.close()
            raise ValueError(f"{self.path} is not an episode database ({exc})") from exc

    def _migrate(self) -> None:
        """Add ``status``, ``error``, ``team_size`` and the episodes' ``final_state`` to a
        database written before they existed."""
        columns = {row["name"] for row in self._conn.execute("PRAGMA table_info(tournaments)")}
        if "status" not in columns:
            self._conn.execute("ALTER TABLE tournaments ADD COLUMN status TEXT NOT NULL "
                               "DEFAULT 'running' CHECK (status IN ('running', 'finished', "
                               "'interrupted'))")
            self._conn.execute("UPDATE tournaments SET status = CASE WHEN finished IS NULL "
                               "THEN 'interrupted' ELSE 'finished' END")
        if "error" not in columns:
            self._conn.execute("ALTER TABLE tournaments ADD COLUMN error TEXT")
        if "team_size" not in columns:
            self._conn.execute("ALTER TABLE tournaments ADD COLUMN team_size INTEGER NOT NULL "
                               "DEFAULT 1 CHECK (team_size >= 1)")
        episodes = {row["name"] for row in self._conn.execute("PRAGMA table_info(episodes)")}
        if "final_state" not in episodes:
            self._conn.execute("ALTER TABLE episodes ADD COLUMN final_state TEXT")

    def __enter__(self) -> EpisodeDB:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._conn.close()

    # -- writing ----------------------------------------------------------------------------
    def create_tournament(self, kind: str, policies: Sequence[str], seed: int,
                          episodes_per_pair: int, config: dict[str, Any]) -> int:
        """A new tournament row; returns its id. Its team size is the environment's
        (``config["env"]["team_size"]``, 1 without one)."""
        team_size = int(config.get("env", {}).get("team_size", 1))
        with self._conn:
            cursor = self._conn.execute(
                "INSERT INTO tournaments (created, kind, policies, seed, episodes_per_pair, "
                "config, status, team_size) VALUES (?, ?, ?, ?, ?, ?, 'running', ?)",
                (time.strftime("%Y-%m-%dT%H:%M:%S%z"), kind, json.dumps(list(policies)), seed,
                 episodes_per_pair, json.dumps(config, sort_keys=True), team_size))
        assert cursor.lastrowid is not None
        return cursor.lastrowid

    def add_episodes(self, tournament_id: int, results: Sequence[EpisodeResult]) -> None:
        """Write ``results`` in one transaction: all of them or, on any error, none."""
        placeholders = ", ".join("?" * len(_EPISODE_COLUMNS))
        with self._conn:
            self._conn.executemany(
                f"INSERT INTO episodes ({', '.join(_EPISODE_COLUMNS)}) VALUES ({placeholders})",
                [_row(tournament_id, r) for r in results])

    def finish(self, tournament_id: int) -> None:
        """Mark the tournament complete."""
        with self._conn:
            self._conn.execute("UPDATE tournaments SET finished = ?, status = 'finished', "
                               "error = NULL WHERE id = ?",
                               (time.strftime("%Y-%m-%dT%H:%M:%S%z"), tournament_id))

    def reopen(self, tournament_id: int) -> None:
        """Mark an interrupted tournament as running again (its missing episodes to come)."""
        with self._conn:
            self._conn.execute("UPDATE tournaments SET status = 'running', error = NULL "
                               "WHERE id = ?", (tournament_id,))

    def latest_interrupted(self) -> int | None:
        """The id of the latest interrupted tournament, None when there is none."""
        row = self._conn.execute("SELECT MAX(id) FROM tournaments WHERE status = "
                                 "'interrupted'").fetchone()
        return None if row[0] is None else int(row[0])

    def interrupt(self, tournament_id: int, error: str) -> None:
        """Mark the tournament as ended early, by ``error`` (its cause, one line)."""
        with self._conn:
            self._conn.execute("UPDATE tournaments SET status = 'interrupted', error = ? "
                               "WHERE id = ?", (error, tournament_id))

    # -- reading ----------------------------------------------------------------------------
    def tournament(self, tournament_id: int) -> dict[str, Any]:
        """The tournament row as a dict (``policies`` and ``config`` decoded)."""
        row = self._conn.execute("SELECT * FROM tournaments WHERE id = ?",
                                 (tournament_id,)).fetchone()
        if row is None:
            raise KeyError(f"no tournament {tournament_id} in {self.path}")
        data = dict(row)
        data["policies"] = json.loads(data["policies"])
        data["config"] = json.loads(data["config"])
        return data

    def tournaments(self) -> list[dict[str, Any]]:
        """Every tournament, oldest first."""
        ids = [r[0] for r in self._conn.execute("SELECT id FROM tournaments ORDER BY id")]
        return [self.tournament(i) for i in ids]

    def episodes(self, tournament_id: int) -> list[EpisodeResult]:
        """The tournament's episodes in index order."""
        rows = self._conn.execute("SELECT * FROM episodes WHERE tournament_id = ? ORDER BY idx",
                                  (tournament_id,))
        return [_result(r) for r in rows]

    def episode(self, episode_id: int) -> tuple[int, EpisodeResult]:
        """(tournament id, result) of the episode with database id ``episode_id``."""
        row = self._conn.execute("SELECT * FROM episodes WHERE id = ?",
                                 (episode_id,)).fetchone()
        if row is None:
            raise KeyError(f"no episode {episode_id} in {self.path}")
        return row["tournament_id"], _result(row)

    def episode_id_range(self, tournament_id: int) -> tuple[int, int] | None:
        """The lowest and highest database id of the tournament's episodes (ids follow the
        order episodes were written in, not their index); None without episodes."""
        low, high = self._conn.execute("SELECT MIN(id), MAX(id) FROM episodes WHERE "
                                       "tournament_id = ?", (tournament_id,)).fetchone()
        return None if low is None else (low, high)

    def episode_ids(self, tournament_id: int) -> list[int]:
        """Database ids of the tournament's episodes in index order (for ``replay``)."""
        rows = self._conn.execute("SELECT id FROM episodes WHERE tournament_id = ? ORDER BY idx",
                                  (tournament_id,))
        return [r[0] for r in rows]
