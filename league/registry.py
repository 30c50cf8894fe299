"""The league registry: members, their matches and ratings in one SQLite file (stdlib sqlite3).

Tables (``docs/league.md``):

* ``members``: a policy in the league: its unique name, policy spec (a registered name or a
  policy file, with the file's sha256), parent, training steps, kind (``permanent``: a fixed
  policy that stays in every pool; ``learned``: a learner or its snapshot), creation time, and
  for learned members the role of the learner that made it (``main``, ``main_exploiter``,
  ``league_exploiter``) and whether it is a learner's live member (its latest self) rather
  than a snapshot (schema 2; a schema-1 file gains both columns when opened);
* ``matches``: one row per played episode between two members, A and B: its unique ``key``,
  seed, A's side, the outcome (``a``, ``b`` or ``draw``: no one dribbled), how it ended,
  its length, its source (``league`` game or ``tournament``) and origin;
* ``ratings``: the rating history: each member's initial rating (``match_id`` NULL) and its
  rating after every rated match (``league.ratings``);
* ``suites``: each member's figures on the opponent suite (``league.suite``), one row per
  opponent: episodes, dribble rate, falls, M, time-outs, balls out (schema 3; an older file
  gains the table, empty, when opened);
* ``settings``: the rating model the registry was made with (JSON).

Safe for several processes at once: WAL mode (readers do not block the writer), a busy timeout
(a writer waits for another instead of failing), and every write one ``BEGIN IMMEDIATE``
transaction (the write lock is taken before anything is read, so writers queue up and never
work on a stale view). A match and the ratings it changes are written in the same transaction:
a process killed at any point (SIGKILL, power loss: ``synchronous = FULL``) leaves either both
or neither. Recording is idempotent: a match whose key is already stored is not counted again
(a retried or replayed write is harmless), and a key stored with a different result is an
error. Match ids follow the order of the transactions, which is the order ratings were
updated in, so ``rerate`` (rate every match again in id order) gives the same ratings.

One ``Registry`` object per process (or thread); open as many as needed.
"""

from __future__ import annotations

import contextlib
import difflib
import json
import os
import sqlite3
import time
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from league import ratings as rating_model
from league.matchmaking import ROLES
from league.ratings import Rating, RatingConfig
from league.sqlite_files import check_sqlite_path

DEFAULT_REGISTRY = "runs/league.sqlite"
#: ``PRAGMA application_id`` of a league registry ("SMLG"), told apart from other SQLite files.
APPLICATION_ID = 0x534D4C47
SCHEMA_VERSION = 3
#: The columns schema 2 added to ``members``, as ``ALTER TABLE`` adds them to a schema-1 file.
_ADDED_IN_2 = ("role TEXT CHECK (role IN ('main', 'main_exploiter', 'league_exploiter'))",
               "learner INTEGER NOT NULL DEFAULT 0 CHECK (learner IN (0, 1))")
#: The table schema 3 added: each member's figures on the opponent suite (``league.suite``),
#: one row per opponent, the latest suite played replacing an earlier one.
_SUITES = """CREATE TABLE IF NOT EXISTS suites (
        member_id INTEGER NOT NULL REFERENCES members (id),
        opponent TEXT NOT NULL,
        episodes INTEGER NOT NULL CHECK (episodes > 0),
        dribble_rate REAL NOT NULL CHECK (dribble_rate BETWEEN 0 AND 1),
        fall_rate REAL NOT NULL CHECK (fall_rate BETWEEN 0 AND 1),
        m REAL CHECK (m BETWEEN 0 AND 1),
        time_out_rate REAL NOT NULL CHECK (time_out_rate BETWEEN 0 AND 1),
        ball_out_rate REAL NOT NULL CHECK (ball_out_rate BETWEEN 0 AND 1),
        created TEXT NOT NULL,
        PRIMARY KEY (member_id, opponent))"""
