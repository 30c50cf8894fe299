"""The soccer-marl command line: the top-level parser with every command, the bench commands
and :func:`main`. What the commands share (argument types, the parser class) is in
:mod:`soccer_marl.arguments`.

A user error (a bad option value, a missing or unfit policy file, an output path that cannot be
written, a broken configuration) ends the command with one line on stderr, ``soccer-marl: error:
...``, and exit status 2, before any work is done: numbers and paths are checked by the
parser's ``type=`` functions (:mod:`soccer_marl.arguments`), and :func:`main` turns the
project's user-facing errors into that line. ``--debug`` (or ``SOCCER_MARL_DEBUG=1``) shows
the traceback instead.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import BrokenExecutor

from soccer_marl.arguments import (
    Parser,
    positive_float,
    positive_int,
)
from soccer_marl.console import counted
from soccer_marl.workers import WorkerError

#: Environment variable that makes :func:`main` show tracebacks (as ``--debug`` does).
DEBUG_ENV = "SOCCER_MARL_DEBUG"
#: The errors :func:`main` reports as one line (ConfigError and the policy loaders' errors are
#: ValueErrors, a missing file an OSError).
USER_ERRORS = (ValueError, OSError, WorkerError, BrokenExecutor)

DESCRIPTION = ("RoboCup 3D Nao soccer on MuJoCo: train racing and dribble policies (PPO, TRPO, "
               "DDPG, SAC), evaluate them (the paper's protocols, a suite of opponents), "
               "dribble tournaments with their episode database, a self-play league, videos, "
               "replays, benchmarks and walk tuning. The PettingZoo environments are "
               "soccer_marl.parallel_env(task='racing' | 'dribble'): docs/environment.md.")
EPILOG = (f"Every command's options: soccer-marl COMMAND --help. A user error exits with "
          f"status 2 and one line on stderr; --debug (or {DEBUG_ENV}=1) shows the traceback.")


def _version() -> str:
    from soccer_marl import __version__

    return __version__


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = Parser(prog="soccer-marl", description=DESCRIPTION, epilog=EPILOG)
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}",
                        help="print the version and exit")
    parser.add_argument("--debug", action="store_true",
                        help=f"show tracebacks of errors (also: {DEBUG_ENV}=1)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_bench(sub)
    for register in _registrars():
        register(sub)
    return parser


def _registrars() -> list[Callable[[argparse._SubParsersAction], None]]:
    """Subcommand registrars of the other modules (walking, environments, ...)."""
    from league import cli as league_cli
    from soccer_marl import demo, evaluation, video
    from soccer_marl.training import cli as training_cli
    from soccer_marl.walking import cli as walk_cli

    def evaluations(sub: argparse._SubParsersAction) -> None:
        from league import suite  # the suite plays tournaments: the league's layer

        suite.add_parser(evaluation.register(sub))

    def walking(sub: argparse._SubParsersAction) -> None:
        from soccer_marl import kick_tuning  # kicks in the game environment: above walking

        kick_tuning.add_parser(walk_cli.register(sub))

    return [demo.register, walking, video.register, league_cli.register, evaluations,
            training_cli.register]


# -- bench --------------------------------------------------------------------------------------
def _bench_physics(args: argparse.Namespace) -> int:
    from soccer_marl.bench import common, physics

    result = physics.run(cycles=args.cycles, repeats=args.repeats)
    print(f"bare physics, {result['scene']}:")
    print(f"  timestep {result['timestep_s'] * 1000:.1f} ms, {result['substeps_per_cycle']} steps "
          f"per 20 ms cycle")
    print(f"  {result['us_per_physics_step']:.1f} us per physics step")
    print(f"  {result['us_per_cycle']:.1f} us per cycle "
          f"({result['cycles_per_second']:.0f} cycles/s)")
    return common.record(result, args)


def _bench_walk(args: argparse.Namespace) -> int:
    from soccer_marl import console
    from soccer_marl.bench import common, walk
    from soccer_marl.walking.params import load_walk_params

    params = load_walk_params(args.params)
    config = walk.WalkBenchConfig(seeds=args.seeds, workers=args.workers,
                                  random_minutes=args.random_minutes)
    print(f"walking benchmark: {args.params}, {counted(args.seeds, 'seed')}, perception noise on")
    with console.progress_bar(walk.trial_count(config), "walking trials", "trial",
                             not args.no_progress) as bar:
        result = walk.run(params, config, log=bar.write, progress=bar.update)
    print("achieved against requested velocity (second half of a 6 s walk):")
    print(walk.format_grid(result["grid"]))
    print(f"highest forward request covering 18 m in >= 90% of seeds: "
          f"{result['max_forward_request_9_of_10']} m/s, achieved "
          f"{result['max_forward_achieved_speed'] or 0:.3f} m/s")
    print(f"lateral drift after 18 m at 0.5 m/s (open loop): "
          f"{result['lateral_drift_0.5_mean_m'] or float('nan'):.3f} m")
    print(f"walking engine: {result['engine_us_per_cycle']:.1f} us per 20 ms cycle per robot")
    result["params"] = args.params
    return common.record(result, args)


def _add_bench(sub: argparse._SubParsersAction) -> None:
    from soccer_marl.bench import common

    bench = sub.add_parser("bench", help="benchmarks that print their figures and write them "
                                         "to JSON (--json)")
    bsub = bench.add_subparsers(dest="bench", required=True, metavar="BENCHMARK")
    p = bsub.add_parser("physics", help="bare MuJoCo stepping of two Naos and the ball")
    p.add_argument("--cycles", type=positive_int, default=3000, help="20 ms cycles timed")
    p.add_argument("--repeats", type=positive_int, default=3,
                   help="timed repeats (the best counts)")
    common.record_options(p, progress=False)
    p.set_defaults(func=_bench_physics)
    w = bsub.add_parser("walk", help="the walking engine's acceptance figures")
    w.add_argument("--params", default="walk/default.yaml",
                   help="walk parameters (YAML, a path or relative to configs/)")
    w.add_argument("--seeds", type=positive_int, default=10,
                   help="perception-noise seeds per item")
    w.add_argument("--workers", type=positive_int, default=2, help="processes")
    w.add_argument("--random-minutes", type=positive_float, default=5.0,
                   help="simulated minutes of random requests per seed")
    common.record_options(w)
    w.set_defaults(func=_bench_walk)
    from soccer_marl.bench import env as env_bench
    from soccer_marl.bench import kick as kick_bench

    env_bench.add_parser(bsub)
    kick_bench.add_parser(bsub)


# -- entry point --------------------------------------------------------------------------------
@contextlib.contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM (``kill``, ``timeout``) ends a command as Ctrl-C does, so that it cleans up (a
    tournament marks its run interrupted, worker processes are stopped, a server frees its
    port); SIGINT interrupts even where the parent ignored it (a shell's background job), so
    that the servers stop on it as their help says."""
    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt("terminated (SIGTERM)")

    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
        previous_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, previous_int)


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``soccer-marl``: the command's exit status (2 for a user error)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version or a usage error, already printed
        return exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 2
    args.argv = argv  # the command as given, for the benchmarks' records
    debug = args.debug or bool(os.environ.get(DEBUG_ENV))
    try:
        with _terminate_as_interrupt():
            return int(args.func(args) or 0)
    except KeyboardInterrupt:
        if debug:
            raise
        print("soccer-marl: interrupted", file=sys.stderr)
        return 130
    except USER_ERRORS as exc:
        if debug:
            raise
        print(f"soccer-marl: error: {_one_line(exc)}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
