"""The schema of a training config (``configs/train/*.yaml``) and its mapping onto rsl-rl.

A config is a :class:`TrainConfig`: dataclass defaults, overridden by the YAML file, then by the
command line. A key that is not in the schema is an error naming the closest known key; wrong
types and values are errors naming the key (:class:`soccer_marl.config.ConfigError`).

:func:`runner_config` turns a config into the dict ``rsl_rl.runners.OnPolicyRunner`` takes
(rsl-rl-lib 5.x and 6.x: ``algorithm`` with ``class_name: PPO``, ``actor`` and ``critic`` as
``MLPModel`` with their own ``obs_normalization``, the actor's ``distribution_cfg`` a
``GaussianDistribution``). rsl-rl-lib 2-4 took ``policy: {class_name: ActorCritic, ...}`` and
``empirical_normalization`` instead and are not supported. rsl-rl's PPO has a fixed or a
KL-adaptive learning rate; ``schedule: linear`` (the paper's, OpenAI Baselines') is done by the
trainer: rsl-rl runs "fixed" and the trainer sets the learning rate and the clip range to
``(1 - steps / total_steps)`` times their start values before every update.

``algo`` picks the learner: ``ppo`` (rsl-rl, the block ``algorithm``) or one of
Stable-Baselines3's ``trpo`` (sb3-contrib), ``ddpg`` and ``sac``, each with its own block of the
same name (:class:`TRPOConfig`, :class:`DDPGConfig`, :class:`SACConfig`); a config that sets the
block of another algorithm is an error, and :func:`config_dict` writes only the block that
applies.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from soccer_marl.config import ConfigError, check_keys, load, read_yaml, to_dict
from soccer_marl.curriculum import SELF, Curriculum

#: The tasks a run can learn (the game's trainer is yet to come).
TASKS = ("racing", "dribble", "game")
#: The learners: PPO on rsl-rl, the others on Stable-Baselines3 (TRPO from sb3-contrib).
ALGORITHMS = ("ppo", "trpo", "ddpg", "sac")
#: The config block that holds each algorithm's settings.
ALGORITHM_BLOCKS = {"ppo": "algorithm", "trpo": "trpo", "ddpg": "ddpg", "sac": "sac"}
#: The off-policy learners (a replay buffer, updates every ``train_freq`` steps).
OFF_POLICY = ("ddpg", "sac")
#: rsl-rl's activation names (``rsl_rl.utils.resolve_nn_activation``).
ACTIVATIONS = ("elu", "selu", "relu", "crelu", "lrelu", "tanh", "sigmoid", "softplus", "gelu",
               "swish", "mish", "identity")
#: The observation group of :class:`soccer_marl.adapters.rsl_rl.RslRlVecEnv`.
OBSERVATION_GROUP = "policy"


@dataclass(frozen=True)
class NetConfig:
    """An MLP (rsl-rl ``MLPModel``) and, for the actor, its Gaussian."""

    hidden_dims: tuple[int, ...] = (64, 64)
    activation: str = "tanh"
    obs_normalization: bool = True  # running mean and std of the observations
    init_std: float = 1.0  # actor only: the Gaussian's starting std (1.0: log-std 0)
    std_type: Literal["scalar", "log"] = "log"  # actor only: how the std is learnt

    def validate(self) -> None:
        if not self.hidden_dims or any(d < 1 for d in self.hidden_dims):
            raise ValueError("hidden_dims must be one or more positive layer sizes")
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"activation {self.activation!r} is not one of {list(ACTIVATIONS)}")
        if not self.init_std > 0:
            raise ValueError("init_std must be positive")


@dataclass(frozen=True)
class PPOConfig:
    """rsl-rl's PPO settings; ``schedule: linear`` anneals the learning rate and the clip range
    to zero over the run (done by the trainer)."""

    learning_rate: float = 3e-4
    schedule: Literal["fixed", "adaptive", "linear"] = "fixed"
    desired_kl: float = 0.01  # adaptive schedule: the KL the learning rate steers to
    num_learning_epochs: int = 5
    num_mini_batches: int = 4
    clip_param: float = 0.2
    gamma: float = 0.99
    lam: float = 0.95
    entropy_coef: float = 0.0
    value_loss_coef: float = 1.0
    use_clipped_value_loss: bool = True
    max_grad_norm: float = 1.0
    normalize_advantage_per_mini_batch: bool = False

    def validate(self) -> None:
        for name in ("learning_rate", "clip_param", "max_grad_norm", "desired_kl"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive")
        if self.num_learning_epochs < 1 or self.num_mini_batches < 1:
            raise ValueError("num_learning_epochs and num_mini_batches must be at least 1")
        for name in ("gamma", "lam"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"{name} must be in [0, 1]")
        if self.entropy_coef < 0 or self.value_loss_coef < 0:
            raise ValueError("entropy_coef and value_loss_coef must be non-negative")


@dataclass(frozen=True)
class Sb3Config:
    """What every Stable-Baselines3 learner takes (the observation normaliser is SB3's
    ``VecNormalize``, on with ``actor.obs_normalization``)."""

    learning_rate: float = 3e-4
    gamma: float = 0.99
    obs_clip: float = 10.0  # normalised observations are clipped to +-obs_clip

    def validate(self) -> None:
        if not self.learning_rate > 0 or not self.obs_clip > 0:
            raise ValueError("learning_rate and obs_clip must be positive")
        if not 0 <= self.gamma <= 1:
            raise ValueError("gamma must be in [0, 1]")


@dataclass(frozen=True)
class TRPOConfig(Sb3Config):
    """sb3-contrib's TRPO (defaults: sb3-contrib's); its rollout is ``num_steps_per_env``
    steps per copy."""

    learning_rate: float = 1e-3  # the value function's Adam (the policy steps by the KL bound)
    batch_size: int = 128  # the value function's minibatch
    n_critic_updates: int = 10  # epochs of value-function minibatches per batch
    target_kl: float = 0.01  # the KL bound of each policy step
    cg_max_steps: int = 15  # conjugate-gradient iterations
    cg_damping: float = 0.1
    line_search_shrinking_factor: float = 0.8
    line_search_max_iter: int = 10
    gae_lambda: float = 0.95
    normalize_advantage: bool = True
    sub_sampling_factor: int = 1  # every k-th step of the batch for the Fisher-vector products

    def validate(self) -> None:
        super().validate()
        for name in ("batch_size", "n_critic_updates", "cg_max_steps", "line_search_max_iter",
                     "sub_sampling_factor"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1")
        if not self.target_kl > 0 or not self.cg_damping >= 0:
            raise ValueError("target_kl must be positive and cg_damping non-negative")
        if not 0 < self.line_search_shrinking_factor < 1:
            raise ValueError("line_search_shrinking_factor must be in (0, 1)")
        if not 0 <= self.gae_lambda <= 1:
            raise ValueError("gae_lambda must be in [0, 1]")


@dataclass(frozen=True)
class OffPolicyConfig(Sb3Config):
    """What DDPG and SAC share: the replay buffer and the update schedule."""

    buffer_size: int = 1_000_000  # transitions the replay buffer holds
    learning_starts: int = 100  # steps (all copies) of uniform random actions before updates
    batch_size: int = 256  # the minibatch of every gradient step
    tau: float = 0.005  # the target networks' soft-update rate
    train_freq: int = 1  # steps per copy between updates
    gradient_steps: int = 1  # gradient steps per update (-1: one per step collected)

    def validate(self) -> None:
        super().validate()
        for name in ("buffer_size", "batch_size", "train_freq"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1")
        if self.learning_starts < 0:
            raise ValueError("learning_starts must be non-negative")
        if self.gradient_steps < -1:
            raise ValueError("gradient_steps must be -1 (one per step collected) or more")
        if not 0 < self.tau <= 1:
            raise ValueError("tau must be in (0, 1]")


@dataclass(frozen=True)
class DDPGConfig(OffPolicyConfig):
    """Stable-Baselines3's DDPG (defaults: SB3's), with the original's separate critic
    learning rate, critic L2 and layer norm. SB3 has no parameter-space noise: exploration is
    Gaussian (``normal``) or Ornstein-Uhlenbeck action noise of ``noise_std`` (actions in
    [-1, 1])."""

    learning_rate: float = 1e-3  # the actor's Adam
    critic_learning_rate: float = 1e-3  # the critic's Adam
    critic_l2: float = 0.0  # L2 weight decay of the critic's hidden-layer weights
    layer_norm: bool = False  # LayerNorm after every hidden layer of actor and critic
    noise: Literal["normal", "ornstein-uhlenbeck", "none"] = "normal"
    noise_std: float = 0.1
    noise_theta: float = 0.15  # ornstein-uhlenbeck: the pull back to zero

    def validate(self) -> None:
        super().validate()
        if not self.critic_learning_rate > 0:
            raise ValueError("critic_learning_rate must be positive")
        if self.critic_l2 < 0 or self.noise_std < 0 or self.noise_theta < 0:
            raise ValueError("critic_l2, noise_std and noise_theta must be non-negative")


@dataclass(frozen=True)
class SACConfig(OffPolicyConfig):
    """Stable-Baselines3's SAC (defaults: SB3's)."""

    ent_coef: str | float = "auto"  # "auto" (learnt), "auto_<start>" or a fixed value
    target_entropy: str | float = "auto"  # "auto": minus the action count
    target_update_interval: int = 1  # gradient steps between target updates

    def validate(self) -> None:
        super().validate()
        if isinstance(self.ent_coef, str):
            ok = self.ent_coef == "auto"
            if self.ent_coef.startswith("auto_"):
                try:
                    ok = float(self.ent_coef[len("auto_"):]) > 0
                except ValueError:
                    ok = False
            if not ok:
                raise ValueError(f"ent_coef must be 'auto', 'auto_<start value>' or a "
                                 f"positive number, got {self.ent_coef!r}")
        elif not self.ent_coef > 0:
            raise ValueError("ent_coef must be positive")
        if isinstance(self.target_entropy, str) and self.target_entropy != "auto":
            raise ValueError(f"target_entropy must be 'auto' or a number, got "
                             f"{self.target_entropy!r}")
        if self.target_update_interval < 1:
            raise ValueError("target_update_interval must be at least 1")


@dataclass(frozen=True)
class CurriculumConfig:
    """The dribble curriculum (:class:`soccer_marl.curriculum.Curriculum`'s schedule fields)."""

    mode: Literal["steps", "success"] = "steps"
    spawn_steps: tuple[int, ...] = (300_000, 600_000, 1_000_000)
    spawn_scales: tuple[float, ...] = (0.2, 0.6, 1.0, 1.2)
    opponent_spawn_scales: tuple[float, ...] = (1.0, 0.85, 0.7, 0.6)
    opponent_steps: tuple[int, ...] = (1_400_000,)
    opponent_stages: tuple[str, ...] = ("frozen", "scripted")
    promote_at: float = 0.6
    min_steps_per_level: int = 0
    max_steps_per_level: int = 0  # success mode: move up after this many steps anyway (0: never)
    league_match: bool = True  # the league and mixture stages play matches (tournament's terms)
    mixture: dict[str, float] = field(default_factory=dict)  # stage "mixture": spec -> weight
    #: success mode: finished episodes the success rate is judged over (the latest ones)
    success_window: int = 100

    def validate(self) -> None:
        self.build().validate()
        if self.success_window < 1:
            raise ValueError("success_window must be at least 1")

    def build(self) -> Curriculum:
        """A fresh :class:`Curriculum` with this schedule, at step 0."""
        data = {k: v for k, v in dataclasses.asdict(self).items()
                if k != "success_window"}
        return Curriculum(**data)


@dataclass(frozen=True)
class TrainConfig:
    """One training run: the task, its environment, the copies and workers, the learner and its
    settings, the budget, checkpoints and the dribble curriculum."""

    task: Literal["racing", "dribble", "game"] = "racing"
    #: the learner: "ppo" (rsl-rl, settings in ``algorithm``), "trpo", "ddpg" or "sac"
    #: (Stable-Baselines3, settings in the block of that name)
    algo: Literal["ppo", "trpo", "ddpg", "sac"] = "ppo"
    #: overrides of the task's environment config (``configs/env/<task>.yaml`` keys)
    env: dict[str, Any] = field(default_factory=dict)
    opponent: str = "curriculum"  # dribble: "curriculum" (its stages), "frozen", "scripted"
    seed: int = 0
    num_envs: int = 8  # copies of the environment
    workers: int = 2  # processes the copies are split over (0: all in the trainer's process)
    total_steps: int = 200_000  # policy steps over all copies (the budget)
    #: a budget of wall-clock minutes over all of the run's sessions as well: training stops
    #: after the first iteration that ends past it (checkpoint, exports and run card as at the
    #: end of the steps; the card says ``stopped: max_minutes``). None: the steps alone
    max_minutes: float | None = None
    #: steps per copy per iteration (PPO's and TRPO's rollout; for DDPG and SAC the unit of the
    #: progress line and of save_interval, a multiple of train_freq)
    num_steps_per_env: int = 64
    save_interval: int = 10  # iterations between checkpoints (and one at the end)
    torch_threads: int = 1  # the learner's threads (the workers use the cores)
    rsl_rl_console: bool = False  # print rsl-rl's own block per iteration as well (ppo only)
    #: ppo: who samples the actions while collecting: "workers" (each worker process rolls
    #: out its copies with a copy of the actor, no round trip per step) or "learner"
    #: (rsl-rl's own loop: one round trip to the workers per vector step), the same algorithm;
    #: "overlapped": as "workers", the next rollout collected during PPO's update by the
    #: policy from before it (one update behind: PPO's ratio is taken against it)
    collection: Literal["workers", "overlapped", "learner"] = "workers"
    #: ppo: torch's fused Adam (the whole step in one kernel; the same algorithm, a shorter
    #: update on the CPU) in place of rsl-rl's default Adam
    fused_optimizer: bool = False
    #: ppo, dribble: with a curriculum mixture naming "self", the learner's snapshot it plays
    #: is refreshed every this many iterations (``snapshots/self.pt`` in the run folder)
    self_snapshot_every: int = 10
    #: ppo, dribble with a curriculum: at its last stage the last this many copies (an even
    #: number) are seat pairs, the learner against itself with both seats' experience
    #: collected (0: none)
    both_seats: int = 0
    #: ppo: the actor starts from this trained policy (a shipped name such as ppo-dribble, or
    #: a TorchScript export) instead of fresh weights; the critic starts fresh
    #: (``soccer_marl.training.warm_start``). None: fresh weights
    init_policy: str | None = None
    actor: NetConfig = field(default_factory=NetConfig)
    critic: NetConfig = field(default_factory=NetConfig)
    algorithm: PPOConfig = field(default_factory=PPOConfig)
    trpo: TRPOConfig = field(default_factory=TRPOConfig)
    ddpg: DDPGConfig = field(default_factory=DDPGConfig)
    sac: SACConfig = field(default_factory=SACConfig)
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)

    def validate(self) -> None:
        if self.seed < 0:
            raise ValueError("seed must be non-negative")
        for name in ("num_envs", "total_steps", "num_steps_per_env", "save_interval",
                     "torch_threads"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1")
        if self.workers < 0:
            raise ValueError("workers must be non-negative")
        if self.max_minutes is not None and self.max_minutes <= 0:
            raise ValueError(f"max_minutes must be positive (minutes) or null, got "
                             f"{self.max_minutes!r}")
        if self.max_minutes is not None and self.algo == "ppo" and self.collection == "learner":
            raise ValueError("max_minutes needs collection 'workers' or 'overlapped': rsl-rl's "
                             "own loop (collection 'learner') cannot be stopped between "
                             "iterations")
        if self.collection not in ("workers", "overlapped", "learner"):
            raise ValueError(f"collection must be 'workers', 'overlapped' or 'learner', got "
                             f"{self.collection!r}")
        if self.workers > self.num_envs:
            raise ValueError(f"workers ({self.workers}) must not exceed num_envs "
                             f"({self.num_envs})")
        if self.algo == "ppo" and self.algorithm.num_mini_batches > self.batch_size:
            raise ValueError(f"algorithm.num_mini_batches ({self.algorithm.num_mini_batches}) "
                             f"exceeds the batch of {self.batch_size} steps")
        if self.algo != "ppo":
            self._validate_sb3()
        if self.task == "dribble" and self.opponent not in ("curriculum", "frozen", "scripted"):
            raise ValueError(f"opponent {self.opponent!r} is not 'curriculum', 'frozen' or "
                             f"'scripted'")
        if self.task == "game" and not (isinstance(self.opponent, str) and self.opponent):
            raise ValueError(f"opponent {self.opponent!r} is not 'curriculum' or a game "
                             f"policy's name")
        if self.self_snapshot_every < 1:
            raise ValueError("self_snapshot_every must be at least 1")
        if self.init_policy is not None and (self.algo != "ppo"
                                             or not isinstance(self.init_policy, str)):
            raise ValueError(f"init_policy must be a policy name or file, with algo ppo; got "
                             f"{self.init_policy!r} with algo {self.algo!r}")
        if self.both_seats:
            if self.both_seats < 0 or self.both_seats % 2 or self.both_seats > self.num_envs:
                raise ValueError(f"both_seats must be an even number of copies up to num_envs "
                                 f"({self.num_envs}), got {self.both_seats}")
            if self.algo != "ppo" or not self.uses_curriculum:
                raise ValueError("both_seats needs the PPO trainer and a dribble curriculum "
                                 "(the seats pair up at its last stage)")
        if self.plays_self and self.algo != "ppo":
            raise ValueError(f"the curriculum's mixture names {SELF!r} (snapshots of the "
                             f"learner), which only the PPO trainer keeps; {self.algo} cannot")
        if "normalized_actions" in self.env:
            raise ValueError("env.normalized_actions is fixed to true for training (policies "
                             "act in [-1, 1], policies.loading's convention)")
        if self.env.get("action_base") is not None and "action_limits" in self.env:
            raise ValueError("env.action_base with env.action_limits: a residual learner's "
                             "files load on the default limits; leave action_limits out")

    def _validate_sb3(self) -> None:
        """What the Stable-Baselines3 learners cannot do."""
        if self.workers not in (0, self.num_envs):
            raise ValueError(f"workers ({self.workers}) must be 0 or num_envs ({self.num_envs}) "
                             f"for {self.algo}: SB3's SubprocVecEnv runs one copy per process")
        if self.rsl_rl_console:
            raise ValueError(f"rsl_rl_console is rsl-rl's (algo ppo), not {self.algo}'s")
        for name, default in (("collection", "workers"), ("fused_optimizer", False)):
            if getattr(self, name) != default:
                raise ValueError(f"{name} is the rsl-rl trainer's (algo ppo), not "
                                 f"{self.algo}'s")
        for name in ("activation", "obs_normalization"):
            if getattr(self.actor, name) != getattr(self.critic, name):
                raise ValueError(f"actor.{name} and critic.{name} must be the same for "
                                 f"{self.algo} (SB3 takes one for both)")
        if self.algo == "trpo":
            if self.actor.std_type != "log":
                raise ValueError("actor.std_type must be 'log' for trpo (SB3 learns a log-std)")
            if self.trpo.batch_size > self.batch_size:
                raise ValueError(f"trpo.batch_size ({self.trpo.batch_size}) exceeds the batch "
                                 f"of {self.batch_size} steps")
        if self.algo in OFF_POLICY:
            train_freq = self.settings.train_freq  # type: ignore[union-attr]
            if self.num_steps_per_env % train_freq:
                raise ValueError(f"num_steps_per_env ({self.num_steps_per_env}) must be a "
                                 f"multiple of {self.algo}.train_freq ({train_freq}): "
                                 f"iterations end between updates")

    @property
    def settings(self) -> PPOConfig | TRPOConfig | DDPGConfig | SACConfig:
        """The block of settings of the config's algorithm."""
        return getattr(self, ALGORITHM_BLOCKS[self.algo])

    @property
    def batch_size(self) -> int:
        """Steps collected per iteration."""
        return self.num_envs * self.num_steps_per_env

    @property
    def iterations(self) -> int:
        """Iterations the budget takes (the last one may pass ``total_steps``)."""
        return -(-self.total_steps // self.batch_size)

    @property
    def uses_curriculum(self) -> bool:
        return self.task in ("dribble", "game") and self.opponent == "curriculum"

    @property
    def plays_self(self) -> bool:
        """Whether the curriculum's mixture stage plays snapshots of the learner."""
        return (self.uses_curriculum and "mixture" in self.curriculum.opponent_stages
                and self.curriculum.mixture.get(SELF, 0) > 0)


# -- reading ------------------------------------------------------------------------------------
def load_config(path: str | Path | None = None, **overrides: Any) -> TrainConfig:
    """The config at ``path`` (a file, or a shipped name like ``train/ppo-racing.yaml``) with
    ``overrides`` (top-level keys) applied; ConfigError naming the file and the key if wrong."""
    where = str(path) if path is not None else "train config"
    data = read_yaml(path) if path is not None else {}
    check_keys(TrainConfig, data, where)
    _check_blocks({**data, **overrides}, where)
    try:
        return load(TrainConfig, None, **{**data, **overrides})
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _check_blocks(data: dict[str, Any], source: str) -> None:
    """ConfigError when ``data`` sets the settings block of an algorithm it does not train."""
    algo = data.get("algo", "ppo")
    if algo not in ALGORITHMS:
        return  # the schema names the allowed values
    for other, block in ALGORITHM_BLOCKS.items():
        if other != algo and block in data:
            raise ConfigError(f"{source}: {block!r} holds {other}'s settings, but the config "
                              f"trains {algo} (algo: {algo}); {algo}'s go under "
                              f"{ALGORITHM_BLOCKS[algo]!r}")


def config_dict(config: TrainConfig) -> dict[str, Any]:
    """The config as plain YAML-ready data (tuples as lists), with the settings block of its
    own algorithm only."""
    data = _plain(to_dict(config))
    for algo, block in ALGORITHM_BLOCKS.items():
        if algo != config.algo:
            del data[block]
    return data


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def differences(a: TrainConfig, b: TrainConfig, ignore: tuple[str, ...] = ()) -> list[str]:
    """``"key: a != b"`` for every (nested, dotted) key where the configs differ."""
    out: list[str] = []

    def walk(x: Any, y: Any, where: str) -> None:
        if isinstance(x, dict) and isinstance(y, dict):
            for key in sorted(set(x) | set(y)):
                name = f"{where}.{key}" if where else str(key)
                if name not in ignore:
                    walk(x.get(key), y.get(key), name)
        elif x != y:
            out.append(f"{where}: {x!r} != {y!r}")

    walk(config_dict(a), config_dict(b), "")
    return out


# -- rsl-rl ---------------------------------------------------------------------------------------
def _model(net: NetConfig, actor: bool) -> dict[str, Any]:
    model: dict[str, Any] = {"class_name": "MLPModel", "hidden_dims": list(net.hidden_dims),
                             "activation": net.activation,
                             "obs_normalization": net.obs_normalization}
    if actor:
        model["distribution_cfg"] = {"class_name": "GaussianDistribution",
                                     "init_std": net.init_std, "std_type": net.std_type}
    return model


def runner_config(config: TrainConfig) -> dict[str, Any]:
    """``OnPolicyRunner``'s ``train_cfg`` for ``config`` (rsl-rl-lib 5.x / 6.x layout)."""
    algorithm = dataclasses.asdict(config.algorithm)
    if algorithm["schedule"] == "linear":  # annealed by the trainer
        algorithm["schedule"] = "fixed"
    return {
        "num_steps_per_env": config.num_steps_per_env,
        "save_interval": config.save_interval,
        "obs_groups": {"actor": [OBSERVATION_GROUP], "critic": [OBSERVATION_GROUP]},
        "logger": "tensorboard",
        "algorithm": {"class_name": "PPO", **algorithm},
        "actor": _model(config.actor, actor=True),
        "critic": _model(config.critic, actor=False),
    }
