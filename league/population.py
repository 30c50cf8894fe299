"""Several learners on one registry: ``soccer-marl league population CONFIG [--ray ADDRESS]``.

A population config (``configs/league/population.yaml``) names a registry and its learners,
each a league training run (``league.train_config``: its config file, run folder, role, seed
and budget): typically a main agent beside a main exploiter, AlphaStar's league in small. Every
learner trains as ``soccer-marl league train`` would, with its own environment workers, all of
them reading and writing the one registry (safe for several processes, ``league.registry``),
so a main exploiter trains against whatever the main agent is now (the other learners wait
for the main agents' latest selves before their first league game). A learner whose folder
holds a checkpoint resumes there, so the command run again after any interruption continues
the whole population.

Where the learners run: by default each in a process of its own on this machine (its output in
``<out>/population.log``); with ``--ray auto|ADDRESS`` each as a Ray actor
(``league.ray_engine.connected``: ``auto`` joins or starts a local Ray), ``cpus`` of the
cluster's CPUs reserved for it. On a cluster the registry and the run folders must be on a
file system every node shares.
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from league.matchmaking import ROLES
from league.train_config import RUN_CONFIG, LeagueTrainConfig, plan_league_run
from soccer_marl.config import ConfigError, check_keys, read_yaml

#: The shipped population: a main agent and a main exploiter on one registry.
DEFAULT_POPULATION = "league/population.yaml"
#: Each learner's output when it runs in a process of its own.
LOG = "population.log"


@dataclass(frozen=True)
class LearnerSpec:
    """One learner of the population: a league training run."""

    out: str  # its run folder (resumed when it holds a checkpoint)
    config: str = "league/train-gated.yaml"  # its league training config
    role: str | None = None  # None: the config's
    name: str = ""  # its member name ("": the config's, else the run folder's name)
    seed: int | None = None  # None: the config's
    steps: int | None = None  # its budget (None: the config's)
    workers: int | None = None  # its environment processes (None: the config's)
    cpus: float = 1.0  # CPUs a Ray actor reserves for it (--ray only)

    def validate(self) -> None:
        """ValueError naming the first setting out of range."""
        if not isinstance(self.out, str) or not self.out:
            raise ValueError("a learner needs its run folder (out)")
        if self.role is not None and self.role not in ROLES:
            raise ValueError(f"learner {self.out}: role must be one of {', '.join(ROLES)}, got "
                             f"{self.role!r}")
        if not self.cpus > 0:
            raise ValueError(f"learner {self.out}: cpus must be positive, got {self.cpus}")

    def train_overrides(self) -> dict[str, Any]:
        """Its top-level training keys (seed, workers, total_steps) that it sets."""
        return {key: value for key, value in (("seed", self.seed), ("workers", self.workers),
                                              ("total_steps", self.steps))
                if value is not None}


@dataclass(frozen=True)
class PopulationConfig:
    """The learners and the registry they share."""

    learners: tuple[LearnerSpec, ...] = ()
    registry: str = "runs/league.sqlite"

    def validate(self) -> None:
        """ValueError when there is no learner or two share a folder."""
        if not self.learners:
            raise ValueError("a population needs at least one learner")
        for learner in self.learners:
            learner.validate()
        folders = [str(Path(s.out).resolve()) for s in self.learners]
        twice = sorted({f for f in folders if folders.count(f) > 1})
        if twice:
            raise ValueError(f"two learners train in the same folder {twice[0]}")


def load_population(path: str | Path = DEFAULT_POPULATION) -> PopulationConfig:
    """The population at ``path`` (a path, or relative to ``configs/``); ConfigError naming the
    file and the key when something is wrong."""
    where = str(path)
    data = read_yaml(path)
    check_keys(PopulationConfig, data, where)
    learners = data.get("learners")
    if not isinstance(learners, list):
        raise ConfigError(f"{where}: learners must be a list of learners")
    specs = []
    for i, learner in enumerate(learners):
        if not isinstance(learner, dict):
            raise ConfigError(f"{where}: learners[{i}] must be a mapping")
        check_keys(LearnerSpec, learner, f"{where}: learners[{i}]")
        specs.append(LearnerSpec(**learner))
    try:
        config = PopulationConfig(learners=tuple(specs),
                                  **{k: v for k, v in data.items() if k != "learners"})
        config.validate()
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {' '.join(str(exc).split())}") from None
    return config


@dataclass(frozen=True)
class PlannedLearner:
    """A learner's resolved run: its config, folder, and whether it resumes."""

    spec: LearnerSpec
    config: LeagueTrainConfig
    run_dir: Path
    resume: bool

    @property
    def name(self) -> str:
        return self.config.name

    def awaits(self, planned: Sequence[PlannedLearner]) -> list[str]:
        """The main agents among ``planned`` it waits for before its first league game: all
        of them for an exploiter, none for a main agent."""
        if self.config.role == "main":
            return []
        return [p.name for p in planned if p.config.role == "main"]

    def argv(self, awaits: Sequence[str] = ()) -> list[str]:
        """``soccer-marl league train`` for it (resumed when it has a checkpoint)."""
        s = self.spec
        base = [sys.executable, "-m", "soccer_marl.cli", "league", "train", "--no-progress"]
        if self.resume:
            base += ["--resume", str(self.run_dir)]
        else:
            base += ["--config", s.config, "--out", str(self.run_dir), "--league",
                     self.config.registry, "--name", self.config.name]
            if s.role is not None:
                base += ["--role", s.role]
            if s.seed is not None:
                base += ["--seed", str(s.seed)]
        if s.steps is not None:
            base += ["--steps", str(s.steps)]
        if s.workers is not None:
            base += ["--workers", str(s.workers)]
        for name in awaits:
            base += ["--await-member", name]
        return base


