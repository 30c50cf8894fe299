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
"""

from __future__ import annotations

import dataclasses
import difflib
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from soccer_marl.config import ConfigError, load, read_yaml, to_dict
from soccer_marl.curriculum import Curriculum

TASKS = ("racing", "dribble")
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
    """One training run: the task, its environment, the copies and workers, PPO, the budget,
    checkpoints and the dribble curriculum."""

    task: Literal["racing", "dribble"] = "racing"
    #: overrides of the task's environment config (``configs/env/<task>.yaml`` keys)
    env: dict[str, Any] = field(default_factory=dict)
    opponent: str = "curriculum"  # dribble: "curriculum" (its stages), "frozen", "scripted"
    seed: int = 0
    num_envs: int = 8  # copies of the environment
    workers: int = 2  # processes the copies are split over (0: all in the trainer's process)
    total_steps: int = 200_000  # policy steps over all copies (the budget)
    num_steps_per_env: int = 64  # steps per copy per iteration
    save_interval: int = 10  # iterations between checkpoints (and one at the end)
    torch_threads: int = 1  # the learner's threads (the workers use the cores)
    rsl_rl_console: bool = False  # print rsl-rl's own block per iteration as well
    actor: NetConfig = field(default_factory=NetConfig)
    critic: NetConfig = field(default_factory=NetConfig)
    algorithm: PPOConfig = field(default_factory=PPOConfig)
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
        if self.workers > self.num_envs:
            raise ValueError(f"workers ({self.workers}) must not exceed num_envs "
                             f"({self.num_envs})")
        if self.algorithm.num_mini_batches > self.batch_size:
            raise ValueError(f"algorithm.num_mini_batches ({self.algorithm.num_mini_batches}) "
                             f"exceeds the batch of {self.batch_size} steps")
        if self.task == "dribble" and self.opponent not in ("curriculum", "frozen", "scripted"):
            raise ValueError(f"opponent {self.opponent!r} is not 'curriculum', 'frozen' or "
                             f"'scripted'")
        if "normalized_actions" in self.env:
            raise ValueError("env.normalized_actions is fixed to true for training (policies "
                             "act in [-1, 1], policies.loading's convention)")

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
        return self.task == "dribble" and self.opponent == "curriculum"


# -- reading ------------------------------------------------------------------------------------
def _check_keys(cls: type, data: Any, source: str, prefix: str = "") -> None:
    """ConfigError for the first key of ``data`` (nested too) that ``cls`` does not have,
    naming the closest known key."""
    if not isinstance(data, dict):
        return
    hints = typing.get_type_hints(cls)
    for key, value in data.items():
        if key not in hints:
            close = difflib.get_close_matches(str(key), list(hints), n=1, cutoff=0.6)
            hint = (f"; did you mean {prefix + close[0]!r}?" if close
                    else f"; known keys are {sorted(hints)}")
            raise ConfigError(f"{source}: unknown key {prefix + str(key)!r}{hint}")
        if dataclasses.is_dataclass(hints[key]):
            _check_keys(hints[key], value, source, f"{prefix}{key}.")


def load_config(path: str | Path | None = None, **overrides: Any) -> TrainConfig:
    """The config at ``path`` (a file, or a shipped name like ``train/ppo-racing.yaml``) with
    ``overrides`` (top-level keys) applied; ConfigError naming the file and the key if wrong."""
    where = str(path) if path is not None else "train config"
    data = read_yaml(path) if path is not None else {}
    _check_keys(TrainConfig, data, where)
    try:
        return load(TrainConfig, None, **{**data, **overrides})
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def config_dict(config: TrainConfig) -> dict[str, Any]:
    """The config as plain YAML-ready data (tuples as lists)."""
    return _plain(to_dict(config))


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
