"""Bad input gets a clear error that names the problem, and a failed reset changes nothing."""

from __future__ import annotations

import math

import numpy as np
import pytest

import soccer_marl
from soccer_marl.config import ConfigError
from soccer_marl.curriculum import Curriculum
from soccer_marl.tasks.spawns import (
    SpawnConfig,
    SpawnError,
    spawn_ball,
    spawn_learner,
    spawn_match,
    spawn_opponent,
)


@pytest.fixture(scope="module")
def env():
    e = soccer_marl.parallel_env(task="dribble", opponent="external")
    yield e
    e.close()


@pytest.fixture
def live(env):
    env.reset(seed=0)
    return env


@pytest.mark.parametrize(("action", "match"), [
    (np.zeros(2), r"shape \(3,\)"),
    (np.zeros((1, 3)), r"shape \(3,\)"),
    (np.array([0.1, np.nan, 0.0]), "finite"),
    (np.array([np.inf, 0.0, 0.0]), "finite"),
    ("fast", "real numbers"),
    (["0.1", "0", "0"], "real numbers"),
    ([True, False, True], "real numbers"),
    (np.array([0.1 + 1j, 0.0, 0.0]), "real numbers"),
    ([object(), 0.0, 0.0], "real numbers"),
])
def test_bad_actions(live, action, match):
    with pytest.raises(ValueError, match=match) as exc:
        live.step({"blue": action, "red": np.zeros(3)})
    assert "'blue'" in str(exc.value)


def test_integer_actions_are_taken_as_floats(live):
    live.step({"blue": [0, 0, 1], "red": np.zeros(3, dtype=np.int32)})
    assert live.walkers[0].engine.request == (0.0, 0.0, 1.0)
    assert all(isinstance(v, float) for v in live.walkers[0].engine.request)


def test_unknown_and_missing_agents(live):
    with pytest.raises(ValueError, match="unknown or finished agent 'green'"):
        live.step({"blue": np.zeros(3), "red": np.zeros(3), "green": np.zeros(3)})
    with pytest.raises(KeyError, match="unknown agent 'green'"):  # also a ValueError
        live.observation_space("green")
    with pytest.raises(ValueError, match="unknown agent 'green'"):
        live.action_space("green")
    with pytest.raises(ValueError, match="no action for live agent 'red'"):
        live.step({"blue": np.zeros(3)})
    with pytest.raises(ValueError, match="must be a dict"):
        live.step([np.zeros(3), np.zeros(3)])


def test_out_of_range_actions_are_clipped(live):
    _, _, _, _, infos = live.step({"blue": np.array([5.0, -3.0, 100.0]), "red": np.zeros(3)})
    assert live._requests[0] == pytest.approx((0.9, -0.4, 5.235987755982989))
    assert infos["blue"]["reward_raw/backward"] == 0.0


def test_unknown_options_warn_by_default_and_raise_when_strict(live):
    with pytest.warns(UserWarning, match=r"unknown reset option\(s\) \['curiculum'\]"):
        live.reset(seed=0, options={"curiculum": {}})
    with pytest.raises(ValueError, match="mapping"):
        live.reset(options=["curriculum"])
    strict = soccer_marl.parallel_env(task="racing", strict_options=True)
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['speed'\]"):
        strict.reset(options={"speed": 1})
    strict.close()


def test_unknown_config_keys_and_values():
    with pytest.raises(ConfigError,
                       match=r"unknown key 'action_repet'; did you mean 'action_repeat'"):
        soccer_marl.parallel_env(task="racing", action_repet=3)
    with pytest.raises(ValueError, match=r"DribbleWeights: unknown key 'bonus'"):
        soccer_marl.parallel_env(task="dribble", reward={"paper": {"bonus": 1.0}})
    with pytest.raises(ConfigError, match="action_repeat"):
        soccer_marl.parallel_env(task="racing", action_repeat=0)
    with pytest.raises(ConfigError, match="variant"):
        soccer_marl.parallel_env(task="racing", reward={"variant": "preprint"})


def test_unknown_task_opponent_and_misplaced_arguments():
    with pytest.raises(ValueError, match="unknown task 'soccer'"):
        soccer_marl.parallel_env(task="soccer")
    with pytest.raises(ValueError, match="unknown opponent 'goalie'.*external, curriculum"):
        soccer_marl.parallel_env(task="dribble", opponent="goalie")
    with pytest.raises(ValueError, match="neither a mode name"):
        soccer_marl.parallel_env(task="dribble", opponent=42)
    with pytest.raises(ValueError, match="racing task has no opponent"):
        soccer_marl.parallel_env(task="racing", opponent="scripted")
    with pytest.raises(ValueError, match="racing task has no curriculum"):
        soccer_marl.parallel_env(task="racing", curriculum={})


def test_opponent_option_needs_an_internal_opponent(live):
    with pytest.raises(ValueError, match="cannot change"):
        live.reset(options={"opponent": "scripted"})


def test_step_after_the_end_and_league_without_member():
    env = soccer_marl.parallel_env(task="racing", max_steps=1)
    env.reset(seed=0)
    env.step({"racer": np.zeros(3)})
    with pytest.raises(RuntimeError, match="call reset"):
        env.step({"racer": np.zeros(3)})
    env.close()
    league = soccer_marl.parallel_env(task="dribble", opponent="curriculum",
                                      curriculum={"steps": 3_000_000})
    with pytest.raises(RuntimeError, match="league_opponent"):
        league.reset(seed=0)
    with pytest.raises(ValueError, match="not a policy"):
        league.reset(options={"league_opponent": "best"})
    league.close()


