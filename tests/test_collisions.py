"""Robots collide with each other, the ground and the ball, never with themselves."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from soccer_marl.robot.mjcf import collision_bits
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import World


def contact_pairs(world: World, owners: list[str | None]) -> list[tuple[str | None, str | None]]:
    d = world.data
    return [(owners[d.contact.geom1[i]], owners[d.contact.geom2[i]]) for i in range(d.ncon)]


def test_collision_bits_exclude_self_pairs(two_robot_model, geom_owners):
    m = two_robot_model
    owners = geom_owners(m)
    for robot in ("a", "b"):
        geoms = [g for g in range(m.ngeom) if owners[g] == robot]
        assert len(geoms) == 23
        for g1, g2 in itertools.combinations(geoms, 2):
            ct1, ca1 = int(m.geom_contype[g1]), int(m.geom_conaffinity[g1])
            ct2, ca2 = int(m.geom_contype[g2]), int(m.geom_conaffinity[g2])
            assert ct1 & ca2 == 0 and ct2 & ca1 == 0, (m.geom(g1).name, m.geom(g2).name)


def test_collision_bits_keep_other_pairs(two_robot_model, geom_owners):
    m = two_robot_model
    owners = geom_owners(m)
    ground = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ground")
    ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball")

    def collide(g1: int, g2: int) -> bool:
        return bool(m.geom_contype[g1] & m.geom_conaffinity[g2]
                    or m.geom_contype[g2] & m.geom_conaffinity[g1])

    solid = {r: [g for g in range(m.ngeom) if owners[g] == r and m.geom_contype[g]]
             for r in ("a", "b")}
    assert len(solid["a"]) == 13  # 23 bodies less the 10 small collision-free marker spheres
    for g1, g2 in itertools.product(solid["a"], solid["b"]):
        assert collide(g1, g2)
    for g in solid["a"] + solid["b"]:
        assert collide(g, ground) and collide(g, ball)
    assert collide(ball, ground)


def test_collision_bits_many_robots():
    n = 6
    bits = [collision_bits(i, n) for i in range(n)]
    for i, j in itertools.product(range(n), repeat=2):
        ct_i, ca_i = bits[i]
        ct_j, ca_j = bits[j]
        touching = bool(ct_i & ca_j or ct_j & ca_i)
        assert touching == (i != j)
    with pytest.raises(ValueError):
        collision_bits(0, 31)


def test_overlapping_robots_touch(make_stand_world, geom_owners):
    spec = SceneSpec(robots=(RobotSpec("a", x=0.0), RobotSpec("b", x=0.08, yaw=np.pi)), ball=None)
    world = make_stand_world(spec)
    pairs = contact_pairs(world, geom_owners(world.model))
    assert ("a", "b") in pairs or ("b", "a") in pairs
    assert not any(p[0] == p[1] and p[0] is not None for p in pairs)


def test_robot_dropped_on_robot_collides(make_stand_world, geom_owners):
    spec = SceneSpec(robots=(RobotSpec("a"), RobotSpec("b", x=0.05)), ball=None)
    world = make_stand_world(spec)
    b = world.robots[1]
    world.data.qpos[b.root_qpos + 2] += 0.45  # b's feet above a's head
    world.forward()
    owners = geom_owners(world.model)
    robot_robot = 0
    for _ in range(50):
        world.step_cycle()
        pairs = contact_pairs(world, owners)
        robot_robot += sum(p in (("a", "b"), ("b", "a")) for p in pairs)
        assert not any(p[0] == p[1] and p[0] is not None for p in pairs)
    assert robot_robot > 0
    assert np.isfinite(world.data.qpos).all()


def test_no_self_contact_under_random_motion(geom_owners):
    """Random joint targets flail both robots (they fall and tumble): robot-robot and
    robot-ground contacts happen, and parts of one robot pass through each other, but no
    contact is ever between two geoms of the same robot."""
    spec = SceneSpec(robots=(RobotSpec("a"), RobotSpec("b", x=0.3, yaw=np.pi)), ball=None)
    world = World(spec)
    m, d = world.model, world.data
    owners = geom_owners(m)
    rng = np.random.default_rng(7)
    ranges = [m.jnt_range[m.actuator_trnid[h.actuators, 0]] for h in world.robots]
    solid = {r: [g for g in range(m.ngeom) if owners[g] == r and m.geom_contype[g]]
             for r in ("a", "b")}
    parent = m.body_parentid
    non_adjacent = [(g1, g2) for g1, g2 in itertools.combinations(solid["a"], 2)
                    if parent[m.geom_bodyid[g1]] != m.geom_bodyid[g2]
                    and parent[m.geom_bodyid[g2]] != m.geom_bodyid[g1]]
    kinds: set[tuple[str | None, str | None]] = set()
    self_overlaps = 0
    targets = [np.zeros(len(h.joint_names)) for h in world.robots]
    for cycle in range(400):
        if cycle % 10 == 0:
            targets = [rng.uniform(r[:, 0], r[:, 1]) for r in ranges]
        for i in range(len(world.robots)):
            world.apply_targets(i, targets[i], world.joint_angles(i))
        for _ in range(world.substeps):
            mujoco.mj_step(m, d)
            for g1, g2 in contact_pairs(world, owners):
                assert not (g1 == g2 and g1 is not None), f"self-contact in robot {g1}"
                kinds.add(tuple(sorted((g1 or "world", g2 or "world"))))
        if cycle % 20 == 0:
            self_overlaps += sum(mujoco.mj_geomDistance(m, d, g1, g2, 0.01, None) < 0
                                 for g1, g2 in non_adjacent)
    assert np.isfinite(d.qpos).all()
    assert ("a", "b") in kinds and ("a", "world") in kinds
    assert self_overlaps > 0, "the motion never made a robot's parts overlap: test is vacuous"
