"""The Stable-Baselines3 trainer: TRPO (sb3-contrib), DDPG and SAC (stable-baselines3) over SB3
vector environments of :class:`~soccer_marl.envs.single_agent.SingleAgentEnv`, with what the
rsl-rl trainer has (:mod:`soccer_marl.training.base`): the configs, the dribble curriculum, the
progress line and rows, TensorBoard, atomic checkpoints, ``--resume``, the run card and the
TorchScript and ONNX exports.

The copies run in this process (``workers: 0``, ``DummyVecEnv``) or one per process
(``SubprocVecEnv``, started with "spawn"); ``actor.obs_normalization`` puts SB3's
``VecNormalize`` over them (observations only, clipped to ``obs_clip``). One ``model.learn``
runs the whole budget: a callback ends an iteration (``num_envs * num_steps_per_env`` steps)
when the next rollout is about to start past its last step, so its updates are done, and at the
end of training. A run folder holds what a PPO run's does, with SB3's checkpoints::

    model_<it>.zip      SB3's model.save (policy, optimisers, step count) with an entry
                        soccer_marl.json: the policy's metadata, VecNormalize's statistics
                        and the trainer's state (steps, wall-clock, curriculum, windows,
                        random states); every save_interval iterations and at the end
    replay_<it>.pkl     DDPG and SAC: the replay buffer of the latest checkpoint, written
                        before its model_<it>.zip (older ones are removed after it)

Every file is written through a temporary file and ``os.replace``. ``--resume`` continues from
the latest checkpoint that is complete (for DDPG and SAC: whose replay buffer is there): the step
count, the optimisers, the replay buffer, the normaliser, the curriculum, the wall-clock; the
copies start new episodes (seeded from the iteration). The policy files (``policy.pt``,
``policy.onnx``, and the checkpoints themselves) load with :func:`policies.loading.load_policy`:
the deterministic actor (TRPO's mean, DDPG's actor, SAC's tanh-squashed mean) behind the
observation normaliser.
"""

from __future__ import annotations

import base64
import functools
import json
import math
import re
import time
import zipfile
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from rsl_rl.utils import resolve_nn_activation
from stable_baselines3 import DDPG as _DDPG
from stable_baselines3 import SAC
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import configure
from stable_baselines3.common.noise import (
    ActionNoise,
    NormalActionNoise,
    OrnsteinUhlenbeckActionNoise,
)
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.utils import update_learning_rate
from stable_baselines3.common.vec_env import (
    DummyVecEnv,
    SubprocVecEnv,
    VecEnv,
    VecEnvWrapper,
    VecNormalize,
)
from stable_baselines3.td3.policies import TD3Policy

from policies.loading import METADATA_KEY, SB3_EXTRA
from policies.networks import (
    SB3_ON_POLICY,
    SB3_SAC,
    SB3_TD3,
    ObservationNormalizer,
    build_sb3_actor,
)
from soccer_marl.console import counted
from soccer_marl.envs.infos import episode_log
from soccer_marl.envs.single_agent import SingleAgentEnv
from soccer_marl.files import atomic_path
from soccer_marl.training import checkpoints, curves, export
from soccer_marl.training.base import BaseTrainer
from soccer_marl.training.config import OFF_POLICY, DDPGConfig, TrainConfig, config_dict
from soccer_marl.training.run_card import STACK, write_yaml

#: The checkpoints' suffix (SB3's zip archives).
SUFFIX = ".zip"
REPLAY = re.compile(r"^replay_(\d+)\.pkl$")
#: How SubprocVecEnv starts its processes (as the rsl-rl adapter's workers).
START_METHOD = "spawn"
#: The actor's layout in each algorithm's policy (policies.networks).
LAYOUTS = {"trpo": SB3_ON_POLICY, "ddpg": SB3_TD3, "sac": SB3_SAC}
#: Finished episodes kept for the trainer between iterations (the oldest are dropped).
EPISODE_BUFFER = 10_000
#: Keys SB3's vector environments add to a finished episode's info.
_VEC_INFO_KEYS = ("terminal_observation", "TimeLimit.truncated")
#: The version of the soccer_marl.json entry's layout.
FORMAT = 1


