"""What every trainer keeps the same way, whatever learns: the run folder, the episode windows,
the dribble curriculum, the per-iteration row, progress line and TensorBoard figures, the
trainer's state in a checkpoint and the run card.

:class:`BaseTrainer` holds it; the rsl-rl trainer (:class:`soccer_marl.training.trainer.Trainer`)
and the Stable-Baselines3 one (:class:`soccer_marl.training.sb3.Sb3Trainer`) add the learner,
its environment and its checkpoints. A subclass ends each iteration with
:meth:`BaseTrainer._end_iteration` (the episodes the iteration finished in), pushes curriculum
changes to its copies in :meth:`BaseTrainer._push_curriculum` and writes the run card with
:meth:`BaseTrainer._write_card`.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import torch

from soccer_marl.curriculum import Curriculum
from soccer_marl.envs.infos import outcome_name
from soccer_marl.training import curves
from soccer_marl.training.config import TrainConfig, config_dict
from soccer_marl.training.console import curriculum_label, duration, progress_line
from soccer_marl.training.run_card import RUN_CARD, STACK, git_state, versions, write_yaml

#: The outcome that counts as a success, by task.
SUCCESS = {"racing": "finished", "dribble": "dribbled", "game": "goal"}
#: Finished episodes the progress figures are means over (the latest).
WINDOW = 100

T = TypeVar("T", bound="BaseTrainer")
#: ``add(tag, value, iteration)``: where a trainer's TensorBoard figures go.
AddScalar = Callable[[str, float, int], Any]


class BaseTrainer:
    """The bookkeeping of one training run (fresh, or resumed from its folder)."""

    #: The packages whose versions the run card records.
    packages: tuple[str, ...] = STACK

    #: log the line per iteration (``train(progress=False)``: only the start, the
    #: curriculum's changes and the end)
    progress: bool = True

    def __init__(self, config: TrainConfig, run_dir: str | Path, resume: bool = False,
                 command: str | None = None, log: Callable[[str], Any] = print) -> None:
        self.config = config
        self.run_dir = Path(run_dir)
        self.resume = resume
        self.command = command
        self.log = log
        self.curriculum: Curriculum | None = None
        self.start_iteration = 0
        self.steps = 0
        self.wall_before = 0.0  # wall-clock of earlier sessions (before a resume)
        self.resumes = 0
        self.stopped_by_time = False  # the run ended at its max_minutes, not its steps
        self.window: deque[tuple[float, float, bool, float]] = deque(maxlen=WINDOW)
        self.success_window: deque[bool] = deque(maxlen=config.curriculum.success_window)
        self.stage_episodes = 0  # episodes finished since the curriculum's last change
        self._session_start = time.monotonic()
        self._last_time = self._session_start
        self._session_iterations = 0
        self._env_seconds = 0.0
        self._env_seconds_seen = 0.0  # the environment's seconds at the last iteration's end
        # the checkout this session trains with, read now: edits made while it runs do not
        # change what it runs; the run's first session's (from the checkpoint) goes on the card
        self.git_session = git_state()
        self.git_first = self.git_session

    # -- set-up ---------------------------------------------------------------------------------
    def _start_fresh(self) -> None:
        """A new run: the folder, without the logs of an earlier run that never saved."""
        self.run_dir.mkdir(parents=True, exist_ok=True)
        for stale in (curves.PROGRESS, curves.CURRICULUM_LOG):
            (self.run_dir / stale).unlink(missing_ok=True)

    def _make_curriculum(self, state: Mapping[str, Any] | None) -> None:
        """The run's curriculum (when the config uses one): the checkpoint's, else a new one."""
        cfg = self.config
        if cfg.uses_curriculum:
            self.curriculum = (Curriculum.from_dict(state["curriculum"]) if state
                               else cfg.curriculum.build())

    def _env_kwargs(self) -> dict[str, Any]:
        """What every copy of the environment is built with."""
        cfg = self.config
        env_kwargs: dict[str, Any] = {**cfg.env, "normalized_actions": True}
        if cfg.task != "racing":
            env_kwargs["opponent"] = cfg.opponent
        if self.curriculum is not None:
            env_kwargs["curriculum"] = self.curriculum.to_dict()
        if cfg.plays_self:  # until the trainer's first snapshot of the learner, before any
            env_kwargs["league_opponent"] = "frozen"  # rollout (Trainer._snapshot_self)
        return env_kwargs

    def _restore(self, state: Mapping[str, Any]) -> None:
        """The trainer's state from a checkpoint (:meth:`_training_state`)."""
        self.steps = int(state["steps"])
        self.wall_before = float(state["wall_seconds"])
        self.resumes = int(state.get("resumes", 0)) + 1
        self.git_first = state.get("git", self.git_session)
        self.window.extend(tuple(w) for w in state.get("window", []))  # type: ignore[misc]
        self.success_window.extend(bool(s) for s in state.get("success_window", []))
        self.stage_episodes = int(state.get("stage_episodes", 0))
        if "torch_rng" in state:
            torch.set_rng_state(state["torch_rng"])

    def _resumed(self, checkpoint: Path) -> None:
        """After restoring ``checkpoint``: drop the logs' later rows (they are done again) and
        say where the run goes on."""
        for log in (curves.PROGRESS, curves.CURRICULUM_LOG):
            curves.truncate_rows(self.run_dir / log, self.start_iteration - 1)
        self.log(f"resumed {self.run_dir} from {checkpoint.name}: iteration "
                 f"{self.start_iteration + 1}, {self.steps:,} steps"
                 + (f", curriculum {curriculum_label(self.curriculum.state())}"
                    if self.curriculum else ""))

    def _metadata(self) -> dict[str, Any]:
        """The policy's metadata (``policies.loading``'s fields)."""
        cfg = self.config
        meta = {"task": cfg.task, "normalized_actions": True, "activation": cfg.actor.activation}
        if cfg.env.get("action_base") is not None:  # a residual learner: its base goes along
            meta["action_base"] = cfg.env["action_base"]
        return meta

    def _training_state(self) -> dict[str, Any]:
        """What a checkpoint carries of the trainer: steps, wall-clock, curriculum, windows,
        torch's random state, the config."""
        cfg = self.config
        return {"steps": self.steps, "wall_seconds": self.wall_seconds,
                "curriculum": self.curriculum.to_dict() if self.curriculum else None,
                "window": [list(w) for w in self.window],
                "success_window": list(self.success_window),
                "stage_episodes": self.stage_episodes,
                "resumes": self.resumes, "torch_rng": torch.get_rng_state(),
                "git": self.git_first, "config": config_dict(cfg)}

    @property
    def wall_seconds(self) -> float:
        """Wall-clock of the whole run so far, over its sessions."""
        return self.wall_before + time.monotonic() - self._session_start

    def out_of_time(self) -> bool:
        """Whether the run has used its ``max_minutes`` (over all its sessions); logged once."""
        limit = self.config.max_minutes
        if limit is None or self.wall_seconds < limit * 60:
            return False
        if not self.stopped_by_time:
            self.stopped_by_time = True
            self.log(f"stopping at {self.steps:,} steps: max_minutes ({limit:g}) reached")
        return True

    # -- one iteration --------------------------------------------------------------------------
    def _push_curriculum(self) -> None:
        """Send the changed curriculum to every copy of the environment."""
        raise NotImplementedError

    def _learning_rate(self) -> float:
        """The learner's (actor's) learning rate now."""
        raise NotImplementedError

    def _end_iteration(self, it: int, episodes: Sequence[Mapping[str, float]],
                       add_scalar: AddScalar | None) -> dict[str, Any]:
        """Iteration ``it`` is done (its update included) and finished ``episodes`` (final
        infos): the windows, the curriculum, the progress row, TensorBoard and the line."""
        cfg = self.config
        now = time.monotonic()
        iteration_seconds, self._last_time = now - self._last_time, now
        self._session_iterations += 1
        self.steps += cfg.batch_size
        success = SUCCESS[cfg.task]
        for e in episodes:
            won = outcome_name(e) == success
            self.window.append((e["episode_return"], e["episode_steps"], won,
                                e["episode_seconds"]))
            self.success_window.append(won)
        self.stage_episodes += len(episodes)
        if self.curriculum is not None:
            judged = (sum(self.success_window) / len(self.success_window)
                      if len(self.success_window) == self.success_window.maxlen else None)
            before = self.curriculum.state()
            if self.curriculum.advance(cfg.batch_size, judged):
                self.success_window.clear()
                self.stage_episodes = 0
                self._push_curriculum()
                reason = ("steps" if self.curriculum.mode == "steps" or judged is None
                          or judged < self.curriculum.promote_at else f"success {judged:.0%}")
                self._log_curriculum(it, reason, before)
        env_seconds, update = self._collected_seconds(), self._update_seconds()
        row = {**self._row(it, iteration_seconds),
               "stage_episodes": self.stage_episodes,
               "iteration_seconds": round(iteration_seconds, 4),
               "env_seconds": round(env_seconds - self._env_seconds_seen, 4),
               "update_seconds": None if update is None else round(update, 4)}
        self._env_seconds_seen = env_seconds
        curves.append_row(self.run_dir / curves.PROGRESS, row)
        if add_scalar is not None:
            self._tensorboard(row, it, add_scalar)
        remaining = cfg.iterations - it - 1
        eta = (now - self._session_start) / self._session_iterations * remaining
        if self.progress:
            self.log(self._progress_line(row, eta))
        return row

    def _collected_seconds(self) -> float:
        """Seconds spent in the environment this session so far (its steps or rollouts, the
        transfers from the workers included)."""
        return self._env_seconds

    def _update_seconds(self) -> float | None:
        """Seconds of the last iteration's learning update, where the learner reports it."""
        return None

    def _progress_line(self, row: dict[str, Any], eta: float) -> str:
        """The iteration's line (:func:`~soccer_marl.training.console.progress_line`)."""
        cfg = self.config
        return progress_line(row, cfg.iterations, cfg.iterations * cfg.batch_size, eta)

    def _row(self, it: int, iteration_seconds: float) -> dict[str, Any]:
        window = list(self.window)
        finished = [w for w in window if w[2]]
        speed = None
        if self.config.task == "racing" and finished:
            from soccer_marl.evaluation.racing import FINISH_X_M

            speed = float(np.mean([FINISH_X_M / w[3] for w in finished if w[3] > 0]))
        mean = (lambda k: float(np.mean([w[k] for w in window]))) if window else (lambda k: None)
        return {"iteration": it, "steps": self.steps, "wall_seconds": round(self.wall_seconds, 3),
                "steps_per_second": self.config.batch_size / max(iteration_seconds, 1e-9),
                "episodes": len(window), "mean_return": mean(0), "mean_length": mean(1),
                "success_rate": mean(2), "speed": speed,
                "learning_rate": float(self._learning_rate()),
                "curriculum": self.curriculum.state() if self.curriculum else None}

    def _tensorboard(self, row: dict[str, Any], it: int, add_scalar: AddScalar) -> None:
        for key in ("mean_return", "mean_length", "success_rate", "speed", "steps"):
            if row[key] is not None:
                add_scalar(f"Train/{key}", row[key], it)
        if row["curriculum"]:
            for key in ("spawn_level", "spawn_scale", "opponent_spawn_scale"):
                add_scalar(f"Curriculum/{key}", row["curriculum"][key], it)
            assert self.curriculum is not None
            add_scalar("Curriculum/opponent_level", self.curriculum.opponent_level, it)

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

    # -- the end --------------------------------------------------------------------------------
    def _write_card(self, final: Path, exports: dict[str, str]) -> dict[str, Any]:
        """Write the run card (``run.yaml``) of a run whose last checkpoint is ``final``."""
        cfg = self.config
        rows = curves.read_rows(self.run_dir / curves.PROGRESS)
        last = rows[-1] if rows else {}
        wall = self.wall_seconds
        session = time.monotonic() - self._session_start
        session_steps = self._session_iterations * cfg.batch_size
        env_seconds = self._collected_seconds()
        card = {
            "task": cfg.task, "seed": cfg.seed, "config": config_dict(cfg),
            "command": self.command, "git": self.git_first,
            **({"git_last_session": self.git_session}
               if self.git_session != self.git_first else {}),
            "versions": versions(self.packages),
            "iterations": int(last.get("iteration", -1)) + 1, "steps": self.steps,
            "wall_seconds": round(wall, 1), "wall_clock": duration(wall),
            "steps_per_second": round(self.steps / wall, 1) if wall > 0 else None,
            "last_session": {
                "steps": session_steps, "wall_seconds": round(session, 1),
                "steps_per_second": round(session_steps / session, 1) if session > 0 else None,
                "env_step_steps_per_second": (round(session_steps / env_seconds, 1)
                                              if env_seconds > 0 else None)},
            "resumes": self.resumes,
            "stopped": "max_minutes" if self.stopped_by_time else "total_steps",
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
        """Stop the environment's copies and workers."""
        raise NotImplementedError

    def __enter__(self: T) -> T:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
