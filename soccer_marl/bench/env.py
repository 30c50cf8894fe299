"""Environment throughput: policy steps per second of racing and dribble.

Measured in one process and in one process per core (spawned worker processes), against the
bare-physics bound (``soccer_marl.bench.physics``: two moving Naos and the ball, MuJoCo stepping
only) measured in the same run; the bound in policy steps is its cycles per second divided by
the action repeat. Both dribble robots walk: the learner and the internal opponent are each the
scripted dribbler; the racer walks straight at 0.5 m/s. Resets (with their 30 settle cycles) are
included in the timing, as a trainer pays for them.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

from soccer_marl.workers import WorkerPool

TASKS = ("racing", "dribble")
#: The issue's aims: dribble at >= 60 % of the bound in one process, >= 500 steps/s per core.
AIM_RATIO = 0.6
AIM_PER_CORE = 500.0


@dataclass(frozen=True)
class EnvBenchConfig:
    """How long to measure, and with how many processes."""

    steps: int = 2000  # policy steps timed per task and process
    warmup: int = 20  # untimed steps first
    workers: int = 0  # processes for the per-core figure (0: one per core)
    physics_cycles: int = 3000
    physics_repeats: int = 3
    seed: int = 0


def measure(task: str, steps: int, warmup: int = 20, seed: int = 0) -> dict[str, Any]:
    """Time ``steps`` policy steps of ``task`` in this process."""
    from policies import GoStraight, ScriptedDribbler
    from soccer_marl.envs.parallel_env import SoccerEnv

    if task == "dribble":
        env = SoccerEnv("dribble", opponent="scripted")
        policy: Any = ScriptedDribbler()
    else:
        env = SoccerEnv("racing")
        policy = GoStraight(0.5)
    (agent,) = env.possible_agents
    obs, _ = env.reset(seed=seed)
    resets = 0
    start = time.perf_counter()
    for n in range(warmup + steps):
        if n == warmup:
            start = time.perf_counter()
        if not env.agents:
            obs, _ = env.reset()
            policy.reset()
            resets += 1
        obs, *_ = env.step({agent: policy.act(obs[agent])})
    end = time.perf_counter()
    env.close()
    seconds = end - start
    return {"steps": steps, "seconds": seconds, "steps_per_second": steps / seconds,
            "resets": resets, "cycles_per_step": env.config.action_repeat}


def _worker(args: tuple[str, int, int, int]) -> dict[str, Any]:
    return measure(*args)


def measurement_count(config: EnvBenchConfig) -> int:
    """How many measurements :func:`run` makes (for a progress bar)."""
    return 1 + 2 * len(TASKS) * config.physics_repeats


def run(config: EnvBenchConfig | None = None,
        progress: Callable[[], Any] | None = None) -> dict[str, Any]:
    """All figures: the bound, each task in one process and in one process per core;
    ``progress()`` after every measurement (outside the timed parts)."""
    from soccer_marl.bench import physics

    config = config or EnvBenchConfig()
    done = progress or (lambda: None)
    workers = config.workers or os.cpu_count() or 1
    bound = physics.run(cycles=config.physics_cycles, repeats=config.physics_repeats)
    done()
    result: dict[str, Any] = {"config": asdict(config), "workers": workers, "bound": bound,
                              "tasks": {}}

    def single(task: str) -> dict[str, Any]:
        measured = measure(task, config.steps, config.warmup, config.seed)
        done()
        return measured

    def parallel_runs(pool: WorkerPool, task: str) -> list[dict[str, Any]]:
        runs = list(pool.map(_worker, [(task, config.steps, config.warmup, config.seed + k)
                                       for k in range(workers)]))
        done()
        return runs

    # Like the bound, the best of ``physics_repeats`` runs counts, in one process and in one
    # process per core (the least disturbed by the rest of the machine).
    singles = {task: max((single(task) for _ in range(config.physics_repeats)),
                         key=lambda r: r["steps_per_second"]) for task in TASKS}
    with WorkerPool(workers) as pool:
        parallel = {task: max((parallel_runs(pool, task)
                               for _ in range(config.physics_repeats)),
                              key=lambda runs: sum(r["steps_per_second"] for r in runs))
                    for task in TASKS}
    for task in TASKS:
        single, runs = singles[task], parallel[task]
        total = sum(r["steps_per_second"] for r in runs)
        bound_steps = bound["cycles_per_second"] / single["cycles_per_step"]
        result["tasks"][task] = {
            "one_process": single,
            "per_process": runs,
            "all_processes_steps_per_second": total,
            "per_core_steps_per_second": total / workers,
            "bound_steps_per_second": bound_steps,
            "ratio_to_bound": single["steps_per_second"] / bound_steps,
        }
    dribble = result["tasks"]["dribble"]
    result["aims"] = {
        "dribble_ratio_to_bound": {"aim": AIM_RATIO, "value": dribble["ratio_to_bound"],
                                   "met": dribble["ratio_to_bound"] >= AIM_RATIO},
        "dribble_per_core": {"aim": AIM_PER_CORE, "value": dribble["per_core_steps_per_second"],
                             "met": dribble["per_core_steps_per_second"] >= AIM_PER_CORE},
    }
    return result


def format_result(result: dict[str, Any]) -> str:
    """The figures as text."""
    b = result["bound"]
    lines = [f"bare-physics bound: {b['cycles_per_second']:.0f} cycles/s "
             f"({b['us_per_cycle']:.0f} us per cycle, two Naos and the ball)"]
    for task, r in result["tasks"].items():
        lines.append(
            f"{task:8s} one process {r['one_process']['steps_per_second']:7.0f} steps/s "
            f"({r['ratio_to_bound']:.0%} of the bound {r['bound_steps_per_second']:.0f}); "
            f"{result['workers']} processes {r['all_processes_steps_per_second']:7.0f} steps/s, "
            f"{r['per_core_steps_per_second']:.0f} per core")
    for name, aim in result["aims"].items():
        lines.append(f"aim {name}: {aim['value']:.3g} against {aim['aim']:g}: "
                     f"{'met' if aim['met'] else 'NOT met'}")
    return "\n".join(lines)


def _command(args: argparse.Namespace) -> int:
    from soccer_marl.bench import common
    from soccer_marl.cli import command_line

    config = EnvBenchConfig(steps=args.steps, workers=args.workers,
                            physics_cycles=args.physics_cycles, physics_repeats=args.repeats,
                            seed=args.seed)
    with common.progress_bar(measurement_count(config), "environment benchmark", "run",
                             not args.no_progress) as bar:
        result = run(config, bar.update)
    result["machine"] = common.machine_info()
    result["command"] = command_line(args)
    print(format_result(result))
    if args.json:
        common.write_json_atomic(args.json, result)
        print(f"wrote {args.json}")
    return 0


def add_parser(bsub: argparse._SubParsersAction) -> None:
    """Add ``bench env`` to the ``bench`` command group."""
    from soccer_marl.cli import non_negative_int, output_file, positive_int

    p = bsub.add_parser("env", help="policy steps per second of the racing and dribble "
                                    "environments against the bare-physics bound")
    p.add_argument("--steps", type=positive_int, default=EnvBenchConfig.steps,
                   help="policy steps timed per task and process")
    p.add_argument("--workers", type=non_negative_int, default=0,
                   help="processes (0: one per core)")
    p.add_argument("--physics-cycles", type=positive_int, default=EnvBenchConfig.physics_cycles,
                   help="20 ms cycles of the bare-physics bound")
    p.add_argument("--repeats", type=positive_int, default=EnvBenchConfig.physics_repeats,
                   help="repeats of every measurement (the best counts)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="reset seed")
    p.add_argument("--json", type=output_file(), help="write the results to this file")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_command)
