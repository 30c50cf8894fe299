"""League roles (issue 35, AlphaStar's league): matchmaking per role, members that carry their
learner's role, schema-1 registries migrated, exploiters that start afresh, and the
exploitability estimate."""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass

import numpy as np
import pytest

from league import matchmaking
from league import registry as registry_module
from league import trainer as trainer_module
from league.matchmaking import MatchmakingConfig, pool, probabilities
from league.nash import empirical_win_probs, exploitability
from league.registry import Match, Registry, RegistryError
from league.train_config import plan_league_run
from league.trainer import START, train_league
from soccer_marl.config import ConfigError

TINY = "league/train-tiny.yaml"


@dataclass(frozen=True)
class M:
    name: str
    kind: str = "learned"
    role: str | None = "main"
    learner: bool = False


LEAGUE = [M("frozen", "permanent", None), M("scripted", "permanent", None),
          M("main-a", learner=True), M("main-a-g1"), M("main-b", learner=True),
          M("exp", role="main_exploiter", learner=True), M("exp-g1", role="main_exploiter"),
          M("lex", role="league_exploiter", learner=True)]


def _even(i: str, j: str) -> float:
    return 0.5


def test_each_role_draws_from_its_own_pool():
    config = MatchmakingConfig(weighting="uniform", self_play=0.25)
    live_exploiters = {"exp", "lex"}  # they join through their snapshots
    main = probabilities("main-a", LEAGUE, _even, config, "main")
    assert main["main-a"] == 0.25 and set(main) == {m.name for m in LEAGUE} - live_exploiters
    exploiter = probabilities("exp", LEAGUE, _even, config, "main_exploiter")
    assert exploiter == {"main-a": 0.5, "main-b": 0.5}  # the main agents' latest selves only
    league_exploiter = probabilities("lex", LEAGUE, _even, config, "league_exploiter")
    assert "lex" not in league_exploiter  # no self-play
    assert set(league_exploiter) == {m.name for m in LEAGUE} - live_exploiters
    assert sum(league_exploiter.values()) == pytest.approx(1.0)
    without_mains = [m for m in LEAGUE if m.role != "main"]
    assert pool("exp", without_mains, config, "main_exploiter") == [
        "frozen", "scripted", "exp-g1"]  # no main agent yet: the main pool
    with pytest.raises(ValueError, match="unknown role 'boss'"):
        pool("exp", LEAGUE, config, "boss")
    assert matchmaking.ROLES == ("main", "main_exploiter", "league_exploiter")


def test_members_carry_a_role_and_permanent_ones_none(tmp_path):
    with Registry(tmp_path / "r.sqlite") as registry:
        registry.add_member("scripted", "scripted", kind="permanent")
        a = registry.add_member("a", "frozen", kind="learned")
        b = registry.add_member("b", "frozen", kind="learned", role="main_exploiter",
                                learner=True)
        assert (a.role, a.learner, b.role, b.learner) == ("main", False, "main_exploiter", True)
        assert registry.member("scripted").role is None
        with pytest.raises(RegistryError, match="role must be one of"):
            registry.add_member("c", "frozen", kind="learned", role="boss")
        with pytest.raises(RegistryError, match="permanent member has no role"):
            registry.add_member("d", "frozen", kind="permanent", role="main")
        assert registry.update_member("a", steps=5).learner  # a learner moving on


def test_a_schema_1_registry_gains_roles_when_opened(tmp_path):
    path = tmp_path / "old.sqlite"
    with Registry(path) as registry:
        registry.add_member("frozen", "frozen", kind="permanent")
        registry.add_member("old", "scripted", kind="learned")
    conn = sqlite3.connect(path)  # back to schema 1: the members table without the columns
    conn.executescript(
        "CREATE TABLE m1 AS SELECT id, name, policy, sha256, parent_id, steps, kind, created "
        "FROM members; PRAGMA foreign_keys = OFF; DROP TABLE members; "
        "ALTER TABLE m1 RENAME TO members; PRAGMA user_version = 1;")
    conn.close()
    with Registry(path) as registry:
        assert registry.member("old").role == "main" and not registry.member("old").learner
        assert registry.member("frozen").role is None
    assert sqlite3.connect(path).execute("PRAGMA user_version").fetchone()[0] == \
        registry_module.SCHEMA_VERSION


