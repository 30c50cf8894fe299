"""CMA-ES tuning of the kick (``soccer-marl walk tune-kick``), as the walk was tuned.

A candidate's score is the mean over ``kicks`` kicks of the kick benchmark's trials
(:func:`soccer_marl.bench.kick.trial`: from where the scripted approach leaves the ball,
perception noise on) of the distance the ball went (m), less ``direction_weight`` per degree of
direction error and ``fall_penalty`` for a fall: distance, direction and reliability, as the
issue's aims weigh them. Every candidate of a generation kicks on the same seeds
(:func:`soccer_marl.cmaes.search`).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import soccer_marl.cmaes as cmaes
from soccer_marl.walking.kick import KickParams, load_kick_params

__all__ = ["BOUNDS", "KickTuneConfig", "from_unit", "load_kick_params", "score", "to_unit",
           "tune"]

#: Tuned parameters and their search bounds (s, m).
BOUNDS: dict[str, tuple[float, float]] = {
    "shift_time": (0.2, 1.0),
    "shift": (0.0, 0.04),
    "lift_time": (0.1, 0.6),
    "lift_height": (0.03, 0.1),
    "retract": (0.0, 0.12),
    "swing_time": (0.04, 0.25),
    "reach": (0.05, 0.22),
    "kick_height": (0.01, 0.08),
    "return_time": (0.1, 0.5),
    "land_time": (0.1, 0.5),
    "unshift_time": (0.2, 1.0),
}


@dataclass(frozen=True)
class KickTuneConfig:
    """Budget and objective of a kick tuning run."""

    generations: int = 30
    popsize: int = 12
    kicks: int = 8  # kicks per candidate and generation
    sigma: float = 0.2
    workers: int = 2
    seed: int = 0
    final_seeds: int = 3  # fresh seeds (of ``kicks`` kicks each) for the final choice
    direction_weight: float = 0.05  # score per degree of direction error
    fall_penalty: float = 5.0


def to_unit(params: KickParams) -> np.ndarray:
    """The tuned parameters of ``params`` scaled to [0, 1]."""
    return cmaes.to_unit(params, BOUNDS)


def from_unit(x: np.ndarray, base: KickParams) -> KickParams:
    """``base`` with the tuned parameters read from the unit vector ``x`` (clipped)."""
    return cmaes.from_unit(x, base, BOUNDS)


def score(params: KickParams, seed: int, config: KickTuneConfig = KickTuneConfig()) -> float:
    """The objective (higher is better) over ``config.kicks`` kicks from seed ``seed`` on."""
    from soccer_marl.bench.kick import trial

    params.validate()
    total = 0.0
    for k in range(config.kicks):
        t = trial(seed + k, params=params)
        total += (t.get("distance_m", 0.0) - config.direction_weight
                  * t.get("direction_error_deg", 180.0) - config.fall_penalty * t["fell"])
    return total / config.kicks


def _evaluate(args: tuple[np.ndarray, KickParams, int, KickTuneConfig]) -> float:
    x, base, seed, config = args
    try:
        return score(from_unit(x, base), seed, config)
    except ValueError:  # an invalid combination (a kick height above the lift)
        return -100.0


def tune(base: KickParams, out: str | Path, config: KickTuneConfig = KickTuneConfig(),
         progress: Callable[[int, float, float], None] | None = None,
         final_progress: Callable[[int, int], None] | None = None) -> tuple[KickParams, float]:
    """Run CMA-ES from ``base`` (:func:`soccer_marl.cmaes.tune`): the distribution's mean
    written to ``out`` after every generation, the chosen kick (re-scored on fresh seeds) at
    the end; it and its score."""
    return cmaes.tune(base, out, BOUNDS, _evaluate, config, what="kick",
                      generations=config.generations, popsize=config.popsize,
                      sigma=config.sigma, workers=config.workers, seed=config.seed,
                      final_seeds=config.final_seeds, note=f", {config.kicks} kicks each",
                      progress=progress, final_progress=final_progress)


def _command(args: argparse.Namespace) -> int:
    from soccer_marl.walking.cli import run_tuning

    base = load_kick_params(args.start)
    config = KickTuneConfig(generations=args.generations, popsize=args.popsize,
                            kicks=args.kicks, workers=args.workers, seed=args.seed,
                            sigma=args.sigma)
    return run_tuning(args, "kick", lambda *hooks: tune(base, args.out, config, *hooks))


def add_parser(wsub: argparse._SubParsersAction) -> None:
    """Add ``walk tune-kick`` to the ``walk`` command group."""
    from soccer_marl.arguments import positive_int
    from soccer_marl.walking.cli import add_tuning_options

    t = wsub.add_parser("tune-kick", help="optimise the kick parameters with CMA-ES")
    add_tuning_options(t, "kick", generations=KickTuneConfig.generations,
                       popsize=KickTuneConfig.popsize, sigma=KickTuneConfig.sigma)
    t.add_argument("--kicks", type=positive_int, default=KickTuneConfig.kicks,
                   help="kicks per candidate and generation")
    t.set_defaults(func=_command)
