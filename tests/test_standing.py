"""A Nao holds its stance for 30 s through the 50 Hz angle loop, with noisy perception."""

from __future__ import annotations

import numpy as np
import pytest

from soccer_marl.robot.poses import STAND_DEG, pose_vector
from soccer_marl.world.perception import Perception, PerceptionConfig
from soccer_marl.world.scene import RobotSpec, SceneSpec

CYCLES = 1500  # 30 s of 20 ms cycles
MIN_TORSO_HEIGHT = 0.3
MAX_DRIFT = 0.15  # m; noise makes the feet shuffle a little, not walk away
MAX_TILT_DEG = 10.0


@pytest.mark.parametrize("seed", [0, 1])
def test_stands_30s_with_perception_noise(make_stand_world, seed):
    world = make_stand_world(SceneSpec(robots=(RobotSpec("a"),), ball=None, arena="none"))
    perception = Perception(world, PerceptionConfig(noise=True), np.random.default_rng(seed))
    stand = pose_vector(world.robots[0].joint_names, STAND_DEG)
    start = world.data.qpos[:2].copy()
    noisy_cycles = 0
    for cycle in range(CYCLES):
        percept = perception.sense(0)
        noisy_cycles += not np.array_equal(percept.joint_angles, world.joint_angles(0))
        world.apply_targets(0, stand, percept.joint_angles)
        world.step_cycle()
        assert np.isfinite(world.data.qpos).all(), f"NaN at cycle {cycle}"
        assert not world.fallen(0), f"fell at cycle {cycle}"
        assert world.torso_height(0) > MIN_TORSO_HEIGHT, f"sank at cycle {cycle}"
        tilt = np.degrees(np.arccos(np.clip(world.data.xmat[world.robots[0].torso_body][8], -1, 1)))
        assert tilt < MAX_TILT_DEG, f"torso tilted {tilt:.1f} deg at cycle {cycle}"
    assert world.time == pytest.approx(30.0)
    assert noisy_cycles == CYCLES  # the noise really was on
    assert np.linalg.norm(world.data.qpos[:2] - start) < MAX_DRIFT
    # and the pose was held
    assert np.degrees(np.abs(world.joint_angles(0) - stand)).max() < 3.0


def test_dropped_from_10cm_lands_standing(make_stand_world):
    world = make_stand_world(SceneSpec(robots=(RobotSpec("a"),), ball=None, arena="none"))
    stand = pose_vector(world.robots[0].joint_names, STAND_DEG)
    settled = world.torso_height(0)
    world.data.qpos[world.robots[0].root_qpos + 2] += 0.1
    world.forward()
    deepest = 0.0
    for _ in range(150):  # 3 s
        world.apply_targets(0, stand, world.joint_angles(0))
        world.step_cycle()
        if world.data.ncon:
            deepest = max(deepest, float(-world.data.contact.dist.min()))
        assert not world.fallen(0)
    assert np.isfinite(world.data.qpos).all()
    assert world.torso_height(0) == pytest.approx(settled, abs=0.005)
    assert np.linalg.norm(world.data.qvel) < 1e-2  # come to rest, no bouncing or jitter
    assert deepest < 0.03  # soft contacts, but no sinking through the ground
