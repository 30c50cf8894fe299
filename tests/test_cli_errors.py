"""Bad input ends a command with one clear line before any work; worker pools fail fast; an
interrupted tournament is marked as such in the episode database."""

from __future__ import annotations

import operator
import os
import sqlite3
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import pytest

from league.db import EpisodeDB
from league.tournament import TournamentConfig, run
from soccer_marl import cli
from soccer_marl.config import ConfigError
from soccer_marl.workers import WorkerError, WorkerPool

REPO = Path(__file__).resolve().parent.parent
#: Far more than a check takes, far less than the work a check is there to prevent.
QUICK_S = 30.0


@pytest.fixture(scope="module")
def small_policy(tmp_path_factory) -> bytes:
    """A TorchScript policy whose network takes 5 observations (the dribble has 17)."""
    torch = pytest.importorskip("torch", reason="the unfit-checkpoint case needs torch")
    path = tmp_path_factory.mktemp("policy") / "small.pt"
    with warnings.catch_warnings():  # newer torch deprecates TorchScript; loaders still read it
        warnings.simplefilter("ignore", DeprecationWarning)
        torch.jit.script(torch.nn.Linear(5, 3)).save(str(path))
    return path.read_bytes()


@pytest.fixture
def files(tmp_path, small_policy):
    """A folder with a regular text file (posing as a database too) and the unfit policy."""
    (tmp_path / "notes.txt").write_text("not a database\n")
    (tmp_path / "small.pt").write_bytes(small_policy)
    return tmp_path


def _one_line_error(code: int, err: str, *needles: str) -> str:
    assert code == 2, err
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


BAD_INPUT = {
    # video
    "unknown policy": (["video", "nosuch", "--out", "{t}/v.gif"],
                       ["unknown policy 'nosuch'"]),
    "wrong extension": (["video", "--out", "{t}/v.avi"], ["--out", ".mp4 or .gif"]),
    "missing checkpoint": (["video", "{t}/missing.pt", "--out", "{t}/v.gif"],
                           ["not found", "missing.pt"]),
    "zero fps": (["video", "--fps", "0", "--out", "{t}/v.gif"], ["--fps", "greater than 0"]),
    "negative fps": (["video", "--fps", "-5", "--out", "{t}/v.gif"], ["--fps", "got -5"]),
    "infinite fps": (["video", "--fps", "inf", "--out", "{t}/v.gif"], ["--fps", "finite"]),
    "video under a file": (["video", "--out", "{t}/notes.txt/v.gif"],
                           ["notes.txt is a file, not a directory"]),
    "unfit checkpoint (video)": (["video", "{t}/small.pt", "--out", "{t}/v.gif"],
                                 ["small.pt does not fit"]),
    # databases
    "db is a directory": (["tournament", "scripted", "frozen", "--db", "{t}"],
                          ["--db", "is a directory"]),
    "db is not a database": (["tournament", "scripted", "frozen", "--db", "{t}/notes.txt"],
                             ["--db", "not an episode database"]),
    "replay db is a directory": (["replay", "--db", "{t}", "--episode", "1"],
                                 ["is a directory"]),
    "replay db is not a database": (["replay", "--db", "{t}/notes.txt", "--episode", "1"],
                                    ["not an episode database"]),
    "replay without a database": (["replay", "--db", "{t}/none.sqlite", "--episode", "1"],
                                  ["no episode database", "soccer-marl tournament"]),
    # policies
    "import path that is not a factory": (["tournament", "scripted", "math:pi", "--no-db"],
                                          ["math:pi", "not a factory"]),
    "unfit checkpoint (tournament)": (["tournament", "scripted", "{t}/small.pt", "--no-db"],
                                      ["small.pt does not fit"]),
    # output paths, checked before the run
    "json under a file": (["tournament", "scripted", "frozen", "--no-db", "--json",
                           "{t}/notes.txt/r.json"], ["--json", "notes.txt is a file"]),
    "json is a directory": (["tournament", "scripted", "frozen", "--no-db", "--json", "{t}"],
                            ["--json", "is a directory"]),
    "out-dir under a file": (["eval", "racing", "go-straight", "--out",
                              "{t}/notes.txt/eval"], ["--out", "notes.txt is a file"]),
    "out-dir is a file": (["eval", "racing", "go-straight", "--out", "{t}/notes.txt"],
                          ["--out", "is a file, not a directory"]),
    "bench json under a file": (["bench", "physics", "--json", "{t}/notes.txt/p.json"],
                                ["--json", "notes.txt is a file"]),
    # folders that pass the permission check yet take no files
    "video into /proc": (["video", "--out", "/proc/x.mp4"], ["--out", "/proc takes no new files"]),
    "eval out-dir in /proc": (["eval", "racing", "go-straight", "--out", "/proc/evalx"],
                              ["--out", "/proc takes no new files"]),
    # numbers
    "zero max-steps": (["tournament", "frozen", "frozen", "--max-steps", "0"],
                       ["--max-steps", "at least 1"]),
    "odd episodes": (["tournament", "frozen", "frozen", "--episodes", "3", "--no-db"],
                     ["even"]),
    "negative seed": (["video", "--seed", "-1", "--out", "{t}/v.gif"], ["--seed", "at least 0"]),
    "not a number": (["bench", "walk", "--seeds", "ten"], ["--seeds", "expected an integer"]),
    # typos: the closest option of the command given
    "mistyped option": (["tournament", "frozen", "frozen", "--epsiodes", "2"],
                        ["soccer-marl tournament:", "unrecognized arguments: --epsiodes 2",
                         "did you mean --episodes"]),
    "mistyped bench option": (["bench", "walk", "--sedes=3"],
                              ["soccer-marl bench walk:", "did you mean --seeds"]),
}


