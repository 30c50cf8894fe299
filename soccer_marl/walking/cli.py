"""``soccer-marl walk ...`` subcommands: tune the walk with CMA-ES."""

from __future__ import annotations

import argparse

from soccer_marl.config import ConfigError


def _tune(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from soccer_marl.walking.params import load_walk_params
    from soccer_marl.walking.tuning import TuneConfig, tune

    if args.generations < 1 or args.popsize < 2 or args.workers < 1:
        raise ConfigError("--generations >= 1, --popsize >= 2 and --workers >= 1 are required")
    base = load_walk_params(args.start)
    config = TuneConfig(generations=args.generations, popsize=args.popsize,
                        workers=args.workers, seed=args.seed, sigma=args.sigma)
    bar = tqdm(total=args.generations, desc="CMA-ES walk tuning", unit="gen")

    def progress(gen: int, median: float, best: float) -> None:
        bar.set_postfix(median=f"{median:.2f}", best=f"{best:.2f}")
        bar.update(1)

    params, score = tune(base, args.out, config, progress)
    bar.close()
    print(f"best parameters (score {score:.3f} on fresh seeds) written to {args.out}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``walk`` command group to the top-level parser."""
    walk = sub.add_parser("walk", help="the walking engine: tuning")
    wsub = walk.add_subparsers(dest="walk", required=True)
    t = wsub.add_parser("tune", help="optimise the walk parameters with CMA-ES")
    t.add_argument("--start", default="walk/default.yaml",
                   help="YAML to start from (default: the shipped walk)")
    t.add_argument("--out", default="configs/walk/tuned.yaml", help="where to write the result")
    t.add_argument("--generations", type=int, default=60)
    t.add_argument("--popsize", type=int, default=16)
    t.add_argument("--workers", type=int, default=2)
    t.add_argument("--sigma", type=float, default=0.15)
    t.add_argument("--seed", type=int, default=0)
    t.set_defaults(func=_tune)
