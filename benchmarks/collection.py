"""Collection throughput: rsl-rl's ``RslRlVecEnv`` and training against the environment's raw rate.

Issue #10 asks that training collect at least 80 % of ``soccer-marl bench env``'s all-processes
rate for the same task and process count. The process count is each task's shipped config's
``workers`` (racing 4, the dribble 2; ``--workers`` sets one for both). The machine is shared,
so every figure is measured in the same run, interleaved, best of ``--repeats``:

* ``raw``: ``--workers`` processes, each stepping its share of the ``--envs`` single-agent copies
  one after another with the same random actions the vector environment gets (uniform in
  [-1, 1], normalised actions), auto-resetting; the sum of the processes' rates;
* ``bench_env``: ``soccer-marl bench env``'s measurement with its defaults (the scripted
  dribbler or a constant 0.5 m/s request, one copy per process, 2000 steps each) over the same
  number of processes, the sum of their rates: the issue's reference figure;
* ``bench_env_cores``: the same over one process per core, where the task's workers are more
  than the cores (racing's 4 on 2): the machine's own rate beside it;
* ``vecenv``: ``RslRlVecEnv(task, num_envs=--envs, workers=--workers)`` stepped with random
  actions from this process;
* ``vecenv_policy``: the same with a 2 x 64 tanh MLP's forward pass for every vector step (what
  a training rollout adds), torch on one thread;
* ``rollout``: :meth:`RslRlVecEnv.rollout`, what training collects with: each worker samples
  its copies' actions from a copy of an rsl-rl 2 x 64 tanh Gaussian actor and steps them
  ``64`` times on its own, one message per rollout;
* ``training``: ``soccer-marl train TASK`` itself (the shipped config ``ppo-TASK.yaml``,
  ``--workers`` processes, its own copies), ``--train-iterations`` iterations in a scratch
  folder: the steady rate of its progress log, from the end of its first iteration to the end
  of its last (rollouts, PPO updates, checkpoints and logs; the start of the workers and the
  final exports, which a long run spreads over many iterations, left out). The first iterations
  act with a nearly random policy, whose episodes end soon (a reset and its 30 settle cycles
  every few dozen steps), so this window understates a run's rate;
* ``training_run``: the same over the shipped config's whole budget, for the tasks whose
  budget is at most ``--full-run-max-steps`` (racing's 600k steps, about five minutes; not the
  dribble's 1.5M): a real training run's steady rate. Where it is measured it is the issue's
  figure, else ``training`` is: training's steps/s against ``bench_env``;
* ``training_learner``: the same with ``collection: learner``, rsl-rl's own loop (the learner
  samples every vector step's actions, one round trip to the workers per step): what the
  rollouts in the workers replaced.

Where a training run's time goes (``breakdown``, from its progress rows, the first iteration
left out): the share of its iterations in the environment (the rollouts, the transfers from
the workers included), in PPO's update, and the rest (the learner's storage fill, logs,
checkpoints), and the rate of the rollouts alone. And what a learning policy's workload costs
(``workload``): in this process, interleaved, the CPU time per copy step of a worker's rollout
(``ROLLOUT_STEPS`` steps of a worker's share of the training run's copies, acting with its
final policy as the workers sample it) against bench env's own workload. From the two, an
estimate of how far this design could go (``ceiling_update_overlapped``, :func:`ceiling`): the
workload's ratio times the CPU share left once the update is paid on one core, as if the update
ran beside the next rollout and nothing else were lost.

Besides the rates, the CPU time per copy step of all processes together (the parent's and the
workers'): on a busy machine the rates of lock-stepped workers suffer from every other process,
the CPU time much less, so ``cpu_ratio_raw_to_vecenv_policy`` is the adapter's cost alone.

Ratios: ``vecenv / raw`` (the adapter's own cost) and ``training / bench_env`` (the issue's
aim; ``vecenv_policy``, ``rollout`` and ``training_learner`` against ``bench_env`` beside it).
Results go to ``runs/benchmarks/collection.json`` unless ``--out-dir`` says otherwise;
``--record`` writes ``benchmarks/results/collection.json``. A run of one task (``--task``)
keeps the other task's figures in the file; each task's entry names its own command and date.

Usage::

    python benchmarks/collection.py                       # racing and dribble, 8 copies
    python benchmarks/collection.py --task racing --envs 16 --steps 1000
    python benchmarks/collection.py --record
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from soccer_marl.arguments import Parser, output_dir, positive_int
from soccer_marl.bench import env as env_bench
from soccer_marl.bench.common import machine_info
from soccer_marl.files import write_json_atomic
from soccer_marl.workers import WorkerPool

RESULTS = Path(__file__).resolve().parent / "results"
DEFAULT_OUT = Path("runs/benchmarks")
AIM = 0.8  # the issue's: training collects >= 80 % of the bench env rate
MEASURES = ("raw", "bench_env", "vecenv", "vecenv_policy", "rollout", "training",
            "training_learner", "training_run")
FULL_RUN_MAX_STEPS = 700_000  # whole training runs measured up to this budget (racing's 600k)
ROLLOUT_STEPS = 64  # steps per copy per rollout, as the shipped configs


def _raw(args: tuple[str, int, int, int]) -> dict[str, Any]:
    """In a worker: ``copies`` single-agent copies stepped in turn for ``steps`` steps in all."""
    from soccer_marl.envs.single_agent import SingleAgentEnv
    from soccer_marl.rollout import step_on

    task, copies, steps, seed = args
    envs = [SingleAgentEnv(task=task, normalized_actions=True) for _ in range(copies)]
    for k, env in enumerate(envs):
        env.reset(seed=seed + k)
    rng = np.random.default_rng(seed)
    start, cpu = time.perf_counter(), time.process_time()
    for n in range(steps):
        step_on(envs[n % copies], rng.uniform(-1, 1, 3).astype(np.float32))
    seconds = time.perf_counter() - start
    return {"steps": steps, "seconds": seconds, "steps_per_second": steps / seconds,
            "cpu_seconds": time.process_time() - cpu}


def _bench_env(args: tuple[str, int]) -> dict[str, Any]:
    """``soccer-marl bench env``'s measurement with its own defaults (2000 steps per process
    after 20 untimed): shorter runs overlap less and so overstate the processes' sum."""
    task, seed = args
    defaults = env_bench.EnvBenchConfig()
    return env_bench.measure(task, defaults.steps, defaults.warmup, seed=seed)