#: Seconds a writer waits for another one's transaction before giving up.
BUSY_TIMEOUT_S = 60.0
KINDS = ("permanent", "learned")
SOURCES = ("league", "tournament")
OUTCOMES = ("a", "b", "draw")
#: The dribble's two sides (robot names), as episodes and the schemas spell them.
SIDES = ("blue", "red")
#: How an episode ends (as ``league.episodes.END_KINDS``, not imported: it loads the policies).
END_KINDS = ("dribble", "goal", "ball_out", "fall", "out", "time_limit")

_SCHEMA = (
    """CREATE TABLE settings (key TEXT PRIMARY KEY, value TEXT NOT NULL)""",
    """CREATE TABLE members (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        policy TEXT NOT NULL,
        sha256 TEXT,
        parent_id INTEGER REFERENCES members (id),
        steps INTEGER NOT NULL DEFAULT 0 CHECK (steps >= 0),
        kind TEXT NOT NULL CHECK (kind IN ('permanent', 'learned')),
        created TEXT NOT NULL,
        role TEXT CHECK (role IN ('main', 'main_exploiter', 'league_exploiter')),
        learner INTEGER NOT NULL DEFAULT 0 CHECK (learner IN (0, 1)))""",
    """CREATE TABLE matches (
        id INTEGER PRIMARY KEY,
        key TEXT NOT NULL UNIQUE,
        a_id INTEGER NOT NULL REFERENCES members (id),
        b_id INTEGER NOT NULL REFERENCES members (id),
        seed INTEGER NOT NULL,
        a_side TEXT NOT NULL CHECK (a_side IN ('blue', 'red')),
        outcome TEXT NOT NULL CHECK (outcome IN ('a', 'b', 'draw')),
        end_kind TEXT NOT NULL,
        steps INTEGER NOT NULL CHECK (steps >= 0),
        seconds REAL NOT NULL,
        source TEXT NOT NULL CHECK (source IN ('league', 'tournament')),
        origin TEXT NOT NULL DEFAULT '',
        created TEXT NOT NULL)""",
    """CREATE TABLE ratings (
        id INTEGER PRIMARY KEY,
        member_id INTEGER NOT NULL REFERENCES members (id),
        match_id INTEGER REFERENCES matches (id),
        mu REAL NOT NULL,
        sigma REAL NOT NULL CHECK (sigma > 0),
        created TEXT NOT NULL,
        UNIQUE (member_id, match_id))""",
    "CREATE INDEX ratings_by_member ON ratings (member_id, id)",
    "CREATE INDEX matches_by_pair ON matches (a_id, b_id)",
    _SUITES,
)
_MAKE_ONE = "make one with: soccer-marl league init --league {}"


class RegistryError(ValueError):
    """A registry that cannot be used as asked: not one, an unknown member, a taken name."""


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


def check_registry_path(path: str | os.PathLike, must_exist: bool = False) -> Path:
    """``path`` as a Path that can hold a league registry: not a directory, an SQLite file (or
    empty) when it exists, in a folder that exists or can be made. FileNotFoundError (when
    ``must_exist`` and it is missing, saying how to make one) or RegistryError otherwise."""
    return check_sqlite_path(path, must_exist, "a league registry", _MAKE_ONE.format(path),
                             RegistryError)


def file_sha256(path: str | os.PathLike) -> str:
    """The sha256 of a file's bytes, in hex (``policies.file_sha256``, imported on use)."""
    from policies import file_sha256 as sha256

    return sha256(path)


@dataclass(frozen=True)
class Member:
    """A league member as stored."""

    id: int
    name: str
    policy: str  # a policy spec (policies.make_policy): a registered name or a policy file
    sha256: str | None  # of the policy file when the spec is one
    parent: str | None  # the member it was trained from
    steps: int  # environment steps of training behind it
    kind: str  # "permanent" or "learned"
    created: str
    role: str | None = None  # a learned member's role (ROLES): its learner's; None: permanent
    learner: bool = False  # the live member of a learner (its latest self), not a snapshot

    def __post_init__(self) -> None:
        object.__setattr__(self, "learner", bool(self.learner))  # SQLite's 0 and 1


