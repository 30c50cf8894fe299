"""Issue 33's recipe for users' own learners: Stable-Baselines3's PPO, through SuperSuit, trains
a dribbler on the PettingZoo environment with its own curriculum, and a 200-episode tournament
against Frozen judges it.

The recipe (``docs/environment.md``, "Training a dribbler with your own learner"): ``blue``
learns; red is the environment's internal opponent ``"curriculum"``, driven by a steps-mode
:class:`~soccer_marl.curriculum.Curriculum` that every copy advances by its own steps
(``advance_curriculum=True``), so no trainer callback is needed. The schedule is in per cent of
each copy's share of ``--steps``: the learner's spawn scale grows (0.3, 0.65, 1) against a
frozen opponent for the first half, then a mixture stage (Frozen 3 : scripted dribbler 1,
drawn per episode) plays matches on the tournament's terms (both spawn scales 1, a coin for
which robot takes the learner's spawn, either robot's fall ends the episode). SuperSuit
vectorises the copies (``pettingzoo_env_to_vec_env_v1`` per copy, over ``--workers`` processes;
each copy built and seeded in its process: :func:`make_venv` says why), SB3's
``VecNormalize`` normalises the observations (the rewards too, for the critic: the policy never
sees them), and PPO learns an ``MlpPolicy`` of 2 x 64 tanh.

The model is saved with ``model.save`` plus a ``soccer_marl.json`` entry holding the policy's
metadata and ``VecNormalize``'s observation statistics, which ``policies.make_policy`` reads
(``policies/loading.py``): the policy the tournament plays is the trained one, normaliser
included, acting with its mean action.

What the run prints: a progress line every ``--progress-seconds`` (steps, steps/s, the
curriculum's stage, the mean return and the dribble, out and fall shares of the episodes
finished since the last line), then the tournament's table. Figures recorded: the learner's
dribble rate against Frozen (with Wilson's 95 % interval), its out and fall rates, M, the
wall-clock of training and of the evaluation, and their steps per second.

Aims (issue 33): the whole command in at most 30 minutes on the project's 2-core machine; the
policy dribbles past Frozen in at least 50 % of the 200 episodes and leaves the area in at most
10 %.

Seeds: ``--seed`` seeds torch and NumPy (the network's initial weights, PPO's sampled actions
and minibatches), copy i of the environment (``seed + i``, by a first reset) and the
tournament.

The results go to ``runs/benchmarks/external.json`` (``--record``: the recorded
``benchmarks/results/external.json``; ``--json`` any path), the model to ``--out``.

Usage::

    python benchmarks/external.py --record
    python benchmarks/external.py --minutes 8 --out runs/external/pilot.zip
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import sys
import time
import zipfile
from collections import Counter
from pathlib import Path
from typing import Any

from soccer_marl import files
from soccer_marl.bench import common

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "benchmarks" / "results" / "external.json"
DEFAULT_OUT = Path("runs") / "benchmarks" / "external.json"
DEFAULT_MODEL = Path("runs") / "external" / "ppo-sb3-dribble.zip"
#: Aims (low, high) on the figures of the match against Frozen and on the whole command.
AIMS = {"dribble_rate": (0.50, None), "out_rate": (None, 0.10), "total_minutes": (None, 30.0)}

#: The recipe's defaults: budget, copies, training episodes, PPO's settings.
STEPS = 1_600_000  # policy steps over all copies; --minutes may stop training earlier
MINUTES = 21.0  # training's wall-clock cap: with the evaluation inside the 30 minutes
COPIES = 16
WORKERS = 2  # processes stepping the copies (0: in this process)
MAX_STEPS = 600  # training episodes of 60 s
ROLLOUT = 2048  # steps a rollout, over all copies
N_STEPS = ROLLOUT // COPIES  # steps per copy per rollout
MINIBATCHES = 4
EPISODES = 200
#: Per cent of each copy's steps at which the curriculum moves on.
SPAWN_AT = (12, 30)  # the learner's spawn scale 0.3 -> 0.65 -> 1.0 ...
SPAWN_SCALES = (0.3, 0.65, 1.0)
OPPONENT_SPAWN_SCALES = (1.0, 0.85, 0.7)
MIXTURE_AT = 50  # ... against Frozen, then the mixture's matches
MIXTURE = {"frozen": 3, "scripted": 1}
#: The metadata ``policies.loading`` reads from the model's ``soccer_marl.json`` entry.
METADATA = {"task": "dribble", "normalized_actions": True, "activation": "tanh"}


def curriculum(steps: int, copies: int) -> Any:
    """The schedule, on each copy's own clock (``advance_curriculum=True``): its share of
    ``steps``."""
    from soccer_marl.curriculum import Curriculum

    per_copy = steps // copies
    return Curriculum(mode="steps", spawn_scales=SPAWN_SCALES,
                      opponent_spawn_scales=OPPONENT_SPAWN_SCALES,
                      spawn_steps=tuple(per_copy * p // 100 for p in SPAWN_AT),
                      opponent_stages=("frozen", "mixture"),
                      opponent_steps=(per_copy * MIXTURE_AT // 100,), mixture=dict(MIXTURE))


def _final_outcomes() -> Any:
    """A PettingZoo wrapper keeping each episode's outcome in its last info as
    ``final_outcome``: SuperSuit merges the next episode's reset infos (``outcome`` 0) into
    the last step's."""
    from pettingzoo.utils.wrappers import BaseParallelWrapper

    class FinalOutcome(BaseParallelWrapper):
        def step(self, actions: Any) -> Any:
            obs, rewards, terms, truncs, infos = self.env.step(actions)
            for agent, info in infos.items():
                if terms[agent] or truncs[agent]:
                    info["final_outcome"] = info["outcome"]
            return obs, rewards, terms, truncs, infos

    return FinalOutcome


