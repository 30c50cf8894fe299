"""The curriculum: schedules, promotion by success, serialisation, and how resets apply it."""

from __future__ import annotations

import json

import numpy as np
import pytest

import soccer_marl
from policies import Frozen, Policy, ScriptedDribbler
from soccer_marl.config import ConfigError
from soccer_marl.curriculum import Curriculum
from soccer_marl.envs.infos import outcome_name


def test_default_schedule_follows_the_released_code():
    seen = []
    for steps in (0, 299_999, 300_000, 599_999, 600_000, 999_999, 1_000_000, 1_399_999,
                  1_400_000, 2_000_000):
        c = Curriculum(steps=steps)
        seen.append((c.spawn_scales[c.spawn_level], c.opponent_stage))
    assert seen == [(0.2, "frozen"), (0.2, "frozen"), (0.6, "frozen"), (0.6, "frozen"),
                    (1.0, "frozen"), (1.0, "frozen"), (1.2, "frozen"), (1.2, "frozen"),
                    (1.2, "scripted"), (1.2, "league")]
    c = Curriculum()
    assert c.advance(steps=300_000) is True and c.spawn_scale == 0.6
    assert c.advance(steps=10) is False
    assert Curriculum(steps=700_000).opponent_spawn_scale < Curriculum().opponent_spawn_scale


def test_success_mode_promotes_spawns_then_opponents():
    c = Curriculum(mode="success", promote_at=0.5, min_steps_per_level=100)
    assert not c.advance(steps=50, success_rate=0.9)  # too soon on this level
    assert c.advance(steps=50, success_rate=0.9) and c.spawn_level == 1
    assert not c.advance(steps=200, success_rate=0.4)  # not good enough
    for _ in range(2):
        c.advance(steps=100, success_rate=0.8)
    assert c.spawn_scale == 1.2 and c.opponent_stage == "frozen"
    c.advance(steps=100, success_rate=0.8)
    assert c.opponent_stage == "scripted"
    c.advance(steps=100, success_rate=0.8)
    c.advance(steps=100, success_rate=0.8)
    assert c.opponent_stage == "league"
    with pytest.raises(ValueError):
        c.advance(steps=-1)


def test_success_mode_leaves_a_level_after_max_steps_per_level():
    c = Curriculum(mode="success", promote_at=0.9, min_steps_per_level=100,
                   max_steps_per_level=300)
    assert not c.advance(steps=200, success_rate=0.1)
    assert c.advance(steps=100, success_rate=0.1) and c.spawn_level == 1  # 300 steps on level 0
    assert c.advance(steps=100, success_rate=0.95) and c.spawn_level == 2  # earned early
    with pytest.raises(ValueError, match="max_steps_per_level"):
        Curriculum(mode="success", min_steps_per_level=100, max_steps_per_level=50).validate()


def test_serialisation_round_trip_and_errors():
    c = Curriculum(mode="success")
    c.advance(steps=123, success_rate=0.99)
    data = json.loads(json.dumps(c.to_dict()))
    assert Curriculum.from_dict(data) == c
    assert c.copy() == c and c.copy() is not c
    assert c.state()["spawn_scale"] == 0.6
    with pytest.raises(ConfigError, match="unknown key"):
        Curriculum.from_dict({"spawn_scale": 1.0})
    with pytest.raises(ConfigError, match="one more entry"):
        Curriculum.from_dict({"spawn_steps": [1, 2]})
    with pytest.raises(ConfigError, match="unknown opponent stage"):
        Curriculum.from_dict({"opponent_stages": ["frozen", "scripted", "champion"]})


def test_reset_applies_a_curriculum_from_options():
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen")
    trainer = Curriculum()
    _, infos = env.reset(seed=0, options={"curriculum": trainer.to_dict()})
    assert infos["blue"]["spawn_scale"] == 0.2
    near = np.linalg.norm(env.task.state()[:2] - env.task.state()[8:10])
    trainer.advance(steps=1_000_000)
    _, infos = env.reset(seed=0, options={"curriculum": trainer})
    assert infos["blue"]["spawn_scale"] == 1.2
    assert infos["blue"]["curriculum/steps"] == 1_000_000
    far = np.linalg.norm(env.task.state()[:2] - env.task.state()[8:10])
    assert far > near  # the same draws, scaled: the learner starts farther from the ball
    trainer.advance(steps=5)
    assert env.curriculum.steps == 1_000_000  # the environment keeps its own copy
    env.close()