@dataclass(frozen=True)
class Match:
    """One episode between members A and B: what :meth:`Registry.record_match` takes (``id``
    and ``created`` are filled in when stored)."""

    key: str  # unique: the same key is never counted twice
    a: str  # member names
    b: str
    outcome: str  # "a", "b" (who dribbled) or "draw" (no one did)
    end_kind: str  # one of END_KINDS
    seed: int = 0  # the episode's reset seed
    a_side: str = "blue"  # the side A played
    steps: int = 0  # length in policy steps
    seconds: float = 0.0  # and in simulated seconds
    source: str = "league"  # "league" (a league game) or "tournament"
    origin: str = ""  # where it came from (a run, a tournament), free text
    id: int | None = None
    created: str | None = None

    def validate(self) -> None:
        """RegistryError naming the first field out of range."""
        if not isinstance(self.key, str) or not self.key:
            raise RegistryError(f"a match needs a non-empty key, got {self.key!r}")
        for name, value, allowed in (("outcome", self.outcome, OUTCOMES),
                                     ("end_kind", self.end_kind, END_KINDS),
                                     ("a_side", self.a_side, SIDES),
                                     ("source", self.source, SOURCES)):
            if value not in allowed:
                raise RegistryError(f"match {self.key!r}: {name} must be one of {allowed}, got "
                                    f"{value!r}")
        if (self.outcome == "draw") == (self.end_kind == "dribble"):
            raise RegistryError(f"match {self.key!r}: outcome {self.outcome!r} does not go with "
                                f"end {self.end_kind!r} (a win is a dribble, a draw is not)")
        if self.steps < 0 or self.seconds < 0:
            raise RegistryError(f"match {self.key!r}: steps and seconds must be at least 0")

    @property
    def winner(self) -> str | None:
        """The winning member's name, None for a draw."""
        return {"a": self.a, "b": self.b}.get(self.outcome)

    def same_result(self, other: Match) -> bool:
        """Whether ``other`` records the same episode (all but id, created and origin)."""
        fields = ("a", "b", "outcome", "end_kind", "seed", "a_side", "steps", "seconds",
                  "source")
        return all(getattr(self, f) == getattr(other, f) for f in fields)


@dataclass(frozen=True)
class Record:
    """A member's games: won, drawn, lost (a member against itself not counted)."""

    wins: int = 0
    draws: int = 0
    losses: int = 0

    @property
    def games(self) -> int:
        return self.wins + self.draws + self.losses


@dataclass(frozen=True)
class SuiteFigures:
    """A member's figures against one opponent of the suite: shares of all its episodes
    (``m`` over the decisive ones, None without one)."""

    episodes: int
    dribble_rate: float
    fall_rate: float
    m: float | None
    time_out_rate: float
    ball_out_rate: float

    @classmethod
    def from_suite(cls, figures: Mapping[str, Any]) -> SuiteFigures:
        """From a suite result's figures against one opponent (``SuiteResult.to_dict()``'s
        ``opponents[o]["policy"]``)."""
        return cls(episodes=int(figures["episodes"]),
                   dribble_rate=float(figures["player"]["dribble_rate"]),
                   fall_rate=float(figures["player"]["fall_rate"]),
                   m=None if figures["m"] is None else float(figures["m"]),
                   time_out_rate=float(figures["time_out_rate"]),
                   ball_out_rate=float(figures["ball_out_rate"]))


_MEMBER_SELECT = ("SELECT m.id, m.name, m.policy, m.sha256, p.name AS parent, m.steps, m.kind, "
                  "m.created, m.role, m.learner FROM members m "
                  "LEFT JOIN members p ON p.id = m.parent_id")
