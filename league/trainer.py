"""League self-play training: ``soccer-marl league train``.

:class:`LeagueTrainer` is the rsl-rl PPO trainer (:class:`soccer_marl.training.trainer.Trainer`:
worker processes, the curriculum, checkpoints, TensorBoard, the run card, the exports) with the
league around it. The learner is a member of the registry (``learned``, its policy the latest
self ``learner.pt`` in the run folder, brought up to date every ``snapshots.latest_every``
iterations); the curriculum's stages stand (frozen), then play the scripted dribbler, then the
league: after every iteration each copy's next opponent is drawn by matchmaking (PFSP over the
payoff table, a share of games against the latest self) and sent to the copies, which report
its registry id in the final infos of the episodes it played. Every finished league episode
becomes a match, all of an iteration's in one transaction, with the key
``league:<learner>:<session>:<iteration>:<copy>:<k>`` (k counts the copy's episodes in the
iteration). A snapshot (TorchScript, ``snapshots/<learner>-g<n>.pt``) joins the league as a
member every ``snapshots.every_steps`` steps (in the ``snapshots.periodic_stages`` only, when
given), or once the learner beats every member of its pool by ``snapshots.margin``, with the
previous snapshot (the learner, for the first) as its parent.

Killed at any moment (``kill -9`` included), a run resumes from its latest checkpoint, and the
registry, the checkpoints and the payoff table agree again:

* matches are kept: the registry is the record of played games, each written once, in a
  transaction, at the end of its iteration. Those of iterations after the checkpoint stay (they
  were played by the learner member, whose policy moves on anyway); the resumed run is a new
  *session* (one more than any session of this learner in the registry or the checkpoint), so
  the iterations it plays again get keys of their own and nothing is counted twice. Matches a
  checkpoint holds as not yet recorded (the registry was busy) are recorded on resume; keys
  already stored are skipped;
* a snapshot's file is written first (atomically), then the checkpoint that lists it, then its
  member: a member never points at a half-written file, and on resume a snapshot the
  checkpoint lists but the registry lacks is added (its file checked by sha256);
* the latest self is exported again from the checkpoint's weights and the learner member's
  steps set back to the checkpoint's; the payoff table is rebuilt from the registry's matches;
  temporary files a killed write left behind are removed.
"""

from __future__ import annotations

import dataclasses
import json
import sqlite3
import time
from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from league import matchmaking
from league.payoff import PayoffTable
from league.registry import (
    Match,
    Member,
    Registry,
    RegistryError,
    SuiteFigures,
    file_sha256,
    match_key,
)
from league.suite_jobs import SuiteJobs, worst_opponent
from league.train_config import RUN_CONFIG, LeagueTrainConfig, ResetConfig
from soccer_marl.envs.infos import outcome_name
from soccer_marl.envs.opponents import SEAT_PAIR_ID
from soccer_marl.training import checkpoints, export
from soccer_marl.training.base import AddScalar
from soccer_marl.training.run_card import RUN_CARD, STACK, write_yaml
from soccer_marl.training.trainer import Trainer

#: The latest self: the learner's policy now, the self-play opponent.
LATEST = "learner.pt"
#: An exploiter's fixed start (the run's initial weights), what its resets go back to.
START = "start.pt"
#: The folder of the snapshots' TorchScript files.
SNAPSHOTS = "snapshots"
#: What the curriculum's league stage plays before the first draw (never recorded).
PLACEHOLDER = "frozen"
#: Seconds a learner waits for the members it awaits before its first league game
#: (:meth:`LeagueTrainer._await_members`), and between looks at the registry meanwhile.
AWAIT_S = 600.0
AWAIT_POLL_S = 0.5
#: A training episode has no reset seed of its own (it continues its copy's random stream).
NO_SEED = -1
#: How an episode ended for the learner: (outcome, end) of its match.
ENDS = {"dribbled": ("a", "dribble"), "opponent_dribbled": ("b", "dribble"),
        "ball_out": ("draw", "ball_out"), "fell": ("draw", "fall"),
        "opponent_fell": ("draw", "fall"), "out": ("draw", "out"),
        "opponent_out": ("draw", "out"), "time_limit": ("draw", "time_limit")}