# -- DDPG as the original had it -----------------------------------------------------------------
class DDPGPolicy(TD3Policy):
    """SB3's DDPG/TD3 policy with the original DDPG's options: ``layer_norm`` (LayerNorm after
    every hidden layer of the actor and the critic, before the activation) and ``critic_l2``
    (L2 weight decay on the critic's hidden-layer weights, not its biases or output layer)."""

    def __init__(self, *args: Any, layer_norm: bool = False, critic_l2: float = 0.0,
                 **kwargs: Any) -> None:
        self.layer_norm = layer_norm
        self.critic_l2 = critic_l2
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor: Any = None) -> Any:
        actor = super().make_actor(features_extractor)
        if self.layer_norm:
            actor.mu = torch.nn.Sequential(*create_mlp(
                actor.features_dim, get_action_dim(self.action_space), actor.net_arch,
                actor.activation_fn, squash_output=True,
                post_linear_modules=[torch.nn.LayerNorm])).to(self.device)
        return actor

    def make_critic(self, features_extractor: Any = None) -> Any:
        critic = super().make_critic(features_extractor)
        if self.layer_norm:
            inputs = critic.q_networks[0][0].in_features
            critic.q_networks = []
            for index in range(critic.n_critics):
                q_net = torch.nn.Sequential(*create_mlp(
                    inputs, 1, self.critic_kwargs["net_arch"], self.activation_fn,
                    post_linear_modules=[torch.nn.LayerNorm])).to(self.device)
                critic.add_module(f"qf{index}", q_net)
                critic.q_networks.append(q_net)
        return critic

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        if self.critic_l2 > 0:
            hidden = {id(linear.weight) for q_net in self.critic.q_networks
                      for linear in [m for m in q_net if isinstance(m, torch.nn.Linear)][:-1]}
            params = list(self.critic.parameters())
            self.critic.optimizer = self.optimizer_class(
                [{"params": [p for p in params if id(p) in hidden],
                  "weight_decay": self.critic_l2},
                 {"params": [p for p in params if id(p) not in hidden]}],
                lr=lr_schedule(1), **self.optimizer_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {**super()._get_constructor_parameters(), "layer_norm": self.layer_norm,
                "critic_l2": self.critic_l2}


class DDPG(_DDPG):
    """SB3's DDPG with a learning rate of the critic's own (``critic_learning_rate``; the
    original's 1e-3 beside the actor's 1e-4): SB3 sets one rate for both before every update."""

    def __init__(self, *args: Any, critic_learning_rate: float | None = None,
                 **kwargs: Any) -> None:
        self.critic_learning_rate = critic_learning_rate
        super().__init__(*args, **kwargs)

    def _update_learning_rate(self, optimizers: Any) -> None:
        super()._update_learning_rate(optimizers)
        if self.critic_learning_rate is not None:
            update_learning_rate(self.critic.optimizer, self.critic_learning_rate)
            self.logger.record("train/critic_learning_rate", self.critic_learning_rate)


def algorithm_class(algo: str) -> Any:
    """The SB3 class that learns ``algo``."""
    if algo == "trpo":
        from sb3_contrib import TRPO

        return TRPO
    return {"ddpg": DDPG, "sac": SAC}[algo]


def _noise(settings: DDPGConfig, size: int) -> ActionNoise | None:
    """DDPG's exploration: SB3 has no parameter-space noise, so action-space noise of
    ``noise_std`` (actions in [-1, 1])."""
    mean, sigma = np.zeros(size), np.full(size, settings.noise_std)
    if settings.noise == "normal":
        return NormalActionNoise(mean, sigma)
    if settings.noise == "ornstein-uhlenbeck":
        return OrnsteinUhlenbeckActionNoise(mean, sigma, theta=settings.noise_theta)
    return None


def build_model(config: TrainConfig, venv: VecEnv) -> Any:
    """A new SB3 model of ``config``'s algorithm and settings on ``venv``, seeded (torch,
    numpy and the copies: copy ``i`` starts from ``seed + i``)."""
    s = config.settings
    activation = type(resolve_nn_activation(config.actor.activation))
    common = {"learning_rate": s.learning_rate, "gamma": s.gamma, "seed": config.seed,
              "device": "cpu", "verbose": 0}
    if config.algo == "trpo":
        net_arch = {"pi": list(config.actor.hidden_dims), "vf": list(config.critic.hidden_dims)}
        return algorithm_class("trpo")(
            "MlpPolicy", venv, n_steps=config.num_steps_per_env, batch_size=s.batch_size,
            cg_max_steps=s.cg_max_steps, cg_damping=s.cg_damping,
            line_search_shrinking_factor=s.line_search_shrinking_factor,
            line_search_max_iter=s.line_search_max_iter, n_critic_updates=s.n_critic_updates,
            gae_lambda=s.gae_lambda, normalize_advantage=s.normalize_advantage,
            target_kl=s.target_kl, sub_sampling_factor=s.sub_sampling_factor,
            policy_kwargs={"net_arch": net_arch, "activation_fn": activation,
                           "log_std_init": math.log(config.actor.init_std)}, **common)
    net_arch = {"pi": list(config.actor.hidden_dims), "qf": list(config.critic.hidden_dims)}
    common.update(buffer_size=s.buffer_size, learning_starts=s.learning_starts,
                  batch_size=s.batch_size, tau=s.tau, train_freq=(s.train_freq, "step"),
                  gradient_steps=s.gradient_steps)
    if config.algo == "ddpg":
        return DDPG(DDPGPolicy, venv, action_noise=_noise(s, get_action_dim(venv.action_space)),
                    critic_learning_rate=s.critic_learning_rate,
                    policy_kwargs={"net_arch": net_arch, "activation_fn": activation,
                                   "layer_norm": s.layer_norm, "critic_l2": s.critic_l2},
                    **common)
    return SAC("MlpPolicy", venv, ent_coef=s.ent_coef, target_entropy=s.target_entropy,
               target_update_interval=s.target_update_interval,
               policy_kwargs={"net_arch": net_arch, "activation_fn": activation}, **common)


# -- the environment -------------------------------------------------------------------------------
class EpisodeRecorder(VecEnvWrapper):
    """Keeps the final infos of the episodes that end (flat, numeric:
    :mod:`soccer_marl.envs.infos`) for the trainer, and the seconds the copies take to step."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        self.episodes: deque[dict[str, float]] = deque(maxlen=EPISODE_BUFFER)
        self.seconds = 0.0
        self._started = 0.0

    def reset(self) -> Any:
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        self._started = time.perf_counter()
        self.venv.step_async(actions)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        self.seconds += time.perf_counter() - self._started
        for done, info in zip(dones, infos, strict=True):
            if done:
                self.episodes.append({k: v for k, v in info.items() if k not in _VEC_INFO_KEYS})
        return obs, rewards, dones, infos

    def drain(self) -> list[dict[str, float]]:
        """The episodes finished since the last call, oldest first."""
        episodes = list(self.episodes)
        self.episodes.clear()
        return episodes


def make_vec_env(config: TrainConfig, env_kwargs: dict[str, Any]
                 ) -> tuple[VecEnv, EpisodeRecorder]:
    """``config.num_envs`` copies of the task (in this process with ``workers: 0``, else one
    per process), the recorder of their episodes, and ``VecNormalize`` over them when the
    config normalises observations. Returns (the outermost vector env, the recorder)."""
    factory = functools.partial(SingleAgentEnv, task=config.task, **env_kwargs)
    factories = [factory] * config.num_envs
    venv: VecEnv = (SubprocVecEnv(factories, start_method=START_METHOD) if config.workers
                    else DummyVecEnv(factories))
    recorder = EpisodeRecorder(venv)
    if not config.actor.obs_normalization:
        return recorder, recorder
    settings = config.settings
    return VecNormalize(recorder, norm_obs=True, norm_reward=False, clip_obs=settings.obs_clip,
                        gamma=settings.gamma), recorder


# -- checkpoints -----------------------------------------------------------------------------------
def replay_path(run_dir: str | Path, iteration: int) -> Path:
    """Where the replay buffer of iteration ``iteration``'s checkpoint goes."""
    return Path(run_dir) / f"replay_{iteration}.pkl"


def save_checkpoint(model: Any, path: str | Path, extra: dict[str, Any],
                    replay: Path | None = None) -> None:
    """``model.save`` to ``path`` with ``extra`` as its ``soccer_marl.json`` entry, and first
    (off-policy) its replay buffer to ``replay``: each atomically."""
    if replay is not None:
        with atomic_path(replay) as tmp:
            model.save_replay_buffer(tmp)
    with atomic_path(path) as tmp:
        model.save(tmp)
        with zipfile.ZipFile(tmp, "a") as archive:
            archive.writestr(SB3_EXTRA, json.dumps(extra))


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """A checkpoint's ``soccer_marl.json`` entry, the torch random state decoded; ValueError in
    one line when it is not a soccer-marl SB3 checkpoint."""
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as archive:
            names = archive.namelist()
            extra = json.loads(archive.read(SB3_EXTRA)) if SB3_EXTRA in names else None
    except (OSError, zipfile.BadZipFile, ValueError) as exc:
        raise ValueError(f"checkpoint {path} cannot be read: {' '.join(str(exc).split())[:200]}"
                         ) from None
    if not (isinstance(extra, dict) and isinstance(extra.get("training"), dict)
            and "iteration" in extra):
        raise ValueError(f"checkpoint {path} is not a soccer-marl training checkpoint: it lacks "
                         f"{SB3_EXTRA} with the trainer's state")
    training = extra["training"]
    training["torch_rng"] = torch.frombuffer(bytearray(base64.b64decode(training["torch_rng"])),
                                             dtype=torch.uint8)
    return extra


def latest_checkpoint(run_dir: str | Path, off_policy: bool) -> tuple[int, Path]:
    """(iteration, path) of the latest checkpoint a run can continue from (off-policy: one whose
    replay buffer is there); ValueError when there is none."""
    found = checkpoints.checkpoints(run_dir, SUFFIX)
    if off_policy:
        found = {it: p for it, p in found.items() if replay_path(run_dir, it).is_file()}
    if not found:
        needs = " with its replay_<iteration>.pkl" if off_policy else ""
        raise ValueError(f"{run_dir} holds no checkpoint (model_<iteration>{SUFFIX}{needs}) to "
                         f"resume from")
    return max(found), found[max(found)]


# -- the trainer -----------------------------------------------------------------------------------
class _Iterations(BaseCallback):
    """Ends the trainer's iterations between rollouts (after their updates) and at the end;
    stops the learning at the first step after ``stop()`` has said so."""

    def __init__(self, between: Callable[[], None], stop: Callable[[], bool]) -> None:
        super().__init__()
        self._between = between
        self._stop = stop

    def _on_step(self) -> bool:
        return not self._stop()

    def _on_rollout_start(self) -> None:
        self._between()

    def _on_training_end(self) -> None:
        self._between()


class Sb3Trainer(BaseTrainer):
    """One TRPO, DDPG or SAC training run (fresh, or resumed from its folder's latest complete
    checkpoint). ``prepare()`` builds the copies and the model (or loads the checkpoint);
    ``run()`` trains to the budget and writes the exports and the run card; ``close()`` stops the
    copies (also on leaving a ``with`` block)."""

    packages = (*STACK, "stable-baselines3", "sb3-contrib", "gymnasium")

    def __init__(self, config: TrainConfig, run_dir: str | Path, resume: bool = False,
                 command: str | None = None, log: Callable[[str], Any] = print) -> None:
        if config.algo not in LAYOUTS:
            raise ValueError(f"Sb3Trainer learns {sorted(LAYOUTS)}, not {config.algo!r}")
        super().__init__(config, run_dir, resume, command, log)
        self.venv: VecEnv | None = None
        self.recorder: EpisodeRecorder | None = None
        self.model: Any = None
        self._iteration = 0  # the next iteration to end
        self._off_policy = config.algo in OFF_POLICY

    # -- set-up ---------------------------------------------------------------------------------
    def prepare(self) -> Sb3Trainer:
        """Build everything; with ``resume``, continue from the latest complete checkpoint."""
        cfg = self.config
        torch.set_num_threads(cfg.torch_threads)
        extra: dict[str, Any] | None = None
        if self.resume:
            last, path = latest_checkpoint(self.run_dir, self._off_policy)
            extra = read_checkpoint(path)
            self.start_iteration = last + 1
        else:
            self._start_fresh()
        self._make_curriculum(extra["training"] if extra else None)
        self.venv, self.recorder = make_vec_env(cfg, self._env_kwargs())
        if extra is not None:
            # loading seeds torch, numpy and the copies with the config's seed: restore after
            self.model = algorithm_class(cfg.algo).load(path, env=self.venv, device="cpu")
            if self._off_policy:
                self.model.load_replay_buffer(replay_path(self.run_dir, last))
            self._restore_normalizer(extra.get("observation_normalizer"))
            self._restore(extra["training"])
            np.random.set_state(_numpy_state(extra["training"]["numpy_rng"]))
            # new episodes, not the first ones again
            self.venv.seed(cfg.seed + cfg.num_envs * self.start_iteration)
            self._resumed(path)
        else:
            self.model = build_model(cfg, self.venv)
            if self.curriculum is not None:
                self._log_curriculum(-1, "start")
        self._iteration = self.start_iteration
        self.model.set_logger(configure(str(self.run_dir), ["tensorboard"]))
        write_yaml(self.run_dir / curves.CONFIG, config_dict(cfg))
        return self

    def _normalizer(self) -> VecNormalize | None:
        return self.venv if isinstance(self.venv, VecNormalize) else None

    def _restore_normalizer(self, spec: dict[str, Any] | None) -> None:
        venv = self._normalizer()
        if venv is not None and spec is not None:
            venv.obs_rms.mean = np.asarray(spec["mean"], dtype=np.float64)
            venv.obs_rms.var = np.asarray(spec["var"], dtype=np.float64)
            venv.obs_rms.count = float(spec["count"])

    def _extra(self, iteration: int) -> dict[str, Any]:
        """A checkpoint's ``soccer_marl.json``: the policy's metadata and observation
        normaliser (read by policies.loading) and the trainer's state."""
        state = self._training_state()
        state["torch_rng"] = base64.b64encode(state["torch_rng"].numpy().tobytes()).decode()
        name, keys, pos, has_gauss, cached = np.random.get_state()
        state["numpy_rng"] = [name, keys.tolist(), pos, has_gauss, cached]
        venv = self._normalizer()
        normalizer = None if venv is None else {
            "mean": venv.obs_rms.mean.tolist(), "var": venv.obs_rms.var.tolist(),
            "count": float(venv.obs_rms.count), "epsilon": venv.epsilon,
            "clip": venv.clip_obs}
        return {"format": FORMAT, "algo": self.config.algo, "iteration": iteration,
                METADATA_KEY: self._metadata(), "observation_normalizer": normalizer,
                "training": state}

    # -- the loop -------------------------------------------------------------------------------
    def run(self) -> dict[str, Any]:
        """Train to the budget; the run card."""
        if self.model is None:
            self.prepare()
        cfg = self.config
        budget = cfg.iterations * cfg.batch_size
        self._session_start = self._last_time = time.monotonic()
        if self.model.num_timesteps < budget:
            self.log(f"training {cfg.task} with {cfg.algo}: "
                     f"{counted(cfg.iterations, 'iteration')} of "
                     f"{cfg.batch_size} steps ({counted(cfg.num_envs, 'copy', 'copies')} over "
                     f"{counted(cfg.workers, 'worker')}), into {self.run_dir}")
            self.model.learn(total_timesteps=budget - self.model.num_timesteps,
                             callback=_Iterations(self._between_rollouts,
                                                  lambda: self.stopped_by_time), log_interval=None,
                             reset_num_timesteps=False)
        return self._finish()

    def _between_rollouts(self) -> None:
        """End every iteration whose steps are all collected and learnt from."""
        assert self.recorder is not None
        cfg = self.config
        logger = self.model.logger
        while self.model.num_timesteps >= (self._iteration + 1) * cfg.batch_size:
            it = self._iteration
            episodes = self.recorder.drain()
            self._end_iteration(it, episodes, lambda tag, value, _: logger.record(tag, value))
            for key, value in episode_log(episodes).items():
                logger.record(key, value)
            logger.dump(step=it)
            stopping = self.out_of_time()  # asked every iteration: the card's "stopped"
            if it % cfg.save_interval == 0 or it == cfg.iterations - 1 or stopping:
                self._save(it)
            self._iteration += 1

    def _save(self, iteration: int) -> None:
        replay = replay_path(self.run_dir, iteration) if self._off_policy else None
        save_checkpoint(self.model, checkpoints.checkpoint_path(self.run_dir, iteration, SUFFIX),
                        self._extra(iteration), replay)
        if replay is not None:  # the older buffers belong to checkpoints no longer the latest
            for old in self.run_dir.glob("replay_*.pkl"):
                match = REPLAY.match(old.name)
                if match and int(match.group(1)) < iteration:
                    old.unlink(missing_ok=True)

    def _push_curriculum(self) -> None:
        assert self.venv is not None
        self.venv.env_method("set_curriculum", self.curriculum)

    def _learning_rate(self) -> float:
        return float(self.model.lr_schedule(self.model._current_progress_remaining))

    # -- the end --------------------------------------------------------------------------------
    def actor(self) -> tuple[torch.nn.Module, int]:
        """The model's deterministic actor behind the observation normaliser (as
        ``policies.loading`` rebuilds it from a checkpoint) and its observation size."""
        venv = self._normalizer()
        normalizer = None if venv is None else ObservationNormalizer(
            venv.obs_rms.mean, venv.obs_rms.var, venv.epsilon, venv.clip_obs)
        module, inputs, _ = build_sb3_actor(self.model.policy.state_dict(),
                                            LAYOUTS[self.config.algo],
                                            self.config.actor.activation, normalizer)
        return module, inputs

    def _collected_seconds(self) -> float:
        return 0.0 if self.recorder is None else self.recorder.seconds

    def _finish(self) -> dict[str, Any]:
        from policies.loading import write_metadata

        assert self.recorder is not None
        cfg = self.config
        _, final = latest_checkpoint(self.run_dir, self._off_policy)
        module, inputs = self.actor()
        exports = export.export_network(module, inputs, self.run_dir, self._metadata())
        write_metadata(self.run_dir, task=cfg.task, activation=cfg.actor.activation,
                       action_base=cfg.env.get("action_base"))
        return self._write_card(final, exports)

    def close(self) -> None:
        """Stop the copies (and their processes)."""
        if self.venv is not None:
            self.venv.close()
            self.venv = None


def _numpy_state(saved: list[Any]) -> tuple[Any, ...]:
    name, keys, pos, has_gauss, cached = saved
    return name, np.asarray(keys, dtype=np.uint32), int(pos), int(has_gauss), float(cached)
