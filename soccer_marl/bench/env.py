"""Environment throughput: policy steps per second of racing and dribble.

Measured in one process and in one process per core (multiprocessing, "spawn"), against the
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
from dataclasses import asdict, dataclass
from typing import Any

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


def run(config: EnvBenchConfig | None = None) -> dict[str, Any]:
    """All figures: the bound, each task in one process and in one process per core."""
    import multiprocessing

    from soccer_marl.bench import physics

    config = config or EnvBenchConfig()
    workers = config.workers or os.cpu_count() or 1
    bound = physics.run(cycles=config.physics_cycles, repeats=config.physics_repeats)
    result: dict[str, Any] = {"config": asdict(config), "workers": workers, "bound": bound,
                              "tasks": {}}
    # Like the bound, the best of ``physics_repeats`` runs counts, in one process and in one
    # process per core (the least disturbed by the rest of the machine).
    singles = {task: max((measure(task, config.steps, config.warmup, config.seed)
                          for _ in range(config.physics_repeats)),
                         key=lambda r: r["steps_per_second"]) for task in TASKS}
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        jobs = {task: [(task, config.steps, config.warmup, config.seed + k)
                       for k in range(workers)] for task in TASKS}
        parallel = {task: max((pool.map(_worker, jobs[task], chunksize=1)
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

    config = EnvBenchConfig(steps=args.steps, workers=args.workers,
                            physics_cycles=args.physics_cycles, physics_repeats=args.repeats,
                            seed=args.seed)
    result = run(config)
    result["machine"] = common.machine_info()
    result["command"] = " ".join(["soccer-marl", *args.argv])
    print(format_result(result))
    if args.json:
        common.write_json_atomic(args.json, result)
        print(f"wrote {args.json}")
    return 0


def add_parser(bsub: argparse._SubParsersAction) -> None:
    """Add ``bench env`` to the ``bench`` command group."""
    p = bsub.add_parser("env", help="policy steps per second of the racing and dribble "
                                    "environments against the bare-physics bound")
    p.add_argument("--steps", type=int, default=EnvBenchConfig.steps,
                   help="policy steps timed per task and process")
    p.add_argument("--workers", type=int, default=0, help="processes (0: one per core)")
    p.add_argument("--physics-cycles", type=int, default=EnvBenchConfig.physics_cycles)
    p.add_argument("--repeats", type=int, default=EnvBenchConfig.physics_repeats,
                   help="repeats of the bare-physics bound (the best counts)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", help="write the results to this file")
    p.set_defaults(func=_command)
