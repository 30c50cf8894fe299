"""The ``soccer-marl`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

from soccer_marl.config import ConfigError


def _bench_physics(args: argparse.Namespace) -> int:
    from soccer_marl.bench import common, physics

    result = physics.run(cycles=args.cycles, repeats=args.repeats)
    result["machine"] = common.machine_info()
    result["command"] = " ".join(["soccer-marl", *sys.argv[1:]])
    print(f"bare physics, {result['scene']}:")
    print(f"  timestep {result['timestep_s'] * 1000:.1f} ms, {result['substeps_per_cycle']} steps "
          f"per 20 ms cycle")
    print(f"  {result['us_per_physics_step']:.1f} us per physics step")
    print(f"  {result['us_per_cycle']:.1f} us per cycle ({result['cycles_per_second']:.0f} cycles/s)")
    if args.json:
        common.write_json_atomic(args.json, result)
        print(f"wrote {args.json}")
    return 0


def _add_bench(sub: argparse._SubParsersAction) -> None:
    bench = sub.add_parser("bench", help="benchmarks that write their results to JSON")
    bsub = bench.add_subparsers(dest="bench", required=True)
    p = bsub.add_parser("physics", help="bare MuJoCo stepping of two Naos and the ball")
    p.add_argument("--cycles", type=int, default=3000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--json", help="write the results to this file")
    p.set_defaults(func=_bench_physics)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = argparse.ArgumentParser(prog="soccer-marl", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    _add_bench(sub)
    for register in _EXTRA_COMMANDS:
        register(sub)
    return parser


#: Subcommand registrars of other modules (walking, environments, ...).
_EXTRA_COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = []


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``soccer-marl``."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ConfigError as exc:
        print(f"soccer-marl: configuration error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("soccer-marl: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
