"""Walking benchmark: the acceptance figures of the walking engine, perception noise on.

Every trial starts standing at the origin facing +x and runs honest physics; seeds differ only in
the perception noise. Trials run in parallel processes.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from soccer_marl.walking.params import WalkParams
from soccer_marl.walking.trials import TrialResult, constant, random_requests, run_trial
from soccer_marl.workers import WorkerPool

TRACK_LENGTH = 18.0


@dataclass(frozen=True)
class WalkBenchConfig:
    """Sizes of the benchmark."""

    seeds: int = 10
    forward_requests: tuple[float, ...] = (0.5, 0.6, 0.7, 0.8, 0.9)
    hold_seconds: float = 20.0
    random_minutes: float = 5.0
    grid_seconds: float = 6.0
    workers: int = 2


def _track(args: tuple[WalkParams, float, int]) -> TrialResult:
    params, request, seed = args
    limit = TRACK_LENGTH / max(request, 0.05) * 2.0 + 10.0
    return run_trial(params, constant((request, 0.0, 0.0)), limit, seed, stop_at_x=TRACK_LENGTH)


def _hold(args: tuple[WalkParams, tuple[float, float, float], float, int]) -> TrialResult:
    params, request, seconds, seed = args
    return run_trial(params, constant(request), seconds, seed, average_after=2.0)


def _random(args: tuple[WalkParams, float, int]) -> TrialResult:
    params, seconds, seed = args
    return run_trial(params, random_requests(seed), seconds, seed, get_up=True)


def _grid(args: tuple[WalkParams, tuple[float, float, float], float, int]) -> TrialResult:
    params, request, seconds, seed = args
    return run_trial(params, constant(request), seconds, seed, average_after=seconds / 2)


def _map(pool: WorkerPool | None, fn: Callable[[Any], TrialResult], jobs: Sequence[Any],
         progress: Callable[[], Any] | None) -> list[TrialResult]:
    results = []
    for result in (pool.map(fn, jobs) if pool is not None else map(fn, jobs)):
        results.append(result)
        if progress is not None:
            progress()
    return results


def _finished(r: TrialResult) -> bool:
    return not r.fell and r.distance_x >= TRACK_LENGTH


def grid_requests() -> list[tuple[float, float, float]]:
    """The requests of the achieved-versus-requested table."""
    reqs = [(vx, 0.0, 0.0) for vx in (-0.4, -0.2, 0.2, 0.4, 0.6, 0.8, 0.9)]
    reqs += [(0.0, vy, 0.0) for vy in (-0.4, -0.2, 0.2, 0.4)]
    reqs += [(0.0, 0.0, vt) for vt in (-3.0, -1.5, 1.5, 3.0)]
    reqs += [(0.5, 0.0, 0.5), (0.5, 0.2, 0.0), (0.3, -0.2, -1.0)]
    return reqs


def trial_count(config: WalkBenchConfig) -> int:
    """How many trials :func:`run` runs (for a progress bar)."""
    return config.seeds * (len(config.forward_requests) + 3) + len(grid_requests())


def run(params: WalkParams, config: WalkBenchConfig = WalkBenchConfig(),
        log: Callable[[str], None] = print,
        progress: Callable[[], Any] | None = None) -> dict[str, Any]:
    """All walking figures, as a JSON-ready dict; ``progress()`` after every trial."""
    seeds = range(config.seeds)
    out: dict[str, Any] = {"seeds": config.seeds, "noise": True}
    pool = WorkerPool(config.workers) if config.workers > 1 else None
    try:
        forward: dict[str, Any] = {}
        for req in config.forward_requests:
            results = _map(pool, _track, [(params, req, s) for s in seeds], progress)
            ok = [r for r in results if _finished(r)]
            forward[f"{req:.2f}"] = {
                "request": req, "finished": len(ok), "falls": sum(r.fell for r in results),
                "achieved_speed": statistics.fmean(r.speed_x for r in ok) if ok else None,
                "lateral_drift_mean": statistics.fmean(abs(r.final_position[1]) for r in ok)
                if ok else None,
                "lateral_drift_signed": [round(r.final_position[1], 3) for r in ok],
                "final_yaw_mean_deg": statistics.fmean(math.degrees(r.final_yaw) for r in ok)
                if ok else None,
                "engine_us_per_cycle": statistics.fmean(r.engine_seconds_per_cycle
                                                        for r in results) * 1e6,
            }
            log(f"forward {req:.2f} m/s: {len(ok)}/{config.seeds} covered 18 m, "
                f"achieved {forward[f'{req:.2f}']['achieved_speed'] or 0:.3f} m/s")
        out["forward_18m"] = forward
        qualifying = [v for v in forward.values() if v["finished"] >= math.ceil(
            0.9 * config.seeds)]
        best = max(qualifying, key=lambda v: v["request"], default=None)
        out["max_forward_request_9_of_10"] = best["request"] if best else None
        out["max_forward_achieved_speed"] = best["achieved_speed"] if best else None
        half = forward.get("0.50")
        out["forward_0.5_finished"] = half["finished"] if half else None
        out["lateral_drift_0.5_mean_m"] = half["lateral_drift_mean"] if half else None

        holds = {}
        for name, req in (("sideways_0.2", (0.0, 0.2, 0.0)), ("turn_1.5", (0.0, 0.0, 1.5))):
            results = _map(pool, _hold, [(params, req, config.hold_seconds, s) for s in seeds],
                           progress)
            holds[name] = {"request": req, "seconds": config.hold_seconds,
                           "no_fall": sum(not r.fell for r in results),
                           "achieved": [statistics.fmean(r.mean_velocity[i] for r in results)
                                        for i in range(3)]}
            vx, vy, vt = holds[name]["achieved"]
            log(f"{name} for {config.hold_seconds:.0f} s: {holds[name]['no_fall']}/"
                f"{config.seeds} without a fall, achieved ({vx:+.3f}, {vy:+.3f}, {vt:+.3f})")
        out["holds"] = holds

        seconds = config.random_minutes * 60.0
        results = _map(pool, _random, [(params, seconds, s) for s in seeds], progress)
        falls = [r.falls for r in results]
        out["random_requests"] = {"minutes": config.random_minutes, "falls": falls,
                                  "falls_per_5_min": statistics.fmean(falls) * 5.0 /
                                  config.random_minutes}
        log(f"random requests: {out['random_requests']['falls_per_5_min']:.2f} falls per 5 min")

        grid = grid_requests()
        results = _map(pool, _grid, [(params, r, config.grid_seconds, 0) for r in grid],
                       progress)
        out["grid"] = [{"request": list(r), "achieved": list(res.mean_velocity),
                        "fell": res.fell} for r, res in zip(grid, results, strict=True)]
        out["engine_us_per_cycle"] = statistics.fmean(
            v["engine_us_per_cycle"] for v in forward.values())
    except BaseException:
        if pool is not None:
            pool.close(terminate=True)
        raise
    if pool is not None:
        pool.close()
    return out


def format_grid(grid: list[dict[str, Any]]) -> str:
    """The achieved-versus-requested table as text."""
    lines = ["  requested (vx, vy, vth)      achieved (vx, vy, vth)     fell"]
    for row in grid:
        r, a = row["request"], row["achieved"]
        lines.append(f"  ({r[0]:+.2f}, {r[1]:+.2f}, {r[2]:+.2f})   "
                     f"({a[0]:+.3f}, {a[1]:+.3f}, {a[2]:+.3f})   {'yes' if row['fell'] else 'no'}")
    return "\n".join(lines)
