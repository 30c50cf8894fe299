"""The trainer: rsl-rl's ``OnPolicyRunner`` (PPO) over :class:`RslRlVecEnv` with worker processes,
the dribble curriculum, a progress line, curves, checkpoints, resume, exports and the run card.

A run lives in one folder::

    config.yaml         the resolved config (what --resume continues with)
    model_<it>.pt       checkpoints every ``save_interval`` iterations and at the end (atomic)
    progress.jsonl      one row per iteration: steps, wall-clock, steps/s, mean return, ...
    curriculum.jsonl    the curriculum's start and every change, with its step
    events.out.tfevents.*  TensorBoard (rsl-rl's writer, plus the rows' figures)
    policy.pt, policy.onnx, policy_meta.json   exports of the final policy
    run.yaml            the run card, written at the end

Per iteration (after PPO's update, before rsl-rl logs and saves): the finished episodes are
taken from the environment, the curriculum advances by the collected steps (or judges the
success rate) and, when it changes, goes to every worker; the row is logged and printed.
"""

from __future__ import annotations

import contextlib
import io
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from rsl_rl.runners import OnPolicyRunner

from soccer_marl.adapters.rsl_rl import RslRlVecEnv
from soccer_marl.curriculum import Curriculum
from soccer_marl.envs.infos import outcome_name
from soccer_marl.training import checkpoints, curves, export
from soccer_marl.training.config import (
    TrainConfig,
    config_dict,
    differences,
    load_config,
    runner_config,
)
from soccer_marl.training.console import curriculum_label, duration, progress_line
from soccer_marl.training.run_card import RUN_CARD, git_state, versions, write_yaml

#: The outcome that counts as a success, by task.
SUCCESS = {"racing": "finished", "dribble": "dribbled"}
#: Finished episodes the progress figures are means over (the latest).
WINDOW = 100
#: Config keys a resumed run may change: the budget and how it runs, not what it learns.
RESUMABLE = ("total_steps", "workers", "save_interval", "torch_threads", "rsl_rl_console")


class _Runner(OnPolicyRunner):
    """OnPolicyRunner whose checkpoints are written atomically and carry the trainer's state."""

    def __init__(self, env: RslRlVecEnv, train_cfg: dict[str, Any], log_dir: str,
                 infos: Callable[[], dict[str, Any]]) -> None:
        self._infos = infos
        super().__init__(env, train_cfg, log_dir=log_dir, device="cpu")

    def save(self, path: str, infos: dict | None = None) -> None:
        data = self.alg.save()
        data["iter"] = self.current_learning_iteration
        data["infos"] = {**self._infos(), **(infos or {})}
        checkpoints.save_checkpoint(path, data)


def plan_run(task: str, config_path: str | Path | None, overrides: dict[str, Any],
             out: str | Path | None, resume: str | Path | None) -> tuple[TrainConfig, Path, bool]:
    """(config, run folder, resuming) from the command's options, checked before any work:
    a fresh run needs a folder without a run in it; ``resume`` needs a run folder whose config
    matches ``config_path`` (when given) except for :data:`RESUMABLE` keys."""
    if resume is None:
        config = load_config(config_path or f"train/ppo-{task}.yaml", **overrides)
        _check_task(config, task, config_path)
        run_dir = Path(out) if out is not None else (
            Path("runs/train") / f"{Path(config_path or f'ppo-{task}').stem}-seed{config.seed}")
        if checkpoints.checkpoints(run_dir):
            raise ValueError(f"{run_dir} already holds a training run: continue it with "
                             f"--resume {run_dir}, or choose another --out")
        return config, run_dir, False
    run_dir = Path(resume)
    if not run_dir.is_dir():
        raise ValueError(f"resume folder {run_dir} does not exist")
    if not (run_dir / curves.CONFIG).is_file():
        raise ValueError(f"{run_dir} holds no training run ({curves.CONFIG} is missing)")
    if out is not None and Path(out).resolve() != run_dir.resolve():
        raise ValueError("give --resume DIR or --out DIR, not both (a resumed run stays in its "
                         "folder)")
    saved = load_config(run_dir / curves.CONFIG)
    wanted = load_config(config_path, **overrides) if config_path else \
        load_config(run_dir / curves.CONFIG, **overrides)
    _check_task(saved, task, run_dir / curves.CONFIG)
    changed = differences(saved, wanted, ignore=RESUMABLE)
    if changed:
        more = f" (and {len(changed) - 1} more)" if len(changed) > 1 else ""
        raise ValueError(f"{run_dir} was trained with a different config: {changed[0]}{more}; "
                         f"resume it without --config, or with the config it was started with")
    checkpoints.latest_checkpoint(run_dir)
    return wanted, run_dir, True