def measure_vecenv(task: str, envs: int, workers: int, steps: int, policy: bool, seed: int = 0,
                   env_class: Any = None) -> dict[str, Any]:
    """Steps per second of ``env_class`` (default :class:`RslRlVecEnv`) over ``steps`` copy
    steps in all, random actions (through a 2 x 64 tanh MLP when ``policy``)."""
    import torch

    from soccer_marl.adapters.rsl_rl import OBSERVATION_GROUP, RslRlVecEnv

    torch.set_num_threads(1)
    env = (env_class or RslRlVecEnv)(task, num_envs=envs, workers=workers, seed=seed,
                                     normalized_actions=True)
    size = env.get_observations()[OBSERVATION_GROUP].shape[1]
    net = torch.nn.Sequential(torch.nn.Linear(size, 64), torch.nn.Tanh(), torch.nn.Linear(64, 64),
                              torch.nn.Tanh(), torch.nn.Linear(64, 3))
    generator = torch.Generator().manual_seed(seed)
    vector_steps = max(1, steps // envs)
    obs = env.get_observations()
    try:
        workers_cpu = sum(env.worker_cpu_seconds())
        start, cpu = time.perf_counter(), time.process_time()
        for _ in range(vector_steps):
            actions = torch.rand(envs, 3, generator=generator) * 2 - 1
            if policy:
                with torch.inference_mode():
                    actions = (0.1 * net(obs[OBSERVATION_GROUP]) + actions).clamp(-1, 1)
            obs, *_ = env.step(actions)
        seconds, cpu_seconds = time.perf_counter() - start, time.process_time() - cpu
        workers_cpu = sum(env.worker_cpu_seconds()) - workers_cpu
    finally:
        env.close()
    total = vector_steps * envs
    return {"steps": total, "seconds": seconds, "steps_per_second": total / seconds,
            "parent_cpu_seconds": cpu_seconds,
            "cpu_seconds": workers_cpu + (cpu_seconds if workers else 0.0)}


def measure_rollout(task: str, envs: int, workers: int, steps: int, seed: int = 0
                    ) -> dict[str, Any]:
    """Steps per second of :meth:`RslRlVecEnv.rollout` (rollouts of :data:`ROLLOUT_STEPS` steps
    per copy, at least ``steps`` copy steps in all, after an untimed first one) with an rsl-rl
    2 x 64 tanh Gaussian actor."""
    import torch
    from rsl_rl.models import MLPModel

    from soccer_marl.adapters.rsl_rl import OBSERVATION_GROUP, RslRlVecEnv

    torch.set_num_threads(1)
    env = RslRlVecEnv(task, num_envs=envs, workers=workers, seed=seed, normalized_actions=True)
    actor = MLPModel(env.get_observations(), {"actor": [OBSERVATION_GROUP]}, "actor",
                     env.num_actions, hidden_dims=[64, 64], activation="tanh",
                     obs_normalization=True,
                     distribution_cfg={"class_name": "GaussianDistribution", "init_std": 0.5})
    rollouts = max(1, -(-steps // (envs * ROLLOUT_STEPS)))
    try:
        env.rollout(actor, ROLLOUT_STEPS, seed=seed - 1)  # untimed: the workers import rsl-rl
        start = time.perf_counter()
        for k in range(rollouts):
            env.rollout(actor, ROLLOUT_STEPS, seed=seed + 1000 * k)
        seconds = time.perf_counter() - start
    finally:
        env.close()
    total = rollouts * ROLLOUT_STEPS * envs
    return {"steps": total, "seconds": seconds, "steps_per_second": total / seconds}


def breakdown(rows: list[dict[str, Any]]) -> dict[str, float]:
    """Shares of a training run's wall-clock after its first iteration: in the environment
    (``env``), in the update (``update``; 0 where the learner does not report it) and the rest
    (``other``); ``env_steps_per_second``: the steps over the environment's seconds alone."""
    steady = rows[1:]
    if not steady:
        raise ValueError("a breakdown needs at least two progress rows")
    total = sum(r["iteration_seconds"] for r in steady)
    env = sum(r["env_seconds"] for r in steady)
    update = sum(r["update_seconds"] or 0.0 for r in steady)
    steps = steady[-1]["steps"] - rows[0]["steps"]
    return {"env": env / total, "update": update / total, "other": 1.0 - (env + update) / total,
            "env_steps_per_second": steps / env}


def ceiling(workload_ratio: float, parts: dict[str, float], cores: int) -> float:
    """The best ``training / bench_env`` this design could reach with the update fully
    overlapped with collection and nothing else lost: the learning workload's cost per step
    (``workload_ratio``, bench env's CPU per step over a rollout's) times the share of the
    machine's CPU time left to the rollouts once the update's is paid. From a breakdown
    (``parts``): the update runs on one core while the workers wait, the rollouts and the
    rest keep ``cores`` cores busy (the workers', at most one per core)."""
    update = parts["update"]
    busy = cores * (parts["env"] + parts["other"])
    return workload_ratio * (1.0 - update / (update + busy))


def measure_workload(task: str, copies: int, actor: Any, steps: int, repeats: int,
                     seed: int = 0) -> dict[str, list[float]]:
    """CPU microseconds per copy step in this process, ``repeats`` times interleaved: rollouts
    of ``copies`` copies acting with ``actor`` (a :class:`GaussianActor`, as a worker samples)
    for at least ``steps`` copy steps, and bench env's workload for ``steps`` steps."""
    from soccer_marl.adapters.rsl_rl import RslRlVecEnv

    env = RslRlVecEnv(task, num_envs=copies, workers=0, seed=seed, normalized_actions=True)
    copies_part = env._local  # noqa: SLF001 - the copies a worker steps, here in this process
    assert copies_part is not None
    rollouts = max(1, -(-steps // (copies * ROLLOUT_STEPS)))
    result: dict[str, list[float]] = {"rollout": [], "bench_env": []}
    try:
        copies_part.rollout(actor, ROLLOUT_STEPS, seed=seed - 1)  # untimed
        for r in range(repeats):
            cpu = time.process_time()
            for k in range(rollouts):
                copies_part.rollout(actor, ROLLOUT_STEPS, seed=seed + 1000 * r + k)
            cpu = time.process_time() - cpu
            result["rollout"].append(1e6 * cpu / (rollouts * ROLLOUT_STEPS * copies))
            bench = env_bench.measure(task, steps, seed=seed + r)
            result["bench_env"].append(1e6 * bench["cpu_seconds"] / bench["steps"])
    finally:
        env.close()
    return result


def shipped_config(task: str, workers: int | None = None, seed: int = 0,
                   collection: str | None = None) -> Any:
    """The shipped PPO config of ``task``, over ``workers`` processes and with ``collection``
    where given (None: the config's own)."""
    from soccer_marl.training.config import load_config

    overrides: dict[str, Any] = {"seed": seed}
    if workers is not None:
        overrides["workers"] = workers
    if collection is not None:
        overrides["collection"] = collection
    return load_config(f"train/ppo-{task}.yaml", **overrides)


def measure_training(task: str, workers: int, iterations: int | None, seed: int = 0,
                     collection: str | None = None) -> dict[str, Any]:
    """Steps per second of ``iterations`` iterations (None: the whole budget) of the shipped
    PPO config of ``task`` over ``workers`` processes (``collection``: the config's key, None:
    the shipped one): the
    steady rate between the first and the last iteration's end, the run's :func:`breakdown`
    and its final policy as a worker samples it (``actor``, a :class:`GaussianActor`)."""
    import dataclasses
    import tempfile

    from soccer_marl.adapters.numpy_actor import GaussianActor
    from soccer_marl.training import curves
    from soccer_marl.training.trainer import Trainer

    config = shipped_config(task, workers, seed, collection)
    if iterations is not None:
        config = dataclasses.replace(config, total_steps=iterations * config.batch_size)
    with tempfile.TemporaryDirectory(prefix="collection-") as folder:
        with Trainer(config, folder, log=lambda _: None) as trainer:
            card = trainer.run()
            assert trainer.runner is not None
            actor = GaussianActor.from_model(trainer.runner.alg.actor)
        rows = curves.read_rows(Path(folder) / curves.PROGRESS)
    first, last = rows[0], rows[-1]
    steps = last["steps"] - first["steps"]
    seconds = last["wall_seconds"] - first["wall_seconds"]
    return {"steps": steps, "seconds": seconds, "steps_per_second": steps / seconds,
            "num_envs": config.num_envs, "run_card_steps_per_second": card["steps_per_second"],
            "breakdown": breakdown(rows), "actor": actor}


def measure(task: str, envs: int, workers: int, steps: int, repeats: int, seed: int = 0,
            log: Any = print, train_iterations: int = 40,
            full_run_max_steps: int = FULL_RUN_MAX_STEPS) -> dict[str, Any]:
    """Every figure of ``task``, interleaved, best of ``repeats``: steps per second (all
    processes together) and CPU microseconds per copy step (all processes). The whole
    training run (``training_run``) only when the shipped budget is at most
    ``full_run_max_steps``."""
    per_process = [len(part) for part in np.array_split(np.arange(envs), workers)]
    shipped = shipped_config(task, workers)
    full_run = shipped.total_steps <= full_run_max_steps
    judged = "training_run" if full_run else "training"
    cores = os.cpu_count() or workers
    rates: dict[str, list[float]] = {name: [] for name in MEASURES
                                     if full_run or name != "training_run"}
    if cores != workers:  # the machine's own rate beside the one with as many processes
        rates["bench_env_cores"] = []
    cpu: dict[str, list[float]] = {name: [] for name in ("raw", "vecenv", "vecenv_policy")}
    share = steps // workers
    breakdowns: list[dict[str, float]] = []  # the judged run's, repeat by repeat
    workload: dict[str, list[float]] = {"rollout": [], "bench_env": []}
    with contextlib.ExitStack() as stack:
        pool = stack.enter_context(WorkerPool(workers))
        core_pool = stack.enter_context(WorkerPool(cores)) if cores != workers else None
        for r in range(repeats):
            raw = list(pool.map(_raw, [(task, n, share, seed + 1000 * k)
                                       for k, n in enumerate(per_process)]))
            rates["raw"].append(sum(x["steps_per_second"] for x in raw))
            cpu["raw"].append(1e6 * sum(x["cpu_seconds"] for x in raw)
                              / sum(x["steps"] for x in raw))
            bench = list(pool.map(_bench_env, [(task, seed + k) for k in range(workers)]))
            rates["bench_env"].append(sum(x["steps_per_second"] for x in bench))
            if core_pool is not None:
                bench = list(core_pool.map(_bench_env, [(task, seed + k) for k in range(cores)]))
                rates["bench_env_cores"].append(sum(x["steps_per_second"] for x in bench))
            for name, policy in (("vecenv", False), ("vecenv_policy", True)):
                run = measure_vecenv(task, envs, workers, steps, policy, seed)
                rates[name].append(run["steps_per_second"])
                cpu[name].append(1e6 * run["cpu_seconds"] / run["steps"])
            rates["rollout"].append(measure_rollout(task, envs, workers, steps,
                                                    seed)["steps_per_second"])
            runs = {name: measure_training(task, workers, train_iterations, seed, collection)
                    for name, collection in (("training", None),
                                             ("training_learner", "learner"))}
            if full_run:
                runs["training_run"] = measure_training(task, workers, None, seed)
            for name, run in runs.items():
                rates[name].append(run["steps_per_second"])
            judged_run = runs[judged]
            breakdowns.append(judged_run["breakdown"])
            work = measure_workload(task, judged_run["num_envs"] // workers, judged_run["actor"],
                                    steps // workers, 3, seed + 10 * r)
            for name, values in work.items():
                workload[name].extend(values)
            log(f"  {task} repeat {r + 1}: " + ", ".join(f"{k} {v[-1]:.0f}"
                                                        for k, v in rates.items()) + " steps/s")
    best = {name: max(values) for name, values in rates.items()}
    cpu_best = {name: min(values) for name, values in cpu.items()}
    fastest = int(np.argmax(rates[judged]))
    work_best = {name: min(values) for name, values in workload.items()}
    workload_ratio = work_best["bench_env"] / work_best["rollout"]
    extra = ({"ratio_training_run_to_bench_env": best["training_run"] / best["bench_env"]}
             if full_run else {})
    return {"task": task, "envs": envs, "workers": workers, "steps": steps,
            "steps_per_second": rates, "cpu_us_per_step": cpu,
            "best_steps_per_second": best, "best_cpu_us_per_step": cpu_best,
            "ratio_vecenv_to_raw": best["vecenv"] / best["raw"],
            "ratio_vecenv_policy_to_raw": best["vecenv_policy"] / best["raw"],
            "ratio_vecenv_to_bench_env": best["vecenv"] / best["bench_env"],
            "ratio_vecenv_policy_to_bench_env": best["vecenv_policy"] / best["bench_env"],
            "ratio_rollout_to_bench_env": best["rollout"] / best["bench_env"],
            "ratio_training_to_bench_env": best["training"] / best["bench_env"],
            "ratio_training_learner_to_bench_env": (best["training_learner"]
                                                    / best["bench_env"]),
            **extra, "judged": judged, "ratio_judged": best[judged] / best["bench_env"],
            **({"cores": cores, "ratio_judged_to_bench_env_cores": (best[judged]
                                                                   / best["bench_env_cores"])}
               if "bench_env_cores" in best else {}),
            "train_iterations": train_iterations,
            "breakdowns": breakdowns, "breakdown_judged": breakdowns[fastest],
            "ratio_rollouts_in_training_to_bench_env": (breakdowns[fastest]["env_steps_per_second"]
                                                        / best["bench_env"]),
            "workload_cpu_us_per_step": workload, "best_workload_cpu_us_per_step": work_best,
            "ratio_workload_bench_env_to_rollout": workload_ratio,
            # None where the shipped config already collects during the update (its
            # breakdown's "env" is then the learner's wait for the rollout)
            "ceiling_update_overlapped": (
                None if shipped.collection == "overlapped"
                else ceiling(workload_ratio, breakdowns[fastest], min(workers, cores))),
            "cpu_ratio_raw_to_vecenv_policy": cpu_best["raw"] / cpu_best["vecenv_policy"]}


def kept_tasks(path: Path, tasks: list[str]) -> dict[str, Any]:
    """The tasks other than ``tasks`` of the record at ``path`` (none where there is no file),
    so that measuring one task does not drop the other's figures; each keeps its own
    ``command`` and ``machine`` (its date), or the file's where it was recorded before tasks
    carried them. Read before measuring: a file that is not a record stops the run at once."""
    if not path.exists():
        return {}
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
        return {task: {"command": old["command"], "machine": old["machine"], **r}
                for task, r in old["tasks"].items() if task not in tasks}
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
        raise SystemExit(f"{path} is not a collection record ({error}); move it away "
                         f"to measure afresh") from None


def main(argv: list[str] | None = None) -> int:
    parser = Parser(description="Steps per second of RslRlVecEnv.step against the "
                                "environment's raw rate over the same processes.")
    parser.add_argument("--task", choices=["racing", "dribble", "both"], default="both")
    parser.add_argument("--workers", type=positive_int,
                        help="processes (default: each task's shipped config's)")
    parser.add_argument("--envs", type=positive_int, default=8, help="copies in all")
    parser.add_argument("--steps", type=positive_int, default=2000,
                        help="copy steps timed per measurement")
    parser.add_argument("--repeats", type=positive_int, default=2,
                        help="repeats of every measurement (the best counts)")
    parser.add_argument("--train-iterations", type=positive_int, default=40,
                        help="iterations of each training measurement")
    parser.add_argument("--full-run-max-steps", type=int, default=FULL_RUN_MAX_STEPS,
                        help="measure whole training runs of shipped budgets up to this many "
                             "steps (0: none)")
    parser.add_argument("--seed", type=int, default=0)
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--out-dir", type=output_dir, default=DEFAULT_OUT,
                       help="where the JSON results go")
    where.add_argument("--record", action="store_true",
                       help="write benchmarks/results/collection.json instead")
    args = parser.parse_args(argv)
    tasks = ["racing", "dribble"] if args.task == "both" else [args.task]
    workers = {task: args.workers or shipped_config(task).workers for task in tasks}
    for task, n in workers.items():
        if args.envs < n:
            parser.error(f"--envs ({args.envs}) must be at least the {n} workers of {task}")
    command = " ".join(["python benchmarks/collection.py", *(argv if argv is not None
                                                              else sys.argv[1:])])
    path = (RESULTS if args.record else args.out_dir) / "collection.json"
    kept = kept_tasks(path, tasks)
    load_before = os.getloadavg()
    results = {task: measure(task, args.envs, workers[task], args.steps, args.repeats, args.seed,
                             train_iterations=args.train_iterations,
                             full_run_max_steps=args.full_run_max_steps) for task in tasks}
    met = True
    for task, r in results.items():
        parts = r["breakdown_judged"]
        print(f"{task}: the {r['judged']} measurement's iterations: {parts['env']:.0%} in the "
              f"environment (its rollouts at {parts['env_steps_per_second']:.0f} steps/s, "
              f"{r['ratio_rollouts_in_training_to_bench_env']:.0%} of bench env), "
              f"{parts['update']:.0%} in the update, {parts['other']:.0%} the rest; in one "
              f"process a worker's rollout with the run's policy costs "
              f"{r['best_workload_cpu_us_per_step']['rollout']:.0f} us CPU a step, bench env's "
              f"workload {r['best_workload_cpu_us_per_step']['bench_env']:.0f} us "
              f"({r['ratio_workload_bench_env_to_rollout']:.0%}); " + (
                  "the update already overlaps collection (the environment's share is the "
                  "wait for the rollout)" if r["ceiling_update_overlapped"] is None else
                  f"with the update overlapped and nothing else lost, training could reach "
                  f"{r['ceiling_update_overlapped']:.0%} of bench env"))
        best = r["best_steps_per_second"]
        ratio = r["ratio_judged"]
        met = met and ratio >= AIM
        window = r["ratio_training_to_bench_env"]
        run = (f"the whole run {best['training_run']:.0f} steps/s ({ratio:.0%} of bench env), "
               if "training_run" in best else "")
        if "ratio_judged_to_bench_env_cores" in r:
            print(f"{task}: {r['workers']} workers on {r['cores']} cores; bench env over "
                  f"{r['cores']} processes {best['bench_env_cores']:.0f} steps/s, the "
                  f"{r['judged']} measurement {r['ratio_judged_to_bench_env_cores']:.0%} of it")
        print(f"{task}: raw {best['raw']:.0f}, bench env {best['bench_env']:.0f}, "
              f"RslRlVecEnv {best['vecenv']:.0f} ({r['ratio_vecenv_to_raw']:.0%} of raw), "
              f"with the policy {best['vecenv_policy']:.0f} "
              f"({r['ratio_vecenv_policy_to_bench_env']:.0%} of bench env), rollouts "
              f"{best['rollout']:.0f}, training's first {r['train_iterations']} iterations "
              f"{best['training']:.0f} steps/s ({window:.0%} of bench env), {run}aim "
              f"{AIM:.0%} ({r['judged']}): {'met' if ratio >= AIM else 'NOT met'}; "
              f"rsl-rl's own loop {best['training_learner']:.0f}, "
              f"{r['ratio_training_learner_to_bench_env']:.0%}); "
              f"CPU per step raw {r['best_cpu_us_per_step']['raw']:.0f} us, with the policy "
              f"{r['best_cpu_us_per_step']['vecenv_policy']:.0f} us (all processes)")
    provenance = {"command": command, "load_average_before": load_before,
                  "load_average_after": os.getloadavg(), "machine": machine_info()}
    for r in results.values():  # each task's own: a record may join two runs
        r.update(provenance)
    data = {**provenance, "tasks": {**kept, **results}, "aim_ratio_to_bench_env": AIM}
    write_json_atomic(path, data)
    print(f"wrote {path}")
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
