"""``soccer-marl walk ...`` subcommands: tune the walk and the kick with CMA-ES."""

from __future__ import annotations

import argparse
from typing import Any


def _tune(args: argparse.Namespace) -> int:
    from soccer_marl.walking.params import load_walk_params
    from soccer_marl.walking.tuning import TuneConfig, tune

    base = load_walk_params(args.start)
    config = TuneConfig(generations=args.generations, popsize=args.popsize,
                        workers=args.workers, seed=args.seed, sigma=args.sigma)
    return run_tuning(args, "walk", lambda *hooks: tune(base, args.out, config, *hooks))


def run_tuning(args: argparse.Namespace, what: str, run: Any) -> int:
    """Run a tuning (``run(progress, final_progress)``) with its progress bars."""
    from soccer_marl.console import progress_bar

    bars = [progress_bar(args.generations, f"CMA-ES {what} tuning", "gen",
                         not args.no_progress)]

    def progress(gen: int, median: float, best: float) -> None:
        bars[0].set_postfix(median=f"{median:.2f}", best=f"{best:.2f}")
        bars[0].update(1)

    def final_progress(done: int, total: int) -> None:
        if done == 1:  # the generations are over: one bar for the final evaluation's trials
            bars[0].close()
            bars[0] = progress_bar(total, "final evaluation on fresh seeds", "trial",
                                   not args.no_progress)
        bars[0].update(1)

    try:
        _, score = run(progress, final_progress)
    finally:
        bars[0].close()
    print(f"best parameters (score {score:.3f} on fresh seeds) written to {args.out}")
    return 0


def register(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """Add the ``walk`` command group to the top-level parser; its subcommands' group (the
    kick's tuning joins it: ``soccer_marl.kick_tuning``)."""
    walk = sub.add_parser("walk", help="the walking engine: tuning the walk and the kick")
    wsub = walk.add_subparsers(dest="walk", required=True, metavar="WALK_COMMAND")
    t = wsub.add_parser("tune", help="optimise the walk parameters with CMA-ES")
    add_tuning_options(t, "walk", generations=60, popsize=16, sigma=0.15)
    t.set_defaults(func=_tune)
    return wsub


def add_tuning_options(t: argparse.ArgumentParser, what: str, generations: int, popsize: int,
                       sigma: float) -> None:
    """A CMA-ES tuning command's options (``configs/<what>/`` for its files)."""
    from soccer_marl.arguments import non_negative_int, output_file, positive_float, positive_int

    t.add_argument("--start", default=f"{what}/default.yaml",
                   help=f"YAML to start from, a path or relative to configs/ (default: the "
                        f"shipped {what})")
    t.add_argument("--out", type=output_file(".yaml", ".yml"),
                   default=f"configs/{what}/tuned.yaml",
                   help="the file the result goes to (rewritten after every generation)")
    t.add_argument("--generations", type=positive_int, default=generations,
                   help="CMA-ES generations")
    t.add_argument("--popsize", type=_popsize, default=popsize,
                   help="candidates per generation (at least 2)")
    t.add_argument("--workers", type=positive_int, default=2, help="processes")
    t.add_argument("--sigma", type=positive_float, default=sigma,
                   help="initial step, as a fraction of each parameter's range")
    t.add_argument("--seed", type=non_negative_int, default=0, help="tuning seed")
    t.add_argument("--no-progress", action="store_true", help="no progress bar")


def _popsize(text: str) -> int:
    from soccer_marl.arguments import positive_int

    value = positive_int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"must be at least 2, got {value}")
    return value