def _check_task(config: TrainConfig, task: str, source: Any) -> None:
    if config.task != task:
        raise ValueError(f"{source} is a {config.task} config, not {task}")


class Trainer:
    """One training run (fresh, or resumed from its folder's latest checkpoint).

    ``prepare()`` builds the environment and the runner and loads the checkpoint; ``run()``
    trains to the budget and writes the exports and the run card; ``close()`` stops the
    workers (also on leaving a ``with`` block).
    """

    def __init__(self, config: TrainConfig, run_dir: str | Path, resume: bool = False,
                 command: str | None = None, log: Callable[[str], Any] = print) -> None:
        self.config = config
        self.run_dir = Path(run_dir)
        self.resume = resume
        self.command = command
        self.log = log
        self.env: RslRlVecEnv | None = None
        self.runner: _Runner | None = None
        self.curriculum: Curriculum | None = None
        self.start_iteration = 0
        self.steps = 0
        self.wall_before = 0.0  # wall-clock of earlier sessions (before a resume)
        self.resumes = 0
        self.window: deque[tuple[float, float, bool, float]] = deque(maxlen=WINDOW)
        self.success_window: deque[bool] = deque(maxlen=config.curriculum.success_window)
        self._session_start = time.monotonic()
        self._last_time = self._session_start
        self._session_iterations = 0
        self._env_seconds = 0.0

    # -- set-up ---------------------------------------------------------------------------------
    def prepare(self) -> Trainer:
        """Build everything; with ``resume``, continue from the latest checkpoint."""
        cfg = self.config
        torch.set_num_threads(cfg.torch_threads)
        state: dict[str, Any] | None = None
        path = None
        if self.resume:
            path = checkpoints.latest_checkpoint(self.run_dir)
            data = checkpoints.read_checkpoint(path)
            state = data["infos"]["training"]
            self.start_iteration = int(data["iter"]) + 1
        else:
            torch.manual_seed(cfg.seed)
            self.run_dir.mkdir(parents=True, exist_ok=True)
            for stale in (curves.PROGRESS, curves.CURRICULUM_LOG):  # of a run never saved
                (self.run_dir / stale).unlink(missing_ok=True)
        if cfg.uses_curriculum:
            self.curriculum = (Curriculum.from_dict(state["curriculum"]) if state
                               else cfg.curriculum.build())
        env_kwargs: dict[str, Any] = {**cfg.env, "normalized_actions": True}
        if cfg.task == "dribble":
            env_kwargs["opponent"] = cfg.opponent
        if self.curriculum is not None:
            env_kwargs["curriculum"] = self.curriculum.to_dict()
        self.env = RslRlVecEnv(cfg.task, num_envs=cfg.num_envs, workers=cfg.workers,
                               seed=cfg.seed, **env_kwargs)
        with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints the models
            self.runner = _Runner(self.env, runner_config(cfg), str(self.run_dir), self._infos)
        self._quiet_rsl_rl()
        if state is not None and path is not None:
            self.runner.load(str(path))
            self._restore(state)
            # new episodes, not the first ones again
            self.env.reset_copies(cfg.seed + cfg.num_envs * self.start_iteration)
            for log in (curves.PROGRESS, curves.CURRICULUM_LOG):
                curves.truncate_rows(self.run_dir / log, self.start_iteration - 1)
            self.log(f"resumed {self.run_dir} from {path.name}: iteration "
                     f"{self.start_iteration + 1}, {self.steps:,} steps"
                     + (f", curriculum {curriculum_label(self.curriculum.state())}"
                        if self.curriculum else ""))
        elif self.curriculum is not None:
            self._log_curriculum(-1, "start")
        write_yaml(self.run_dir / curves.CONFIG, config_dict(cfg))
        hook = getattr(self.runner, "iteration_callbacks", None)
        if hook is None:
            raise RuntimeError("this rsl-rl-lib has no OnPolicyRunner.iteration_callbacks "
                               "(rsl-rl-lib 6.x has): the trainer cannot follow its iterations")
        hook.append(self._after_iteration)
        return self

    def _quiet_rsl_rl(self) -> None:
        """rsl-rl's per-iteration block off (unless asked for), and no git diff of rsl-rl's
        own sources in the run folder (the run card records this checkout's commit)."""
        logger = getattr(self.runner, "logger", None)
        if logger is None:
            return
        if hasattr(logger, "git_status_repos"):
            logger.git_status_repos = []
        if not self.config.rsl_rl_console:
            log = logger.log

            def quiet(*args: Any, **kwargs: Any) -> None:
                with contextlib.redirect_stdout(io.StringIO()):
                    log(*args, **kwargs)

            logger.log = quiet

    def _restore(self, state: dict[str, Any]) -> None:
        self.steps = int(state["steps"])
        self.wall_before = float(state["wall_seconds"])
        self.resumes = int(state.get("resumes", 0)) + 1
        self.window.extend(tuple(w) for w in state.get("window", []))  # type: ignore[misc]
        self.success_window.extend(bool(s) for s in state.get("success_window", []))
        if "torch_rng" in state:
            torch.set_rng_state(state["torch_rng"])

    def _infos(self) -> dict[str, Any]:
        """What a checkpoint carries beyond rsl-rl's own."""
        cfg = self.config
        return {
            "soccer_marl": {"task": cfg.task, "normalized_actions": True,
                            "activation": cfg.actor.activation},
            "training": {"steps": self.steps, "wall_seconds": self.wall_seconds,
                         "curriculum": self.curriculum.to_dict() if self.curriculum else None,
                         "window": [list(w) for w in self.window],
                         "success_window": list(self.success_window),
                         "resumes": self.resumes, "torch_rng": torch.get_rng_state(),
                         "config": config_dict(cfg)},
        }

    @property
    def wall_seconds(self) -> float:
        """Wall-clock of the whole run so far, over its sessions."""
        return self.wall_before + time.monotonic() - self._session_start

    # -- the loop -------------------------------------------------------------------------------
    def run(self) -> dict[str, Any]:
        """Train to the budget; the run card."""
        if self.runner is None:
            self.prepare()
        assert self.runner is not None and self.env is not None
        cfg = self.config
        left = cfg.iterations - self.start_iteration
        self._session_start = self._last_time = time.monotonic()
        self._apply_schedule()
        env_step = self.env.step

        def timed_step(actions: torch.Tensor) -> Any:
            start = time.perf_counter()
            try:
                return env_step(actions)
            finally:
                self._env_seconds += time.perf_counter() - start

        self.env.step = timed_step  # type: ignore[method-assign]
        if left > 0:
            self.log(f"training {cfg.task}: {cfg.iterations} iterations of {cfg.batch_size} "
                     f"steps ({cfg.num_envs} copies over {cfg.workers} workers), "
                     f"into {self.run_dir}")
            self.runner.learn(num_learning_iterations=left)
        return self._finish()

    def _after_iteration(self, runner: Any, it: int, loss: dict, stats: dict) -> None:
        """After PPO's update of iteration ``it``: episodes, curriculum, row, line, schedule."""
        assert self.env is not None
        cfg = self.config
        now = time.monotonic()
        iteration_seconds, self._last_time = now - self._last_time, now
        self._session_iterations += 1
        self.steps += cfg.batch_size
        success = SUCCESS[cfg.task]
        for e in self.env.drain_episodes():
            won = outcome_name(e) == success
            self.window.append((e["episode_return"], e["episode_steps"], won,
                                e["episode_seconds"]))
            self.success_window.append(won)
        if self.curriculum is not None:
            judged = (sum(self.success_window) / len(self.success_window)
                      if len(self.success_window) == self.success_window.maxlen else None)
            before = self.curriculum.state()
            if self.curriculum.advance(cfg.batch_size, judged):
                self.success_window.clear()
                self.env.set_curriculum(self.curriculum)
                reason = ("steps" if self.curriculum.mode == "steps" or judged is None
                          or judged < self.curriculum.promote_at else f"success {judged:.0%}")
                self._log_curriculum(it, reason, before)
        row = self._row(it, iteration_seconds)
        curves.append_row(self.run_dir / curves.PROGRESS, row)
        self._tensorboard(row, it)
        remaining = cfg.iterations - it - 1
        eta = (now - self._session_start) / self._session_iterations * remaining
        self.log(progress_line(row, cfg.iterations, cfg.iterations * cfg.batch_size, eta))
        self._apply_schedule()

    def _row(self, it: int, iteration_seconds: float) -> dict[str, Any]:
        window = list(self.window)
        finished = [w for w in window if w[2]]
        speed = None
        if self.config.task == "racing" and finished:
            from soccer_marl.evaluation.racing import FINISH_X_M

            speed = float(np.mean([FINISH_X_M / w[3] for w in finished if w[3] > 0]))
        mean = (lambda k: float(np.mean([w[k] for w in window]))) if window else (lambda k: None)
        assert self.runner is not None
        return {"iteration": it, "steps": self.steps, "wall_seconds": round(self.wall_seconds, 3),
                "steps_per_second": self.config.batch_size / max(iteration_seconds, 1e-9),
                "episodes": len(window), "mean_return": mean(0), "mean_length": mean(1),
                "success_rate": mean(2), "speed": speed,
                "learning_rate": float(self.runner.alg.learning_rate),
                "curriculum": self.curriculum.state() if self.curriculum else None}

    def _tensorboard(self, row: dict[str, Any], it: int) -> None:
        writer = getattr(getattr(self.runner, "logger", None), "writer", None)
        if writer is None:
            return
        for key in ("mean_return", "mean_length", "success_rate", "speed", "steps"):
            if row[key] is not None:
                writer.add_scalar(f"Train/{key}", row[key], it)
        if row["curriculum"]:
            for key in ("spawn_level", "spawn_scale", "opponent_spawn_scale"):
                writer.add_scalar(f"Curriculum/{key}", row["curriculum"][key], it)
            assert self.curriculum is not None
            writer.add_scalar("Curriculum/opponent_level", self.curriculum.opponent_level, it)

    def _log_curriculum(self, it: int, reason: str, before: dict[str, Any] | None = None
                        ) -> None:
        assert self.curriculum is not None
        state = self.curriculum.state()
        label = curriculum_label(state)
        curves.append_row(self.run_dir / curves.CURRICULUM_LOG,
                          {"iteration": it, "steps": self.steps, "reason": reason,
                           "label": label, "from": before, "to": state})
        if before is not None:
            self.log(f"curriculum at step {self.steps:,} ({reason}): "
                     f"{curriculum_label(before)} -> {label}")

    def _apply_schedule(self) -> None:
        """``schedule: linear``: learning rate and clip range at (1 - steps / budget) of their
        configured values for the next update."""
        ppo = self.config.algorithm
        if ppo.schedule != "linear" or self.runner is None:
            return
        fraction = max(1.0 - self.steps / self.config.total_steps, 0.0)
        alg = self.runner.alg
        alg.learning_rate = ppo.learning_rate * fraction
        for group in alg.optimizer.param_groups:
            group["lr"] = alg.learning_rate
        alg.clip_param = ppo.clip_param * fraction

    # -- the end --------------------------------------------------------------------------------
    def _finish(self) -> dict[str, Any]:
        from policies.loading import write_metadata

        assert self.runner is not None
        cfg = self.config
        final = checkpoints.latest_checkpoint(self.run_dir)
        meta = self._infos()["soccer_marl"]
        exports = export.export_all(self.runner.alg.get_policy(), self.run_dir, meta)
        write_metadata(self.run_dir, task=cfg.task, activation=cfg.actor.activation)
        rows = curves.read_rows(self.run_dir / curves.PROGRESS)
        last = rows[-1] if rows else {}
        wall = self.wall_seconds
        session = time.monotonic() - self._session_start
        session_steps = self._session_iterations * cfg.batch_size
        card = {
            "task": cfg.task, "seed": cfg.seed, "config": config_dict(cfg),
            "command": self.command, "git": git_state(), "versions": versions(),
            "iterations": int(last.get("iteration", -1)) + 1, "steps": self.steps,
            "wall_seconds": round(wall, 1), "wall_clock": duration(wall),
            "steps_per_second": round(self.steps / wall, 1) if wall > 0 else None,
            "last_session": {
                "steps": session_steps, "wall_seconds": round(session, 1),
                "steps_per_second": round(session_steps / session, 1) if session > 0 else None,
                "env_step_steps_per_second": (round(session_steps / self._env_seconds, 1)
                                              if self._env_seconds > 0 else None)},
            "resumes": self.resumes,
            "results": {k: last.get(k) for k in ("mean_return", "mean_length", "success_rate",
                                                  "speed", "episodes")},
            "curriculum": self.curriculum.state() if self.curriculum else None,
            "checkpoint": final.name, "exports": exports,
        }
        write_yaml(self.run_dir / RUN_CARD, card)
        self.log(f"done: {self.steps:,} steps in {duration(wall)} "
                 f"({card['steps_per_second']} steps/s); {final.name}, "
                 f"{exports['torchscript']}, {exports['onnx']} and {RUN_CARD} in {self.run_dir}")
        return card

    def close(self) -> None:
        """Stop the environment's workers."""
        if self.env is not None:
            self.env.close()
            self.env = None

    def __enter__(self) -> Trainer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def train(config: TrainConfig, run_dir: str | Path, resume: bool = False,
          command: str | None = None, log: Callable[[str], Any] = print) -> dict[str, Any]:
    """Train ``config`` in ``run_dir`` (continuing it with ``resume``); the run card."""
    from soccer_marl.workers import check_not_bootstrapping

    check_not_bootstrapping("training")
    with Trainer(config, run_dir, resume, command, log) as trainer:
        trainer.prepare()
        return trainer.run()
