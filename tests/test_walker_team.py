"""Ticking a scene's walkers together (WalkerTeam) gives exactly what ticking them one by one
gives: the batched perception, angle loop and motor write are a faster form, not a new model."""

from __future__ import annotations

import numpy as np
import pytest

from soccer_marl.robot.joint_controller import JointController
from soccer_marl.walking.lipm import LipmChain, LipmTrajectory, omega
from soccer_marl.walking.params import load_walk_params
from soccer_marl.walking.walker import Walker, WalkerTeam
from soccer_marl.world.perception import Perception, PerceptionBatch, PerceptionConfig
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import World

SPEC = SceneSpec(robots=(RobotSpec("a", x=-1.0), RobotSpec("b", colour="red", x=1.0, yaw=3.0)),
                 arena="dribble")
REQUESTS = ((0.5, 0.0, 0.3), (0.2, -0.2, -1.0))


def _walkers(noise: bool) -> tuple[World, list[Walker]]:
    world = World(SPEC)
    params = load_walk_params()
    walkers = [Walker(world, i, params, PerceptionConfig(noise=noise),
                      np.random.default_rng(10 + i)) for i in range(2)]
    for w, r, request in zip(walkers, SPEC.robots, REQUESTS, strict=True):
        w.place(r.x, r.y, r.yaw)
        w.set_request(*request)
    world.forward()
    return world, walkers


@pytest.mark.parametrize("noise", [False, True])
def test_team_tick_equals_walkers_one_by_one(noise):
    one_world, one = _walkers(noise)
    team_world, walkers = _walkers(noise)
    team = WalkerTeam(walkers)
    assert team._fused is not None  # the compiled team cycle, not the walker-by-walker one
    for cycle in range(160):
        if cycle == 20:  # a kick: the walk stops, the kick writes that robot's targets
            for w in (one[0], walkers[0]):
                w.engine.kick("left", 0.1)
        if cycle == 60:  # a placement mid-way: that robot's angle loop restarts
            for w in (one[1], walkers[1]):
                w.place(1.0, 0.5, 0.0)
                w.set_request(0.3, 0.0, 0.0)
                w.world.forward()
        if cycle == 90:  # new generators, as a seeded reset gives: the noise starts afresh
            for k, w in enumerate(one + walkers):
                w.perception.rng = np.random.default_rng(20 + k % 2)
        for w in one:
            w.tick()
        team.tick()
        np.testing.assert_array_equal(team_world.data.ctrl, one_world.data.ctrl)
        one_world.step_cycle()
        team_world.step_cycle()
    np.testing.assert_array_equal(team_world.data.qpos, one_world.data.qpos)
    assert np.abs(team_world.data.ctrl).max() > 0.1  # the robots were driven


def test_team_needs_every_robot_in_order():
    world, walkers = _walkers(False)
    with pytest.raises(ValueError):
        WalkerTeam(walkers[::-1])
    with pytest.raises(ValueError):
        WalkerTeam(walkers[:1])


def test_perception_batch_equals_single_percepts():
    world, _ = _walkers(True)
    world.step_cycle(3)
    single = [Perception(world, PerceptionConfig(noise=True), np.random.default_rng(i))
              for i in range(2)]
    batch = PerceptionBatch(world, [Perception(world, PerceptionConfig(noise=True),
                                               np.random.default_rng(i)) for i in range(2)])
    for _ in range(3):
        q, imu = batch.sense()
        percepts = [p.sense(i) for i, p in enumerate(single)]
        np.testing.assert_array_equal(q, np.concatenate([s.joint_angles for s in percepts]))
        assert imu == [(s.roll, s.pitch, s.yaw, *s.gyro.tolist()) for s in percepts]


def test_command_all_equals_command_per_robot():
    rng = np.random.default_rng(0)
    speeds = [np.full(3, 2.0), np.full(2, 1.0)]
    ranges = [np.array([[-1.0, 1.0]] * 3), np.array([[-0.5, 0.5]] * 2)]
    one, both = JointController(speeds, None, ranges), JointController(speeds, None, ranges)
    for k in range(6):
        if k == 3:  # robot 1 placed again: no feedforward for it on the next command
            one.reset(1)
            both.reset(1)
        targets, measured = rng.uniform(-1.5, 1.5, 5), rng.uniform(-1.0, 1.0, 5)
        expected = np.concatenate([one.command(0, targets[:3], measured[:3]),
                                   one.command(1, targets[3:], measured[3:])])
        np.testing.assert_array_equal(both.command_all(targets, measured), expected)


def test_lipm_chain_matches_fresh_trajectories():
    w, durations, zmp = omega(0.26), (0.01, 0.1, 0.01), (0.0, 0.02, 0.03, 0.05)
    chain = LipmChain(w, durations)
    for a, b in ((chain.boundary_value(zmp, -0.01, 0.04),
                  LipmTrajectory.boundary_value(w, durations, zmp, -0.01, 0.04)),
                 (chain.shifted(zmp, 0.0, 0.3, 0.06, (1, 2), 0.05),
                  LipmTrajectory.shifted(w, durations, zmp, 0.0, 0.3, 0.06, (1, 2), 0.05))):
        for t in np.linspace(0.0, 0.12, 13):
            assert a.position(t) == b.position(t) and a.velocity(t) == b.velocity(t)
        assert a.segments == b.segments and a.shift == b.shift
    with pytest.raises(ValueError):
        chain.boundary_value((0.0, 0.1), 0.0, 0.0)


def test_an_engine_takes_only_records_of_its_own_kinds():
    from soccer_marl.walking import leg_targets
    _, walkers = _walkers(False)
    engine = walkers[0].engine
    with pytest.raises(ValueError, match="walk record"):
        engine.bind_records(np.zeros(2, leg_targets.WALK), np.zeros(1, leg_targets.STEP))
    with pytest.raises(ValueError, match="step record"):
        engine.bind_records(np.zeros(1, leg_targets.WALK), np.zeros(1, leg_targets.WALK))


def test_robots_sensed_differently_tick_walker_by_walker():
    world = World(SPEC)
    params = load_walk_params()
    walkers = [Walker(world, i, params, PerceptionConfig(noise=i == 0),
                      np.random.default_rng(i)) for i in range(2)]
    team = WalkerTeam(walkers)
    assert not team.sensors.batched and team._fused is None
    with pytest.raises(RuntimeError, match="differ"):
        team.sensors.read()
    team.tick()  # the walker-by-walker cycle
    world.step_cycle()
