"""The shipped environment configs: they are the code defaults, and variants switch cleanly."""

from __future__ import annotations

import pytest

from soccer_marl.config import load, read_yaml, to_dict
from soccer_marl.tasks import DribbleConfig, GameConfig, RacingConfig
from soccer_marl.tasks.rewards import DribbleWeights


@pytest.mark.parametrize(("cls", "path"), [(RacingConfig, "env/racing.yaml"),
                                           (DribbleConfig, "env/dribble.yaml"),
                                           (GameConfig, "env/game.yaml")])
def test_shipped_configs_are_the_code_defaults(cls, path):
    loaded = load(cls, path)
    assert to_dict(loaded) == to_dict(cls())
    assert set(read_yaml(path)) <= set(to_dict(cls()))


def test_released_configs():
    dribble = load(DribbleConfig, "env/dribble_released.yaml")
    assert dribble.action_repeat == 3 and dribble.max_steps == 5000
    assert dribble.reward.variant == "released"
    assert dribble.reward.weights == DribbleWeights(opponent_dribbled=0.0, backward=0.1)
    racing = load(RacingConfig, "env/racing_released.yaml")
    assert racing.action_repeat == 1 and racing.max_steps == 2000
    assert racing.reward.variant == "released"


def test_overriding_one_weight_keeps_the_others():
    config = load(DribbleConfig, "env/dribble.yaml",
                  reward={"variant": "paper", "paper": {"proximity": 0.1}})
    assert config.reward.weights.proximity == 0.1
    assert config.reward.weights.ball_progress == 5.0
    robust = load(DribbleConfig, "env/dribble.yaml", reward={"robust": {"time": -0.02}})
    assert robust.reward.variant == "robust"  # the environment's default
    assert robust.reward.weights.time == -0.02 and robust.reward.weights.out == -10.0