def make_copy(index: int, seed: int, steps: int, copies: int, max_steps: int = MAX_STEPS,
              **env_config: Any) -> Any:
    """Copy ``index`` of the dribble against the curriculum's opponent, as SuperSuit's
    one-slot vector environment: built where it runs (in its worker process) and seeded
    ``seed + index`` by a first reset; its later resets continue that stream."""
    import supersuit

    import soccer_marl

    env = soccer_marl.parallel_env(task="dribble", opponent="curriculum",
                                   curriculum=curriculum(steps, copies),
                                   advance_curriculum=True, normalized_actions=True,
                                   max_steps=max_steps, **env_config)
    env.reset(seed=seed + index)
    return supersuit.pettingzoo_env_to_vec_env_v1(_final_outcomes()(env))


def make_venv(steps: int, copies: int = COPIES, workers: int = WORKERS,
              max_steps: int = MAX_STEPS, seed: int = 0, **env_config: Any) -> Any:
    """``copies`` copies (:func:`make_copy`) as an SB3 vector environment, SuperSuit's over
    ``workers`` processes, with VecMonitor's episode statistics and VecNormalize's
    observation and reward normalisation outermost.

    Not ``supersuit.concat_vec_envs_v1(venv, copies, ...)``: its seeded reset gives process
    p's copy j the seed ``seed + p + j``, so copies repeat each other's spawns. Its own two
    steps, with a constructor per copy, build every copy in its process with its own seed."""
    import warnings

    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize
    from supersuit.vector import MakeCPUAsyncConstructor
    from supersuit.vector.sb3_vector_wrapper import SB3VecEnvWrapper

    example = make_copy(0, seed, steps, copies, max_steps, **env_config)
    spaces = example.observation_space, example.action_space
    example.close()
    makers = [functools.partial(make_copy, i, seed, steps, copies, max_steps, **env_config)
              for i in range(copies)]
    venv = SB3VecEnvWrapper(MakeCPUAsyncConstructor(workers)(makers, *spaces))
    with warnings.catch_warnings():  # SuperSuit's wrapper has no render_mode of SB3's kind
        warnings.filterwarnings("ignore", "The `render_mode` attribute is not defined")
        return VecNormalize(VecMonitor(venv), norm_obs=True, norm_reward=True)


def make_model(venv: Any, n_steps: int = N_STEPS) -> Any:
    """PPO on ``venv`` as the recipe has it: SB3's ``MlpPolicy`` (2 x 64 tanh, actor and
    critic apart), its Gaussian's std starting at 0.5; rollouts of ``n_steps`` per copy in
    :data:`MINIBATCHES` minibatches, 5 epochs. The rest are SB3's defaults (learning rate
    3e-4, gamma 0.99, GAE lambda 0.95, clip 0.2)."""
    from stable_baselines3 import PPO

    batch = n_steps * venv.num_envs
    return PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=max(1, batch // MINIBATCHES),
               n_epochs=5, ent_coef=0.005, max_grad_norm=1.0, device="cpu",
               policy_kwargs={"log_std_init": math.log(0.5)})


