"""The compiled type-0 Nao against SimSpark's figures (docs: shared/reference/simspark-nao.md).

The reference values are typed in here from the reference document, independently of
soccer_marl.robot.description, and compared with what MuJoCo compiled.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import World

S = math.sqrt(0.5)

#: joint -> (lower, upper) limit in degrees, SimSpark's values.
LIMITS_DEG: dict[str, tuple[float, float]] = {
    "hj1": (-120, 120), "hj2": (-45, 45),
    "raj1": (-120, 120), "raj2": (-95, 1), "raj3": (-120, 120), "raj4": (-1, 90),
    "laj1": (-120, 120), "laj2": (-1, 95), "laj3": (-120, 120), "laj4": (-90, 1),
    "rlj1": (-90, 1), "rlj2": (-45, 25), "rlj3": (-25, 100), "rlj4": (-130, 1),
    "rlj5": (-45, 75), "rlj6": (-25, 45),
    "llj1": (-90, 1), "llj2": (-25, 45), "llj3": (-25, 100), "llj4": (-130, 1),
    "llj5": (-45, 75), "llj6": (-45, 25),
}

#: joint -> rotation axis in the MuJoCo torso frame (x forward, y left, z up) at zero angles.
AXES: dict[str, tuple[float, float, float]] = {
    "hj1": (0, 0, 1), "hj2": (0, -1, 0),
    "raj1": (0, -1, 0), "raj2": (0, 0, 1), "raj3": (1, 0, 0), "raj4": (0, 0, 1),
    "laj1": (0, -1, 0), "laj2": (0, 0, 1), "laj3": (1, 0, 0), "laj4": (0, 0, 1),
    "rlj1": (0, S, S), "rlj2": (1, 0, 0), "rlj3": (0, -1, 0), "rlj4": (0, -1, 0),
    "rlj5": (0, -1, 0), "rlj6": (1, 0, 0),
    "llj1": (0, S, -S), "llj2": (1, 0, 0), "llj3": (0, -1, 0), "llj4": (0, -1, 0),
    "llj5": (0, -1, 0), "llj6": (1, 0, 0),
}

#: joint -> anchor (m) relative to the torso centre, right side; the left side mirrors y.
ANCHORS_RIGHT: dict[str, tuple[float, float, float]] = {
    "aj1": (0, -0.098, 0.075), "aj2": (0, -0.098, 0.075),
    "aj3": (0.09, -0.098, 0.084), "aj4": (0.09, -0.098, 0.084),
    "lj1": (-0.01, -0.055, -0.115), "lj2": (-0.01, -0.055, -0.115),
    "lj3": (-0.01, -0.055, -0.115), "lj4": (-0.005, -0.055, -0.235),
    "lj5": (-0.005, -0.055, -0.335), "lj6": (-0.005, -0.055, -0.335),
}
ANCHORS_HEAD: dict[str, tuple[float, float, float]] = {"hj1": (0, 0, 0.09), "hj2": (0, 0, 0.15)}

#: body -> mass (kg); right side shown, the left side has the same masses.
MASSES: dict[str, float] = {
    "torso": 1.2171, "neck": 0.05, "head": 0.35,
    "shoulder": 0.07, "upperarm": 0.15, "elbow": 0.035, "lowerarm": 0.2,
    "hip1": 0.09, "hip2": 0.125, "thigh": 0.275, "shank": 0.225, "ankle": 0.125, "foot": 0.2,
}
SIDED = ("shoulder", "upperarm", "elbow", "lowerarm", "hip1", "hip2", "thigh", "shank", "ankle",
         "foot")
TOTAL_MASS = 4.607

#: body -> centre (m) relative to the torso centre, right side.
CENTRES: dict[str, tuple[float, float, float]] = {
    "neck": (0, 0, 0.09), "head": (0, 0, 0.155),
    "shoulder": (0, -0.098, 0.075), "upperarm": (0.02, -0.108, 0.075),
    "elbow": (0.09, -0.098, 0.084), "lowerarm": (0.14, -0.098, 0.084),
    "hip1": (-0.01, -0.055, -0.115), "hip2": (-0.01, -0.055, -0.115),
    "thigh": (0, -0.055, -0.155), "shank": (0.005, -0.055, -0.28),
    "ankle": (-0.005, -0.055, -0.335), "foot": (0.025, -0.055, -0.375),
}

#: box bodies -> full sizes (m), for uniform-solid inertias.
BOXES: dict[str, tuple[float, float, float]] = {
    "torso": (0.10, 0.10, 0.18), "upperarm": (0.08, 0.07, 0.06), "lowerarm": (0.11, 0.05, 0.05),
    "thigh": (0.07, 0.07, 0.14), "shank": (0.07, 0.08, 0.11), "foot": (0.16, 0.08, 0.02),
}
SPHERES: dict[str, float] = {"head": 0.065, "shoulder": 0.01, "elbow": 0.01, "hip1": 0.01,
                             "hip2": 0.01, "ankle": 0.01}
NO_COLLISION = ("shoulder", "elbow", "hip1", "hip2", "ankle")


def _robot_hinges(model: mujoco.MjModel, prefix: str) -> dict[str, int]:
    out = {}
    for j in range(model.njnt):
        name = model.joint(j).name
        if name.startswith(prefix) and model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            out[name[len(prefix):]] = j
    return out


def _full_names() -> list[str]:
    names = ["torso", "neck", "head"]
    for side in "rl":
        names += [side + b for b in SIDED]
    return names


def test_scene_with_two_robots_and_ball_compiles(two_robot_model, name_of):
    m = two_robot_model
    for prefix in ("a/", "b/"):
        name_of(m, mujoco.mjtObj.mjOBJ_BODY, prefix + "torso")
        assert len(_robot_hinges(m, prefix)) == 22
    ball = name_of(m, mujoco.mjtObj.mjOBJ_BODY, "ball")
    assert m.body_mass[ball] == pytest.approx(0.026)
    assert m.geom_size[name_of(m, mujoco.mjtObj.mjOBJ_GEOM, "ball")][0] == pytest.approx(0.042)
    data = mujoco.MjData(m)
    mujoco.mj_step(m, data)
    assert np.isfinite(data.qpos).all()


def test_type0_has_exactly_simspark_joints(two_robot_model):
    hinges = _robot_hinges(two_robot_model, "a/")
    assert sorted(hinges) == sorted(LIMITS_DEG)
    assert len(hinges) == 22
    # one velocity motor per joint, named like the joint
    m = two_robot_model
    for name in hinges:
        act = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "a/" + name)
        assert act >= 0 and m.actuator_trnid[act, 0] == hinges[name]


@pytest.mark.parametrize("joint", sorted(LIMITS_DEG))
def test_joint_limits_match_reference(two_robot_model, joint):
    m = two_robot_model
    j = _robot_hinges(m, "a/")[joint]
    assert m.jnt_limited[j]
    lo, hi = np.degrees(m.jnt_range[j])
    assert (lo, hi) == pytest.approx(LIMITS_DEG[joint], abs=1e-6)


def test_joint_axes_match_reference(two_robot_model, zero_pose_data):
    # robot "a" stands at the origin with identity orientation, so world axes = torso frame axes
    for name, j in _robot_hinges(two_robot_model, "a/").items():
        np.testing.assert_allclose(zero_pose_data.xaxis[j], AXES[name], atol=1e-6, err_msg=name)


def test_joint_anchors_match_reference(two_robot_model, zero_pose_data, name_of):
    m, d = two_robot_model, zero_pose_data
    torso = d.xpos[name_of(m, mujoco.mjtObj.mjOBJ_BODY, "a/torso")]
    expected = dict(ANCHORS_HEAD)
    for suffix, (x, y, z) in ANCHORS_RIGHT.items():
        expected["r" + suffix] = (x, y, z)
        expected["l" + suffix] = (x, -y, z)
    for name, j in _robot_hinges(m, "a/").items():
        np.testing.assert_allclose(d.xanchor[j] - torso, expected[name], atol=1e-9, err_msg=name)


def test_body_masses_match_reference(two_robot_model, name_of):
    m = two_robot_model
    for full in _full_names():
        base = full if full in MASSES else full[1:]
        mass = m.body_mass[name_of(m, mujoco.mjtObj.mjOBJ_BODY, "a/" + full)]
        assert mass == pytest.approx(MASSES[base], rel=0.01), full


def test_total_mass(two_robot_model):
    m = two_robot_model
    robot = [i for i in range(m.nbody) if m.body(i).name.startswith("a/")]
    assert len(robot) == 23
    assert float(m.body_mass[robot].sum()) == pytest.approx(TOTAL_MASS, rel=0.005)


def test_body_centres_match_reference(two_robot_model, zero_pose_data, name_of):
    m, d = two_robot_model, zero_pose_data
    torso = d.xipos[name_of(m, mujoco.mjtObj.mjOBJ_BODY, "a/torso")]
    for base, (x, y, z) in CENTRES.items():
        names = [("r" + base, (x, y, z)), ("l" + base, (x, -y, z))] if base in SIDED else \
            [(base, (x, y, z))]
        for full, centre in names:
            com = d.xipos[name_of(m, mujoco.mjtObj.mjOBJ_BODY, "a/" + full)]
            np.testing.assert_allclose(com - torso, centre, atol=1e-9, err_msg=full)


def test_inertias_are_uniform_solids(two_robot_model, name_of):
    m = two_robot_model
    for full in _full_names():
        base = full if full in MASSES else full[1:]
        b = name_of(m, mujoco.mjtObj.mjOBJ_BODY, "a/" + full)
        mass = MASSES[base]
        if base in BOXES:
            x, y, z = BOXES[base]
            expected = [mass / 12 * (y * y + z * z), mass / 12 * (x * x + z * z),
                        mass / 12 * (x * x + y * y)]
        elif base in SPHERES:
            expected = [0.4 * mass * SPHERES[base] ** 2] * 3
        else:
            continue  # the neck capsule
        np.testing.assert_allclose(sorted(m.body_inertia[b]), sorted(expected), rtol=1e-6,
                                   err_msg=full)


def test_marker_bodies_do_not_collide(two_robot_model, name_of):
    m = two_robot_model
    for side in "rl":
        for base in NO_COLLISION:
            g = name_of(m, mujoco.mjtObj.mjOBJ_GEOM, f"a/{side}{base}")
            assert m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0, base


def test_standing_height_at_zero_angles(two_robot_model, zero_pose_data, name_of):
    """All joints at zero: the torso centre is 0.385 m above the soles."""
    m, d = two_robot_model, zero_pose_data
    torso_z = d.xpos[name_of(m, mujoco.mjtObj.mjOBJ_BODY, "a/torso")][2]
    for foot in ("a/rfoot", "a/lfoot"):
        g = name_of(m, mujoco.mjtObj.mjOBJ_GEOM, foot)
        rot = d.geom_xmat[g].reshape(3, 3)
        sole_z = d.geom_xpos[g][2] - np.abs(rot[2]) @ m.geom_size[g]
        assert torso_z - sole_z == pytest.approx(0.385, abs=1e-3), foot


def test_zero_pose_robot_stands_on_ground_at_reference_height():
    """The scene places the robot with its soles on the ground: after settling, the torso is at
    0.385 m less the contact's static sinkage."""
    world = World(SceneSpec(robots=(RobotSpec("a"),), ball=None, arena="none"))
    zero = np.zeros(len(world.robots[0].joint_names))
    for _ in range(25):
        world.apply_targets(0, zero, world.joint_angles(0))
        world.step_cycle()
    assert world.torso_height(0) == pytest.approx(0.385, abs=3e-3)
