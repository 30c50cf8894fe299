"""The ``soccer-marl`` command line."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from soccer_marl.config import ConfigError


def _bench_physics(args: argparse.Namespace) -> int:
    from soccer_marl.bench import common, physics

    result = physics.run(cycles=args.cycles, repeats=args.repeats)
    result["machine"] = common.machine_info()
    result["command"] = " ".join(["soccer-marl", *args.argv])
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
    print(f"walking benchmark: {args.params}, {args.seeds} seeds, perception noise on")
    result = walk.run(params, config)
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
    result["command"] = " ".join(["soccer-marl", *sys.argv[1:]])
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
    w = bsub.add_parser("walk", help="the walking engine's acceptance figures")
    w.add_argument("--params", default="walk/default.yaml", help="walk parameters (YAML)")
    w.add_argument("--seeds", type=int, default=10)
    w.add_argument("--workers", type=int, default=2)
    w.add_argument("--random-minutes", type=float, default=5.0)
    w.add_argument("--json", help="write the results to this file")
    w.set_defaults(func=_bench_walk)
    from soccer_marl.bench import env as env_bench

    env_bench.add_parser(bsub)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand."""
    parser = argparse.ArgumentParser(prog="soccer-marl", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    _add_bench(sub)
    for register in _registrars():
        register(sub)
    return parser


def _registrars() -> list[Callable[[argparse._SubParsersAction], None]]:
    """Subcommand registrars of the other modules (walking, environments, ...)."""
    from league import cli as league_cli
    from soccer_marl import demo, evaluation, video
    from soccer_marl.walking import cli as walk_cli

    return [demo.register, walk_cli.register, video.register, league_cli.register,
            evaluation.register]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``soccer-marl``."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(argv)
    args.argv = argv  # the command as given, for the benchmarks' records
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