def test_the_environment_can_advance_its_own_copy():
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen", advance_curriculum=True,
                                   curriculum=Curriculum(steps=299_998))
    env.reset(seed=0)
    for _ in range(2):
        env.step({"blue": np.zeros(3)})
    assert env.curriculum.steps == 300_000
    _, infos = env.reset()
    assert infos["blue"]["spawn_scale"] == 0.6
    env.close()


class Member(Policy):
    def act(self, observation: np.ndarray) -> np.ndarray:
        return np.array([0.2, 0.0, 0.0], dtype=np.float32)


def test_curriculum_opponent_stages():
    env = soccer_marl.parallel_env(task="dribble", opponent="curriculum")
    _, infos = env.reset(seed=0)
    assert env.opponent_label == "frozen" and type(env.opponent.policy) is Frozen
    assert infos["blue"]["curriculum/opponent_level"] == 0
    _, infos = env.reset(options={"curriculum": Curriculum(steps=1_500_000)})
    assert env.opponent_label == "scripted" and infos["blue"]["curriculum/opponent_level"] == 1
    assert isinstance(env.opponent.policy, ScriptedDribbler)
    member = Member()
    _, infos = env.reset(options={"curriculum": Curriculum(steps=2_500_000),
                                  "league_opponent": member})
    assert env.opponent_label == "league" and env.opponent.policy is member
    env.step({"blue": np.zeros(3)})
    assert env._requests[1] == pytest.approx((0.2, 0.0, 0.0))
    env.reset(options={"opponent": "scripted"})  # a fixed opponent from now on
    assert env.opponent_label == "scripted"
    env.close()


def test_the_league_stage_plays_matches_on_the_tournaments_terms():
    league = Curriculum(steps=2_500_000)
    assert league.match and (league.spawn_scale, league.opponent_spawn_scale) == (1.0, 1.0)
    assert league.state()["match"] is True and (1.0, 1.0) in league.scale_pairs()
    drill = Curriculum(steps=2_500_000, league_match=False)  # the drills' terms kept
    assert not drill.match and drill.spawn_scale == 1.2 and drill.opponent_spawn_scale == 0.6
    scripted = Curriculum(steps=1_500_000)
    assert not scripted.match and scripted.spawn_scale == 1.2
    assert Curriculum.from_dict(league.to_dict()) == league


def _faces_ball(state: np.ndarray, robot: int) -> bool:
    x, y, _, yaw = state[4 * robot:4 * robot + 4]
    bx, by = state[8:10]
    return bool(np.cos(yaw - np.arctan2(by - y, bx - x)) > 0.999)


@pytest.mark.parametrize("match", [True, False])
def test_a_match_draws_the_spawns_by_coin_and_never_respawns(match):
    env = soccer_marl.parallel_env(task="dribble", opponent="curriculum",
                                   league_opponent="frozen",
                                   curriculum=Curriculum(steps=2_500_000, league_match=match))
    took_opponent_spawn = 0  # the opponent's spawn faces the ball; the learner's is random
    for seed in range(16):
        _, infos = env.reset(seed=seed)
        assert infos["blue"]["spawn_scale"] == (1.0 if match else 1.2)
        assert infos["blue"]["opponent_spawn_scale"] == (1.0 if match else 0.6)
        took_opponent_spawn += _faces_ball(env.task.state(), 0)
    assert (0 < took_opponent_spawn < 16) if match else took_opponent_spawn == 0
    env.task.arrange([(-1.0, 0.0, 0.0), (4.9, 0.0, 0.0)], (0.0, 0.0))  # red out of the area
    _, _, terms, _, infos = env.step({"blue": np.zeros(3)})
    if match:  # ended as a tournament ends it: the opponent left the area
        assert terms == {"blue": True} and env.agents == []
        assert outcome_name(infos["blue"]) == "opponent_out" and env._respawns == 0
    else:  # a drill: red put back near the ball, the episode goes on
        assert terms == {"blue": False} and env._respawns == 1
    env.close()