def episode_match(info: Mapping[str, Any], key: str, learner: str, opponent: str,
                  origin: str) -> Match:
    """The match of a finished training episode (its final info) of ``learner`` (blue, A)
    against ``opponent`` (B)."""
    outcome, end = ENDS[outcome_name(info)]
    return Match(key=key, a=learner, b=opponent, outcome=outcome, end_kind=end, seed=NO_SEED,
                 a_side="blue", steps=int(info["episode_steps"]),
                 seconds=float(info["episode_seconds"]), source="league", origin=origin)


class LeagueTrainer(Trainer):
    """One league training run (fresh, or resumed from its folder's latest checkpoint)."""

    packages = (*STACK, "openskill")

    def __init__(self, config: LeagueTrainConfig, run_dir: str | Path, resume: bool = False,
                 command: str | None = None, log: Callable[[str], Any] = print,
                 await_members: Sequence[str] = ()) -> None:
        super().__init__(config.train, run_dir, resume, command, log)
        self.league = config
        self.await_members = tuple(await_members)
        self.learner = config.name or self.run_dir.resolve().name
        self.registry: Registry | None = None
        self.payoff = PayoffTable(config.league.payoff)
        self.rng = np.random.default_rng(np.random.SeedSequence([config.train.seed, 1]))
        self.session = 1  # this session's number (matches' keys)
        self.snapshots: list[dict[str, Any]] = []  # the snapshots taken, oldest first
        self.pending: list[dict[str, Any]] = []  # matches not recorded yet
        self.last_snapshot_steps = 0
        self.last_reset_steps = 0  # an exploiter's last start afresh (its steps then)
        self.resets = 0
        self.recorded = 0  # matches this session recorded
        self.pool_size = 0
        self._checkpoint_session = 0
        self._names: dict[int, str] = {}
        self._missing: set[str] = set()
        self.suites = SuiteJobs(self.run_dir, config.suite, log)
        self._suite_backlog: dict[str, Mapping[str, SuiteFigures]] = {}  # not recorded yet

    @property
    def latest_path(self) -> Path:
        return (self.run_dir / LATEST).resolve()

    # -- set-up ---------------------------------------------------------------------------------
    def prepare(self) -> LeagueTrainer:
        """The registry (checked before anything is built), then everything the PPO trainer
        builds, then the league: the learner member, the reconciliation after a kill, the
        payoff table and, at the league stage, the copies' opponents."""
        self._open_registry()
        super().prepare()
        write_yaml(self.run_dir / RUN_CONFIG, self.league.to_dict())
        self._start_league()
        return self

    def _open_registry(self) -> None:
        cfg = self.league
        self.registry = registry = Registry(cfg.registry, ratings=cfg.league.ratings)
        for spec in cfg.league.permanent:
            registry.add_member(spec, spec, kind="permanent", exist_ok=True)
        if not self.resume:
            try:
                member = registry.member(self.learner)
            except RegistryError:
                return
            if member.policy != str(self.latest_path):
                raise ValueError(f"member {self.learner!r} already exists in {cfg.registry} "
                                 f"(policy {member.policy}); choose another --name or --out")

    def _env_kwargs(self) -> dict[str, Any]:
        return {**super()._env_kwargs(), "league_opponent": PLACEHOLDER}

    def _restore(self, state: Mapping[str, Any]) -> None:
        super()._restore(state)
        league = state.get("league") or {}
        self.snapshots = [dict(s) for s in league.get("snapshots", [])]
        self.pending = [dict(m) for m in league.get("pending", [])]
        self.last_snapshot_steps = int(league.get("last_snapshot_steps", 0))
        self.last_reset_steps = int(league.get("last_reset_steps", 0))
        self.resets = int(league.get("resets", 0))
        self._checkpoint_session = int(league.get("session", 0))
        if "rng" in league:
            self.rng.bit_generator.state = json.loads(league["rng"])

    def _training_state(self) -> dict[str, Any]:
        return {**super()._training_state(), "league": {
            "learner": self.learner, "session": self.session, "snapshots": self.snapshots,
            "pending": self.pending, "last_snapshot_steps": self.last_snapshot_steps,
            "last_reset_steps": self.last_reset_steps, "resets": self.resets,
            "rng": json.dumps(self.rng.bit_generator.state)}}

    def _start_league(self) -> None:
        assert self.registry is not None and self.env is not None
        self._keep_start()
        for folder in (self.run_dir, self.run_dir / SNAPSHOTS):  # left by a killed write
            for stale in folder.glob(".*.tmp"):
                stale.unlink(missing_ok=True)
        self._export_latest()
        for record in self.snapshots:
            self._add_snapshot(record)
        self._resume_suites()
        prefix = match_key("league", self.learner, "")
        sessions = [int(k[len(prefix):].split(":", 1)[0]) for k in
                    self.registry.match_keys(prefix)]
        self.session = max([self._checkpoint_session, *sessions]) + 1
        self._flush()
        self.payoff.add_matches(self.registry.matches())
        if self._stage() == "league":
            self._draw_opponents()
            cfg = self.config
            self.env.reset_copies(cfg.seed + cfg.num_envs * self.start_iteration)
        self.log(f"league: learner {self.learner} in {self.league.registry} (session "
                 f"{self.session}, {len(self.snapshots)} snapshots, "
                 f"{self.registry.match_count()} matches in the registry)")

    def _await_members(self) -> None:
        """Wait (at most :data:`AWAIT_S`) until every member of ``await_members`` (the main
        agents a population starts beside an exploiter) is in the registry with its policy
        file, so that the first games are against them; past the wait, go on without them."""
        assert self.registry is not None
        waiting = list(self.await_members)
        deadline = time.monotonic() + AWAIT_S
        while waiting:
            present = {m.name: m for m in self.registry.members()}
            waiting = [n for n in waiting
                       if n not in present or not self._playable(present[n], quiet=True)]
            if not waiting:
                return
            if time.monotonic() > deadline:
                self.log(f"league: {', '.join(waiting)} not in {self.league.registry} after "
                         f"{AWAIT_S:g} s; the first games go to the pool without them")
                return
            time.sleep(AWAIT_POLL_S)

    # -- every iteration ------------------------------------------------------------------------
    def _end_iteration(self, it: int, episodes: Sequence[Mapping[str, float]],
                       add_scalar: AddScalar | None) -> dict[str, Any]:
        self._record(it, episodes)
        row = super()._end_iteration(it, episodes, add_scalar)
        self._league_step(it)
        last = it + 1 >= self.config.iterations  # the last suites in while TensorBoard is open
        if last and self.suites.running:
            self.log(f"league: waiting for the suites of {', '.join(self.suites.running)}")
        self._take_suites(self.suites.finished(wait=last), add_scalar)
        return row

    def _stage(self) -> str:
        assert self.curriculum is not None
        return self.curriculum.opponent_stage

    def _record(self, it: int, episodes: Sequence[Mapping[str, float]]) -> None:
        """The iteration's league episodes as matches (one transaction)."""
        assert self.env is not None
        counts: dict[int, int] = defaultdict(int)
        origin = f"league train {self.run_dir}"
        for e in episodes:
            copy = int(e["copy"])
            k, counts[copy] = counts[copy], counts[copy] + 1
            opponent_id = int(e.get("opponent_id", -1))
            if opponent_id >= 0:
                if opponent_id not in self._names:
                    self._members()
                opponent = self._names[opponent_id]
            elif opponent_id == SEAT_PAIR_ID and copy in self.env.seat_pairs:
                opponent = self.learner  # a seat pair's game, counted once (its blue row's)
            else:  # the curriculum's earlier stages, a seat pair's red row
                continue
            key = match_key("league", self.learner, self.session, it, copy, k)
            match = episode_match(e, key, self.learner, opponent, origin)
            self.pending.append(dataclasses.asdict(match))
        self._flush()

    def _flush(self) -> None:
        """Record the pending matches; when the registry stays locked, they wait."""
        assert self.registry is not None
        if not self.pending:
            return
        try:
            self.recorded += self.registry.record_matches(Match(**m) for m in self.pending)
        except sqlite3.OperationalError as exc:
            self.log(f"league registry busy ({exc}): {len(self.pending)} matches wait for the "
                     f"next iteration")
            return
        self.pending = []

    def _league_step(self, it: int) -> None:
        """After the iteration's update and curriculum: the payoff, a snapshot when one is
        due, the latest self, and the copies' next opponents."""
        assert self.registry is not None
        self.payoff.add_matches(self.registry.matches(after=self.payoff.last_id))
        reason = self._snapshot_reason()
        reset = self.league.reset
        if reason is not None:
            self._snapshot(it, reason)
            if reset.on_snapshot:
                self._reset(it, "its snapshot joined the league")
        elif (reset.after_steps and self.steps - max(self.last_snapshot_steps,
                                                     self.last_reset_steps) >= reset.after_steps):
            self._reset(it, f"no snapshot joined in {reset.after_steps:,} steps")
        if (it + 1) % self.league.snapshots.latest_every == 0:
            self._export_latest()
        if self._stage() == "league":
            self._draw_opponents()

    def _members(self) -> list[Member]:
        """The registry's members (and their ids, refreshed)."""
        assert self.registry is not None
        members = self.registry.members()
        self._names = {m.id: m.name for m in members}
        return members

    def _playable(self, member: Member, quiet: bool = False) -> bool:
        """Whether ``member``'s policy can be loaded here (a file of another run may be gone);
        logged once per member unless ``quiet``."""
        from policies import is_policy_path

        if not is_policy_path(member.policy) or Path(member.policy).is_file():
            return True
        if not quiet and member.name not in self._missing:
            self._missing.add(member.name)
            self.log(f"league: member {member.name} is left out of the pool: its policy file "
                     f"{member.policy} is missing")
        return False

    def _draw_opponents(self) -> None:
        """Each copy's next league opponent, drawn by matchmaking, sent to the copies (the
        first draw once the awaited members are in)."""
        assert self.env is not None
        if self.await_members:
            self._await_members()
            self.await_members = ()
        members = [m for m in self._members() if m.name == self.learner or self._playable(m)]
        probs = matchmaking.probabilities(self.learner, members, self.payoff.win_prob,
                                          self.league.league.matchmaking, self.league.role)
        self.pool_size = sum(1 for name in probs if name != self.learner)
        by_name = {m.name: m for m in members}
        drawn = [by_name[name] for name in matchmaking.draw(probs, self.rng, self.config.num_envs)]
        actions = self.league.league.member_actions
        self.env.set_opponents([actions.spec(m) for m in drawn], [m.id for m in drawn],
                               league=True)

    # -- the learner and its snapshots ------------------------------------------------------------
    def _export(self, path: Path) -> None:
        assert self.runner is not None
        export.export_torchscript(self.runner.alg.get_policy(), path, self._metadata())

    def _export_latest(self) -> None:
        """The latest self from the weights now, and the learner member brought up to it."""
        assert self.registry is not None
        self._export(self.latest_path)
        role = self.league.role
        try:
            member = self.registry.member(self.learner)
        except RegistryError:
            self.registry.add_member(self.learner, str(self.latest_path), kind="learned",
                                     steps=self.steps, role=role, learner=True)
            return
        if member.role != role:
            raise ValueError(f"member {self.learner!r} of {self.league.registry} is a "
                             f"{member.role}, not a {role}: resume it with its own role")
        self.registry.update_member(self.learner, policy=str(self.latest_path), steps=self.steps)

    def _snapshot_reason(self) -> str | None:
        """Why a snapshot joins now (None: none does)."""
        s = self.league.snapshots
        periodic = not s.periodic_stages or self._stage() in s.periodic_stages
        if (s.every_steps and periodic
                and self.steps - self.last_snapshot_steps >= s.every_steps):
            return f"every {s.every_steps:,} steps"
        if not s.margin or self._stage() != "league":
            return None
        pool = matchmaking.pool(self.learner, self._members(), self.league.league.matchmaking,
                                self.league.role)
        if pool and all(self.payoff.games(self.learner, m) >= s.min_games
                        and self.payoff.win_prob(self.learner, m) >= 0.5 + s.margin
                        for m in pool):
            return f"x >= {0.5 + s.margin:g} against all {len(pool)} of its pool"
        return None

    def _snapshot(self, it: int, reason: str) -> None:
        """File, then the checkpoint that lists it, then the member."""
        assert self.runner is not None and self.registry is not None
        taken = {m.name for m in self.registry.members()}  # by a run this folder held before
        name = next(f"{self.learner}-g{n}" for n in range(len(self.snapshots) + 1, 1 << 30)
                    if f"{self.learner}-g{n}" not in taken)
        path = (self.run_dir / SNAPSHOTS / f"{name}.pt").resolve()
        self._export(path)
        record = {"name": name, "file": str(path), "sha256": file_sha256(path),
                  "parent": self.snapshots[-1]["name"] if self.snapshots else self.learner,
                  "steps": self.steps, "iteration": it, "reason": reason}
        self.snapshots.append(record)
        self.last_snapshot_steps = self.steps
        self.runner.save(str(checkpoints.checkpoint_path(self.run_dir, it)))
        self._add_snapshot(record)
        self.log(f"snapshot {name} joined the league at step {self.steps:,} ({reason})")
        self.suites.start(name, str(path))

    def _keep_start(self) -> None:
        """An exploiter's fixed start: the run's initial weights (and optimiser), kept in the
        run folder (atomically) for its resets."""
        assert self.runner is not None
        if self.league.reset != ResetConfig() and not self.resume:
            self.runner.save(str(self.run_dir / START))

    def _reset(self, it: int, why: str) -> None:
        """Start afresh from the run's initial weights; the checkpoint of iteration ``it``
        written again with them, so a resume keeps the reset."""
        assert self.runner is not None
        start = checkpoints.read_checkpoint(self.run_dir / START)
        self.runner.alg.load(start, {"actor": True, "critic": True, "optimizer": True}, True)
        self._set_fused()
        self.resets += 1
        self.last_reset_steps = self.steps
        self.runner.save(str(checkpoints.checkpoint_path(self.run_dir, it)))
        self._export_latest()
        self.log(f"{self.league.role} {self.learner} starts afresh at step {self.steps:,} "
                 f"({why}; reset {self.resets})")

    def _add_snapshot(self, record: Mapping[str, Any]) -> None:
        """The snapshot's member (kept when it is there), its file checked first."""
        assert self.registry is not None
        path = Path(record["file"])
        if not path.is_file() or file_sha256(path) != record["sha256"]:
            raise RuntimeError(f"snapshot {record['name']}: its file {path} is missing or not "
                               f"the one its checkpoint lists (sha256 {record['sha256'][:12]})")
        self.registry.add_member(record["name"], str(path), parent=record["parent"],
                                 steps=int(record["steps"]), kind="learned", exist_ok=True,
                                 role=self.league.role)

    # -- the snapshots' suites ------------------------------------------------------------------
    def _resume_suites(self) -> None:
        """Each snapshot without figures in the registry: its suite's result, when a killed
        run left it on disk, is recorded; otherwise its suite starts (again)."""
        assert self.registry is not None
        if not self.suites.config.enabled:
            return
        played = self.registry.suites()
        for record in self.snapshots:
            name = record["name"]
            if name in played:
                continue
            figures = self.suites.finished_earlier(name)
            if figures is None:
                self.suites.start(name, record["file"])
            else:
                self._take_suites({name: figures}, None)

    def _take_suites(self, done: Mapping[str, Mapping[str, SuiteFigures]],
                     add_scalar: AddScalar | None) -> None:
        """Finished suites into the registry, their figures into TensorBoard at the iteration
        their snapshot was taken (``Suite/<opponent>/dribble_rate``, ``.../fall_rate``,
        ``Suite/worst_dribble_rate``), and one line each."""
        assert self.registry is not None
        iterations = {r["name"]: int(r["iteration"]) for r in self.snapshots}
        self._suite_backlog.update(done)
        for name, figures in list(self._suite_backlog.items()):
            try:
                self.registry.record_suite(name, figures)
            except sqlite3.OperationalError as exc:  # busy: the next iteration tries again
                self.log(f"league registry busy ({exc}): the suite of {name} waits")
                continue
            del self._suite_backlog[name]
            worst = worst_opponent(figures)
            if add_scalar is not None and name in iterations:
                it = iterations[name]
                for opponent, f in figures.items():
                    add_scalar(f"Suite/{opponent}/dribble_rate", f.dribble_rate, it)
                    add_scalar(f"Suite/{opponent}/fall_rate", f.fall_rate, it)
                add_scalar("Suite/worst_dribble_rate", figures[worst].dribble_rate, it)
            rates = ", ".join(f"{o} {f.dribble_rate:.0%}" for o, f in figures.items())
            self.log(f"suite of {name} ({figures[worst].episodes} episodes per opponent): "
                     f"dribbles {rates}; worst {figures[worst].dribble_rate:.0%} ({worst})")

    # -- what an iteration reports ------------------------------------------------------------
    def _league_figures(self) -> dict[str, Any]:
        assert self.registry is not None
        rating = self.registry.ratings()[self.learner]
        return {"stage": self._stage(), "pool": self.pool_size, "session": self.session,
                "latest": self.snapshots[-1]["name"] if self.snapshots else None,
                "snapshots": len(self.snapshots), "matches": self.recorded,
                "mu": rating.mu, "sigma": rating.sigma,
                "conservative": rating.conservative(self.league.league.ratings.z)}

    def _row(self, it: int, iteration_seconds: float) -> dict[str, Any]:
        return {**super()._row(it, iteration_seconds), "league": self._league_figures()}

    def _progress_line(self, row: dict[str, Any], eta: float) -> str:
        league = row["league"]
        return (f"{super()._progress_line(row, eta)}  pool {league['pool']}  latest "
                f"{league['latest'] or '-'}  matches {league['matches']}")

    def _tensorboard(self, row: dict[str, Any], it: int, add_scalar: AddScalar) -> None:
        super()._tensorboard(row, it, add_scalar)
        for key in ("pool", "snapshots", "matches", "mu", "conservative"):
            add_scalar(f"League/{key}", row["league"][key], it)

    # -- the end --------------------------------------------------------------------------------
    def _finish(self) -> dict[str, Any]:
        self._export_latest()
        return super()._finish()

    def _write_card(self, final: Path, exports: dict[str, str]) -> dict[str, Any]:
        card = super()._write_card(final, exports)
        card["league"] = {"registry": self.league.registry, "learner": self.learner,
                          "latest_self": LATEST, **self._league_figures(),
                          "snapshot_members": self.snapshots}
        write_yaml(self.run_dir / RUN_CARD, card)
        return card

    def close(self) -> None:
        super().close()
        self.suites.stop()
        if self.registry is not None:
            self.registry.close()
            self.registry = None


def train_league(config: LeagueTrainConfig, run_dir: str | Path, resume: bool = False,
                 command: str | None = None, log: Callable[[str], Any] = print,
                 progress: bool = True, await_members: Sequence[str] = ()) -> dict[str, Any]:
    """Train ``config`` against the league in ``run_dir`` (continuing it with ``resume``;
    ``progress=False``: no line per iteration; ``await_members``: members to wait for before
    the first league game, :meth:`LeagueTrainer._await_members`); the run card."""
    from soccer_marl.workers import check_not_bootstrapping

    check_not_bootstrapping("league training")
    with LeagueTrainer(config, run_dir, resume, command, log, await_members) as trainer:
        trainer.progress = progress
        trainer.prepare()
        return trainer.run()