def plan(population: PopulationConfig) -> list[PlannedLearner]:
    """Every learner's run, checked before any starts: a folder with a checkpoint resumes (its
    saved config must match the learner's config file, but for the budget), any other starts
    afresh; two learners with one member name are
    an error."""
    population.validate()
    planned = []
    for s in population.learners:
        run_dir = Path(s.out)
        if (run_dir / RUN_CONFIG).is_file() and _has_checkpoint(run_dir):
            config, run_dir, resume = plan_league_run(s.config, s.train_overrides(), None,
                                                      run_dir, role=s.role)
        else:
            config, run_dir, resume = plan_league_run(s.config, s.train_overrides(), run_dir,
                                                      None, registry=population.registry,
                                                      role=s.role, name=s.name or None)
        planned.append(PlannedLearner(s, config, run_dir, resume))
    shared = Path(population.registry).resolve()
    for p in planned:
        if Path(p.config.registry).resolve() != shared:
            raise ValueError(f"learner {p.name} ({p.run_dir}) trains in the registry "
                             f"{p.config.registry}, not the population's {shared}")
    names = [p.name for p in planned]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"two learners would be member {twice[0]!r}; give them names")
    return planned


def _has_checkpoint(run_dir: Path) -> bool:
    from soccer_marl.training import checkpoints

    return bool(checkpoints.checkpoints(run_dir))


@dataclass
class LearnerResult:
    """How a learner's run ended: its exit code (0: done) and, on Ray, its steps and seconds
    or the actor's error."""

    name: str
    run_dir: Path
    code: int
    card: dict[str, Any] | None = None
    error: str | None = None


def run_population(planned: Sequence[PlannedLearner], ray: str | None = None,
                   log: Callable[[str], Any] = print) -> list[LearnerResult]:
    """Train every planned learner at once until each has spent its budget: in processes of
    their own, or as Ray actors with ``ray`` (``auto`` or a cluster's address)."""
    for p in planned:
        what = "resumes" if p.resume else "starts"
        log(f"population: {p.config.role} {p.name} {what} in {p.run_dir}")
    results = _on_ray(planned, ray) if ray is not None else _in_processes(planned)
    for r in results:
        if r.code == 0:
            log(f"population: {r.name} done")
        elif ray is None:
            log(f"population: {r.name} failed (exit code {r.code}); see {r.run_dir / LOG}")
        else:
            log(f"population: {r.name} failed on Ray: {r.error}")
    return results


def _in_processes(planned: Sequence[PlannedLearner]) -> list[LearnerResult]:
    running = []
    for p in planned:
        p.run_dir.mkdir(parents=True, exist_ok=True)
        log = open(p.run_dir / LOG, "ab")  # noqa: SIM115 (closed when it ends)
        process = subprocess.Popen(p.argv(p.awaits(planned)), stdout=log, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL)
        running.append((p, process, log))
    results = []
    try:
        for p, process, log in running:
            code = process.wait()
            log.close()
            results.append(LearnerResult(p.name, p.run_dir, code))
    finally:  # interrupted: the learners stop with the command (each resumes later)
        for _, process, log in running:
            if process.poll() is None:
                process.terminate()
                process.wait()
            log.close()
    return results


def _on_ray(planned: Sequence[PlannedLearner], address: str) -> list[LearnerResult]:
    from league.ray_engine import connected

    with connected(address) as ray:
        learner = ray.remote(_RayLearner)
        actors = [learner.options(num_cpus=p.spec.cpus).remote() for p in planned]
        refs = [a.train.remote(p.config, str(p.run_dir.resolve()), p.resume, p.awaits(planned))
                for a, p in zip(actors, planned, strict=True)]
        results = []
        for p, ref in zip(planned, refs, strict=True):
            try:
                card = ray.get(ref)
                results.append(LearnerResult(p.name, p.run_dir, 0, card))
            except Exception as exc:  # the actor's error, reported with the others
                results.append(LearnerResult(p.name, p.run_dir, 1,
                                             error=" ".join(str(exc).split())[:500]))
        for a in actors:
            ray.kill(a)
        return results


class _RayLearner:
    """A Ray actor that trains one learner (its environment workers its own processes)."""

    def train(self, config: LeagueTrainConfig, run_dir: str, resume: bool,
              awaits: Sequence[str] = ()) -> dict[str, Any]:
        from league.trainer import train_league

        start = time.perf_counter()
        Path(run_dir).mkdir(parents=True, exist_ok=True)
        with open(Path(run_dir) / LOG, "a") as out:
            def log(line: str) -> None:
                out.write(line + "\n")
                out.flush()

            card = train_league(config, run_dir, resume=resume, progress=False, log=log,
                                await_members=awaits)
        return {"steps": card.get("steps"), "wall_seconds": time.perf_counter() - start}
