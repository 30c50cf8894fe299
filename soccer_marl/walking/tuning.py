"""CMA-ES tuning of the walk parameters in simulation, as the paper's team and UT Austin Villa did.

The objective is measured with perception noise on, over several scenarios, so that the optimum
is robust rather than lucky: walking fast at the full forward request, tracking a moderate
request, surviving random requests over the whole command box, and walking sideways and turning.
Every candidate of a generation is scored on the same seeds; the seeds change each generation.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import soccer_marl.cmaes as cmaes
from soccer_marl.walking.params import WalkParams
from soccer_marl.walking.trials import constant, random_requests, run_trial

#: Tuned parameters and their search bounds.
BOUNDS: dict[str, tuple[float, float]] = {
    "step_period": (0.10, 0.30),
    "double_support_ratio": (0.1, 0.5),
    "walk_height": (0.28, 0.36),
    "com_height": (0.18, 1.0),
    "com_offset_x": (-0.03, 0.03),
    "foot_separation": (0.04, 0.075),
    "step_height": (0.01, 0.06),
    "swing_ramp": (0.02, 0.5),
    "torso_pitch": (-0.1, 0.3),
    "zmp_x_start": (-0.05, 0.08),
    "zmp_x_end": (-0.03, 0.10),
    "zmp_y": (-0.02, 0.02),
    "max_forward": (0.4, 0.9),
    "max_backward": (0.1, 0.6),
    "max_sideways": (0.22, 0.4),
    "max_turn": (1.6, 5.236),
    "accel_forward": (0.3, 2.0),
    "decel_forward": (0.3, 2.0),
    "accel_sideways": (0.3, 2.0),
    "accel_turn": (1.0, 20.0),
    "ankle_pitch_gain": (-1.0, 1.0),
    "ankle_roll_gain": (-1.0, 1.0),
    "hip_roll_gain": (-1.0, 1.0),
    "gyro_pitch_gain": (-0.2, 0.2),
    "gyro_roll_gain": (-0.2, 0.2),
    "swing_hip_roll": (-0.1, 0.1),
    "tilt_slowdown": (0.1, 1.0),
    "velocity_blend": (0.0, 1.0),
    "step_pitch_gain": (-0.3, 0.3),
    "step_pitch_rate_gain": (-0.05, 0.05),
    "step_roll_gain": (-0.3, 0.3),
    "step_roll_rate_gain": (-0.05, 0.05),
}

@dataclass(frozen=True)
class TuneConfig:
    """Budget and shape of a tuning run."""

    generations: int = 60
    popsize: int = 16
    sigma: float = 0.15  # initial step, as a fraction of each parameter's range
    workers: int = 2
    seed: int = 0
    fast_request: float = 0.9
    tracked_request: float = 0.6
    final_seeds: int = 4


def to_unit(params: WalkParams) -> np.ndarray:
    """The tuned parameters of ``params`` scaled to [0, 1]."""
    return cmaes.to_unit(params, BOUNDS)


def from_unit(x: np.ndarray, base: WalkParams) -> WalkParams:
    """``base`` with the tuned parameters read from the unit vector ``x`` (clipped)."""
    return cmaes.from_unit(x, base, BOUNDS)


def score(params: WalkParams, seed: int, config: TuneConfig = TuneConfig()) -> dict[str, float]:
    """The objective's terms for one candidate (higher is better) and their sum, "total".

    Distances are rewarded so that a candidate that falls later still scores better than one
    that falls at once, which gives the search a slope to climb from a poor start.
    """
    terms: dict[str, float] = {}
    fast = run_trial(params, constant((config.fast_request, 0.0, 0.0)), 8.0, seed)
    terms["fast"] = (fast.distance_x * (0.5 if fast.fell else 1.0) - 2.0 * fast.fell
                     - abs(fast.final_position[1]))
    tracked = run_trial(params, constant((config.tracked_request, 0.0, 0.0)), 8.0, seed + 1)
    terms["tracked"] = (0.3 * tracked.distance_x - 3.0 * tracked.fell
                        - 2.0 * abs(tracked.speed_x - config.tracked_request)
                        - abs(tracked.final_position[1]))
    rand = run_trial(params, random_requests(seed + 2), 40.0, seed + 2, get_up=True)
    terms["random"] = -3.0 * rand.falls
    side = run_trial(params, constant((0.0, 0.2, 0.0)), 4.0, seed + 3, average_after=1.0)
    terms["sideways"] = -abs(side.mean_velocity[1] - 0.2) - 2.0 * side.fell
    turn = run_trial(params, constant((0.0, 0.0, 1.5)), 4.0, seed + 4, average_after=1.0)
    terms["turn"] = -0.3 * abs(turn.mean_velocity[2] - 1.5) - 2.0 * turn.fell
    terms["total"] = sum(terms.values())
    return terms


def _evaluate(args: tuple[np.ndarray, WalkParams, int, TuneConfig]) -> float:
    x, base, seed, config = args
    try:
        return score(from_unit(x, base), seed, config)["total"]
    except ValueError:  # an invalid combination of parameters
        return -100.0


def tune(base: WalkParams, out: str | Path, config: TuneConfig = TuneConfig(),
         progress: Callable[[int, float, float], None] | None = None,
         final_progress: Callable[[int, int], None] | None = None) -> tuple[WalkParams, float]:
    """Run CMA-ES from ``base`` (:func:`soccer_marl.cmaes.tune`): the distribution's mean
    written to ``out`` after every generation; at the end the mean and the best candidates,
    scored again on ``config.final_seeds`` fresh seeds, the best of them. Returns it and its
    re-evaluated score."""
    return cmaes.tune(base, out, BOUNDS, _evaluate, config, what="walk",
                      generations=config.generations, popsize=config.popsize,
                      sigma=config.sigma, workers=config.workers, seed=config.seed,
                      final_seeds=config.final_seeds, progress=progress,
                      final_progress=final_progress)


def describe(params: WalkParams) -> dict[str, Any]:
    """The tuned parameters of ``params`` as a plain dict."""
    return {k: getattr(params, k) for k in BOUNDS}
