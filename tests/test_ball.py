"""The ball: size and mass, and its rolling resistance against BallConfig's derived figures."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from soccer_marl.bench.physics import rolling_ball_world
from soccer_marl.config import ConfigError, load
from soccer_marl.physics_config import PhysicsConfig
from soccer_marl.world.ball import BallConfig
from soccer_marl.world.world import World

STOP_SPEED = 1e-3  # m/s
MAX_CYCLES = 500  # 10 s


def roll(ball: BallConfig, speed: float, physics: PhysicsConfig | None = None
         ) -> tuple[World, float, float | None]:
    """Roll the ball along +x at ``speed`` (pure rolling: spin = speed / radius, a test-only
    initial condition) until it stops; (world, distance, stopping time or None)."""
    world = rolling_ball_world(ball, speed, physics)
    a, b = world.ball_qpos, world.ball_qvel
    start = world.data.qpos[a:a + 3].copy()
    stopped = None
    for cycle in range(MAX_CYCLES):
        world.step_cycle()
        assert abs(world.data.qpos[a + 2] - ball.radius) < 2e-3, "the ball left the ground"
        if np.linalg.norm(world.data.qvel[b:b + 3]) < STOP_SPEED:
            stopped = (cycle + 1) * 0.02
            break
    distance = float(np.linalg.norm(world.data.qpos[a:a + 2] - start[:2]))
    return world, distance, stopped


def test_ball_is_robocup_3d_ball(two_robot_model):
    m = two_robot_model
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball")
    assert m.geom_size[g][0] == pytest.approx(0.042)
    assert m.body_mass[m.geom_bodyid[g]] == pytest.approx(0.026)
    assert m.geom_condim[g] == 6  # rolling and torsional friction act


def test_derived_figures():
    ball = BallConfig()
    assert ball.rolling_deceleration == pytest.approx(0.5)
    assert ball.stopping_distance(1.0) == pytest.approx(1.0)
    assert ball.stopping_distance(2.0) == pytest.approx(4.0)
    # rigid solid sphere: a = mu_roll g / (1.4 r)
    assert ball.ideal_rolling_friction * 9.81 / (1.4 * 0.042) == pytest.approx(0.5)


def test_rolling_ball_stops_at_derived_distance():
    ball = BallConfig()
    world, distance, stopped = roll(ball, 1.0)
    ideal_time = 1.0 / ball.rolling_deceleration  # 2 s
    assert stopped is not None, "the ball never stopped"
    assert stopped < 1.5 * ideal_time
    assert distance == pytest.approx(ball.stopping_distance(1.0), rel=0.15)
    # and at rest it stays: no creep
    b = world.ball_qpos
    rest = world.data.qpos[b:b + 2].copy()
    world.step_cycle(50)
    assert np.linalg.norm(world.data.qpos[b:b + 2] - rest) < 1e-3


@pytest.mark.parametrize("timestep", [0.0025, 0.005, 0.01])
@pytest.mark.parametrize("cone", ["pyramidal", "elliptic"])
def test_rolling_calibration_holds_across_timesteps_and_cones(timestep, cone):
    ball = BallConfig()
    _, distance, stopped = roll(ball, 1.0, load(PhysicsConfig, timestep=timestep, cone=cone))
    assert stopped is not None
    assert distance == pytest.approx(ball.stopping_distance(1.0), rel=0.03)


@pytest.mark.parametrize("speed", [0.5, 2.0])
def test_stopping_distance_scales_with_speed_squared(speed):
    """A constant deceleration, not a viscous creep: the distance goes with v^2."""
    ball = BallConfig()
    _, distance, stopped = roll(ball, speed)
    assert stopped is not None
    assert distance == pytest.approx(ball.stopping_distance(speed), rel=0.03)
    assert stopped == pytest.approx(speed / ball.rolling_deceleration, abs=0.2)


@pytest.mark.parametrize("cone", ["pyramidal", "elliptic"])
@pytest.mark.parametrize(("deceleration", "sliding"), [(1.0, 0.8), (2.0, 0.8), (0.5, 0.5),
                                                       (1.0, 1.2)])
def test_calibration_holds_for_other_surfaces(cone, deceleration, sliding):
    ball = load(BallConfig, rolling_deceleration=deceleration, sliding_friction=sliding)
    _, distance, stopped = roll(ball, 1.0, load(PhysicsConfig, cone=cone))
    assert stopped is not None
    assert distance == pytest.approx(ball.stopping_distance(1.0), rel=0.03)


def test_rolling_friction_depends_on_cone():
    ball = BallConfig()
    assert ball.rolling_friction == pytest.approx(ball.rolling_friction_for("pyramidal"))
    # the elliptic cone needs hardly more than the rigid-body figure, the pyramidal ~9 % more
    assert ball.rolling_friction_for("elliptic") == pytest.approx(ball.ideal_rolling_friction,
                                                                  rel=0.01)
    assert ball.rolling_friction_for("pyramidal") > 1.05 * ball.ideal_rolling_friction
    with pytest.raises(ValueError, match="cone"):
        ball.rolling_friction_for("conical")


@pytest.mark.parametrize("bad", [{"radius": 0.0}, {"mass": -1.0},
                                 {"rolling_deceleration": math.nan},
                                 {"contact_solimp": [0.99, 1.5, 0.001]},
                                 {"rolling_deceleration": 9.0, "sliding_friction": 0.8}])
def test_invalid_ball_config_raises(bad):
    with pytest.raises(ConfigError):
        load(BallConfig, **bad)