# -- a failed reset changes nothing ----------------------------------------------------------
def test_a_failed_reset_keeps_the_old_curriculum():
    env = soccer_marl.parallel_env(task="dribble", opponent="curriculum")
    _, infos = env.reset(seed=0)
    assert infos["blue"]["spawn_scale"] == 0.2 and infos["blue"]["curriculum/steps"] == 0
    later = Curriculum(steps=1_000_000).to_dict()
    with pytest.raises(ValueError, match="unknown opponent 'nosuch'"):
        env.reset(options={"curriculum": later, "opponent": "nosuch"})
    assert env.curriculum.steps == 0 and env.opponent_label == "frozen"
    _, infos = env.reset()
    assert infos["blue"]["spawn_scale"] == 0.2 and infos["blue"]["curriculum/steps"] == 0
    # the league stage without a member: refused, and again nothing is applied
    with pytest.raises(RuntimeError, match="league_opponent"):
        env.reset(options={"curriculum": Curriculum(steps=3_000_000)})
    assert env.curriculum.steps == 0
    env.close()


def test_a_bad_seed_keeps_the_old_opponent_and_the_episode():
    env = soccer_marl.parallel_env(task="dribble", opponent="scripted")
    obs, _ = env.reset(seed=0)
    for seed in (-1, 1.5, "7", True):
        with pytest.raises(ValueError, match="seed must be None or a non-negative integer"):
            env.reset(seed=seed, options={"opponent": "frozen"})
    assert env.opponent_label == "scripted" and env.agents == ["blue"]
    env.step({"blue": np.zeros(3)})  # the episode under way goes on
    env.reset(seed=np.int64(3))  # numpy integers are seeds
    assert env.opponent_label == "scripted"
    assert env.opponent.command(env.skill)[0] != (0.0, 0.0, 0.0)
    env.close()


# -- spawn settings are checked against the area ---------------------------------------------
@pytest.mark.parametrize(("spawn", "match"), [
    ({"margin": 10}, r"spawn\.margin=10 m"),
    ({"ball_radius": 50}, r"spawn\.ball_radius=50 m spawns the ball outside"),
    ({"min_separation": 0.1}, r"spawn\.min_separation=0\.1 m lets the robots spawn on top"),
    ({"learner_x": [0, 0], "learner_y": [0, 0], "opponent_x": [0, 0], "opponent_y": [0, 0]},
     r"on top of each other.*spawn\.min_separation"),
])
def test_spawn_settings_that_do_not_fit_the_area_are_refused(spawn, match):
    with pytest.raises(ConfigError, match=match):
        soccer_marl.parallel_env(task="dribble", spawn=spawn)


def test_spawn_checks_accept_tight_but_possible_settings_and_check_curricula():
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen", spawn={"margin": 2.5})
    env.reset(seed=0)
    x, y = env.state()[0:2]
    assert abs(x) <= 4 - 2.5 + 0.05 and abs(y) <= 3 - 2.5 + 0.05  # settling moves it a little
    tiny = {"spawn_scales": [0.01] * 4, "opponent_spawn_scales": [0.01] * 4}
    with pytest.raises(ConfigError, match="curriculum: .*on top of each other"):
        env.set_curriculum(tiny)
    with pytest.raises(ConfigError, match="curriculum: .*on top of each other"):
        env.reset(options={"curriculum": tiny})
    assert env.curriculum is None
    env.close()


def test_spawn_opponent_refuses_to_stack_the_robots():
    config = SpawnConfig(opponent_x=(0.0, 0.0), opponent_y=(0.0, 0.0))
    with pytest.raises(SpawnError, match="spawn.max_tries=50"):
        spawn_opponent(np.random.default_rng(0), (0.0, 0.0), 1.0, config, avoid=[(0.1, 0.0)])


def test_a_crowded_team_spawn_is_drawn_afresh_not_refused():
    """Seed 184 put the ball where the last of six robots found no room in 50 draws (a 3v3
    reset failed about once in 370); the match is now drawn afresh, every robot clear."""
    config = SpawnConfig()
    ball, poses = spawn_match(np.random.default_rng(184), config, (1.0, 1.0), 6)
    assert len(poses) == 6
    for i, (x, y, _) in enumerate(poses):
        for ax, ay, _ in poses[:i]:
            assert math.hypot(x - ax, y - ay) >= config.min_separation
    for seed in range(300):  # and the draws that always succeeded are the same draws as before
        rng, again = np.random.default_rng(seed), np.random.default_rng(seed)
        first = spawn_match(rng, config, (1.0, 1.0), 2)
        b = spawn_ball(again, config)
        assert first == (b, [spawn_learner(again, b, 1.0, config),
                             spawn_opponent(again, b, 1.0, config, avoid=[first[1][0][:2]])])
    impossible = SpawnConfig(opponent_x=(0.0, 0.0), opponent_y=(0.0, 0.0), learner_x=(0.0, 0.0),
                             learner_y=(0.0, 0.0))
    with pytest.raises(SpawnError, match="spawn.max_tries=50"):
        spawn_match(np.random.default_rng(0), impossible, (1.0, 1.0), 2)
