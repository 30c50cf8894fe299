"""The 50 Hz angle loop: velocity commands from angle errors, speed and range clamps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soccer_marl.config import ConfigError, load
from soccer_marl.physics_config import CYCLE_DT
from soccer_marl.robot.joint_controller import JointController, JointControllerConfig
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import World


def test_proportional_and_speed_clamped():
    ctrl = JointController([np.array([6.1395, 6.1395])], JointControllerConfig(gain=0.5))
    v = ctrl.command(0, np.array([0.01, 1.0]), np.array([0.0, 0.0]))
    assert v[0] == pytest.approx(0.5 * 0.01 / CYCLE_DT)
    assert v[1] == pytest.approx(6.1395)


def test_targets_clamped_into_joint_range():
    ranges = [np.array([[-0.5, 0.5], [-1.0, 1.0]])]
    ctrl = JointController([np.array([10.0, 10.0])], JointControllerConfig(gain=1.0), ranges)
    # at the upper limit, a target beyond it asks for no motion; inside, it drives to the limit
    v = ctrl.command(0, np.array([2.0, 2.0]), np.array([0.5, 0.9]))
    assert v[0] == pytest.approx(0.0)
    assert v[1] == pytest.approx(0.1 / CYCLE_DT)


def test_mismatched_ranges_rejected():
    with pytest.raises(ValueError):
        JointController([np.ones(2), np.ones(2)], None, [np.zeros((2, 2))])


@pytest.mark.parametrize("gain", [0.0, -1.0, 3.0, math.nan])
def test_bad_gain_rejected(gain):
    with pytest.raises(ConfigError):
        load(JointControllerConfig, gain=gain)


def test_world_controller_uses_model_limits():
    world = World(SceneSpec(robots=(RobotSpec("a"),), ball=None, arena="none"))
    h = world.robots[0]
    i = h.joint_names.index("raj2")  # -95..1 deg
    targets = np.zeros(len(h.joint_names))
    targets[i] = math.radians(30.0)
    world.apply_targets(0, targets, world.joint_angles(0))
    v = world.data.ctrl[h.actuators[i]]
    assert v == pytest.approx(world.controller.config.gain * math.radians(1.0) / CYCLE_DT)


def test_arm_driven_into_its_stop_does_not_overshoot(make_stand_world):
    """SimSpark's motor stops at a joint limit; commanding beyond it must not push through."""
    world = make_stand_world(SceneSpec(robots=(RobotSpec("a"),), ball=None, arena="none"))
    h = world.robots[0]
    i = h.joint_names.index("laj2")  # -1..95 deg
    targets = world.joint_angles(0).copy()
    targets[i] = math.radians(-60.0)
    worst = 0.0
    for _ in range(50):
        world.apply_targets(0, targets, world.joint_angles(0))
        world.step_cycle()
        worst = min(worst, math.degrees(world.joint_angles(0)[i]))
    assert worst > -1.5
    assert math.degrees(world.joint_angles(0)[i]) == pytest.approx(-1.0, abs=0.3)
