"""The walking engine in simulation: a short walk moves the robot forward, it starts and stops."""

import math

import numpy as np
import pytest

from soccer_marl.config import ConfigError
from soccer_marl.walking.engine import WalkingEngine
from soccer_marl.walking.params import WalkParams, load_walk_params
from soccer_marl.walking.trials import constant, run_trial


@pytest.fixture(scope="module")
def params() -> WalkParams:
    return load_walk_params()


def test_short_walk_moves_forward(params):
    result = run_trial(params, constant((0.3, 0.0, 0.0)), 4.0, seed=1, noise=True)
    assert not result.fell
    assert result.distance_x > 0.5  # requested 0.3 m/s for 4 s, with the acceleration ramp
    assert abs(result.final_position[1]) < 0.3


def test_zero_request_stands_still(params):
    result = run_trial(params, constant((0.0, 0.0, 0.0)), 3.0, seed=2, noise=True)
    assert not result.fell
    assert math.hypot(*result.final_position) < 0.03


def test_engine_starts_and_stops_cleanly(params):
    engine = WalkingEngine(params)
    stance = engine.stance()
    assert engine.state == "standing"
    engine.set_request(0.4, 0.0, 0.0)
    for _ in range(100):
        engine.tick()
    assert engine.state == "walking" and engine.steps > 5
    engine.set_request(0.0, 0.0, 0.0)
    for _ in range(200):
        engine.tick()
    assert engine.state == "standing"
    # Back in the stance, moved forward in the walk frame, feet side by side.
    assert engine.torso.x > 0.2
    np.testing.assert_allclose(engine.tick(), stance, atol=1e-9)


def test_targets_are_continuous_and_within_joint_speed(params):
    engine = WalkingEngine(params)
    engine.set_request(0.5, 0.1, 0.5)
    previous = engine.tick().copy()
    for _ in range(150):
        targets = engine.tick().copy()
        # No jump larger than two cycles at twice SimSpark's joint speed limit.
        assert np.max(np.abs(targets - previous)) < 2 * 6.1395 * 0.02 * 2
        previous = targets


def test_bad_request_and_config():
    engine = WalkingEngine()
    with pytest.raises(ValueError, match="finite"):
        engine.set_request(float("inf"), 0.0, 0.0)
    with pytest.raises(ConfigError, match="step_perod"):
        load_walk_params(step_perod=0.2)
    with pytest.raises(ConfigError):
        load_walk_params(step_period=-1.0)
