"""Perception: exact without noise, Gaussian with the configured spreads with noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soccer_marl.config import ConfigError, load
from soccer_marl.world.perception import Perception, PerceptionConfig
from soccer_marl.world.scene import RobotSpec, SceneSpec

SAMPLES = 3000


@pytest.fixture
def world(make_stand_world):
    w = make_stand_world(SceneSpec(robots=(RobotSpec("a", yaw=0.3),), ball=None, arena="none"))
    w.step_cycle(5)  # some real motion so gyro and angles are not trivially zero
    return w


def _truth(world):
    p = Perception(world, PerceptionConfig(noise=False))
    return p.sense(0)


def test_noise_off_is_exact(world):
    p = Perception(world, PerceptionConfig(noise=False), np.random.default_rng(0))
    rot = world.data.xmat[world.robots[0].torso_body].reshape(3, 3)
    for _ in range(3):
        s = p.sense(0)
        np.testing.assert_array_equal(s.joint_angles, world.joint_angles(0))
        h = world.robots[0]
        np.testing.assert_array_equal(s.gyro, world.data.qvel[h.root_qvel + 3:h.root_qvel + 6])
        assert s.yaw == pytest.approx(math.atan2(rot[1, 0], rot[0, 0]))
        assert s.yaw == pytest.approx(0.3, abs=0.01)
        assert abs(s.roll) < 0.05 and abs(s.pitch) < 0.05
        world.step_cycle()


def test_percept_is_a_copy(world):
    s = Perception(world, PerceptionConfig(noise=False)).sense(0)
    s.joint_angles[:] = 99.0
    assert not np.any(world.joint_angles(0) == 99.0)


def test_noise_on_has_configured_spread(world):
    config = PerceptionConfig(noise=True)
    p = Perception(world, config, np.random.default_rng(1))
    truth = _truth(world)
    q, o, g = [], [], []
    for _ in range(SAMPLES):
        s = p.sense(0)
        q.append(s.joint_angles - truth.joint_angles)
        o.append([s.roll - truth.roll, s.pitch - truth.pitch, s.yaw - truth.yaw])
        g.append(s.gyro - truth.gyro)
    q, o, g = (np.degrees(np.asarray(x)) for x in (q, o, g))
    # quantisation to 0.01 deg adds a uniform error of std 0.01 / sqrt(12)
    expected_q = math.hypot(config.joint_angle_deg, config.quantum_deg / math.sqrt(12))
    assert q.std() == pytest.approx(expected_q, rel=0.05)
    assert abs(q.mean()) < 0.01
    assert o.std() == pytest.approx(config.orientation_deg, rel=0.05)
    assert g.std() == pytest.approx(config.gyro_deg_s, rel=0.05)
    # independent across joints: per-joint spreads all near the same figure
    assert np.allclose(q.std(axis=0), expected_q, rtol=0.15)
    # joint angles arrive in SimSpark's two-decimal degrees
    sensed = np.degrees(p.sense(0).joint_angles) / config.quantum_deg
    np.testing.assert_allclose(sensed, np.round(sensed), atol=1e-6)


def test_noise_follows_config(world):
    config = PerceptionConfig(noise=True, joint_angle_deg=1.0, quantum_deg=0.0)
    p = Perception(world, config, np.random.default_rng(2))
    truth = _truth(world).joint_angles
    d = np.degrees(np.array([p.sense(0).joint_angles - truth for _ in range(SAMPLES)]))
    assert d.std() == pytest.approx(1.0, rel=0.05)


def test_seeded_noise_is_reproducible(world):
    a = Perception(world, PerceptionConfig(noise=True), np.random.default_rng(5)).sense(0)
    b = Perception(world, PerceptionConfig(noise=True), np.random.default_rng(5)).sense(0)
    np.testing.assert_array_equal(a.joint_angles, b.joint_angles)


def test_negative_noise_rejected():
    with pytest.raises(ConfigError, match="joint_angle_deg"):
        load(PerceptionConfig, joint_angle_deg=-0.1)
