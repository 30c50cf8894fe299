"""The league's settings: permanent members, payoff table, matchmaking and ratings.

The defaults live beside their code (``PayoffConfig`` in ``league.payoff``,
``MatchmakingConfig`` in ``league.matchmaking``, ``RatingConfig`` in ``league.ratings``); YAML
files (``configs/league/default.yaml``) only override them, read through
``soccer_marl.config``. A misspelled key is an error that suggests the nearest known one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from league.matchmaking import MatchmakingConfig
from league.payoff import PayoffConfig
from league.ratings import RatingConfig
from soccer_marl.config import check_keys, merge, read_yaml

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
