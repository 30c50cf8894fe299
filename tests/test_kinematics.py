"""Leg kinematics against the MJCF itself: FK vs MuJoCo, IK round trips through MuJoCo."""

from __future__ import annotations

import math
import random
from dataclasses import dataclass
from functools import cache

import mujoco
import numpy as np
import pytest

from soccer_marl.robot.description import robot_type
from soccer_marl.walking.kinematics import (
    LegGeometry,
    clip_to_limits,
    foot_yaw_range,
    leg_fk,
    leg_fk_rpy,
    leg_geometries,
    leg_ik,
    leg_ik_matrix,
    matrix_to_rpy,
    rpy_to_matrix,
    within_limits,
)
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import World

SIDES = ("left", "right")
POS_TOL = 1e-3  # m
ROT_TOL_DEG = 0.5
N_SAMPLES = 500
#: Keep the knee this far from straight (singular); its upper limit is +1 deg.
KNEE_MAX = math.radians(-3.0)


@dataclass
class Rig:
    """A one-robot MuJoCo world with the leg joints and bodies resolved."""

    model: mujoco.MjModel
    data: mujoco.MjData
    torso: int
    root_qpos: int
    qpos: dict[str, list[int]]
    ankle_joint: dict[str, int]  # lj6: its anchor is the ankle point
    ankle_body: dict[str, int]
    foot_body: dict[str, int]
    geom: dict[str, LegGeometry]


@cache
def rig(rtype: int) -> Rig:
    params = robot_type(rtype)
    world = World(SceneSpec(robots=(RobotSpec("nao", params=params),), ball=None, arena="none"))
    m = world.model

    def jid(name: str) -> int:
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"nao/{name}")
        assert i >= 0, name
        return i

    def bid(name: str) -> int:
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"nao/{name}")
        assert i >= 0, name
        return i

    left, right = leg_geometries(params)
    return Rig(
        model=m, data=world.data, torso=bid("torso"), root_qpos=world.robots[0].root_qpos,
        qpos={s: [int(m.jnt_qposadr[jid(f"{s[0]}lj{k}")]) for k in range(1, 7)] for s in SIDES},
        ankle_joint={s: jid(f"{s[0]}lj6") for s in SIDES},
        ankle_body={s: bid(f"{s[0]}ankle") for s in SIDES},
        foot_body={s: bid(f"{s[0]}foot") for s in SIDES},
        geom={"left": left, "right": right})


def random_root(r: Rig, rng: random.Random) -> None:
    """A random torso pose, so that torso-relative reading is really exercised."""
    q = np.array([rng.gauss(0.0, 1.0) for _ in range(4)])
    a = r.root_qpos
    r.data.qpos[a:a + 3] = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.2, 1.0))
    r.data.qpos[a + 3:a + 7] = q / np.linalg.norm(q)


def mujoco_pose(r: Rig, side: str, angles) -> tuple[np.ndarray, np.ndarray]:
    """Set the leg's joints, run MuJoCo FK; ankle point and foot rotation in the torso frame."""
    r.data.qpos[r.qpos[side]] = angles
    mujoco.mj_kinematics(r.model, r.data)
    rt = r.data.xmat[r.torso].reshape(3, 3)
    pt = r.data.xpos[r.torso]
    ankle = rt.T @ (r.data.xanchor[r.ankle_joint[side]] - pt)
    foot = rt.T @ r.data.xmat[r.foot_body[side]].reshape(3, 3)
    return ankle, foot


def rot_err_deg(a, b) -> float:
    """Angle of the rotation between two rotation matrices (degrees)."""
    rel = np.asarray(a).T @ np.asarray(b)
    c = (np.trace(rel) - 1.0) / 2.0
    return math.degrees(math.acos(min(1.0, max(-1.0, c))))


def random_angles(geom: LegGeometry, rng: random.Random) -> list[float]:
    q = [rng.uniform(lo, hi) for lo, hi in geom.limits]
    q[3] = rng.uniform(geom.limits[3][0], KNEE_MAX)
    return q


# -- geometry ------------------------------------------------------------------------------------
@pytest.mark.parametrize("rtype", [0, 1, 3])
def test_geometry_from_params(rtype: int) -> None:
    p = robot_type(rtype)
    for side, sy in (("left", 1.0), ("right", -1.0)):
        g = LegGeometry.from_params(p, side)
        assert g.hip == pytest.approx((-0.01, sy * p.hip_half_width, -0.115), abs=1e-12)
        assert g.thigh == pytest.approx((0.005, 0.0, -p.thigh_length), abs=1e-12)
        assert g.shank == pytest.approx((0.0, 0.0, -p.shank_length), abs=1e-12)
        assert g.axes[0] == pytest.approx((0.0, math.sqrt(0.5), -sy * math.sqrt(0.5)))
        assert g.ankle_height == pytest.approx(0.05)
        assert g.limits[0] == pytest.approx((math.radians(-90), math.radians(1)))
        assert g.max_reach == pytest.approx(p.thigh_length + p.shank_length, abs=1e-3)


