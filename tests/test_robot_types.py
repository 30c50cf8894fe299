"""SimSpark's heterogeneous robot types 1-4, measured on the compiled MuJoCo model.

Reference values typed in from the robot-type table of shared/reference/simspark-nao.md.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from soccer_marl.robot.description import robot_type
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import World

#: type -> (hip half-width, thigh length, shank length, elbow offset) (m)
GEOMETRY: dict[int, tuple[float, float, float, float]] = {
    0: (0.055, 0.12, 0.10, 0.07),
    1: (0.055, 0.13832, 0.11832, 0.10664),
    2: (0.055, 0.12, 0.10, 0.07),
    3: (0.072954, 0.147868, 0.127868, 0.125737),
    4: (0.055, 0.12, 0.10, 0.07),
}
#: type -> (lj5 max speed, lj6 max speed) (rad/s)
ANKLE_SPEEDS: dict[int, tuple[float, float]] = {
    0: (6.1395, 6.1395), 1: (6.1395, 6.1395), 2: (8.80667, 3.47234), 3: (6.1395, 6.1395),
    4: (6.1395, 6.1395),
}
JOINT_SPEED = 6.1395
KNEE_X_OFFSET = 0.005  # the knee sits 5 mm ahead of the hip in x (the reference table)
ANKLE_ABOVE_SOLE = 0.05
TOTAL_MASS = 4.607
TYPES = sorted(GEOMETRY)


@pytest.fixture(scope="module")
def all_types() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """One scene with a robot of each type, "t0".."t4", 1 m apart; kinematics at zero angles."""
    spec = SceneSpec(robots=tuple(RobotSpec(f"t{t}", params=robot_type(t), y=float(t))
                                  for t in TYPES), ball=None, arena="none")
    model = World(spec).model
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return model, data


def _jid(model: mujoco.MjModel, name: str) -> int:
    j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    assert j >= 0, f"joint {name} missing"
    return j


def _bid(model: mujoco.MjModel, name: str) -> int:
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    assert b >= 0, f"body {name} missing"
    return b


@pytest.mark.parametrize("t", TYPES)
@pytest.mark.parametrize("side", ["l", "r"])
def test_leg_lengths(all_types, t, side):
    model, data = all_types
    _, thigh, shank, _ = GEOMETRY[t]
    hip = data.xanchor[_jid(model, f"t{t}/{side}lj3")]
    knee = data.xanchor[_jid(model, f"t{t}/{side}lj4")]
    ankle = data.xanchor[_jid(model, f"t{t}/{side}lj5")]
    # vertical lengths are the table's; the knee's 5 mm x offset makes the thigh slightly longer
    assert hip[2] - knee[2] == pytest.approx(thigh, abs=1e-6)
    assert knee[2] - ankle[2] == pytest.approx(shank, abs=1e-6)
    assert np.linalg.norm(hip - knee) == pytest.approx(math.hypot(thigh, KNEE_X_OFFSET), abs=1e-6)
    assert knee[0] - hip[0] == pytest.approx(KNEE_X_OFFSET, abs=1e-6)
    assert np.linalg.norm(knee - ankle) == pytest.approx(shank, abs=1e-6)


@pytest.mark.parametrize("t", TYPES)
def test_hip_half_width(all_types, t):
    model, data = all_types
    torso = data.xpos[_bid(model, f"t{t}/torso")]
    half = GEOMETRY[t][0]
    for side, sign in (("l", 1.0), ("r", -1.0)):
        for j in (1, 2, 3, 4, 5, 6):
            anchor = data.xanchor[_jid(model, f"t{t}/{side}lj{j}")]
            assert anchor[1] - torso[1] == pytest.approx(sign * half, abs=1e-9), (side, j)


@pytest.mark.parametrize("t", TYPES)
def test_elbow_offset_along_upper_arm(all_types, t):
    model, data = all_types
    for side in "lr":
        elbow = data.xanchor[_jid(model, f"t{t}/{side}aj3")]
        upper = data.xipos[_bid(model, f"t{t}/{side}upperarm")]
        assert elbow[0] - upper[0] == pytest.approx(GEOMETRY[t][3], abs=1e-9)


@pytest.mark.parametrize("t", TYPES)
def test_standing_height_and_mass(all_types, t):
    model, data = all_types
    _, thigh, shank, _ = GEOMETRY[t]
    torso = data.xpos[_bid(model, f"t{t}/torso")]
    ankle = data.xanchor[_jid(model, f"t{t}/rlj5")]
    # 0.115 m torso centre to hip, then the legs, then 0.05 m ankle to sole
    expected = 0.115 + thigh + shank + ANKLE_ABOVE_SOLE
    assert torso[2] - ankle[2] + ANKLE_ABOVE_SOLE == pytest.approx(expected, abs=1e-6)
    foot = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"t{t}/rfoot")
    sole = data.geom_xpos[foot][2] - model.geom_size[foot][2]
    assert torso[2] - sole == pytest.approx(expected, abs=1e-6)
    robot = [b for b in range(model.nbody) if model.body(b).name.startswith(f"t{t}/")]
    assert float(model.body_mass[robot].sum()) == pytest.approx(TOTAL_MASS, rel=0.005)


@pytest.mark.parametrize("t", TYPES)
def test_ankle_speed_limits(all_types, t):
    model, _ = all_types
    pitch, roll = ANKLE_SPEEDS[t]
    for side in "lr":
        for j in range(1, 7):
            act = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"t{t}/{side}lj{j}")
            assert act >= 0
            speed = {5: pitch, 6: roll}.get(j, JOINT_SPEED)
            np.testing.assert_allclose(model.actuator_ctrlrange[act], (-speed, speed), rtol=1e-6)
            np.testing.assert_allclose(model.actuator_forcerange[act], (-10.0, 10.0))


@pytest.mark.parametrize("t", TYPES)
def test_toe_joint_only_on_type4(all_types, t):
    model, data = all_types
    names = [model.joint(j).name for j in range(model.njnt) if model.joint(j).name.startswith(
        f"t{t}/") and model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    if t != 4:
        assert len(names) == 22
        assert f"t{t}/llj7" not in names and f"t{t}/rlj7" not in names
        return
    assert len(names) == 24
    for side in "lr":
        j = _jid(model, f"t4/{side}lj7")
        assert np.degrees(model.jnt_range[j]) == pytest.approx((-1.0, 70.0))
        # about the lateral axis
        assert abs(data.xaxis[j][1]) == pytest.approx(1.0)
        foot = model.body_mass[_bid(model, f"t4/{side}foot")]
        toe = model.body_mass[_bid(model, f"t4/{side}toe")]
        assert (foot, toe) == pytest.approx((0.1778, 0.0222))
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"t4/{side}toe")
        np.testing.assert_allclose(2 * model.geom_size[g], (0.0355, 0.08, 0.01))
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"t4/{side}foot")
        np.testing.assert_allclose(2 * model.geom_size[g], (0.1245, 0.08, 0.02))


@pytest.mark.parametrize("t", [1, 3])
def test_box_sizes_unchanged_by_type(all_types, t):
    """Types 1-4 move bodies, they do not resize them."""
    model, _ = all_types
    for part in ("torso", "rthigh", "lshank", "rupperarm", "llowerarm", "rfoot", "head"):
        g0 = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"t0/{part}")
        gt = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"t{t}/{part}")
        np.testing.assert_array_equal(model.geom_size[g0], model.geom_size[gt])


def test_unknown_type_raises():
    with pytest.raises(ValueError, match="types 0-4"):
        robot_type(5)
