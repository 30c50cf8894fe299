"""CMA-ES tuning of the walk parameters in simulation, as the paper's team and UT Austin Villa did.

The objective is measured with perception noise on, over several scenarios, so that the optimum
is robust rather than lucky: walking fast at the full forward request, tracking a moderate
request, surviving random requests over the whole command box, and walking sideways and turning.
Every candidate of a generation is scored on the same seeds; the seeds change each generation.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from soccer_marl.files import write_text_atomic
from soccer_marl.walking.params import WalkParams
from soccer_marl.walking.trials import constant, random_requests, run_trial
from soccer_marl.workers import WorkerPool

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
    return np.array([(getattr(params, k) - lo) / (hi - lo) for k, (lo, hi) in BOUNDS.items()])


def from_unit(x: np.ndarray, base: WalkParams) -> WalkParams:
    """``base`` with the tuned parameters read from the unit vector ``x`` (clipped)."""
    values = {k: lo + float(np.clip(v, 0.0, 1.0)) * (hi - lo)
              for v, (k, (lo, hi)) in zip(x, BOUNDS.items(), strict=True)}
    return dataclasses.replace(base, **values)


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


def write_params_atomic(path: str | Path, params: WalkParams, header: str = "") -> None:
    """Write ``params`` as YAML (``header`` as comments above) atomically."""
    data = {k: float(v) for k, v in dataclasses.asdict(params).items()}
    comments = "".join(f"# {line}\n" for line in header.splitlines()) if header else ""
    write_text_atomic(path, comments + yaml.safe_dump(data, sort_keys=False))


def tune(base: WalkParams, out: str | Path, config: TuneConfig = TuneConfig(),
         progress: Callable[[int, float, float], None] | None = None,
         final_progress: Callable[[int, int], None] | None = None) -> tuple[WalkParams, float]:
    """Run CMA-ES from ``base``.

    After every generation the mean of the search distribution (more robust than the luckiest
    candidate of one generation) is written to ``out``. At the end the mean and the best
    candidates of the last generations are scored again on ``config.final_seeds`` fresh seeds,
    and the best of them is written to ``out``. Returns it and its re-evaluated score.
    ``progress(generation, median, best)`` is called after every generation and
    ``final_progress(done, total)`` after every job of the final evaluation.
    """
    import cma

    x0 = np.clip(to_unit(base), 0.0, 1.0)
    es = cma.CMAEvolutionStrategy(x0, config.sigma, {
        "bounds": [0.0, 1.0], "popsize": config.popsize, "seed": config.seed + 1,
        "verbose": -9})
    rng = np.random.default_rng(config.seed)
    finalists: list[tuple[float, np.ndarray]] = []
    with WorkerPool(config.workers) as pool:
        for gen in range(config.generations):
            xs = es.ask()
            seed = int(rng.integers(1 << 30))
            scores = list(pool.map(_evaluate, [(x, base, seed, config) for x in xs]))
            es.tell(xs, [-s for s in scores])
            i = int(np.argmax(scores))
            finalists = sorted([*finalists, (scores[i], np.array(xs[i]))],
                               key=lambda f: -f[0])[:3]
            write_params_atomic(out, from_unit(np.asarray(es.mean), base),
                                f"CMA-ES tuned walk: distribution mean after generation "
                                f"{gen + 1}; generation median score "
                                f"{float(np.median(scores)):.3f}, best {max(scores):.3f}")
            if progress:
                progress(gen, float(np.median(scores)), float(max(scores)))
        candidates = [np.asarray(es.mean)] + [x for _, x in finalists]
        seeds = [int(rng.integers(1 << 30)) for _ in range(config.final_seeds)]
        jobs = [(x, base, s, config) for x in candidates for s in seeds]
        flat = []
        for result in pool.map(_evaluate, jobs):
            flat.append(result)
            if final_progress:
                final_progress(len(flat), len(jobs))
    totals = [float(np.mean(flat[k * len(seeds):(k + 1) * len(seeds)]))
              for k in range(len(candidates))]
    k = int(np.argmax(totals))
    best = from_unit(candidates[k], base)
    label = "distribution mean" if k == 0 else f"generation-best candidate {k}"
    write_params_atomic(out, best, f"CMA-ES tuned walk ({config.generations} generations of "
                        f"{config.popsize}): {label}, mean score {totals[k]:.3f} over "
                        f"{len(seeds)} fresh seeds")
    return best, totals[k]


def describe(params: WalkParams) -> dict[str, Any]:
    """The tuned parameters of ``params`` as a plain dict."""
    return {k: getattr(params, k) for k in BOUNDS}
