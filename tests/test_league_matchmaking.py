"""Matchmaking: PFSP's weightings and probabilities on hand-made payoffs, the pool, the share
against the latest self, reproducible draws; the league configuration."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from league import matchmaking as mm
from league.config import LeagueConfig, load_league_config
from league.matchmaking import Candidate, MatchmakingConfig
from soccer_marl.config import ConfigError

X = [0.2, 0.5, 0.9]  # the learner's win probability against three opponents


def _payoff(table: dict[str, float]):
    """A win_prob(i, j) over the learner's x against each opponent."""
    return lambda i, j: table[j]


def test_weightings_by_hand():
    assert mm.f_hard(X, 2.0) == pytest.approx([0.64, 0.25, 0.01])
    assert mm.f_hard(X, 1.0) == pytest.approx([0.8, 0.5, 0.1])
    assert mm.f_var(X) == pytest.approx([0.16, 0.25, 0.09])


@pytest.mark.parametrize("weighting, p, expected", [
    ("hard", 2.0, [0.64 / 0.9, 0.25 / 0.9, 0.01 / 0.9]),  # 0.711111, 0.277778, 0.011111
    ("hard", 1.0, [4 / 7, 5 / 14, 1 / 14]),
    ("var", 2.0, [0.32, 0.5, 0.18]),
    ("uniform", 2.0, [1 / 3, 1 / 3, 1 / 3]),
])
def test_pfsp_probabilities(weighting, p, expected):
    probs = mm.pfsp(X, MatchmakingConfig(weighting=weighting, p=p))
    assert probs == pytest.approx(expected, abs=1e-12)
    assert probs.sum() == pytest.approx(1.0)


def test_all_zero_weights_fall_back_to_uniform():
    assert mm.pfsp([1.0, 1.0], MatchmakingConfig(weighting="hard")) == pytest.approx([0.5, 0.5])
    assert mm.pfsp([0.0, 1.0, 1.0], MatchmakingConfig(weighting="var")) == \
        pytest.approx([1 / 3] * 3)
    assert len(mm.pfsp([], MatchmakingConfig())) == 0


def test_probabilities_with_the_latest_self_share():
    members = [Candidate("frozen", "permanent"), Candidate("scripted", "permanent"),
               Candidate("v1", "learned"), Candidate("learner", "learned")]
    win = _payoff({"frozen": 0.9, "scripted": 0.2, "v1": 0.5})
    probs = mm.probabilities("learner", members, win, MatchmakingConfig(self_play=0.35))
    assert list(probs) == ["learner", "frozen", "scripted", "v1"]
    assert probs["learner"] == pytest.approx(0.35)
    assert probs["frozen"] == pytest.approx(0.65 * 0.01 / 0.9)
    assert probs["scripted"] == pytest.approx(0.65 * 0.64 / 0.9)
    assert probs["v1"] == pytest.approx(0.65 * 0.25 / 0.9)
    assert sum(probs.values()) == pytest.approx(1.0)
    no_self = mm.probabilities("learner", members, win, MatchmakingConfig(self_play=0.0))
    assert "learner" not in no_self and sum(no_self.values()) == pytest.approx(1.0)
    alone = mm.probabilities("learner", [Candidate("learner", "learned")], win,
                             MatchmakingConfig(self_play=0.2))
    assert alone == {"learner": 1.0}


def test_a_permanent_share_spreads_evenly_over_the_permanent_members():
    members = [Candidate("frozen", "permanent"), Candidate("scripted", "permanent"),
               Candidate("v1", "learned"), Candidate("learner", "learned")]
    win = _payoff({"frozen": 0.9, "scripted": 0.2, "v1": 0.5})
    config = MatchmakingConfig(self_play=0.2, permanent_share=0.3)
    probs = mm.probabilities("learner", members, win, config)
    assert probs["learner"] == pytest.approx(0.2)
    # a half of the games by PFSP (as above), 0.15 to each permanent member on top
    assert probs["frozen"] == pytest.approx(0.5 * 0.01 / 0.9 + 0.15)
    assert probs["scripted"] == pytest.approx(0.5 * 0.64 / 0.9 + 0.15)
    assert probs["v1"] == pytest.approx(0.5 * 0.25 / 0.9)
    assert sum(probs.values()) == pytest.approx(1.0)
    # no permanent member in the pool: the share goes to PFSP
    only = mm.probabilities("learner", members[2:], win, config)
    assert only == pytest.approx({"learner": 0.2, "v1": 0.8})
    # the default keeps the draws as they were
    assert mm.probabilities("learner", members, win, MatchmakingConfig(self_play=0.2)) == \
        mm.probabilities("learner", members, win,
                         MatchmakingConfig(self_play=0.2, permanent_share=0.0))
    with pytest.raises(ValueError, match=r"permanent_share must be in \[0, 1 - self_play\]"):
        MatchmakingConfig(self_play=0.8, permanent_share=0.3).validate()


def test_permanent_members_stay_in_a_limited_pool():
    members = [Candidate("frozen", "permanent"), *(Candidate(f"v{k}", "learned")
                                                   for k in range(5)),
               Candidate("scripted", "permanent")]
    config = MatchmakingConfig(max_learned=2)
    assert mm.pool("v4", members, config) == ["frozen", "v2", "v3", "scripted"]
    assert mm.pool("v4", members, MatchmakingConfig()) == ["frozen", "v0", "v1", "v2", "v3",
                                                            "scripted"]


def test_draws_are_reproducible_and_follow_the_probabilities():
    probs = {"learner": 0.5, "frozen": 0.3, "scripted": 0.2}
    a = mm.draw(probs, np.random.default_rng(7), 4000)
    b = mm.draw(probs, np.random.default_rng(7), 4000)
    assert a == b
    assert a != mm.draw(probs, np.random.default_rng(8), 4000)
    for name, p in probs.items():
        assert a.count(name) / len(a) == pytest.approx(p, abs=0.03)
    assert mm.draw(probs, np.random.default_rng(0), 0) == []


def test_the_shipped_config_is_the_code_defaults():
    assert load_league_config() == LeagueConfig()
    assert load_league_config(None) == LeagueConfig()
    config = load_league_config(None, matchmaking={"weighting": "var"}, permanent=["frozen"])
    assert config.matchmaking.weighting == "var" and config.permanent == ("frozen",)
    assert dataclasses.asdict(config)["payoff"] == dataclasses.asdict(LeagueConfig().payoff)


@pytest.mark.parametrize("overrides, needle", [
    ({"matchmaking": {"self_paly": 0.5}}, "did you mean 'matchmaking.self_play'"),
    ({"payof": {}}, "did you mean 'payoff'"),
    ({"matchmaking": {"self_play": 1.5}}, "self_play must be in [0, 1]"),
    ({"matchmaking": {"weighting": "hardest"}}, "is not one of"),
    ({"payoff": {"rate": 0.0}}, "rate must be in (0, 1]"),
    ({"ratings": {"sigma": -1.0}}, "sigma must be greater than 0"),
    ({"permanent": ["frozen", "frozen"]}, "distinct"),
])
def test_bad_settings_name_the_key(overrides, needle):
    with pytest.raises(ConfigError) as info:
        load_league_config(None, **overrides)
    assert needle in str(info.value)


def test_a_config_file_with_a_typo(tmp_path):
    path = tmp_path / "league.yaml"
    path.write_text("matchmaking:\n  weigthing: var\n")
    with pytest.raises(ConfigError, match="did you mean 'matchmaking.weighting'"):
        load_league_config(path)
