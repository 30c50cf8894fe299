"""The trainer: rsl-rl's ``OnPolicyRunner`` (PPO) over :class:`RslRlVecEnv` with worker processes,
the dribble curriculum, a progress line, curves, checkpoints, resume, exports and the run card;
:func:`train` runs the Stable-Baselines3 learners too (:mod:`soccer_marl.training.sb3`).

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
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch
from rsl_rl.runners import OnPolicyRunner
from tensordict import TensorDict

from soccer_marl.adapters.rsl_rl import OBSERVATION_GROUP, RslRlVecEnv
from soccer_marl.console import counted
from soccer_marl.training import checkpoints, curves, export, warm_start
from soccer_marl.training.base import SUCCESS, WINDOW, BaseTrainer
from soccer_marl.training.config import (
    TrainConfig,
    config_dict,
    differences,
    load_config,
    runner_config,
)
from soccer_marl.training.run_card import write_yaml

__all__ = ["RESUMABLE", "SUCCESS", "WINDOW", "Trainer", "plan_run", "train"]

#: The folder of the learner's snapshots in a run folder, and the snapshot "self" plays.
SNAPSHOTS = "snapshots"
SELF_SNAPSHOT = "self.pt"

#: Config keys a resumed run may change: the budget and how it runs, not what it learns
#: (``collection`` between "workers" and "learner"; "overlapped" samples one update behind).
RESUMABLE = ("total_steps", "max_minutes", "workers", "save_interval", "torch_threads",
             "rsl_rl_console", "collection", "fused_optimizer")


class _Runner(OnPolicyRunner):
    """OnPolicyRunner whose checkpoints are written atomically and carry the trainer's state,
    and whose rollouts are sampled in the workers (``collection="workers"``,
    :meth:`RslRlVecEnv.rollout`; ``"overlapped"``: the next rollout runs beside PPO's update)
    unless rsl-rl's own per-step loop is asked for."""

    env: RslRlVecEnv

    def __init__(self, env: RslRlVecEnv, train_cfg: dict[str, Any], log_dir: str,
                 infos: Callable[[], dict[str, Any]], collection: str = "workers",
                 seed: int = 0, stop: Callable[[], bool] = lambda: False) -> None:
        self._infos = infos
        self._stop = stop  # asked after every iteration: end the run there
        self.collection = collection
        self.seed = seed
        self.learn_seconds: float | None = None  # the last iteration's returns and update
        super().__init__(env, train_cfg, log_dir=log_dir, device="cpu")

    def learn(self, num_learning_iterations: int, init_at_random_ep_len: bool = False) -> None:
        """rsl-rl's loop (update, callbacks, logging, checkpoints) with the rollout collected
        in one :meth:`RslRlVecEnv.rollout` per iteration; with ``collection="overlapped"`` the
        next iteration's rollout is started, with the actor as it is, before this iteration's
        update, so that the workers collect while the learner updates (each rollout is then
        sampled by the policy one update behind the one it trains; PPO's ratio and clipping are
        taken against the log-probabilities it was sampled with)."""
        if self.collection == "learner":
            super().learn(num_learning_iterations, init_at_random_ep_len)
            return
        if self.is_distributed or init_at_random_ep_len:
            raise ValueError(f"collection {self.collection!r} trains on one device from fresh "
                             f"episodes")
        self.alg.train_mode()
        self.logger.init_logging_writer()
        start_it = 0 if self.current_learning_iteration is None else \
            self.current_learning_iteration + 1
        total_it = start_it + num_learning_iterations
        steps = self.cfg["num_steps_per_env"]
        try:
            for it in range(start_it, total_it):
                start = time.time()
                with torch.inference_mode():
                    if it == start_it or self.collection != "overlapped":
                        self.env.rollout_start(self.alg.actor, steps, seed=self._seed(it))
                    rollout = self.env.rollout_finish()
                    if self.collection == "overlapped" and it + 1 < total_it:
                        self.env.rollout_start(self.alg.actor, steps, seed=self._seed(it + 1))
                    last = self._store(rollout)
                    collect_time = time.time() - start
                    start = time.time()
                    self.alg.compute_returns(last)
                loss_dict, stats_dict = self.alg.update()
                learn_time = self.learn_seconds = time.time() - start
                self.current_learning_iteration = it
                for callback in self.iteration_callbacks:
                    callback(self, it, loss_dict, stats_dict)
                self.logger.log(it=it, start_it=start_it, total_it=total_it,
                                collect_time=collect_time, learn_time=learn_time,
                                loss_dict=loss_dict, stats_dict=stats_dict)
                if self.logger.writer is not None and it % self.cfg["save_interval"] == 0:
                    self.save(os.path.join(self.logger.log_dir, f"model_{it}.pt"))
                if self._stop():
                    if self.collection == "overlapped" and it + 1 < total_it:
                        self.env.rollout_finish()  # the next rollout, never learnt from
                    break
            if self.logger.writer is not None and self.current_learning_iteration is not None:
                self.save(os.path.join(self.logger.log_dir,
                                       f"model_{self.current_learning_iteration}.pt"))
        except BaseException:
            self.logger.abort_logging_writer()
            raise
        self.logger.stop_logging_writer()

    def _seed(self, it: int) -> int:
        """The workers' sampling seed for iteration ``it``'s rollout."""
        return (self.seed * 100_003 + it) * 64

    def _store(self, rollout: Any) -> Any:
        """A rollout into PPO's storage, step by step as ``PPO.act`` and
        ``PPO.process_env_step`` would have stored it (values from one batched critic pass,
        time-outs bootstrapped); the observation after it."""
        alg = self.alg
        steps = self.cfg["num_steps_per_env"]
        n = self.env.num_envs
        flat = rollout.observations[:steps].reshape(steps * n, -1)
        values = alg.critic(TensorDict({OBSERVATION_GROUP: flat}, batch_size=[steps * n]))
        values = values.reshape(steps, n, -1)
        for t in range(steps):
            transition = alg.transition
            transition.hidden_states = (alg.actor.get_hidden_state(),
                                        alg.critic.get_hidden_state())
            transition.observations = rollout.group(t)
            transition.actions = rollout.actions[t]
            transition.values = values[t]
            transition.actions_log_prob = rollout.log_probs[t]
            transition.distribution_params = tuple(p[t] for p in rollout.distribution_params)
            extras = {"time_outs": rollout.time_outs[t], "log": rollout.logs[t]}
            step_dict = alg.process_env_step(rollout.group(t + 1), rollout.rewards[t],
                                             rollout.dones[t], extras)
            self.logger.process_env_step(rollout.dones[t], extras, step_dict)
        return rollout.group(steps)

    def save(self, path: str, infos: dict | None = None) -> None:
        data = self.alg.save()
        data["iter"] = self.current_learning_iteration
        data["infos"] = {**self._infos(), **(infos or {})}
        checkpoints.save_checkpoint(path, data)


def plan_run(task: str, config_path: str | Path | None, overrides: dict[str, Any],
             out: str | Path | None, resume: str | Path | None, algo: str | None = None
             ) -> tuple[TrainConfig, Path, bool]:
    """(config, run folder, resuming) from the command's options, checked before any work:
    a fresh run needs a folder without a run in it; ``resume`` needs a run folder whose config
    matches ``config_path`` (when given) except for :data:`RESUMABLE` keys. ``algo`` (None:
    the config's) picks the default config ``train/<algo>-<task>.yaml`` and must be the
    config's."""
    if resume is None:
        default = f"{algo or 'ppo'}-{task}"
        config = load_config(config_path or f"train/{default}.yaml", **overrides)
        _check_task(config, task, config_path)
        _check_algo(config, algo, config_path or f"train/{default}.yaml")
        run_dir = Path(out) if out is not None else (
            Path("runs/train") / f"{Path(config_path or default).stem}-seed{config.seed}")
        if any(checkpoints.checkpoints(run_dir, suffix) for suffix in checkpoints.SUFFIXES):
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
    _check_algo(saved, algo, run_dir / curves.CONFIG)
    changed = differences(saved, wanted, ignore=RESUMABLE)
    if "overlapped" in (saved.collection, wanted.collection) and \
            saved.collection != wanted.collection:  # one update of lag, or none: what it learns
        changed.insert(0, f"collection: {saved.collection!r} != {wanted.collection!r}")
    if changed:
        more = f" (and {len(changed) - 1} more)" if len(changed) > 1 else ""
        raise ValueError(f"{run_dir} was trained with a different config: {changed[0]}{more}; "
                         f"resume it without --config, or with the config it was started with")
    checkpoints.latest_checkpoint(run_dir, ".pt" if saved.algo == "ppo" else ".zip")
    return wanted, run_dir, True


def _check_task(config: TrainConfig, task: str, source: Any) -> None:
    if config.task != task:
        raise ValueError(f"{source} is a {config.task} config, not {task}")


def _check_algo(config: TrainConfig, algo: str | None, source: Any) -> None:
    if algo is not None and config.algo != algo:
        raise ValueError(f"{source} is a {config.algo} config, not {algo} (--algo {algo}); "
                         f"give a {algo} config or leave --algo out")


def _zero_output(actor: Any) -> None:
    """A residual learner starts as its base: the actor's last linear layer set to zero, so
    its mean correction is zero for every observation (its Gaussian still explores)."""
    last = [m for m in actor.mlp.modules() if isinstance(m, torch.nn.Linear)][-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.zero_()


class Trainer(BaseTrainer):
    """One PPO training run on rsl-rl (fresh, or resumed from its folder's latest checkpoint).

    ``prepare()`` builds the environment and the runner and loads the checkpoint; ``run()``
    trains to the budget and writes the exports and the run card; ``close()`` stops the
    workers (also on leaving a ``with`` block).
    """

    def __init__(self, config: TrainConfig, run_dir: str | Path, resume: bool = False,
                 command: str | None = None, log: Callable[[str], Any] = print) -> None:
        super().__init__(config, run_dir, resume, command, log)
        self.env: RslRlVecEnv | None = None
        self.runner: _Runner | None = None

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
            self._start_fresh()
        self._make_curriculum(state)
        self.env = RslRlVecEnv(cfg.task, num_envs=cfg.num_envs, workers=cfg.workers,
                               seed=cfg.seed, both_seats=cfg.both_seats, **self._env_kwargs())
        with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints the models
            self.runner = _Runner(self.env, runner_config(cfg), str(self.run_dir), self._infos,
                                  collection=cfg.collection, seed=cfg.seed,
                                  stop=self.out_of_time)
        self._quiet_rsl_rl()
        if state is None and cfg.init_policy is not None:
            warm_start.start_from_policy(self.runner.alg.actor, self.runner.alg.critic,
                                         cfg.init_policy, cfg.env.get("action_base"),
                                         cfg.actor.activation)
        elif state is None and cfg.env.get("action_base") is not None:
            _zero_output(self.runner.alg.actor)
        if state is not None and path is not None:
            self.runner.load(str(path))
            self._restore(state)
            # new episodes, not the first ones again
            self.env.reset_copies(cfg.seed + cfg.num_envs * self.start_iteration)
            self._resumed(path)
        elif self.curriculum is not None:
            self._log_curriculum(-1, "start")
        if cfg.plays_self:  # the learner's snapshot plays "self" from the first rollout on
            self._snapshot_self()
            if self.curriculum is not None and self.curriculum.opponent_stage == "mixture":
                self.env.reset_copies(cfg.seed + cfg.num_envs * self.start_iteration)
        self._pair_seats()
        self._set_fused()  # after loading: the config's choice, not the checkpoint's
        write_yaml(self.run_dir / curves.CONFIG, config_dict(cfg))
        hook = getattr(self.runner, "iteration_callbacks", None)
        if hook is None:
            raise RuntimeError("this rsl-rl-lib has no OnPolicyRunner.iteration_callbacks "
                               "(rsl-rl-lib 6.x has): the trainer cannot follow its iterations")
        hook.append(self._after_iteration)
        return self

    def _set_fused(self) -> None:
        """rsl-rl's Adam stepping with torch's fused kernel (``fused_optimizer``) or its
        default one: the same update; a loaded optimiser state carries the flag it was saved
        with, so it is set after loading."""
        assert self.runner is not None
        for group in self.runner.alg.optimizer.param_groups:
            group["fused"] = True if self.config.fused_optimizer else None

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

    def _infos(self) -> dict[str, Any]:
        """What a checkpoint carries beyond rsl-rl's own."""
        return {"soccer_marl": self._metadata(), "training": self._training_state()}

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
        # the time spent collecting, for the run card's rate inside the environment
        self.env.step = self._timed(self.env.step)  # type: ignore[method-assign]
        for name in ("rollout_start", "rollout_finish"):  # what the loop waits on
            setattr(self.env, name, self._timed(getattr(self.env, name)))
        if left > 0:
            self.log(f"training {cfg.task}: {counted(cfg.iterations, 'iteration')} of "
                     f"{cfg.batch_size} steps ({counted(cfg.num_envs, 'copy', 'copies')} over "
                     f"{counted(cfg.workers, 'worker')}), "
                     f"into {self.run_dir}")
            self.runner.learn(num_learning_iterations=left)
        return self._finish()

    def _timed(self, method: Callable[..., Any]) -> Callable[..., Any]:
        """``method``, adding the seconds it takes to ``_env_seconds``."""

        def timed(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                self._env_seconds += time.perf_counter() - start

        return timed

    def _after_iteration(self, runner: Any, it: int, loss: dict, stats: dict) -> None:
        """After PPO's update of iteration ``it``: episodes, curriculum, row, line, schedule."""
        assert self.env is not None
        writer = getattr(getattr(self.runner, "logger", None), "writer", None)
        self._end_iteration(it, self.env.drain_episodes(),
                            None if writer is None else writer.add_scalar)
        if self.config.plays_self and (it + 1) % self.config.self_snapshot_every == 0:
            self._snapshot_self()
        self._apply_schedule()

    def _snapshot_self(self) -> None:
        """The actor now, as TorchScript (written atomically), becomes the league member the
        curriculum's mixture plays as "self" in every copy, from each copy's next episode."""
        assert self.runner is not None and self.env is not None
        path = self.run_dir / SNAPSHOTS / SELF_SNAPSHOT
        path.parent.mkdir(parents=True, exist_ok=True)
        export.export_torchscript(self.runner.alg.get_policy(), path, self._metadata())
        self.env.set_opponent(str(path), league=True)

    def _update_seconds(self) -> float | None:
        return None if self.runner is None else self.runner.learn_seconds

    def _push_curriculum(self) -> None:
        assert self.env is not None and self.curriculum is not None
        self.env.set_curriculum(self.curriculum)
        self._pair_seats()

    def _pair_seats(self) -> None:
        """At the curriculum's last stage the seat pairs (``both_seats``) play the learner
        against itself, both seats learning."""
        assert self.env is not None
        c = self.curriculum
        if (self.config.both_seats and c is not None and not self.env.both_seats
                and c.opponent_level == len(c.opponent_stages) - 1):
            self.env.play_both_seats(True)
            self.log(f"{self.config.both_seats} copies now play the learner against itself, "
                     f"both seats learning")

    def _learning_rate(self) -> float:
        assert self.runner is not None
        return float(self.runner.alg.learning_rate)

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
        exports = export.export_all(self.runner.alg.get_policy(), self.run_dir,
                                    self._metadata())
        write_metadata(self.run_dir, task=cfg.task, activation=cfg.actor.activation,
                       action_base=cfg.env.get("action_base"))
        return self._write_card(final, exports)

    def close(self) -> None:
        """Stop the environment's workers."""
        if self.env is not None:
            self.env.close()
            self.env = None


def train(config: TrainConfig, run_dir: str | Path, resume: bool = False,
          command: str | None = None, log: Callable[[str], Any] = print,
          progress: bool = True) -> dict[str, Any]:
    """Train ``config`` in ``run_dir`` (continuing it with ``resume``) with its algorithm: PPO
    on rsl-rl (:class:`Trainer`) or a Stable-Baselines3 learner
    (:class:`soccer_marl.training.sb3.Sb3Trainer`); the run card. ``log`` takes every line
    printed; ``progress=False`` leaves out the line per iteration (the start, the curriculum's
    changes and the end are still logged; ``progress.jsonl`` has every iteration)."""
    from soccer_marl.workers import check_not_bootstrapping

    check_not_bootstrapping("training")
    trainer_class: Callable[..., Any] = Trainer
    if config.algo != "ppo":
        _check_sb3(config.algo)
        from soccer_marl.training.sb3 import Sb3Trainer

        trainer_class = Sb3Trainer
    with trainer_class(config, run_dir, resume, command, log) as trainer:
        trainer.progress = progress
        trainer.prepare()
        return trainer.run()


def _check_sb3(algo: str) -> None:
    """ValueError in one line when the packages ``algo`` learns with are not installed."""
    import importlib.util

    for package, name in (("stable_baselines3", "stable-baselines3"),
                          ("sb3_contrib", "sb3-contrib")):
        if (package == "stable_baselines3" or algo == "trpo") and \
                importlib.util.find_spec(package) is None:
            raise ValueError(f"--algo {algo} needs {name}, which is not installed: "
                             f"pip install -e '.[clients]' (stable-baselines3, sb3-contrib)")
