"""The settings of ``soccer-marl league train`` (``configs/league/train-gated.yaml``, the
default, and ``train.yaml``).

A league training config holds the PPO learner's training config (``train``: the keys of
``soccer_marl.training.config.TrainConfig``, inline or as a file name), the league's settings
(``league``: the keys of ``league.config.LeagueConfig``, inline or as a file name), the
registry it plays in, the learner's member name and when its snapshots join the league
(``snapshots``). The learner trains the dribble with PPO against the curriculum's opponent
stages, the last of which must be ``league`` (opponents drawn from the registry by
matchmaking). A misspelled key is an error that suggests the nearest known one.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from league.config import DEFAULT_CONFIG, LeagueConfig, load_league_config
from league.matchmaking import ROLES
from league.registry import DEFAULT_REGISTRY
from league.suite_jobs import SuiteRunConfig
from soccer_marl.config import ConfigError, check_keys, read_yaml
from soccer_marl.curriculum import OPPONENT_STAGES
from soccer_marl.training.config import TrainConfig, config_dict, differences, load_config

#: The shipped league training configuration (relative to ``configs/``): snapshots every 400k
#: steps before the league stage, gated by a margin in it (the recorded run's).
DEFAULT_TRAIN_CONFIG = "league/train-gated.yaml"
#: The resolved config a run folder keeps (what ``--resume`` continues with).
RUN_CONFIG = "league.yaml"


@dataclass(frozen=True)
class SnapshotConfig:
    """When a snapshot of the learner joins the league, and how often the self-play opponent
    (the latest self) is brought up to date."""

    every_steps: int = 200_000  # a snapshot joins every this many training steps (0: never)
    margin: float = 0.0  # or once the learner's x >= 0.5 + margin against its whole pool (0: off)
    min_games: int = 50  # with margin: counted games against each pool member first
    latest_every: int = 1  # iterations between exports of the latest self
    #: the curriculum's opponent stages in which ``every_steps`` counts (empty: all); e.g.
    #: ``[frozen, scripted]``: periodic snapshots until the league stage, then the margin only
    periodic_stages: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if isinstance(self.periodic_stages, list):  # a YAML list, kept as a tuple: a run's
            object.__setattr__(self, "periodic_stages", tuple(self.periodic_stages))  # saved
        # config then equals the one it was started with (resume compares them)

    def validate(self) -> None:
        """ValueError naming the first setting out of range."""
        if self.every_steps < 0:
            raise ValueError(f"every_steps must be at least 0, got {self.every_steps}")
        if not 0 <= self.margin < 0.5:
            raise ValueError(f"margin must be in [0, 0.5), got {self.margin}")
        if self.every_steps == 0 and self.margin == 0:
            raise ValueError("snapshots need every_steps > 0 or margin > 0 (or both)")
        if self.min_games < 1 or self.latest_every < 1:
            raise ValueError("min_games and latest_every must be at least 1")
        if isinstance(self.periodic_stages, str):
            raise ValueError(f"periodic_stages must be a list of stages, got "
                             f"{self.periodic_stages!r}")
        unknown = [s for s in self.periodic_stages if s not in OPPONENT_STAGES]
        if unknown:
            raise ValueError(f"periodic_stages: unknown stage {unknown[0]!r} (the curriculum's "
                             f"stages: {', '.join(OPPONENT_STAGES)})")


@dataclass(frozen=True)
class ResetConfig:
    """When an exploiter starts afresh (AlphaStar's main exploiters: whenever their snapshot
    joins; all exploiters: when they stall), from the run's own initial weights."""

    on_snapshot: bool = False  # reset when one of its snapshots joins the league
    after_steps: int = 0  # reset after this many steps without a snapshot joining (0: never)

    def validate(self) -> None:
        """ValueError naming the first setting out of range."""
        if isinstance(self.after_steps, bool) or self.after_steps < 0:
            raise ValueError(f"reset.after_steps must be at least 0, got {self.after_steps}")


