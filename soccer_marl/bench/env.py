"""Environment throughput: cycles and policy steps per second of racing and dribble.

Measured in one process and in one process per core (spawned worker processes), against the
bare-physics bound of the same run: MuJoCo alone stepping each environment's own scene with the
same settings (``soccer_marl.bench.physics.task_bound``: the bench's workload recorded once and
replayed by ``mj_step`` with ``nstep``, no controller, no Python per physics step). Both dribble
robots walk: the learner and the internal opponent are each the scripted dribbler; the racer
walks straight at 0.5 m/s. Resets (with their 30 settle cycles) are included in the timing, as
a trainer pays for them. Beside them: SimSpark's rates (constants, with their source) and our
ratio to them. CPU times are reported too, for shared machines where wall clocks are noisy.

A shared machine's speed also drifts over seconds, so a bound measured before the environment
can be 30 % off by the time the environment runs. The paired figure (:func:`paired_ratio`)
brackets each timing of the environment between two replays of its bound and takes the median
of the rounds' ratios: the figure to compare across runs.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

from soccer_marl.bench.workload import workload
from soccer_marl.workers import WorkerPool

#: The tasks benchmarked, each against MuJoCo alone on its scene.
TASKS = ("racing", "dribble")

#: SimSpark 0.3.2 / rcssserver3d 0.7.3, built and measured on a machine like the project's (the
#: 2-core VM), sync mode, real-time cap off (issue 9 of this project): cycles per second.
SIMSPARK = {
    "source": "SimSpark 0.3.2 / rcssserver3d 0.7.3, sync mode, real-time cap off, 2-core VM "
              "like this one (issue 9)",
    "single_threaded": {"dribble": 951.0, "racing": 1826.0},  # two moving Naos; one Nao
    "stock_threads": {"dribble": 646.0, "racing": 1140.0},
}
#: Targets: 5x SimSpark's single-threaded rate per process; all processes together >= 1.8x one.
AIM_SIMSPARK_FACTOR = 5.0
AIM_SCALING = 1.8
#: Aim for the environment's share of its bare-physics bound (one process, dribble).
AIM_SHARE = 0.7


@dataclass(frozen=True)
class EnvBenchConfig:
    """How long to measure, and with how many processes."""

    steps: int = 2000  # policy steps timed per task and process
    warmup: int = 20  # untimed steps first
    workers: int = 0  # processes for the per-core figure (0: one per core)
    physics_cycles: int = 3000  # cycles of the recorded trajectory the bound replays
    physics_repeats: int = 3
    paired_rounds: int = 5  # rounds of bound, environment (steps), bound (:func:`paired_ratio`)
    seed: int = 0


def measure(task: str, steps: int, warmup: int = 20, seed: int = 0) -> dict[str, Any]:
    """Time ``steps`` policy steps of ``task`` in this process (wall clock and CPU)."""
    from soccer_marl.rollout import Stepper

    env, policy = workload(task)
    (agent,) = env.possible_agents
    stepper = Stepper(env, {agent: policy}, seed=seed)
    stepper.run(warmup)
    start, cpu = time.perf_counter(), time.process_time()
    stepper.run(steps)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    resets = stepper.resets
    env.close()
    repeat = env.config.action_repeat
    return {"steps": steps, "seconds": seconds, "cpu_seconds": cpu,
            "steps_per_second": steps / seconds, "cycles_per_second": steps * repeat / seconds,
            "cpu_us_per_cycle": cpu / (steps * repeat) * 1e6,
            "resets": resets, "cycles_per_step": repeat}


def paired_ratio(task: str, config: EnvBenchConfig, rec: Any,
                 done: Callable[[], Any] = lambda: None) -> dict[str, Any]:
    """The environment's share of its bare-physics bound in CPU time per cycle, measured in
    rounds of three: the bound replayed, the environment timed, the bound replayed again; each
    round's ratio is the two replays' mean over the environment's, so that the machine's drift
    moves both sides alike (``rec``: ``soccer_marl.bench.physics.record`` of the task). The
    median over ``config.paired_rounds`` rounds, and its range; ``done()`` after each round."""
    import statistics

    from soccer_marl.bench import physics

    ratios = []
    for _ in range(config.paired_rounds):
        before = physics.replay(rec)[1]
        env = measure(task, config.steps, config.warmup, config.seed)
        after = physics.replay(rec)[1]
        bound_us = (before + after) / 2 / config.physics_cycles * 1e6
        ratios.append(bound_us / env["cpu_us_per_cycle"])
        done()
    return {"rounds": config.paired_rounds, "steps": config.steps, "ratios": ratios,
            "median": statistics.median(ratios), "min": min(ratios), "max": max(ratios)}


def _worker(args: tuple[str, int, int, int]) -> dict[str, Any]:
    return measure(*args)


def measurement_count(config: EnvBenchConfig) -> int:
    """How many measurements :func:`run` makes (for a progress bar)."""
    return len(TASKS) * (1 + 2 * config.physics_repeats + config.paired_rounds)


def run(config: EnvBenchConfig | None = None,
        progress: Callable[[], Any] | None = None) -> dict[str, Any]:
    """All figures: each task's bound, the task in one process and in one process per core,
    the SimSpark comparison and the aims; ``progress()`` after every measurement (outside the
    timed parts)."""
    from soccer_marl.bench import physics

    config = config or EnvBenchConfig()
    done = progress or (lambda: None)
    workers = config.workers or os.cpu_count() or 1
    result: dict[str, Any] = {"config": asdict(config), "workers": workers,
                              "simspark": SIMSPARK, "tasks": {}}

    recordings = {task: physics.record(task, config.physics_cycles, config.seed)
                  for task in TASKS}

    def bound(task: str) -> dict[str, Any]:
        measured = physics.task_bound(task, config.physics_cycles, config.physics_repeats,
                                      config.seed, recordings[task])
        done()
        return measured

    def single(task: str) -> dict[str, Any]:
        measured = measure(task, config.steps, config.warmup, config.seed)
        done()
        return measured

    def parallel_runs(pool: WorkerPool, task: str) -> list[dict[str, Any]]:
        runs = list(pool.map(_worker, [(task, config.steps, config.warmup, config.seed + k)
                                       for k in range(workers)]))
        done()
        return runs

    bounds = {task: bound(task) for task in TASKS}
    # Like the bound, the best of ``physics_repeats`` runs counts, in one process and in one
    # process per core (the least disturbed by the rest of the machine).
    singles = {task: max((single(task) for _ in range(config.physics_repeats)),
                         key=lambda r: r["steps_per_second"]) for task in TASKS}
    paired = {task: paired_ratio(task, config, recordings[task], done) for task in TASKS}
    with WorkerPool(workers) as pool:
        parallel = {task: max((parallel_runs(pool, task)
                               for _ in range(config.physics_repeats)),
                              key=lambda runs: sum(r["steps_per_second"] for r in runs))
                    for task in TASKS}
    aims: dict[str, Any] = {}
    for task in TASKS:
        single, runs, bound = singles[task], parallel[task], bounds[task]
        total = sum(r["steps_per_second"] for r in runs)
        cycles = single["cycles_per_second"]
        simspark = SIMSPARK["single_threaded"][task]
        result["tasks"][task] = {
            "one_process": single,
            "per_process": runs,
            "all_processes_steps_per_second": total,
            "all_processes_cycles_per_second": total * single["cycles_per_step"],
            "per_core_steps_per_second": total / workers,
            "scaling": total / single["steps_per_second"],
            "bound": bound,
            "bound_steps_per_second": bound["cycles_per_second"] / single["cycles_per_step"],
            "ratio_to_bound": cycles / bound["cycles_per_second"],
            "cpu_ratio_to_bound": bound["cpu_us_per_cycle"] / single["cpu_us_per_cycle"],
            "paired_ratio_to_bound": paired[task],
            "x_simspark": cycles / simspark,
            "x_simspark_stock_threads": cycles / SIMSPARK["stock_threads"][task],
        }
        target = AIM_SIMSPARK_FACTOR * simspark
        aims[f"{task}_cycles_per_second"] = {"aim": target, "value": cycles,
                                             "met": cycles >= target}
    dribble = result["tasks"]["dribble"]
    aims["dribble_share_of_bound"] = {"aim": AIM_SHARE, "value": dribble["ratio_to_bound"],
                                      "met": dribble["ratio_to_bound"] >= AIM_SHARE}
    scaling = min(r["scaling"] for r in result["tasks"].values())
    aims["all_processes_over_one"] = {"aim": AIM_SCALING, "value": scaling,
                                      "met": scaling >= AIM_SCALING}
    result["aims"] = aims
    return result


def format_result(result: dict[str, Any]) -> str:
    """The figures as text."""
    sim = result["simspark"]
    lines = [f"SimSpark, single-threaded (stock threads): dribble (two moving Naos) "
             f"{sim['single_threaded']['dribble']:.0f} ({sim['stock_threads']['dribble']:.0f}), "
             f"racing (one Nao) {sim['single_threaded']['racing']:.0f} "
             f"({sim['stock_threads']['racing']:.0f}) cycles/s; source: {sim['source']}"]
    for task, r in result["tasks"].items():
        b, one = r["bound"], r["one_process"]
        lines.append(
            f"{task:8s} bare-physics bound {b['cycles_per_second']:6.0f} cycles/s "
            f"({b['us_per_cycle']:.0f} us per cycle, {b['timestep_s'] * 1000:g} ms x "
            f"{b['substeps_per_cycle']}, mj_step alone on the recorded run"
            f"{'' if b['replay_exact'] else ', REPLAY NOT EXACT'})")
        lines.append(
            f"{task:8s} one process {one['cycles_per_second']:6.0f} cycles/s "
            f"= {one['steps_per_second']:.0f} steps/s, {r['ratio_to_bound']:.0%} of the bound "
            f"(CPU time: {r['cpu_ratio_to_bound']:.0%}), {r['x_simspark']:.2f}x SimSpark "
            f"({r['x_simspark_stock_threads']:.2f}x its stock threads); "
            f"{result['workers']} processes {r['all_processes_cycles_per_second']:.0f} cycles/s "
            f"({r['scaling']:.2f}x one process)")
        p = r["paired_ratio_to_bound"]
        lines.append(
            f"{task:8s} paired with its bound ({p['rounds']} rounds of bound, environment, "
            f"bound; CPU time): median {p['median']:.0%} of the bound (range {p['min']:.0%} "
            f"to {p['max']:.0%})")
    for name, aim in result["aims"].items():
        lines.append(f"aim {name}: {aim['value']:.4g} against {aim['aim']:g}: "
                     f"{'met' if aim['met'] else 'NOT met'}")
    return "\n".join(lines)


def _command(args: argparse.Namespace) -> int:
    from soccer_marl import console
    from soccer_marl.bench import common

    config = EnvBenchConfig(steps=args.steps, workers=args.workers or 0,
                            physics_cycles=args.physics_cycles, physics_repeats=args.repeats,
                            paired_rounds=args.paired_rounds, seed=args.seed)
    with console.progress_bar(measurement_count(config), "environment benchmark", "run",
                             not args.no_progress) as bar:
        result = run(config, bar.update)
    print(format_result(result))
    return common.record(result, args)


def add_parser(bsub: argparse._SubParsersAction) -> None:
    """Add ``bench env`` to the ``bench`` command group."""
    from soccer_marl.arguments import non_negative_int, positive_int
    from soccer_marl.bench import common

    p = bsub.add_parser("env", help="cycles and policy steps per second of the racing and "
                                    "dribble environments against the bare-physics bound "
                                    "and SimSpark")
    p.add_argument("--steps", type=positive_int, default=EnvBenchConfig.steps,
                   help="policy steps timed per task and process")
    p.add_argument("--workers", type=positive_int, default=None,
                   help=f"processes (default: one per core, here {os.cpu_count() or 1})")
    p.add_argument("--physics-cycles", type=positive_int, default=EnvBenchConfig.physics_cycles,
                   help="cycles of the recorded run that the bare-physics bound replays")
    p.add_argument("--repeats", type=positive_int, default=EnvBenchConfig.physics_repeats,
                   help="repeats of the bound and of each measurement (the best counts)")
    p.add_argument("--paired-rounds", type=positive_int, default=EnvBenchConfig.paired_rounds,
                   help="rounds of bound, environment, bound for the paired share of the bound")
    p.add_argument("--seed", type=non_negative_int, default=0, help="reset seed")
    common.record_options(p)
    p.set_defaults(func=_command)