def test_exploitability_is_the_best_exploiters_win_rate_against_each_main_agent():
    names = [m.name for m in LEAGUE]
    matches = [Match(key=f"k{i}", a="exp-g1", b="main-a", outcome=o, end_kind="dribble",
                     seed=i, a_side="blue", steps=1, seconds=0.1, source="league")
               for i, o in enumerate(["a", "a", "b", "a"])]
    matches += [Match(key="l", a="main-a", b="lex", outcome="a", end_kind="dribble", seed=9,
                      a_side="blue", steps=1, seconds=0.1, source="league")]
    found = exploitability(LEAGUE, empirical_win_probs(names, matches))
    assert [(e.main, e.exploiter, e.win_rate) for e in found] == [("main-a", "exp-g1", 0.75)]
    assert np.isnan(empirical_win_probs(names, matches)[names.index("exp"),
                                                        names.index("main-b")])


def test_role_and_reset_settings_are_checked(tmp_path):
    with pytest.raises(ConfigError, match="role must be one of"):
        plan_league_run(TINY, {}, tmp_path / "a", None, registry=tmp_path / "r.sqlite",
                        role="boss")
    with pytest.raises(ConfigError, match="a main agent is never reset"):
        plan_league_run(TINY, {}, tmp_path / "b", None, registry=tmp_path / "r.sqlite",
                        reset={"after_steps": 10})


def test_a_main_exploiter_plays_the_main_agent_and_starts_afresh(tmp_path):
    db = tmp_path / "league.sqlite"
    main, _, _ = plan_league_run(TINY, {}, tmp_path / "main", None, registry=db)
    train_league(main, tmp_path / "main", log=lambda _: None)
    config, run_dir, _ = plan_league_run(TINY, {}, tmp_path / "exp", None, registry=db,
                                         role="main_exploiter", reset={"after_steps": 32},
                                         snapshots={"every_steps": 0, "margin": 0.4,
                                                    "min_games": 10_000, "latest_every": 1})
    lines: list[str] = []
    card = train_league(config, run_dir, log=lines.append)
    assert (run_dir / START).is_file()
    resets = [line for line in lines if "starts afresh" in line]
    assert resets and "no snapshot joined in 32 steps" in resets[0]
    with Registry(db) as registry:
        exp = registry.member("exp")
        assert (exp.role, exp.learner) == ("main_exploiter", True)
        assert registry.member("main").role == "main"
        opponents = {m.b for m in registry.matches() if m.a == "exp"}
        assert opponents == {"main"}  # the main agent's latest self, no one else
    assert card["steps"] == 128


def test_a_learner_awaiting_a_member_that_never_joins_goes_on_after_the_wait(tmp_path,
                                                                              monkeypatch):
    monkeypatch.setattr(trainer_module, "AWAIT_S", 0.2)
    config, run_dir, _ = plan_league_run(TINY, {}, tmp_path / "exp", None,
                                         registry=tmp_path / "league.sqlite",
                                         role="main_exploiter")
    lines: list[str] = []
    card = train_league(config, run_dir, log=lines.append, await_members=["main"])
    assert any("main not in" in line and "without them" in line for line in lines), lines
    assert card["steps"] == 128  # it trained on, against the main pool


def test_an_exploiters_snapshots_carry_its_role_and_can_reset_it(tmp_path):
    db = tmp_path / "league.sqlite"
    config, run_dir, _ = plan_league_run(TINY, {}, tmp_path / "lex", None, registry=db,
                                         role="league_exploiter", reset={"on_snapshot": True})
    lines: list[str] = []
    train_league(config, run_dir, log=lines.append)
    assert any("its snapshot joined the league" in line for line in lines)
    with Registry(db) as registry:
        snapshots = [m for m in registry.members() if m.name.startswith("lex-g")]
        assert snapshots and all(m.role == "league_exploiter" and not m.learner
                                 for m in snapshots)