@dataclass(frozen=True)
class LeagueTrainConfig:
    """One league training run."""

    train: TrainConfig = field(default_factory=TrainConfig)
    league: LeagueConfig = field(default_factory=LeagueConfig)
    registry: str = DEFAULT_REGISTRY  # the league registry the learner plays in
    name: str = ""  # the learner's member name ("": the run folder's name)
    snapshots: SnapshotConfig = field(default_factory=SnapshotConfig)
    #: whom the learner plays (league.matchmaking.ROLES): main (PFSP and self-play),
    #: main_exploiter (the main agents' latest selves), league_exploiter (PFSP, no self-play)
    role: str = "main"
    reset: ResetConfig = field(default_factory=ResetConfig)  # exploiters only
    #: the short suite each snapshot plays in the background (league.suite_jobs; 0 episodes:
    #: none)
    suite: SuiteRunConfig = field(default_factory=SuiteRunConfig)

    def validate(self) -> None:
        """ValueError when the training config cannot learn against the league."""
        t = self.train
        if t.algo != "ppo" or t.task != "dribble" or t.opponent != "curriculum":
            raise ValueError(f"train must be a ppo dribble config with opponent: curriculum, "
                             f"got algo {t.algo}, task {t.task}, opponent {t.opponent}")
        stages = t.curriculum.opponent_stages
        if stages[-1] != "league" or stages.count("league") != 1:
            raise ValueError(f"train.curriculum.opponent_stages must end with league (and hold "
                             f"it once), got {list(stages)}")
        if self.role not in ROLES:
            raise ValueError(f"role must be one of {', '.join(ROLES)}, got {self.role!r}")
        if self.role == "main" and self.reset != ResetConfig():
            raise ValueError("reset is the exploiters' (role main_exploiter or "
                             "league_exploiter); a main agent is never reset")
        self.reset.validate()
        self.suite.validate()
        if self.name != self.name.strip():
            raise ValueError(f"name must not start or end with spaces, got {self.name!r}")
        if not self.registry:
            raise ValueError("registry must be a path")

    def to_dict(self) -> dict[str, Any]:
        """Plain YAML-ready data (what the run folder keeps as ``league.yaml``)."""
        return {"registry": self.registry, "name": self.name, "role": self.role,
                "reset": dataclasses.asdict(self.reset),
                "suite": json.loads(json.dumps(dataclasses.asdict(self.suite))),  # lists
                "snapshots": json.loads(json.dumps(dataclasses.asdict(self.snapshots))),
                "league": json.loads(json.dumps(dataclasses.asdict(self.league))),  # lists
                "train": config_dict(self.train)}


def load_league_train_config(path: str | Path | None = DEFAULT_TRAIN_CONFIG,
                             train: dict[str, Any] | None = None,
                             **overrides: Any) -> LeagueTrainConfig:
    """The config at ``path`` (a path, or relative to ``configs/``; None: the defaults), its
    training config overridden by ``train`` (top-level ``TrainConfig`` keys: seed, workers,
    ...), its own keys by ``overrides`` (``registry``, ``name``); ConfigError (a ValueError)
    naming the file and the key when something is wrong."""
    where = "LeagueTrainConfig" if path is None else str(path)
    data = {} if path is None else read_yaml(path)
    check_keys(LeagueTrainConfig, {k: v for k, v in data.items()
                                   if k not in ("train", "league")}, where)
    check_keys(LeagueTrainConfig, overrides, where)
    train_data = data.get("train", {})
    if isinstance(train_data, str):
        train_config = load_config(train_data, **(train or {}))
    elif isinstance(train_data, dict):
        check_keys(TrainConfig, train_data, f"{where}: train")
        train_config = load_config(None, **{**train_data, **(train or {})})
    else:
        raise ConfigError(f"{where}: train must be a mapping of training keys or a file name")
    league_data = data.get("league", DEFAULT_CONFIG)
    if isinstance(league_data, str):
        league_config = load_league_config(league_data)
    elif isinstance(league_data, dict):
        league_config = load_league_config(None, **league_data)
    else:
        raise ConfigError(f"{where}: league must be a mapping of league keys or a file name")
    rest = {k: v for k, v in {**data, **overrides}.items() if k not in ("train", "league")}
    snapshots, reset = rest.pop("snapshots", {}), rest.pop("reset", {})
    suite = rest.pop("suite", {})
    for key, value in (("snapshots", snapshots), ("reset", reset), ("suite", suite)):
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: {key} must be a mapping")
    try:
        config = LeagueTrainConfig(train=train_config, league=league_config,
                                   snapshots=SnapshotConfig(**snapshots),
                                   reset=ResetConfig(**reset), suite=SuiteRunConfig(**suite),
                                   **rest)
        config.snapshots.validate()
        config.validate()
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {' '.join(str(exc).split())}") from None
    return config