def test_bad_side_rejected() -> None:
    with pytest.raises(ValueError):
        LegGeometry.from_params(robot_type(0), "middle")


@pytest.mark.parametrize("rtype", [0, 1, 3])
def test_ankle_body_centre_is_ankle_joint_point(rtype: int) -> None:
    r = rig(rtype)
    rng = random.Random(7)
    for side in SIDES:
        for _ in range(20):
            random_root(r, rng)
            mujoco_pose(r, side, random_angles(r.geom[side], rng))
            lj5 = mujoco.mj_name2id(r.model, mujoco.mjtObj.mjOBJ_JOINT, f"nao/{side[0]}lj5")
            np.testing.assert_allclose(r.data.xpos[r.ankle_body[side]],
                                       r.data.xanchor[r.ankle_joint[side]], atol=1e-9)
            np.testing.assert_allclose(r.data.xanchor[lj5], r.data.xanchor[r.ankle_joint[side]],
                                       atol=1e-9)


# -- rotations -----------------------------------------------------------------------------------
def test_rpy_matches_mujoco_intrinsic_zyx() -> None:
    rng = random.Random(3)
    for _ in range(100):
        roll, pitch, yaw = (rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3))
        quat = np.zeros(4)
        mujoco.mju_euler2Quat(quat, np.array([yaw, pitch, roll]), "zyx")
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, quat)
        np.testing.assert_allclose(np.array(rpy_to_matrix(roll, pitch, yaw)), mat.reshape(3, 3),
                                   atol=1e-12)
        assert matrix_to_rpy(rpy_to_matrix(roll, pitch, yaw)) == pytest.approx((roll, pitch, yaw))


# -- forward kinematics --------------------------------------------------------------------------
@pytest.mark.parametrize("rtype", [0, 1, 3])
def test_fk_matches_mujoco(rtype: int) -> None:
    r = rig(rtype)
    rng = random.Random(100 + rtype)
    for side in SIDES:
        g = r.geom[side]
        for _ in range(N_SAMPLES):
            q = [rng.uniform(lo, hi) for lo, hi in g.limits]
            random_root(r, rng)
            ankle, foot = mujoco_pose(r, side, q)
            p, rot = leg_fk(g, q)
            assert np.linalg.norm(np.array(p) - ankle) < POS_TOL
            assert rot_err_deg(rot, foot) < ROT_TOL_DEG
            _, rpy = leg_fk_rpy(g, q)
            assert rot_err_deg(rpy_to_matrix(*rpy), foot) < ROT_TOL_DEG


def test_zero_pose_is_straight_leg() -> None:
    for g in leg_geometries(robot_type(0)):
        p, rot = leg_fk(g, (0.0,) * 6)
        assert p == pytest.approx((-0.005, g.hip[1], -0.335), abs=1e-12)
        assert rot_err_deg(rot, np.eye(3)) < 1e-9


# -- inverse kinematics --------------------------------------------------------------------------
@pytest.mark.parametrize("rtype", [0, 1, 3])
def test_ik_round_trip_through_mujoco(rtype: int) -> None:
    r = rig(rtype)
    rng = random.Random(200 + rtype)
    for side in SIDES:
        g = r.geom[side]
        for _ in range(N_SAMPLES):
            q = random_angles(g, rng)
            random_root(r, rng)
            target_p, target_r = mujoco_pose(r, side, q)
            roll, pitch, yaw = matrix_to_rpy(tuple(map(tuple, target_r)))
            sol = leg_ik(g, tuple(target_p), roll, pitch, yaw)
            assert all(math.isfinite(a) for a in sol)
            got_p, got_r = mujoco_pose(r, side, sol)
            assert np.linalg.norm(got_p - target_p) < POS_TOL, (side, q, sol)
            assert rot_err_deg(got_r, target_r) < ROT_TOL_DEG, (side, q, sol)
            # Within the limits the solution is unique: the sampled angles come back.
            assert within_limits(g, sol, tol=1e-6)
            assert max(abs(a - b) for a, b in zip(sol, q, strict=True)) < 1e-5, (side, q, sol)


def test_ik_matrix_and_rpy_forms_agree() -> None:
    g = LegGeometry.from_params(robot_type(0), "right")
    rng = random.Random(5)
    for _ in range(50):
        p, rot = leg_fk(g, random_angles(g, rng))
        a = leg_ik_matrix(g, p, rot)
        b = leg_ik(g, p, *matrix_to_rpy(rot))
        assert a == pytest.approx(b, abs=1e-9)