def test_a_training_config_turns_league_matches_off():
    from soccer_marl.training.config import CurriculumConfig

    assert CurriculumConfig().build().league_match
    built = CurriculumConfig(opponent_steps=(0, 0), league_match=False,
                             opponent_stages=("frozen", "scripted", "league")).build()
    assert built.opponent_stage == "league" and not built.match and built.spawn_scale == 0.2


# -- the mixture stage ----------------------------------------------------------------------
def _mixture(weights, **kwargs):
    return Curriculum(mode="steps", opponent_stages=("mixture",), opponent_steps=(),
                      mixture=weights, **kwargs)


def test_the_mixture_draws_opponents_by_weight_and_reports_the_draw():
    c = _mixture({"frozen": 1.0, "blocker": 3.0, "random": 0.0})
    env = soccer_marl.parallel_env(task="dribble", opponent="curriculum", curriculum=c,
                                   max_steps=2)
    labels = {0: "frozen", 1: "blocker", 2: "random"}
    counts = {name: 0 for name in labels.values()}
    for seed in range(200):
        _, infos = env.reset(seed=seed)
        draw = infos["blue"]["opponent_draw"]
        assert env.opponent_label == labels[draw]
        counts[env.opponent_label] += 1
        # a match on the tournament's terms: both spawn scales 1
        assert infos["blue"]["spawn_scale"] == infos["blue"]["opponent_spawn_scale"] == 1.0
    assert counts["random"] == 0  # weight 0: never drawn
    assert 0.65 < counts["blocker"] / 200 < 0.85  # 0.75 expected; 5 sigma is 0.15
    # the same seed draws the same opponent
    _, a = env.reset(seed=7)
    _, b = env.reset(seed=7)
    assert a["blue"]["opponent_draw"] == b["blue"]["opponent_draw"]
    env.close()


def test_the_mixture_round_trips_and_is_checked():
    c = Curriculum(mode="success", opponent_stages=("frozen", "mixture"),
                   opponent_steps=(100,), mixture={"scripted": 2.0, "self": 1.0})
    back = Curriculum.from_dict(json.loads(json.dumps(c.to_dict())))
    assert back == c and back.mixture_names == ("scripted", "self")
    assert Curriculum(opponent_stages=("frozen", "mixture"), opponent_steps=(0,),
                      mixture={"frozen": 1}).match  # the mixture plays matches
    for bad, match in (({"frozen": -1.0}, "non-negative"), ({}, "positive weight"),
                       ({"frozen": 0.0}, "positive weight"), ({"": 1.0}, "non-empty")):
        with pytest.raises(ConfigError, match=match):
            Curriculum.from_dict({**c.to_dict(), "mixture": bad})
    # names are built when the environment takes the curriculum: a typo fails at once
    with pytest.raises(ValueError, match="did you mean 'frozen'"):
        soccer_marl.parallel_env(task="dribble", opponent="curriculum",
                                 curriculum=_mixture({"frozn": 1.0}))
    with pytest.raises(ValueError, match="opponent mode"):
        soccer_marl.parallel_env(task="dribble", opponent="curriculum",
                                 curriculum=_mixture({"external": 1.0}))


def test_the_mixtures_self_is_the_league_member():
    env = soccer_marl.parallel_env(task="dribble", opponent="curriculum",
                                   curriculum=_mixture({"self": 1.0}), max_steps=2)
    with pytest.raises(RuntimeError, match="no league member"):
        env.reset(seed=0)
    member = ScriptedDribbler()
    env.set_opponent(member, opponent_id=4, league=True)
    _, infos = env.reset(seed=0)
    assert env.opponent_label == "self" and env.opponent.policy is member
    assert infos["blue"]["opponent_id"] == 4 and infos["blue"]["opponent_draw"] == 0
    env.close()