def plan_league_run(config_path: str | Path | None, train: dict[str, Any],
                    out: str | Path | None, resume: str | Path | None,
                    **overrides: Any) -> tuple[LeagueTrainConfig, Path, bool]:
    """(config, run folder, resuming) from the command's options, checked before any work. A
    fresh run needs a folder without a checkpoint in it; ``resume`` a run folder (with its
    ``league.yaml``) whose config matches ``config_path`` (when given) and ``overrides``
    except for :data:`RESUMABLE` training keys. A folder whose run was killed before its first
    checkpoint starts again (not resuming)."""
    from soccer_marl.training import checkpoints
    from soccer_marl.training.trainer import RESUMABLE

    overrides = {k: v for k, v in overrides.items() if v is not None}
    if "registry" in overrides:  # kept absolute: a resumed run finds it from anywhere
        overrides["registry"] = str(Path(overrides["registry"]).resolve())
    if resume is None:
        config = load_league_train_config(config_path or DEFAULT_TRAIN_CONFIG, train,
                                          **overrides)
        stem = Path(config_path or DEFAULT_TRAIN_CONFIG).stem
        run_dir = Path(out) if out is not None else (
            Path("runs/league") / f"{stem}-seed{config.train.seed}")
        if checkpoints.checkpoints(run_dir):
            raise ValueError(f"{run_dir} already holds a league training run: continue it with "
                             f"--resume {run_dir}, or choose another --out")
        config = dataclasses.replace(config, registry=str(Path(config.registry).resolve()),
                                     name=config.name or run_dir.resolve().name)
        return config, run_dir, False
    run_dir = Path(resume)
    if not (run_dir / RUN_CONFIG).is_file():
        raise ValueError(f"{run_dir} holds no league training run ({RUN_CONFIG} is missing)")
    if out is not None and Path(out).resolve() != run_dir.resolve():
        raise ValueError("give --resume DIR or --out DIR, not both (a resumed run stays in its "
                         "folder)")
    saved = load_league_train_config(run_dir / RUN_CONFIG)
    wanted = load_league_train_config(config_path or run_dir / RUN_CONFIG, train, **{
        "registry": saved.registry, "name": saved.name, **overrides})
    changed = differences(saved.train, wanted.train, ignore=RESUMABLE)
    changed = [f"train.{c}" for c in changed] + [
        f"{key}: {getattr(saved, key)!r} != {getattr(wanted, key)!r}"
        for key in ("registry", "name", "snapshots", "league", "role", "reset", "suite")
        if getattr(saved, key) != getattr(wanted, key)]
    if changed:
        more = f" (and {len(changed) - 1} more)" if len(changed) > 1 else ""
        raise ValueError(f"{run_dir} was trained with a different config: {changed[0]}{more}; "
                         f"resume it without --config, or with the config it was started with")
    return wanted, run_dir, bool(checkpoints.checkpoints(run_dir))