_MATCH_SELECT = ("SELECT x.key, a.name AS a, b.name AS b, x.outcome, x.end_kind, x.seed, "
                 "x.a_side, x.steps, x.seconds, x.source, x.origin, x.id, x.created "
                 "FROM matches x JOIN members a ON a.id = x.a_id JOIN members b ON b.id = x.b_id")


class Registry(contextlib.AbstractContextManager):
    """An open league registry, created with its schema when missing (``create=True``).

    ``ratings``: the rating model; a new registry stores it (default: ``RatingConfig()``), an
    existing one keeps the model it was made with, and a different one given here is an error
    (:meth:`rerate` changes it)."""

    def __init__(self, path: str | os.PathLike = DEFAULT_REGISTRY, *, create: bool = True,
                 ratings: RatingConfig | None = None, timeout: float = BUSY_TIMEOUT_S) -> None:
        self.path = check_registry_path(path, must_exist=not create)
        if create:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self._conn = sqlite3.connect(self.path, timeout=timeout, isolation_level=None)
        self._conn.row_factory = sqlite3.Row
        self._depth = 0
        self._schema_version = SCHEMA_VERSION
        try:
            self._open(create, ratings)
        except sqlite3.DatabaseError as exc:
            self._conn.close()
            raise RegistryError(f"{self.path} is not a usable league registry "
                                f"({' '.join(str(exc).split())})") from exc
        except BaseException:
            self._conn.close()
            raise

    # -- opening ------------------------------------------------------------------------------
    def _open(self, create: bool, ratings: RatingConfig | None) -> None:
        conn = self._conn
        conn.execute("PRAGMA foreign_keys = ON")
        conn.execute("PRAGMA synchronous = FULL")
        with self._read():  # another kind of file is left as it is
            made = self._check_kind(create)
        if not made:
            with self.transaction():  # a racing process may have made it meanwhile
                if not self._check_kind(create):
                    self._make(ratings or RatingConfig())
        if made and self._schema_version < SCHEMA_VERSION:
            self._migrate()
        conn.execute("PRAGMA journal_mode = WAL")  # persistent; a no-op once set
        stored = self.rating_config
        if ratings is not None and ratings != stored:
            raise RegistryError(f"{self.path} rates with {asdict(stored)}, not {asdict(ratings)}; "
                                f"use its settings, or rate it again with: soccer-marl league "
                                f"rerate --db {self.path} --config FILE")

    def _check_kind(self, create: bool) -> bool:
        """Whether the file is a made registry; RegistryError when it is another database
        (or an empty file where one must exist)."""
        app = self._conn.execute("PRAGMA application_id").fetchone()[0]
        if app == APPLICATION_ID:
            version = self._conn.execute("PRAGMA user_version").fetchone()[0]
            if version > SCHEMA_VERSION:
                raise RegistryError(f"{self.path} was written by a newer soccer-marl (registry "
                                    f"schema {version}, this one reads {SCHEMA_VERSION})")
            self._schema_version = version
            return True
        tables = {r[0] for r in self._conn.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}
        if "tournaments" in tables:
            raise RegistryError(f"{self.path} is a tournament episode database, not a league "
                                f"registry; import its results with: soccer-marl league "
                                f"import-tournament {self.path}")
        if app != 0 or tables:
            raise RegistryError(f"{self.path} is an SQLite file but not a league registry")
        if not create:
            raise FileNotFoundError(f"no league registry at {self.path} (an empty file); "
                                    + _MAKE_ONE.format(self.path))
        return False

    def _migrate(self) -> None:
        """An older registry is brought up to this schema: a schema-1 one gains the members'
        ``role`` (its learned members: ``main``, the only role there was) and ``learner`` (0:
        the trainer marks its live member again when it resumes); a schema-2 one (and so a
        schema-1 one) the ``suites`` table, empty."""
        with self.transaction():
            self._conn.execute(_SUITES)
            columns = {r[1] for r in self._conn.execute("PRAGMA table_info(members)")}
            for column in _ADDED_IN_2:
                if column.split()[0] not in columns:  # a racing process may have added it
                    self._conn.execute(f"ALTER TABLE members ADD COLUMN {column}")
            self._conn.execute("UPDATE members SET role = 'main' WHERE kind = 'learned' AND "
                               "role IS NULL")
            self._conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")

    def _make(self, ratings: RatingConfig) -> None:
        for statement in _SCHEMA:
            self._conn.execute(statement)
        self._conn.execute("INSERT INTO settings (key, value) VALUES ('ratings', ?)",
                           (json.dumps(asdict(ratings), sort_keys=True),))
        self._conn.execute(f"PRAGMA application_id = {APPLICATION_ID}")
        self._conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the connection (a ``with`` block does it at its end)."""
        self._conn.close()

    # -- transactions -------------------------------------------------------------------------
    @contextlib.contextmanager
    def transaction(self) -> Iterator[None]:
        """One write transaction around the block (``BEGIN IMMEDIATE``: it waits for the write
        lock first); committed when the block ends, rolled back on any exception. Nested blocks
        are savepoints: an inner one that fails undoes its own writes only."""
        if self._depth:
            name = f"nested_{self._depth}"
            self._conn.execute(f"SAVEPOINT {name}")
            self._depth += 1
            try:
                yield
            except BaseException:
                self._conn.execute(f"ROLLBACK TO {name}")
                raise
            finally:
                self._depth -= 1
                self._conn.execute(f"RELEASE {name}")
            return
        self._conn.execute("BEGIN IMMEDIATE")
        self._depth = 1
        try:
            yield
            self._conn.execute("COMMIT")
        except BaseException:
            if self._conn.in_transaction:  # the block or the commit failed
                self._conn.execute("ROLLBACK")
            raise
        finally:
            self._depth = 0

    @contextlib.contextmanager
    def _read(self) -> Iterator[None]:
        """A consistent snapshot for several reads (inside a write transaction: that one)."""
        if self._depth or self._conn.in_transaction:
            yield
            return
        self._conn.execute("BEGIN")
        try:
            yield
        finally:
            self._conn.execute("COMMIT")

    # -- members ------------------------------------------------------------------------------
    def _member_id(self, name: str) -> int:
        row = self._conn.execute("SELECT id FROM members WHERE name = ?", (name,)).fetchone()
        if row is None:
            names = [r[0] for r in self._conn.execute("SELECT name FROM members ORDER BY id")]
            close = difflib.get_close_matches(str(name), names, n=1, cutoff=0.6)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            known = ", ".join(names) if names else "none yet"
            raise RegistryError(f"unknown member {name!r}{hint} in {self.path}; members: "
                                f"{known}")
        return int(row[0])

    def add_member(self, name: str, policy: str, *, parent: str | None = None, steps: int = 0,
                   kind: str | None = None, exist_ok: bool = False, role: str | None = None,
                   learner: bool = False) -> Member:
        """Register ``policy`` (a policy spec: a registered name or a policy file) as member
        ``name``; ``kind`` None: "learned" for a policy file, else "permanent". A learned
        member has a ``role`` (:data:`ROLES`, default ``main``), a permanent one none;
        ``learner``: the live member of a learner (its latest self). A taken name is a
        RegistryError, unless ``exist_ok`` and it is the same policy (then it is returned)."""
        if not isinstance(name, str) or not name or name != name.strip():
            raise RegistryError(f"a member name must be a non-empty string without surrounding "
                                f"spaces, got {name!r}")
        if not isinstance(policy, str) or not policy:
            raise RegistryError(f"member {name!r}: the policy must be a non-empty spec")
        if kind is None:
            from policies import is_policy_path

            kind = "learned" if is_policy_path(policy) else "permanent"
        if kind not in KINDS:
            raise RegistryError(f"member {name!r}: kind must be one of {KINDS}, got {kind!r}")
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
            raise RegistryError(f"member {name!r}: steps must be an integer >= 0, got {steps!r}")
        if kind == "learned":
            role = "main" if role is None else role
            if role not in ROLES:
                raise RegistryError(f"member {name!r}: role must be one of {ROLES}, got "
                                    f"{role!r}")
        elif role is not None or learner:
            raise RegistryError(f"member {name!r}: a permanent member has no role and is no "
                                f"learner")
        sha = file_sha256(policy) if Path(policy).is_file() else None
        with self.transaction():
            row = self._conn.execute("SELECT id FROM members WHERE name = ?", (name,)).fetchone()
            if row is not None:
                old = self.member(name)
                if exist_ok and (old.policy, old.sha256, old.kind) == (policy, sha, kind):
                    return old
                raise RegistryError(f"member {name!r} already exists in {self.path} (policy "
                                    f"{old.policy!r}, {old.kind}); choose another name")
            parent_id = None if parent is None else self._member_id(parent)
            cursor = self._conn.execute(
                "INSERT INTO members (name, policy, sha256, parent_id, steps, kind, created, role, "
                "learner) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (name, policy, sha, parent_id, steps, kind, _now(), role, int(learner)))
            start = rating_model.initial(self.rating_config)
            self._conn.execute("INSERT INTO ratings (member_id, match_id, mu, sigma, created) "
                               "VALUES (?, NULL, ?, ?, ?)",
                               (cursor.lastrowid, start.mu, start.sigma, _now()))
            return self.member(name)

    def update_member(self, name: str, *, policy: str | None = None,
                      steps: int | None = None) -> Member:
        """A learner moving on: its new policy file (sha256 taken again) and training steps;
        the member is marked as a learner's live member."""
        with self.transaction():
            old = self.member(name)
            policy = old.policy if policy is None else policy
            steps = old.steps if steps is None else steps
            if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
                raise RegistryError(f"member {name!r}: steps must be an integer >= 0, got "
                                    f"{steps!r}")
            sha = file_sha256(policy) if Path(policy).is_file() else None
            self._conn.execute("UPDATE members SET policy = ?, sha256 = ?, steps = ?, learner = 1 "
                               "WHERE id = ?", (policy, sha, steps, old.id))
            return self.member(name)

    def member(self, name: str) -> Member:
        """The member called ``name``; RegistryError (with the closest name) when unknown."""
        row = self._conn.execute(f"{_MEMBER_SELECT} WHERE m.name = ?", (name,)).fetchone()
        if row is None:
            self._member_id(name)  # raises, naming the closest
        return Member(**dict(row))

    def members(self) -> list[Member]:
        """Every member, in the order they were added."""
        return [Member(**dict(r)) for r in self._conn.execute(f"{_MEMBER_SELECT} ORDER BY m.id")]

    # -- matches ------------------------------------------------------------------------------
    def record_match(self, match: Match) -> bool:
        """Store ``match`` and update the ratings it changes, in one transaction; False when its
        key was already stored (with the same result: a different one is a RegistryError)."""
        return self.record_matches([match]) == 1

    def record_matches(self, matches: Iterable[Match]) -> int:
        """Store ``matches`` in order, all in one transaction (all of them or, on any error,
        none); returns how many were new."""
        added = 0
        with self.transaction():
            config = self.rating_config
            for match in matches:
                added += self._record(match, config)
        return added

    def _record(self, match: Match, config: RatingConfig) -> bool:
        match.validate()
        a_id, b_id = self._member_id(match.a), self._member_id(match.b)
        row = self._conn.execute(f"{_MATCH_SELECT} WHERE x.key = ?", (match.key,)).fetchone()
        if row is not None:
            if not Match(**dict(row)).same_result(match):
                raise RegistryError(f"match key {match.key!r} is already stored with another "
                                    f"result in {self.path}")
            return False
        cursor = self._conn.execute(
            "INSERT INTO matches (key, a_id, b_id, seed, a_side, outcome, end_kind, steps, "
            "seconds, source, origin, created) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (match.key, a_id, b_id, int(match.seed), match.a_side, match.outcome, match.end_kind,
             int(match.steps), float(match.seconds), match.source, match.origin, _now()))
        assert cursor.lastrowid is not None
        self._rate(config, cursor.lastrowid, match)
        return True

    def _rate(self, config: RatingConfig, match_id: int, match: Match) -> None:
        """Append A's and B's ratings after ``match`` (stored as ``match_id``), if it is rated."""
        if not rating_model.is_rated(config, match.a, match.b, match.outcome):
            return
        ids = self._member_id(match.a), self._member_id(match.b)
        new = rating_model.update(config, *map(self._rating, ids), match.outcome)
        self._conn.executemany(
            "INSERT INTO ratings (member_id, match_id, mu, sigma, created) VALUES (?, ?, ?, ?, ?)",
            [(i, match_id, r.mu, r.sigma, _now()) for i, r in zip(ids, new, strict=True)])

    def matches(self, after: int = 0, member: str | None = None) -> list[Match]:
        """The stored matches with id above ``after``, in id order (the order they were rated);
        only those ``member`` played in when given."""
        if member is None:
            rows = self._conn.execute(f"{_MATCH_SELECT} WHERE x.id > ? ORDER BY x.id", (after,))
        else:
            mid = self._member_id(member)
            rows = self._conn.execute(f"{_MATCH_SELECT} WHERE x.id > ? AND (x.a_id = ? OR "
                                      f"x.b_id = ?) ORDER BY x.id", (after, mid, mid))
        return [Match(**dict(r)) for r in rows]

    def match_keys(self, prefix: str = "") -> list[str]:
        """The stored match keys that start with ``prefix``, in id order."""
        rows = self._conn.execute("SELECT key FROM matches WHERE substr(key, 1, ?) = ? ORDER BY "
                                  "id", (len(prefix), prefix))
        return [r[0] for r in rows]

    def match_count(self) -> int:
        """How many matches are stored."""
        return int(self._conn.execute("SELECT COUNT(*) FROM matches").fetchone()[0])

    def records(self) -> dict[str, Record]:
        """Every member's wins, draws and losses."""
        counts = {m.name: [0, 0, 0] for m in self.members()}
        rows = self._conn.execute(
            "SELECT a.name AS a, b.name AS b, x.outcome, COUNT(*) AS n FROM matches x "
            "JOIN members a ON a.id = x.a_id JOIN members b ON b.id = x.b_id "
            "WHERE x.a_id != x.b_id GROUP BY x.a_id, x.b_id, x.outcome")
        for r in rows:
            index = {"a": (0, 2), "b": (2, 0), "draw": (1, 1)}[r["outcome"]]
            counts[r["a"]][index[0]] += r["n"]
            counts[r["b"]][index[1]] += r["n"]
        return {name: Record(*c) for name, c in counts.items()}

    # -- ratings ------------------------------------------------------------------------------
    @property
    def rating_config(self) -> RatingConfig:
        """The rating model the registry was made with."""
        row = self._conn.execute("SELECT value FROM settings WHERE key = 'ratings'").fetchone()
        return RatingConfig(**json.loads(row[0]))

    def _rating(self, member_id: int) -> Rating:
        row = self._conn.execute("SELECT mu, sigma FROM ratings WHERE member_id = ? ORDER BY id "
                                 "DESC LIMIT 1", (member_id,)).fetchone()
        return Rating(row["mu"], row["sigma"])

    def ratings(self) -> dict[str, Rating]:
        """Every member's current rating."""
        rows = self._conn.execute(
            "SELECT m.name, r.mu, r.sigma FROM members m JOIN ratings r ON r.id = "
            "(SELECT MAX(id) FROM ratings WHERE member_id = m.id) ORDER BY m.id")
        return {r["name"]: Rating(r["mu"], r["sigma"]) for r in rows}

    def rating_history(self, name: str) -> list[tuple[int | None, Rating]]:
        """``name``'s ratings in order: (None, the initial one), then (match id, the rating
        after it) for every match that changed it."""
        mid = self._member_id(name)
        rows = self._conn.execute("SELECT match_id, mu, sigma FROM ratings WHERE member_id = ? "
                                  "ORDER BY id", (mid,))
        return [(r["match_id"], Rating(r["mu"], r["sigma"])) for r in rows]

    def rerate(self, config: RatingConfig | None = None) -> dict[str, Rating]:
        """Rate every match again in id order (with ``config``, which the registry then keeps,
        or its own model), replacing the rating history in one transaction."""
        with self.transaction():
            config = config or self.rating_config
            self._conn.execute("DELETE FROM ratings")
            self._conn.execute("UPDATE settings SET value = ? WHERE key = 'ratings'",
                               (json.dumps(asdict(config), sort_keys=True),))
            start = rating_model.initial(config)
            self._conn.executemany(
                "INSERT INTO ratings (member_id, match_id, mu, sigma, created) VALUES "
                "(?, NULL, ?, ?, ?)", [(m.id, start.mu, start.sigma, _now())
                                       for m in self.members()])
            for match in self.matches():
                assert match.id is not None
                self._rate(config, match.id, match)
            return self.ratings()

    # -- suites -------------------------------------------------------------------------------
    def record_suite(self, name: str, figures: Mapping[str, SuiteFigures]) -> None:
        """Member ``name``'s figures on the suite, per opponent, in one transaction (a suite
        played again replaces its rows)."""
        if not figures:
            raise RegistryError(f"member {name!r}: a suite needs at least one opponent's figures")
        with self.transaction():
            member_id = self._member_id(name)
            self._conn.executemany(
                "INSERT OR REPLACE INTO suites (member_id, opponent, episodes, dribble_rate, "
                "fall_rate, m, time_out_rate, ball_out_rate, created) VALUES "
                "(?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [(member_id, opponent, f.episodes, f.dribble_rate, f.fall_rate, f.m,
                  f.time_out_rate, f.ball_out_rate, _now()) for opponent, f in figures.items()])

    def suites(self) -> dict[str, dict[str, SuiteFigures]]:
        """Each member with a suite played: its figures per opponent (in the order stored)."""
        out: dict[str, dict[str, SuiteFigures]] = {}
        for r in self._conn.execute(
                "SELECT m.name, s.opponent, s.episodes, s.dribble_rate, s.fall_rate, s.m, "
                "s.time_out_rate, s.ball_out_rate FROM suites s JOIN members m ON "
                "m.id = s.member_id ORDER BY s.member_id, s.rowid"):
            out.setdefault(r[0], {})[r[1]] = SuiteFigures(*r[2:])
        return out

    # -- checks -------------------------------------------------------------------------------
    def integrity_check(self) -> str:
        """SQLite's ``PRAGMA integrity_check``: "ok", or the problems it found."""
        rows = self._conn.execute("PRAGMA integrity_check").fetchall()
        return "\n".join(str(r[0]) for r in rows)

    def snapshot(self) -> tuple[list[Member], list[Match], dict[str, Rating]]:
        """Members, matches and current ratings read in one consistent view."""
        with self._read():
            return self.members(), self.matches(), self.ratings()


def match_key(*parts: Any) -> str:
    """A match key from its parts (a run, an iteration, an episode): ``"league:run:12:3"``."""
    if not parts:
        raise ValueError("a match key needs at least one part")
    return ":".join(str(p) for p in parts)
