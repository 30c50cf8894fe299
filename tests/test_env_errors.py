"""Bad input gets a clear error that names the problem."""

from __future__ import annotations

import numpy as np
import pytest

import soccer_marl
from soccer_marl.config import ConfigError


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
    ("fast", "numeric"),
])
def test_bad_actions(live, action, match):
    with pytest.raises(ValueError, match=match) as exc:
        live.step({"blue": action, "red": np.zeros(3)})
    assert "'blue'" in str(exc.value)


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
    assert infos["blue"]["reward_terms"]["raw"]["backward"] == 0.0


def test_unknown_options(live):
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['curiculum'\]"):
        live.reset(seed=0, options={"curiculum": {}})
    with pytest.raises(ValueError, match="mapping"):
        live.reset(options=["curriculum"])
    lenient = soccer_marl.parallel_env(task="racing", strict_options=False)
    with pytest.warns(UserWarning, match="unknown reset option"):
        lenient.reset(options={"speed": 1})
    lenient.close()


def test_unknown_config_keys_and_values():
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['action_repet'\]"):
        soccer_marl.parallel_env(task="racing", action_repet=3)
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['bonus'\]"):
        soccer_marl.parallel_env(task="dribble", reward={"paper": {"bonus": 1.0}})
    with pytest.raises(ConfigError, match="action_repeat"):
        soccer_marl.parallel_env(task="racing", action_repeat=0)
    with pytest.raises(ConfigError, match="variant"):
        soccer_marl.parallel_env(task="racing", reward={"variant": "preprint"})


def test_unknown_task_opponent_and_misplaced_arguments():
    with pytest.raises(ValueError, match="unknown task 'soccer'"):
        soccer_marl.parallel_env(task="soccer")
    with pytest.raises(ValueError, match="unknown opponent 'goalie'"):
        soccer_marl.parallel_env(task="dribble", opponent="goalie")
    with pytest.raises(ValueError, match="neither a mode name nor a policy"):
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