@pytest.mark.parametrize("case", list(BAD_INPUT))
def test_bad_input_is_one_line_before_any_work(files, capsys, case):
    argv, needles = BAD_INPUT[case]
    before = sorted(files.rglob("*"))
    start = time.perf_counter()
    code = cli.main([a.replace("{t}", str(files)) for a in argv])
    assert time.perf_counter() - start < QUICK_S
    _one_line_error(code, capsys.readouterr().err, *needles)
    assert sorted(files.rglob("*")) == before  # nothing written


def test_debug_shows_the_traceback(files):
    with pytest.raises(ValueError, match="unknown policy"):
        cli.main(["--debug", "video", "nosuch", "--out", str(files / "v.gif")])


def _soccer_marl(*argv: str, timeout: float = 120.0, cwd: Path | None = None
                 ) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run([sys.executable, "-m", "soccer_marl.cli", *argv], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)


def test_worker_pool_command_with_a_bad_config_exits_within_seconds(tmp_path):
    start = time.perf_counter()
    done = _soccer_marl("tournament", "frozen", "frozen", "--workers", "2", "--max-steps", "0",
                        "--db", str(tmp_path / "t.sqlite"), timeout=60)
    assert time.perf_counter() - start < 60
    _one_line_error(done.returncode, done.stderr, "--max-steps")
    assert not (tmp_path / "t.sqlite").exists()


def test_tournament_checks_the_environment_before_starting_workers(tmp_path):
    config = TournamentConfig(episodes=2, workers=2, env={"max_steps": 0}, progress=False)
    start = time.perf_counter()
    with pytest.raises(ConfigError, match="max_steps"):
        run(["frozen", "frozen"], config, db=tmp_path / "t.sqlite")
    assert time.perf_counter() - start < QUICK_S
    assert not (tmp_path / "t.sqlite").exists()  # opened only once everything is checked


def test_a_worker_that_cannot_start_ends_the_run():
    start = time.perf_counter()
    failing = pytest.raises(WorkerError, match="could not start: ZeroDivisionError")
    with WorkerPool(2, operator.truediv, (1, 0)) as pool, failing:  # the initializer raises
        list(pool.map(abs, [-1, -2, -3]))
    assert time.perf_counter() - start < QUICK_S


def test_a_worker_that_dies_ends_the_run():
    with WorkerPool(1) as pool, pytest.raises(WorkerError, match="died"):
        list(pool.map(os._exit, [3]))


def _statuses(path: Path) -> list[tuple[str, str | None]]:
    with sqlite3.connect(path) as conn:
        return conn.execute("SELECT status, error FROM tournaments ORDER BY id").fetchall()