def test_left_is_mirror_of_right() -> None:
    left, right = leg_geometries(robot_type(3))
    rng = random.Random(11)
    for _ in range(100):
        q = random_angles(right, rng)
        p, rot = leg_fk(right, q)
        s = np.diag([1.0, -1.0, 1.0])
        p_m = (p[0], -p[1], p[2])
        rot_m = tuple(map(tuple, s @ np.array(rot) @ s))
        sol = leg_ik_matrix(left, p_m, rot_m)
        mirrored = (q[0], -q[1], q[2], q[3], q[4], -q[5])
        assert sol == pytest.approx(mirrored, abs=1e-9)


@pytest.mark.parametrize("side", SIDES)
def test_unreachable_targets_give_finite_angles(side: str) -> None:
    r = rig(0)
    g = r.geom[side]
    rng = random.Random(13)
    hip = np.array(g.hip)
    targets = [hip, hip + (0.0, 0.0, -1.0), hip + (0.0, 0.0, -0.01), hip + (0.3, 0.1, -0.3),
               hip + (-0.5, 0.0, 0.2), hip + (0.0, 0.0, -g.max_reach - 1e-9)]
    targets += [hip + np.array([rng.uniform(-2, 2) for _ in range(3)]) for _ in range(50)]
    for t in targets:
        rpy = (rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.5, 0.0))
        sol = leg_ik(g, tuple(t), *rpy)
        assert all(math.isfinite(a) for a in sol)
        lo, hi = g.limits[3]
        assert lo - 1e-12 <= sol[3] <= hi + 1e-12
        # The foot orientation is still met exactly (the other joints are unclipped here).
        got_p, got_r = mujoco_pose(r, side, sol)
        assert rot_err_deg(got_r, rpy_to_matrix(*rpy)) < ROT_TOL_DEG
        dist = float(np.linalg.norm(t - hip))
        reach = float(np.linalg.norm(got_p - hip))
        assert g.min_reach - POS_TOL <= reach <= g.max_reach + POS_TOL
        if dist > 1e-6:
            # The ankle stays on the ray from the hip towards the target.
            along = np.dot(got_p - hip, (t - hip) / dist)
            assert along == pytest.approx(reach, abs=POS_TOL)
            if g.min_reach <= dist <= g.max_reach:
                assert np.linalg.norm(got_p - t) < POS_TOL
    far = leg_ik(g, tuple(hip + (0.0, 0.0, -1.0)), 0.0, 0.0, 0.0)
    assert far == pytest.approx((0.0, 0.0, 0.0, g.limits[3][1], 0.0, 0.0), abs=0.05)


def test_clip_to_limits() -> None:
    g = LegGeometry.from_params(robot_type(0), "left")
    wild = (5.0, -5.0, 5.0, 5.0, -5.0, 5.0)
    clipped = clip_to_limits(g, wild)
    assert clipped == tuple(hi if w > 0 else lo for w, (lo, hi) in zip(wild, g.limits, strict=True))
    assert within_limits(g, clipped)
    assert not within_limits(g, wild)
    inside = tuple((lo + hi) / 2 for lo, hi in g.limits)
    assert clip_to_limits(g, inside) == inside


@pytest.mark.parametrize("side", SIDES)
def test_foot_yaw_range(side: str) -> None:
    g = LegGeometry.from_params(robot_type(0), side)
    lo, hi = foot_yaw_range(g)
    if side == "right":
        assert lo == pytest.approx(-math.pi / 2)
        assert hi == pytest.approx(math.atan(math.tan(math.radians(1)) * math.sqrt(0.5)))
    else:
        assert hi == pytest.approx(math.pi / 2)
        assert lo == pytest.approx(-math.atan(math.tan(math.radians(1)) * math.sqrt(0.5)))
    # Straight leg, flat foot: inside the range lj1 is within its limits, past the inward end not.
    ankle = leg_fk(g, (0.0,) * 6)[0]
    ankle = (ankle[0], ankle[1], ankle[2] + 1e-4)
    lj1_lo, lj1_hi = g.limits[0]
    inward, outward = (hi, lo) if side == "right" else (lo, hi)
    step = math.copysign(math.radians(2), inward)
    assert leg_ik(g, ankle, 0.0, 0.0, inward - step)[0] <= lj1_hi + 1e-6
    assert leg_ik(g, ankle, 0.0, 0.0, inward + step)[0] > lj1_hi
    assert leg_ik(g, ankle, 0.0, 0.0, outward * 0.5)[0] >= lj1_lo
    # A bent walking leg turns out freely but not in.
    bent = (g.hip[0], g.hip[1], g.hip[2] - 0.18)
    assert within_limits(g, leg_ik(g, bent, 0.0, 0.0, outward * 0.5))
    assert leg_ik(g, bent, 0.0, 0.0, inward + step)[0] > lj1_hi