def save_model(model: Any, venv: Any, path: str | Path) -> Path:
    """``model.save`` to ``path`` with the ``soccer_marl.json`` entry ``policies.make_policy``
    reads: the metadata and VecNormalize's observation statistics. Written atomically."""
    from soccer_marl.files import atomic_path

    rms = venv.obs_rms
    extra = {"soccer_marl": METADATA,
             "observation_normalizer": {"mean": rms.mean.tolist(), "var": rms.var.tolist(),
                                        "epsilon": venv.epsilon, "clip": venv.clip_obs}}
    path = Path(path)
    with atomic_path(path) as tmp:
        model.save(tmp)
        with zipfile.ZipFile(tmp, "a") as archive:
            archive.writestr("soccer_marl.json", json.dumps(extra))
    return path


def _progress(steps: int, copies: int, seconds: float, every: float, log: Any) -> Any:
    """An SB3 callback: a progress line every ``every`` seconds (:meth:`line`), and the stop
    once ``seconds`` have passed."""
    from stable_baselines3.common.callbacks import BaseCallback

    schedule = curriculum(steps, copies)

    class Progress(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.start = self.last = time.monotonic()
            self.outcomes: Counter[str] = Counter()
            self.returns: list[float] = []
            self.episodes = 0
            self.now: dict[str, Any] = {}
            self.stopped_by_clock = False

        def _on_step(self) -> bool:
            from soccer_marl.envs.infos import outcome_name

            infos = self.locals["infos"]
            self.now = infos[0]  # copy 0's curriculum, as the environment reports it
            for done, info in zip(self.locals["dones"], infos, strict=True):
                if done:
                    self.episodes += 1
                    self.outcomes[outcome_name(info.get("final_outcome", 0))] += 1
                    if "episode" in info:
                        self.returns.append(float(info["episode"]["r"]))
            now = time.monotonic()
            if now - self.last >= every:
                self.line(now)
            if now - self.start >= seconds:
                self.stopped_by_clock = True
                return False
            return True

        def line(self, now: float) -> None:
            n = sum(self.outcomes.values())
            done = self.model.num_timesteps
            share = {k: self.outcomes[k] / n if n else 0.0 for k in ("dribbled", "out", "fell")}
            mean = sum(self.returns) / len(self.returns) if self.returns else float("nan")
            level = int(self.now.get("curriculum/opponent_level", 0))
            stage = (f"{schedule.opponent_stages[level]} c={self.now.get('spawn_scale', 0):g}"
                     if level >= 0 else "-")
            log(f"{done:>9,} steps  {now - self.start:6.0f} s  "
                f"{done / max(now - self.start, 1e-9):5.0f} steps/s  "
                f"{stage:>16}  {n:4d} episodes: return {mean:6.2f}, "
                f"dribbled {share['dribbled']:4.0%}, out {share['out']:4.0%}, "
                f"fell {share['fell']:4.0%}")
            self.outcomes.clear()
            self.returns.clear()
            self.last = now

    return Progress()


def check_settings(steps: int, minutes: float, copies: int, workers: int, max_steps: int,
                   n_steps: int, episodes: int, eval_workers: int) -> None:
    """ValueError naming the first setting out of range, before anything is built."""
    for name, value in (("steps", steps), ("copies", copies), ("max_steps", max_steps),
                        ("n_steps", n_steps), ("eval_workers", eval_workers)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ValueError(f"workers must be a non-negative integer, got {workers!r}")
    if not (isinstance(minutes, (int, float)) and math.isfinite(minutes) and minutes > 0):
        raise ValueError(f"minutes must be a positive number, got {minutes!r}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 2 \
            or episodes % 2:
        raise ValueError(f"episodes must be even and at least 2 (sides swapped in pairs), got "
                         f"{episodes!r}")


def train(out: str | Path = DEFAULT_MODEL, steps: int = STEPS, minutes: float = MINUTES,
          seed: int = 0, copies: int = COPIES, workers: int = WORKERS,
          max_steps: int = MAX_STEPS, n_steps: int = N_STEPS, progress_seconds: float = 60.0,
          log: Any = print) -> dict[str, Any]:
    """Train for ``steps`` (or until ``minutes`` of wall-clock) and save the model to ``out``;
    the training's figures."""
    import numpy as np
    import torch

    check_settings(steps, minutes, copies, workers, max_steps, n_steps, 2, 1)
    out = files.check_output_file(out, (".zip",))
    torch.manual_seed(seed)
    np.random.seed(seed)
    torch.set_num_threads(1)  # the copies' processes have the cores
    start = time.monotonic()
    venv = make_venv(steps, copies, workers, max_steps, seed)
    try:
        model = make_model(venv, n_steps)
        progress = _progress(steps, copies, minutes * 60.0 - (time.monotonic() - start),
                             progress_seconds, log)
        log(f"training PPO (SB3) on {copies} copies over {workers} processes: {steps:,} steps "
            f"at most, {minutes:g} minutes at most")
        learn_start = time.monotonic()
        model.learn(total_timesteps=steps, callback=progress)
        learn_seconds = time.monotonic() - learn_start
        progress.line(time.monotonic())
        save_model(model, venv, out)
    finally:
        venv.close()
    seconds = time.monotonic() - start
    done = int(model.num_timesteps)
    log(f"trained {done:,} steps in {seconds / 60:.1f} minutes ({done / learn_seconds:.0f} "
        f"steps/s while learning); model in {out}")
    return {"model": str(out), "steps_asked": steps, "steps": done, "seed": seed,
            "copies": copies, "workers": workers, "max_steps": max_steps, "n_steps": n_steps,
            "stopped_by_clock": progress.stopped_by_clock, "wall_seconds": seconds,
            "learn_seconds": learn_seconds, "steps_per_second": done / learn_seconds,
            "curriculum": curriculum(steps, copies).to_dict(), "ppo": ppo_settings(model)}


def ppo_settings(model: Any) -> dict[str, Any]:
    """PPO's settings as the model holds them, for the record."""
    policy = model.policy
    return {"n_steps": model.n_steps, "batch_size": model.batch_size,
            "n_epochs": model.n_epochs, "learning_rate": float(model.lr_schedule(1.0)),
            "gamma": model.gamma, "gae_lambda": model.gae_lambda,
            "clip_range": float(model.clip_range(1.0)), "ent_coef": model.ent_coef,
            "vf_coef": model.vf_coef, "max_grad_norm": model.max_grad_norm,
            "net_arch": policy.net_arch, "activation": policy.activation_fn.__name__,
            "log_std_init": math.log(0.5), "stable_baselines3": _version("stable-baselines3"),
            "supersuit": _version("supersuit")}


def _version(package: str) -> str:
    import importlib.metadata as metadata

    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "missing"


def evaluate(model: str | Path, episodes: int = EPISODES, seed: int = 0, workers: int = 2,
             env: dict[str, Any] | None = None, log: Any = print) -> dict[str, Any]:
    """The model against Frozen in a tournament of ``episodes`` (sides swapped in pairs, mean
    actions, the tournament's terms; ``env``: overrides of its dribble config)."""
    from league.stats import format_match
    from league.tournament import TournamentConfig
    from league.tournament import run as tournament

    config = TournamentConfig(episodes=episodes, seed=seed, workers=workers, env=dict(env or {}))
    result = tournament([str(model), "frozen"], config)
    stats = result.stats
    log(f"\n{model} against frozen: {episodes} episodes in {result.wall_seconds:.0f} s")
    log(format_match(stats))
    steps = sum(r.steps for r in result.results)
    return {**stats.to_dict(), "dribble_rate": stats.a.dribble_rate,
            "dribble_rate_ci": list(stats.a.dribble_rate_ci or ()),
            "out_rate": stats.a.out_rate, "fall_rate": stats.a.fall_rate,
            "episodes_out_rate": stats.out_rate, "episodes_fall_rate": stats.fall_rate,
            "wall_seconds": result.wall_seconds, "env_steps": steps,
            "steps_per_second": steps / result.wall_seconds if result.wall_seconds else None,
            "eval_workers": workers, "env": dict(env or {})}


def run_recipe(out: str | Path = DEFAULT_MODEL, steps: int = STEPS, minutes: float = MINUTES,
               seed: int = 0, copies: int = COPIES, workers: int = WORKERS,
               max_steps: int = MAX_STEPS, n_steps: int = N_STEPS, episodes: int = EPISODES,
               eval_workers: int = 2, eval_env: dict[str, Any] | None = None,
               progress_seconds: float = 60.0, log: Any = print) -> dict[str, Any]:
    """Train, then evaluate against Frozen: the figures, with the aims checked."""
    check_settings(steps, minutes, copies, workers, max_steps, n_steps, episodes, eval_workers)
    start = time.monotonic()
    training = train(out, steps, minutes, seed, copies, workers, max_steps, n_steps,
                     progress_seconds, log)
    frozen = evaluate(out, episodes, seed, eval_workers, eval_env, log)
    total = time.monotonic() - start
    figures = {"dribble_rate": frozen["dribble_rate"], "out_rate": frozen["out_rate"],
               "total_minutes": total / 60}
    return {"training": training, "frozen": frozen, "total_seconds": total,
            "aims": common.check_aims(figures, AIMS)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--steps", type=int, default=STEPS,
                        help="policy steps to train, over all copies (sets the curriculum)")
    parser.add_argument("--minutes", type=float, default=MINUTES,
                        help="training's wall-clock cap (the evaluation comes after it)")
    parser.add_argument("--seed", type=int, default=0,
                        help="torch, NumPy, copy i (seed + i), the tournament")
    parser.add_argument("--copies", type=int, default=COPIES, help="environment copies")
    parser.add_argument("--workers", type=int, default=WORKERS,
                        help="processes stepping the copies (0: this one)")
    parser.add_argument("--max-steps", type=int, default=MAX_STEPS,
                        help="policy steps per training episode")
    parser.add_argument("--episodes", type=int, default=EPISODES,
                        help="tournament episodes against Frozen")
    parser.add_argument("--eval-workers", type=int, default=2, help="tournament processes")
    parser.add_argument("--progress-seconds", type=float, default=60.0,
                        help="seconds between progress lines")
    parser.add_argument("--out", type=Path, default=DEFAULT_MODEL, help="the model (.zip)")
    parser.add_argument("--record", action="store_true",
                        help="write the recorded benchmarks/results/external.json")
    parser.add_argument("--json", type=Path, help="write the results here instead")
    args = parser.parse_args(argv)
    try:
        check_settings(args.steps, args.minutes, args.copies, args.workers, args.max_steps,
                       1, args.episodes, args.eval_workers)
        result_path = files.check_output_file(args.json or (RESULTS if args.record
                                                             else DEFAULT_OUT), (".json",))
        files.check_output_file(args.out, (".zip",))
    except ValueError as exc:
        parser.error(str(exc))

    command = " ".join(["python", "benchmarks/external.py",
                        *(argv if argv is not None else sys.argv[1:])])
    from soccer_marl.training.run_card import git_state

    result: dict[str, Any] = {"command": command, "git": git_state()}
    result.update(run_recipe(args.out, args.steps, args.minutes, args.seed, args.copies,
                             args.workers, args.max_steps, max(1, ROLLOUT // args.copies),
                             args.episodes,
                             args.eval_workers, None, args.progress_seconds,
                             functools.partial(print, flush=True)))
    result["machine"] = common.machine_info()
    files.write_json_atomic(result_path, result)
    frozen, training = result["frozen"], result["training"]
    low, high = frozen["dribble_rate_ci"] or (float("nan"), float("nan"))
    print(f"\ntrained {training['steps']:,} steps in {training['wall_seconds'] / 60:.1f} min "
          f"({training['steps_per_second']:.0f} steps/s); against frozen over {frozen['episodes']} "
          f"episodes: dribbled {frozen['dribble_rate']:.1%} [{low:.1%}, {high:.1%}], out "
          f"{frozen['out_rate']:.1%}, fell {frozen['fall_rate']:.1%}, M "
          f"{'-' if frozen['m'] is None else format(frozen['m'], '.1%')}; evaluated in "
          f"{frozen['wall_seconds'] / 60:.1f} min; all in {result['total_seconds'] / 60:.1f} min")
    print(f"wrote {result_path}")
    unmet = [f"{name} ({aim['value']})" for name, aim in result["aims"].items() if not aim["met"]]
    print("every aim met" if not unmet else f"aims NOT met: {', '.join(unmet)}")
    return 0 if not unmet else 1


if __name__ == "__main__":
    sys.exit(main())
