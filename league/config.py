"""The league's settings: permanent members, payoff table, matchmaking, ratings and how the
members act in the learner's games.

The defaults live beside their code (``PayoffConfig`` in ``league.payoff``,
``MatchmakingConfig`` in ``league.matchmaking``, ``RatingConfig`` in ``league.ratings``); YAML
files (``configs/league/default.yaml``) only override them, read through
``soccer_marl.config``. A misspelled key is an error that suggests the nearest known one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from league.matchmaking import MatchmakingConfig
from league.payoff import PayoffConfig
from league.ratings import RatingConfig
from soccer_marl.config import check_keys, merge, read_yaml

#: The shipped league configuration (relative to ``configs/``).
DEFAULT_CONFIG = "league/default.yaml"


@dataclass(frozen=True)
class MemberActions:
    """How the members the learner meets act, per member kind: their policy's mean action
    (``mean``) or a sample from its Gaussian (``sample``, seeded; the learner itself samples).
    Sampling applies to members whose policy is a file (``"sampled=FILE"``,
    :mod:`policies`); hand-coded members act as they are."""

    learned: Literal["mean", "sample"] = "mean"
    permanent: Literal["mean", "sample"] = "mean"

    def spec(self, member: Any) -> str:
        """The policy spec ``member`` (a registry member: ``policy``, ``kind``) plays with."""
        from policies import SAMPLED, spec_file  # the policies load torch on use only

        mode = self.learned if member.kind == "learned" else self.permanent
        if mode == "sample" and spec_file(member.policy) is not None:
            return f"{SAMPLED}={member.policy}"
        return member.policy


@dataclass(frozen=True)
class LeagueConfig:
    """Everything the league is configured by."""

    permanent: tuple[str, ...] = ("frozen", "scripted")  # policy specs, each its own member
    payoff: PayoffConfig = field(default_factory=PayoffConfig)
    matchmaking: MatchmakingConfig = field(default_factory=MatchmakingConfig)
    ratings: RatingConfig = field(default_factory=RatingConfig)
    member_actions: MemberActions = field(default_factory=MemberActions)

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