def test_a_script_without_the_main_guard_fails_fast(tmp_path):
    """The Python example of docs/tournament.md without its ``__main__`` guard: every spawned
    worker re-runs the script; the run must end at once, not start worker after worker."""
    script = tmp_path / "unguarded.py"
    script.write_text(textwrap.dedent("""\
        from league.db import EpisodeDB
        from league.tournament import TournamentConfig, run

        with EpisodeDB("t.sqlite") as db:
            run(["scripted", "frozen"], TournamentConfig(episodes=2, workers=2,
                env={"max_steps": 5}, progress=False), db=db)
        """))
    start = time.perf_counter()
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120, env={**os.environ, "PYTHONPATH": str(REPO)})
    assert time.perf_counter() - start < 60
    assert done.returncode != 0
    assert "WorkerError" in done.stderr and '__name__ == "__main__"' in done.stderr
    statuses = _statuses(tmp_path / "t.sqlite")
    assert statuses and all(status == "interrupted" for status, _ in statuses)


FLAKY = """\
import numpy as np


class Flaky:
    calls = 0  # over every episode in this process

    def reset(self):
        pass

    def act(self, observation):
        Flaky.calls += 1
        if Flaky.calls > 7:  # the second episode (5 steps each)
            raise {error}("stopped in the second episode")
        return np.zeros(3)


def make():
    return Flaky()
"""


@pytest.mark.parametrize("error", ["RuntimeError", "KeyboardInterrupt"])
def test_an_interrupted_tournament_is_marked_and_keeps_its_episodes(tmp_path, monkeypatch,
                                                                    error):
    module = f"flaky_{error.lower()}"
    (tmp_path / f"{module}.py").write_text(FLAKY.format(error=error))
    monkeypatch.syspath_prepend(str(tmp_path))
    config = TournamentConfig(episodes=4, workers=1, env={"max_steps": 5}, progress=False)
    path = tmp_path / "t.sqlite"
    with EpisodeDB(path) as db, pytest.raises(BaseException, match="second episode") as exc:
        run(["frozen", f"{module}:make"], config, db=db)
    assert type(exc.value).__name__ == error
    ((status, cause),) = _statuses(path)
    assert status == "interrupted" and cause.startswith(error)
    with EpisodeDB(path) as db:
        (tournament,) = db.tournaments()
        assert tournament["finished"] is None
        assert [r.spec.index for r in db.episodes(tournament["id"])] == [0]


#: The fewest arguments each command with an output option takes besides it.
_ARGS = {("bench", "physics"): [], ("bench", "walk"): [], ("bench", "env"): [],
         ("bench", "kick"): [], ("walk", "tune"): [], ("walk", "tune-kick"): [],
         ("video",): [], ("tournament",): ["frozen", "frozen", "--no-db"],
         ("replay",): ["--episode", "1"], ("league", "plot"): [], ("league", "report"): [],
         ("league", "train"): [],
         ("eval", "racing"): ["go-straight"], ("eval", "dribble"): ["scripted"],
         ("eval", "suite"): ["scripted"], ("train",): ["racing"], ("plot",): ["{t}"]}
_SUFFIX = {"--video": "x.mp4", "--plot": "x.png"}


def _output_options() -> list[tuple[tuple[str, ...], str]]:
    import argparse

    found = []

    def walk(parser: argparse.ArgumentParser, command: tuple[str, ...]) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, (*command, name))
            for option in action.option_strings:
                if option in ("--out", "--json", "--video", "--plot"):
                    found.append((command, option))

    walk(cli.build_parser(), ())
    return found


@pytest.mark.parametrize(("command", "option"), _output_options(),
                         ids=lambda v: " ".join(v) if isinstance(v, tuple) else v)
def test_every_output_path_is_checked_before_the_work(files, capsys, command, option):
    """Each command's output options, pointed into /proc (writable by its permissions, yet
    taking no files), end the command at once with the option named."""
    assert command in _ARGS, f"say which arguments {' '.join(command)} needs (_ARGS)"
    suffix = _SUFFIX.get(option, "x.png" if command[-1] == "plot" else
                         "x.mp4" if command == ("video",) else
                         "x.yaml" if command[0] == "walk" else
                         "x.json" if option == "--json" else "x")
    argv = [*command, *(a.replace("{t}", str(files)) for a in _ARGS[command]), option,
            f"/proc/soccer-marl-test/{suffix}"]
    start = time.perf_counter()
    code = cli.main(argv)
    assert time.perf_counter() - start < QUICK_S
    err = capsys.readouterr().err
    assert code == 2 and option in err and "/proc" in err, err
