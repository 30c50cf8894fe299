"""Head-to-head tournaments, of the dribble or the game (``env={"task": "game"}``): a match of
A against B, or a round robin over many policies.

Balance: the episodes of a pair come in twos that share a spawn seed, A playing blue in the
first and red in the second, so that each policy meets every spawn from both sides (an odd
count is refused). The spawn seeds follow from the tournament seed alone
(:func:`pair_seeds`); a round robin plays the same seeds in every pair (common random numbers).

Parallelism: episodes are independent (``league.episodes``); ``workers`` processes each keep
one environment and play the episodes handed to them; the results are sorted by episode index,
so the worker count changes the time taken, not the result. With ``ray`` set (``"auto"`` or a
cluster's address) Ray actors play them instead, on one machine or many
(:mod:`league.ray_engine`), with the same results. Each finished batch of episodes is
written to the episode database (``league.db``) in one transaction.

Failing fast: the policies and the environment configuration are checked in this process
before any worker starts or any row is written; a worker that cannot start, or dies, ends the
run with :class:`~soccer_marl.workers.WorkerError` (no respawning), and a run that ends
early by any cause (an exception, Ctrl-C, a dead worker) is marked ``interrupted`` in the
database. A script that calls :func:`run` with workers must guard its work with
``if __name__ == "__main__":``; without it every spawned worker would re-run the script, and
:func:`run` refuses to start there, which ends the parent's run at once.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass, field
from itertools import combinations
from pathlib import Path
from typing import Any

import numpy as np

from league.db import EpisodeDB
from league.episodes import EpisodeResult, EpisodeRunner, EpisodeSpec, lineup, task_of
from league.stats import MatchStats
from policies import make_policy
from soccer_marl.console import progress_bar
from soccer_marl.workers import WorkerPool, check_not_bootstrapping


@dataclass(frozen=True)
class TournamentConfig:
    """How many episodes, with which seed, in how many processes."""

    episodes: int = 500  # per pair of policies; even (sides swapped in twos)
    seed: int = 0
    workers: int = 1  # processes; 1 plays in this process (with ray: actors, 0 one per CPU)
    #: the environment's settings: the task's config overrides (max_steps ...) and ``task``
    #: (``league.episodes.TASKS``: "dribble", the default, or "game")
    env: dict[str, Any] = field(default_factory=dict)
    batch: int = 50  # episodes per database transaction
    chunk: int = 4  # episodes handed to a worker at a time
    start_method: str = "spawn"  # the only one: workers are spawned (kept for old callers)
    progress: bool = True  # a tqdm progress bar on stderr (when it is a terminal)
    ray: str | None = None  # play on Ray: "auto" or a cluster's address (None: local processes)

    def validate(self) -> None:
        """ValueError naming the first setting that is out of range."""
        if self.episodes < 2 or self.episodes % 2:
            raise ValueError(f"episodes must be even and at least 2 (pairs of the same spawn "
                             f"with sides swapped), got {self.episodes}")
        if self.workers < (0 if self.ray else 1):
            raise ValueError(f"workers must be at least {0 if self.ray else 1}, got "
                             f"{self.workers}")
        if self.ray is not None and not self.ray.strip():
            raise ValueError("ray must be 'auto' or a cluster's address, got an empty string")
        if self.batch < 1 or self.chunk < 1:
            raise ValueError("batch and chunk must be at least 1")
        if self.start_method != "spawn":
            known = multiprocessing.get_all_start_methods()
            raise ValueError(f"start method {self.start_method!r}: workers are always "
                             f"spawned" + ("" if self.start_method in known else
                                           f" (known methods: {known})"))


def pair_seeds(seed: int, pairs: int) -> list[int]:
    """The spawn seed of each pair of episodes, from the tournament seed."""
    state = np.random.SeedSequence(seed).generate_state(pairs, dtype=np.uint32)
    return [int(s) for s in state]


def schedule(pairs: Sequence[tuple[str, str]], config: TournamentConfig) -> list[EpisodeSpec]:
    """Every episode of the tournament, indexed pair by pair."""
    seeds = pair_seeds(config.seed, config.episodes // 2)
    specs = []
    for a, b in pairs:
        for s in seeds:
            for side in ("blue", "red"):
                specs.append(EpisodeSpec(len(specs), s, a, b, side))
    return specs


def check_policies(specs: Sequence[str], team_size: int = 1, task: str = "dribble") -> None:
    """Load each policy once here (each of a lineup's, teams of ``team_size``) for ``task``, so
    that a bad name, file or lineup, or a policy of another task, fails before any worker
    starts (ValueError, or FileNotFoundError for a missing policy file)."""
    names = [name for spec in specs for name in lineup(spec, team_size)]
    for spec in dict.fromkeys(names):
        make_policy(spec, task=task)


def check_environment(env_config: dict[str, Any]) -> tuple[int, str]:
    """Build (and close) the environment every worker builds, so that a bad configuration
    fails here, before any worker starts (ConfigError, a ValueError); its team size and
    task."""
    runner = EpisodeRunner(env_config)
    runner.close()
    return runner.team_size, runner.task


# -- workers ------------------------------------------------------------------------------
_RUNNER: EpisodeRunner | None = None


def _init_worker(env_config: dict[str, Any]) -> None:
    global _RUNNER
    _RUNNER = EpisodeRunner(env_config)


def _play(spec: EpisodeSpec) -> EpisodeResult:
    assert _RUNNER is not None, "worker not initialised"
    return _RUNNER.play(spec)


def _results(specs: Sequence[EpisodeSpec], config: TournamentConfig) -> Iterator[EpisodeResult]:
    """Results as they finish (any order)."""
    if config.ray is not None:
        from league.ray_engine import play

        yield from play(specs, config.env, config.ray, config.workers, config.chunk)
        return
    if config.workers == 1:
        _init_worker(config.env)
        try:
            yield from map(_play, specs)
        finally:
            _close_runner()
        return
    with WorkerPool(config.workers, _init_worker, (config.env,)) as pool:
        yield from pool.unordered(_play, specs, config.chunk)


def _close_runner() -> None:
    global _RUNNER
    if _RUNNER is not None:
        _RUNNER.close()
        _RUNNER = None


def play_all(specs: Sequence[EpisodeSpec], config: TournamentConfig,
             on_batch: Callable[[list[EpisodeResult]], None] | None = None,
             description: str = "episodes") -> list[EpisodeResult]:
    """Play ``specs``; ``on_batch`` gets every ``config.batch`` results; sorted by index."""
    done: list[EpisodeResult] = []
    pending: list[EpisodeResult] = []
    with progress_bar(len(specs), description, "ep", config.progress) as bar:
        try:
            for result in _results(specs, config):
                done.append(result)
                pending.append(result)
                bar.update()
                if on_batch is not None and len(pending) >= config.batch:
                    batch, pending = pending, []
                    on_batch(batch)
        except BaseException:
            if on_batch is not None and pending:  # keep the episodes already played
                with contextlib.suppress(Exception):
                    on_batch(pending)
            raise
    if on_batch is not None and pending:
        on_batch(pending)
    return sorted(done, key=lambda r: r.spec.index)


# -- tournaments --------------------------------------------------------------------------
@dataclass
class TournamentResult:
    """A finished tournament: its episodes and the figures of each pair."""

    kind: str  # "match" or "round_robin"
    policies: list[str]
    config: TournamentConfig
    results: list[EpisodeResult]
    pairs: dict[tuple[str, str], MatchStats]
    wall_seconds: float
    tournament_id: int | None = None
    db_path: str | None = None

    @property
    def stats(self) -> MatchStats:
        """The one pair of a match."""
        (stats,) = self.pairs.values()
        return stats

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON (without the episode list: that is in the database)."""
        n = len(self.results)
        data = {"kind": self.kind, "policies": self.policies, "config": asdict(self.config),
                "episodes": n, "wall_seconds": self.wall_seconds,
                "episodes_per_second": n / self.wall_seconds if self.wall_seconds else None,
                "tournament_id": self.tournament_id, "db": self.db_path,
                "pairs": [{"a": a, "b": b, **s.to_dict()} for (a, b), s in self.pairs.items()]}
        if self.kind == "round_robin":
            data["crosstable"] = self.crosstable()
            data["dribble_rate_crosstable"] = self.dribble_rate_crosstable()
        return data

    def crosstable(self) -> dict[str, dict[str, float | None]]:
        """The paper's M of each policy (row) against each other policy (column): the row's
        share of the decisive episodes of the pair."""
        table: dict[str, dict[str, float | None]] = {p: {} for p in self.policies}
        for (a, b), s in self.pairs.items():
            table[a][b] = s.m
            table[b][a] = None if s.m is None else 1.0 - s.m
        return table

    def dribble_rate_crosstable(self) -> dict[str, dict[str, float | None]]:
        """The dribble rate of each policy (row) against each other policy (column): the row's
        dribbles over all the episodes of the pair."""
        table: dict[str, dict[str, float | None]] = {p: {} for p in self.policies}
        for (a, b), s in self.pairs.items():
            table[a][b] = s.a.dribble_rate
            table[b][a] = s.b.dribble_rate
        return table


def pairs_of(policies: Sequence[str], round_robin: bool = False) -> list[tuple[str, str]]:
    """The (A, B) pairs a match (exactly two policies) or a round robin (at least two distinct
    policies, every pair once, the first-named as A) plays; ValueError otherwise."""
    policies = list(policies)
    if round_robin:
        if len(set(policies)) != len(policies) or len(policies) < 2:
            raise ValueError(f"a round robin needs at least two distinct policies, got "
                             f"{policies}")
        return list(combinations(policies, 2))
    if len(policies) != 2:
        raise ValueError(f"a match needs exactly two policies (A and B), got {policies}")
    return [(policies[0], policies[1])]


def _cause(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__


def run(policies: Sequence[str], config: TournamentConfig, round_robin: bool = False,
        db: EpisodeDB | str | Path | None = None,
        meta: dict[str, Any] | None = None) -> TournamentResult:
    """A match (two policies: A, B) or a round robin (every pair of ``policies``, each row
    policy as A); episodes go to ``db`` (an open database, or a path opened and closed here)
    when given, with ``meta`` in the tournament's config.

    Everything is checked before the run starts (settings, policies, the environment); a run
    that then ends early is marked ``interrupted`` in the database and the error re-raised."""
    check_not_bootstrapping("league.tournament.run")
    config.validate()
    if config.ray is not None:
        from league.ray_engine import import_ray

        import_ray()  # one line when it is missing, before anything runs
    policies = list(policies)
    pairs = pairs_of(policies, round_robin)
    check_policies(policies, *check_environment(config.env))
    kind = "round_robin" if round_robin else "match"
    if db is None or isinstance(db, EpisodeDB):
        return _run(kind, policies, pairs, config, db, meta)
    with EpisodeDB(db) as opened:
        return _run(kind, policies, pairs, config, opened, meta)


def resume(db: EpisodeDB | str | Path, tournament_id: int | None = None, *,
           workers: int | None = None, progress: bool = True,
           ray: str | None = None) -> TournamentResult:
    """Play the episodes an interrupted tournament of ``db`` is missing (``tournament_id``;
    None: the latest interrupted one), with its own policies, seed, episodes and environment,
    and finish it: the result is the whole tournament's, as if it had never stopped."""
    check_not_bootstrapping("league.tournament.resume")
    if not isinstance(db, EpisodeDB):
        with EpisodeDB(db) as opened:
            return resume(opened, tournament_id, workers=workers, progress=progress, ray=ray)
    if tournament_id is None:
        tournament_id = db.latest_interrupted()
        if tournament_id is None:
            raise ValueError(f"no interrupted tournament in {db.path} to resume")
    try:
        row = db.tournament(tournament_id)
    except KeyError as exc:
        raise ValueError(str(exc.args[0])) from None
    if row["status"] == "finished":
        raise ValueError(f"tournament {tournament_id} in {db.path} is finished: nothing to "
                         f"resume")
    stored = row["config"]
    config = TournamentConfig(episodes=row["episodes_per_pair"], seed=row["seed"],
                              workers=stored.get("workers", 1) if workers is None else workers,
                              env=stored.get("env", {}), progress=progress, ray=ray)
    config.validate()
    policies = list(row["policies"])
    pairs = pairs_of(policies, row["kind"] == "round_robin")
    check_policies(policies, *check_environment(config.env))
    done = {r.spec.index: r for r in db.episodes(tournament_id)}
    missing = [s for s in schedule(pairs, config) if s.index not in done]
    db.reopen(tournament_id)
    return _run(row["kind"], policies, pairs, config, db, None, tournament_id=tournament_id,
                done=list(done.values()), specs=missing)


def _run(kind: str, policies: list[str], pairs: list[tuple[str, str]],
         config: TournamentConfig, db: EpisodeDB | None,
         meta: dict[str, Any] | None, tournament_id: int | None = None,
         done: Sequence[EpisodeResult] = (),
         specs: Sequence[EpisodeSpec] | None = None) -> TournamentResult:
    """:func:`run` once everything is checked (and :func:`resume`: the tournament's id, the
    episodes it has, the ones to play)."""
    specs = schedule(pairs, config) if specs is None else specs
    on_batch = None
    if db is not None:
        if tournament_id is None:
            record = {"env": config.env, "workers": config.workers, **(meta or {})}
            if config.ray is not None:
                record["ray"] = config.ray
            tournament_id = db.create_tournament(kind, policies, config.seed, config.episodes,
                                                 record)

        def on_batch(batch: list[EpisodeResult]) -> None:
            db.add_episodes(tournament_id, batch)

    start = time.perf_counter()
    label = " vs ".join(pairs[0]) if len(pairs) == 1 else f"round robin of {len(policies)}"
    try:
        played = play_all(specs, config, on_batch, label) if specs else []
        results = sorted([*done, *played], key=lambda r: r.spec.index)
    except BaseException as exc:
        if db is not None and tournament_id is not None:
            with contextlib.suppress(Exception):  # the database may be the cause
                db.interrupt(tournament_id, _cause(exc))
        raise
    wall = time.perf_counter() - start
    if db is not None and tournament_id is not None:
        db.finish(tournament_id)
    n = config.episodes
    task = task_of(config.env)
    stats = {pair: MatchStats.from_results(*pair, results[k * n:(k + 1) * n], task)
             for k, pair in enumerate(pairs)}
    return TournamentResult(kind, policies, config, results, stats, wall, tournament_id,
                            None if db is None else str(db.path))


def default_workers() -> int:
    """One process per core."""
    return os.cpu_count() or 1
