"""Suites played in the background of a league run: every snapshot that joins the league plays
a short opponent suite (``league.suite``) in a process of its own while the learner trains on,
so the run shows how each generation fares against opponents it did not learn from.

Each job is ``soccer-marl eval suite FILE --no-reference ... --json suites/<member>.json`` in
the run folder (its output in ``suites/<member>.log``); the JSON is written atomically when the
suite is done, so a file there is a finished suite, and a run killed meanwhile starts the job
again when it resumes. The trainer takes the finished ones every iteration
(:meth:`SuiteJobs.finished`) into the registry's ``suites`` table and TensorBoard.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from league.registry import SuiteFigures
from league.suite import SUITE, check_opponents

#: The run folder's folder of the suites' results and logs.
SUITES = "suites"


@dataclass(frozen=True)
class SuiteRunConfig:
    """The suite each new snapshot plays during a league run (``episodes: 0``: none)."""

    episodes: int = 0  # per opponent (even: sides swapped in pairs); 0: no suite
    opponents: tuple[str, ...] = SUITE
    workers: int = 1  # processes of each suite (beside the run's own)
    seed: int = 0
    max_steps: int | None = None  # policy steps per episode (None: the dribble config's)

    def __post_init__(self) -> None:
        if isinstance(self.opponents, list):  # a YAML list, kept as a tuple (resume compares)
            object.__setattr__(self, "opponents", tuple(self.opponents))

    def validate(self) -> None:
        """ValueError naming the first setting out of range."""
        for key in ("episodes", "workers", "seed"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int):
                raise ValueError(f"suite.{key} must be an integer, got {value!r}")
        if self.episodes < 0 or self.episodes % 2:
            raise ValueError(f"suite.episodes must be even and at least 0 (sides are swapped "
                             f"in pairs), got {self.episodes}")
        if self.workers < 1 or self.seed < 0:
            raise ValueError("suite.workers must be at least 1 and suite.seed at least 0")
        if self.max_steps is not None and (isinstance(self.max_steps, bool)
                                           or not isinstance(self.max_steps, int)
                                           or self.max_steps < 1):
            raise ValueError(f"suite.max_steps must be a positive integer or null, got "
                             f"{self.max_steps!r}")
        if isinstance(self.opponents, str):
            raise ValueError(f"suite.opponents must be a list, got {self.opponents!r}")
        check_opponents(self.opponents)

    @property
    def enabled(self) -> bool:
        return self.episodes > 0

    def command(self, policy: str, out: Path) -> list[str]:
        """The job's command line: ``policy`` on the suite, its result to ``out``."""
        return [sys.executable, "-m", "soccer_marl.cli", "eval", "suite", policy,
                "--opponents", *self.opponents, "--no-reference", "--no-progress",
                "--episodes", str(self.episodes), "--workers", str(self.workers),
                "--seed", str(self.seed), "--json", str(out),
                *([] if self.max_steps is None else ["--max-steps", str(self.max_steps)])]


def worst_opponent(figures: Mapping[str, SuiteFigures]) -> str:
    """The opponent a suite's figures show the policy dribbling past least often."""
    return min(figures, key=lambda o: figures[o].dribble_rate)


def read_figures(path: Path) -> dict[str, SuiteFigures]:
    """Per opponent, the policy's figures in a suite's JSON at ``path``."""
    data = json.loads(path.read_text())
    return {o: SuiteFigures.from_suite(v["policy"]) for o, v in data["opponents"].items()}


class SuiteJobs:
    """The background suites of one run folder: started per member, taken when finished."""

    def __init__(self, run_dir: Path, config: SuiteRunConfig,
                 log: Callable[[str], Any] = print) -> None:
        self.folder = Path(run_dir) / SUITES
        self.config = config
        self.log = log
        self._running: dict[str, tuple[subprocess.Popen, IO[bytes]]] = {}

    def result_path(self, member: str) -> Path:
        return self.folder / f"{member}.json"

    @property
    def running(self) -> list[str]:
        """The members whose suite is being played."""
        return list(self._running)

    def start(self, member: str, policy: str) -> None:
        """Play ``policy`` (member ``member``'s file) on the suite in a process of its own,
        unless its suite is finished or running already."""
        if (not self.config.enabled or member in self._running
                or self.result_path(member).is_file()):
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        log = open(self.folder / f"{member}.log", "wb")  # noqa: SIM115 (closed when it ends)
        process = subprocess.Popen(self.config.command(policy, self.result_path(member)),
                                   stdout=log, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
        self._running[member] = (process, log)

    def finished(self, wait: bool = False) -> dict[str, dict[str, SuiteFigures]]:
        """The figures of every suite that has ended well since the last call, by member
        (``wait``: after every running one has ended). A suite that failed is logged with its
        log file and not started again in this session."""
        done: dict[str, dict[str, SuiteFigures]] = {}
        for member, (process, log) in list(self._running.items()):
            code = process.wait() if wait else process.poll()
            if code is None:
                continue
            log.close()
            del self._running[member]
            path = self.result_path(member)
            if code == 0 and path.is_file():
                done[member] = read_figures(path)
            else:
                self.log(f"league: the suite of {member} failed (exit code {code}); see "
                         f"{self.folder / (member + '.log')}")
        return done

    def finished_earlier(self, member: str) -> dict[str, SuiteFigures] | None:
        """The figures of ``member``'s suite when its result is on disk (a run killed before
        it took them), else None."""
        path = self.result_path(member)
        return read_figures(path) if path.is_file() else None

    def stop(self) -> None:
        """End the running suites, their worker processes with them (a resumed run starts
        them again)."""
        for process, _ in self._running.values():
            _signal_group(process, signal.SIGTERM)
        for process, log in self._running.values():
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                _signal_group(process, signal.SIGKILL)
                process.wait()
            log.close()
        self._running.clear()


def _signal_group(process: subprocess.Popen, sig: int) -> None:
    """``sig`` to the job's process group (the job and its workers)."""
    with contextlib.suppress(ProcessLookupError):  # ended meanwhile
        os.killpg(process.pid, sig)
