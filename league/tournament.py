"""Head-to-head dribble tournaments: a match of A against B, or a round robin over many policies.

Balance: the episodes of a pair come in twos that share a spawn seed, A playing blue in the
first and red in the second, so that each policy meets every spawn from both sides (an odd
count is refused). The spawn seeds follow from the tournament seed alone
(:func:`pair_seeds`); a round robin plays the same seeds in every pair (common random numbers).

Parallelism: episodes are independent (``league.episodes``); ``workers`` processes each keep
one environment and play the episodes handed to them; the results are sorted by episode index,
so the worker count changes the time taken, not the result. Each finished batch of episodes is
written to the episode database (``league.db``) in one transaction.
"""

from __future__ import annotations

import multiprocessing
import os
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass, field
from itertools import combinations
from typing import Any

import numpy as np

from league.db import EpisodeDB
from league.episodes import EpisodeResult, EpisodeRunner, EpisodeSpec
from league.stats import MatchStats
from policies import make_policy


@dataclass(frozen=True)
class TournamentConfig:
    """How many episodes, with which seed, in how many processes."""

    episodes: int = 500  # per pair of policies; even (sides swapped in twos)
    seed: int = 0
    workers: int = 1  # processes; 1 plays in this process
    env: dict[str, Any] = field(default_factory=dict)  # dribble config overrides (max_steps ...)
    batch: int = 50  # episodes per database transaction
    chunk: int = 4  # episodes handed to a worker at a time
    start_method: str = "spawn"
    progress: bool = True  # a tqdm progress bar on stderr

    def validate(self) -> None:
        if self.episodes < 2 or self.episodes % 2:
            raise ValueError(f"episodes must be even and at least 2 (pairs of the same spawn "
                             f"with sides swapped), got {self.episodes}")
        if self.workers < 1:
            raise ValueError(f"workers must be at least 1, got {self.workers}")
        if self.batch < 1 or self.chunk < 1:
            raise ValueError("batch and chunk must be at least 1")
        if self.start_method not in multiprocessing.get_all_start_methods():
            raise ValueError(f"unknown start method {self.start_method!r}")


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


def check_policies(specs: Sequence[str]) -> None:
    """Load each policy once here, so that a bad name or file fails before any worker starts
    (ValueError, or FileNotFoundError for a missing policy file)."""
    for spec in dict.fromkeys(specs):
        make_policy(spec, task="dribble")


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
    if config.workers == 1:
        _init_worker(config.env)
        try:
            yield from map(_play, specs)
        finally:
            _close_runner()
        return
    context = multiprocessing.get_context(config.start_method)
    with context.Pool(config.workers, initializer=_init_worker,
                      initargs=(config.env,)) as pool:
        yield from pool.imap_unordered(_play, specs, chunksize=config.chunk)


def _close_runner() -> None:
    global _RUNNER
    if _RUNNER is not None:
        _RUNNER.close()
        _RUNNER = None


def play_all(specs: Sequence[EpisodeSpec], config: TournamentConfig,
             on_batch: Callable[[list[EpisodeResult]], None] | None = None,
             description: str = "episodes") -> list[EpisodeResult]:
    """Play ``specs``; ``on_batch`` gets every ``config.batch`` results; sorted by index."""
    from tqdm import tqdm

    done: list[EpisodeResult] = []
    pending: list[EpisodeResult] = []
    with tqdm(total=len(specs), desc=description, unit="ep", disable=not config.progress,
              dynamic_ncols=True) as bar:
        for result in _results(specs, config):
            done.append(result)
            pending.append(result)
            bar.update()
            if on_batch is not None and len(pending) >= config.batch:
                on_batch(pending)
                pending = []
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
        return data

    def crosstable(self) -> dict[str, dict[str, float | None]]:
        """M of each policy (row) against each other policy (column)."""
        table: dict[str, dict[str, float | None]] = {p: {} for p in self.policies}
        for (a, b), s in self.pairs.items():
            table[a][b] = s.m
            table[b][a] = None if s.m is None else 1.0 - s.m
        return table


def run(policies: Sequence[str], config: TournamentConfig, round_robin: bool = False,
        db: EpisodeDB | None = None, meta: dict[str, Any] | None = None) -> TournamentResult:
    """A match (two policies: A, B) or a round robin (every pair of ``policies``, each row
    policy as A); episodes go to ``db`` when given, with ``meta`` in the tournament's config."""
    config.validate()
    policies = list(policies)
    if round_robin:
        if len(set(policies)) != len(policies) or len(policies) < 2:
            raise ValueError(f"a round robin needs at least two distinct policies, got "
                             f"{policies}")
        pairs = list(combinations(policies, 2))
    else:
        if len(policies) != 2:
            raise ValueError(f"a match needs exactly two policies (A and B), got {policies}")
        pairs = [(policies[0], policies[1])]
    check_policies(policies)
    kind = "round_robin" if round_robin else "match"
    specs = schedule(pairs, config)
    tournament_id = None
    on_batch = None
    if db is not None:
        record = {"env": config.env, "workers": config.workers, **(meta or {})}
        tournament_id = db.create_tournament(kind, policies, config.seed, config.episodes,
                                             record)

        def on_batch(batch: list[EpisodeResult]) -> None:
            db.add_episodes(tournament_id, batch)

    start = time.perf_counter()
    label = " vs ".join(pairs[0]) if len(pairs) == 1 else f"round robin of {len(policies)}"
    results = play_all(specs, config, on_batch, label)
    wall = time.perf_counter() - start
    if db is not None and tournament_id is not None:
        db.finish(tournament_id)
    n = config.episodes
    stats = {pair: MatchStats.from_results(*pair, results[k * n:(k + 1) * n])
             for k, pair in enumerate(pairs)}
    return TournamentResult(kind, policies, config, results, stats, wall, tournament_id,
                            None if db is None else str(db.path))


def default_workers() -> int:
    """One process per core."""
    return os.cpu_count() or 1
