"""The soccer-marl command line: its parser, the argument checks every command shares, and the
bench commands.

A user error (a bad option value, a missing or unfit policy file, an output path that cannot be
written, a broken configuration) ends the command with one line on stderr, ``soccer-marl: error:
...``, and exit status 2, before any work is done: numbers and paths are checked by the
parser's ``type=`` functions below, and :func:`main` turns the project's user-facing errors
into that line. ``--debug`` (or ``SOCCER_MARL_DEBUG=1``) shows the traceback instead.
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import math
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import BrokenExecutor
from pathlib import Path
from typing import NoReturn

from soccer_marl.bench.common import check_output_dir, check_output_file
from soccer_marl.text import counted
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


# -- argument checks (argparse ``type=`` functions) -------------------------------------------
def _number(text: str, kind: type, low: float, inclusive: bool) -> int | float:
    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected {'an integer' if kind is int else 'a number'}, got {text!r}") from None
    if kind is float and not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    if value < low or (value == low and not inclusive):
        bound = f"at least {low:g}" if inclusive else f"greater than {low:g}"
        raise argparse.ArgumentTypeError(f"must be {bound}, got {text}")
    return value


def positive_int(text: str) -> int:
    """An integer >= 1."""
    return int(_number(text, int, 1, True))


def non_negative_int(text: str) -> int:
    """An integer >= 0."""
    return int(_number(text, int, 0, True))


def positive_float(text: str) -> float:
    """A finite number > 0."""
    return float(_number(text, float, 0.0, False))


def _path_type(check: Callable[[str], Path], name: str) -> Callable[[str], Path]:
    def parse(text: str) -> Path:
        try:
            return check(text)
        except (ValueError, OSError) as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = name
    return parse


def output_file(*suffixes: str) -> Callable[[str], Path]:
    """A path where a file (ending in one of ``suffixes``, when given) can be written."""
    return _path_type(lambda text: check_output_file(text, suffixes), "output file")


#: A folder that exists or can be made, and written to.
output_dir = _path_type(check_output_dir, "output folder")


# -- the parser ---------------------------------------------------------------------------------
class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows every option's default, except the unset (None) and off (flags) ones."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if (action.default is None or action.default is False
                or action.default == argparse.SUPPRESS or "default" in text):
            return text
        return super()._get_help_string(action)


class _Subcommands(argparse._SubParsersAction):
    """Subcommands whose own ``--help`` starts with the line the command list shows."""

    def add_parser(self, name: str, **kwargs: object) -> argparse.ArgumentParser:
        kwargs.setdefault("description", kwargs.get("help"))
        return super().add_parser(name, **kwargs)


class Parser(argparse.ArgumentParser):
    """An argument parser that shows defaults and reports a usage error in one line."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self.register("action", "parsers", _Subcommands)

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    def parse_args(self, args: Sequence[str] | None = None,  # type: ignore[override]
                   namespace: argparse.Namespace | None = None) -> argparse.Namespace:
        """As argparse's, with a "did you mean" for a mistyped option, from the options of
        the (sub)command it was given to."""
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            chosen = self._chosen(parsed)
            hints = []
            for extra in extras:
                if extra.startswith("-"):
                    close = difflib.get_close_matches(extra.split("=", 1)[0],
                                                      list(chosen._option_string_actions), n=1)
                    hints += [f"did you mean {close[0]} for {extra}?"] if close else []
            chosen.error(" ".join(["unrecognized arguments:", *extras]) +
                         ("; " + "; ".join(hints) if hints else ""))
        return parsed

    def _chosen(self, parsed: argparse.Namespace) -> argparse.ArgumentParser:
        """The innermost (sub)command parser that ``parsed`` went through."""
        parser: argparse.ArgumentParser = self
        while True:
            subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
            name = getattr(parsed, subs[0].dest, None) if subs else None
            if name is None or name not in subs[0].choices:
                return parser
            parser = subs[0].choices[name]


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
    from soccer_marl import demo, evaluation, training, video
    from soccer_marl.walking import cli as walk_cli

    return [demo.register, walk_cli.register, video.register, league_cli.register,
            evaluation.register, training.register]


def command_line(args: argparse.Namespace) -> str:
    """The command as it was given, for the results' records."""
    return " ".join(["soccer-marl", *getattr(args, "argv", sys.argv[1:])])


# -- bench --------------------------------------------------------------------------------------
def _bench_physics(args: argparse.Namespace) -> int:
    from soccer_marl.bench import common, physics

    result = physics.run(cycles=args.cycles, repeats=args.repeats)
    result["machine"] = common.machine_info()
    result["command"] = command_line(args)
    print(f"bare physics, {result['scene']}:")
    print(f"  timestep {result['timestep_s'] * 1000:.1f} ms, {result['substeps_per_cycle']} steps "
          f"per 20 ms cycle")
    print(f"  {result['us_per_physics_step']:.1f} us per physics step")
    print(f"  {result['us_per_cycle']:.1f} us per cycle "
          f"({result['cycles_per_second']:.0f} cycles/s)")
    if args.json:
        common.write_json_atomic(args.json, result)
        print(f"wrote {args.json}")
    return 0


def _bench_walk(args: argparse.Namespace) -> int:
    from soccer_marl.bench import common, walk
    from soccer_marl.walking.params import load_walk_params

    params = load_walk_params(args.params)
    config = walk.WalkBenchConfig(seeds=args.seeds, workers=args.workers,
                                  random_minutes=args.random_minutes)
    print(f"walking benchmark: {args.params}, {counted(args.seeds, 'seed')}, perception noise on")
    with common.progress_bar(walk.trial_count(config), "walking trials", "trial",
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
    result["machine"] = common.machine_info()
    result["command"] = command_line(args)
    if args.json:
        common.write_json_atomic(args.json, result)
        print(f"wrote {args.json}")
    return 0


def _add_bench(sub: argparse._SubParsersAction) -> None:
    bench = sub.add_parser("bench", help="benchmarks that print their figures and write them "
                                         "to JSON (--json)")
    bsub = bench.add_subparsers(dest="bench", required=True, metavar="BENCHMARK")
    p = bsub.add_parser("physics", help="bare MuJoCo stepping of two Naos and the ball")
    p.add_argument("--cycles", type=positive_int, default=3000, help="20 ms cycles timed")
    p.add_argument("--repeats", type=positive_int, default=3,
                   help="timed repeats (the best counts)")
    p.add_argument("--json", type=output_file(), help="write the results to this JSON file")
    p.set_defaults(func=_bench_physics)
    w = bsub.add_parser("walk", help="the walking engine's acceptance figures")
    w.add_argument("--params", default="walk/default.yaml",
                   help="walk parameters (YAML, a path or relative to configs/)")
    w.add_argument("--seeds", type=positive_int, default=10,
                   help="perception-noise seeds per item")
    w.add_argument("--workers", type=positive_int, default=2, help="processes")
    w.add_argument("--random-minutes", type=positive_float, default=5.0,
                   help="simulated minutes of random requests per seed")
    w.add_argument("--json", type=output_file(), help="write the results to this JSON file")
    w.add_argument("--no-progress", action="store_true", help="no progress bar")
    w.set_defaults(func=_bench_walk)
    from soccer_marl.bench import env as env_bench

    env_bench.add_parser(bsub)


# -- entry point --------------------------------------------------------------------------------
@contextlib.contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM (``kill``, ``timeout``) ends a command as Ctrl-C does, so that it cleans up (a
    tournament marks its run interrupted, worker processes are stopped)."""
    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt("terminated (SIGTERM)")

    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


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
