"""The league's settings: permanent members, payoff table, matchmaking and ratings.

The defaults live beside their code (``PayoffConfig`` in ``league.payoff``,
``MatchmakingConfig`` in ``league.matchmaking``, ``RatingConfig`` in ``league.ratings``); YAML
files (``configs/league/default.yaml``) only override them, read through
``soccer_marl.config``. A misspelled key is an error that suggests the nearest known one.
"""

from __future__ import annotations

import dataclasses
import difflib
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from league.matchmaking import MatchmakingConfig
from league.payoff import PayoffConfig
from league.ratings import RatingConfig
from soccer_marl.config import ConfigError, merge, read_yaml

#: The shipped league configuration (relative to ``configs/``).
DEFAULT_CONFIG = "league/default.yaml"


@dataclass(frozen=True)
class LeagueConfig:
    """Everything the league is configured by."""

    permanent: tuple[str, ...] = ("frozen", "scripted")  # policy specs, each its own member
    payoff: PayoffConfig = field(default_factory=PayoffConfig)
    matchmaking: MatchmakingConfig = field(default_factory=MatchmakingConfig)
    ratings: RatingConfig = field(default_factory=RatingConfig)

    def validate(self) -> None:
        """ValueError for a repeated or empty permanent member."""
        if len(set(self.permanent)) != len(self.permanent) or not all(self.permanent):
            raise ValueError(f"permanent members must be distinct, non-empty policy specs, got "
                             f"{list(self.permanent)}")


def check_keys(cls: type, data: dict[str, Any], where: str) -> None:
    """ConfigError for the first key of ``data`` (nested mappings too) that dataclass ``cls``
    does not have, suggesting the closest one."""
    fields = {f.name for f in dataclasses.fields(cls)}
    hints = typing.get_type_hints(cls)
    for key, value in data.items():
        if key not in fields:
            close = difflib.get_close_matches(str(key), fields, n=1, cutoff=0.6)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ConfigError(f"{where}: unknown key {key!r}{hint}; known keys are "
                              f"{sorted(fields)}")
        nested = hints[key]
        if dataclasses.is_dataclass(nested) and isinstance(value, dict):
            check_keys(nested, value, f"{where}.{key}")


def load_league_config(path: str | Path | None = DEFAULT_CONFIG,
                       **overrides: Any) -> LeagueConfig:
    """The code defaults, overridden by the YAML file at ``path`` (a path, or relative to
    ``configs/``; None: none), then by ``overrides``; ConfigError (a ValueError) for a missing
    file, an unknown key or a value out of range."""
    data = {} if path is None else read_yaml(path)
    where = "LeagueConfig" if path is None else f"{path}"
    check_keys(LeagueConfig, data, where)
    check_keys(LeagueConfig, overrides, "LeagueConfig")
    return merge(LeagueConfig, merge(LeagueConfig, LeagueConfig(), data), overrides)
