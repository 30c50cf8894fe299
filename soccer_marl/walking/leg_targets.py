"""The walking engine's leg joint targets for one cycle, compiled.

Once per 20 ms cycle and robot, :class:`~soccer_marl.walking.engine.WalkingEngine` turns where
it is in the current step into twelve leg joint angles: the torso pose from the LIPM CoM
trajectories (with the engine's velocity blend) and the planned yaw, the swing foot from the
swing profile, both ankles through the closed-form leg inverse kinematics, then the balance
terms. :func:`leg_targets` does all of it in one compiled call, on two records the engine keeps
up to date:

* :data:`WALK` (written once): the walk parameters the cycle uses, the step's timing, the LIPM
  chain's segment ends and both legs' inverse-kinematics constants;
* :data:`STEP` (written when a step begins or the engine stops or resets): standing or walking,
  the swing side, the planted feet, the swing foot's start and end, the torso yaw at the step's
  start and end (standing: the torso's heading), the resting CoM, the velocity blend and both
  axes' LIPM pieces.
"""

from __future__ import annotations

import math

import numpy as np

from soccer_marl.jit import kernel
from soccer_marl.walking.kinematics import leg_ik_solve, rpy_to_matrix
from soccer_marl.walking.lipm import chain_position
from soccer_marl.walking.swing import swing_lift, swing_progress

#: Legs in the records' order.
SIDES = ("left", "right")
#: Segments of a step's LIPM chain (first double support, single support, second double).
SEGMENTS = 3

WALK = np.dtype([
    ("com_offset_x", np.float64), ("swing_ramp", np.float64), ("step_height", np.float64),
    ("walk_height", np.float64), ("torso_pitch", np.float64),
    ("ankle_pitch_gain", np.float64), ("gyro_pitch_gain", np.float64),
    ("ankle_roll_gain", np.float64), ("gyro_roll_gain", np.float64),
    ("hip_roll_gain", np.float64), ("swing_hip_roll", np.float64),
    ("lean", np.float64, 2),  # cos and sin of the torso pitch
    ("period", np.float64), ("double_support", np.float64), ("single_support", np.float64),
    ("omega", np.float64), ("ends", np.float64, SEGMENTS),
    ("ankle_height", np.float64, 2), ("ik", np.float64, (2, 14)),  # per leg, SIDES order
])

STEP = np.dtype([
    ("walking", np.bool_), ("swing", np.int64),  # swing: index into SIDES
    ("feet", np.float64, (2, 3)),  # planted feet (x, y, theta), SIDES order
    ("swing_start", np.float64, 3), ("swing_end", np.float64, 3),
    ("yaw", np.float64, 2),  # torso yaw at the step's start and end (standing: both)
    ("com", np.float64, 2),  # the CoM while standing
    ("blend", np.float64, 2),  # the velocity blend's amplitude, sagittal and lateral
    ("lipm", np.float64, (2, SEGMENTS, 6)),  # LipmTrajectory.table, sagittal and lateral
])


@kernel
def leg_angles(ik: np.ndarray, ankle_height: float, walk_height: float, cp: float, sp: float,
               yaw: float, tx: float, ty: float, px: float, py: float, up: float,
               ptheta: float) -> tuple[float, float, float, float, float, float]:
    """One leg's six joint angles (rad) that put its ankle at ``(px, py)``, ``up`` above its
    standing height, the sole parallel to the ground and turned to ``ptheta``, with the torso
    centre at ``(tx, ty)`` and ``walk_height``, heading ``yaw`` and leaning by the pitch whose
    cosine and sine are ``cp``, ``sp`` (walk frame; ``ik``: the leg's
    :attr:`~soccer_marl.walking.kinematics.LegGeometry.ik_constants`)."""
    c, s_ = math.cos(yaw), math.sin(yaw)
    # The ankle relative to the torso, rotated into the torso frame: Ry(-pitch) Rz(-yaw).
    dx, dy, dz = px - tx, py - ty, ankle_height + up - walk_height
    rx, ry = c * dx + s_ * dy, -s_ * dx + c * dy
    ax, az = cp * rx - sp * dz, sp * rx + cp * dz
    # The sole parallel to the ground, turned to the foot's heading.
    rel_yaw = ptheta - yaw
    cy_, sy_ = math.cos(rel_yaw), math.sin(rel_yaw)
    foot_yaw = math.atan2(sy_, cp * cy_)
    foot_pitch = math.asin(max(-1.0, min(1.0, -sp * cy_)))
    foot_roll = math.atan2(-sp * sy_, cp)
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rpy_to_matrix(foot_roll, foot_pitch,
                                                                       foot_yaw)
    return leg_ik_solve(ik, ax, ry, az, r00, r01, r02, r10, r11, r12, r20, r21, r22)


@kernel
def leg_targets(walk: np.ndarray, step: np.ndarray, t: float, roll: float, pitch: float,
                gyro_roll: float, gyro_pitch: float, index: np.ndarray,
                out: np.ndarray) -> float:
    """Write the leg joint targets (rad) for step time ``t`` into ``out[index]`` (lj1..lj6 of
    the left leg, then of the right) and return the swing phase.

    ``walk`` and ``step``: one-element arrays of :data:`WALK` and :data:`STEP`; ``roll``,
    ``pitch`` (rad) and the gyro rates (rad/s) are the perceived torso orientation, which feeds
    the balance terms.
    """
    w, s = walk[0], step[0]
    swing = -1
    lift = 0.0
    phase = 0.0
    fx = fy = ftheta = 0.0
    if s["walking"]:
        period = w["period"]
        u = 1.0 - t / period
        g = t * u * u
        lipm, blend, ends, omega = s["lipm"], s["blend"], w["ends"], w["omega"]
        cx = chain_position(lipm[0], ends, omega, t) + blend[0] * g
        cy = chain_position(lipm[1], ends, omega, t) + blend[1] * g
        start, end = s["yaw"][0], s["yaw"][1]
        yaw = start + (end - start) * (t / period)
        phase = min(max((t - w["double_support"]) / w["single_support"], 0.0), 1.0)
        swing = s["swing"]
        a, b = s["swing_start"], s["swing_end"]
        k = swing_progress(phase, w["swing_ramp"])
        turn = b[2] - a[2]
        fx, fy = a[0] + (b[0] - a[0]) * k, a[1] + (b[1] - a[1]) * k
        ftheta = a[2] + ((turn + math.pi) % (2.0 * math.pi) - math.pi) * k
        lift = swing_lift(phase, w["step_height"])
    else:
        cx, cy = s["com"][0], s["com"][1]
        yaw = s["yaw"][0]
    c, s_ = math.cos(yaw), math.sin(yaw)
    tx, ty = cx - c * w["com_offset_x"], cy - s_ * w["com_offset_x"]
    cp, sp = w["lean"][0], w["lean"][1]
    pitch_err = pitch - w["torso_pitch"]
    ankle_pitch = w["ankle_pitch_gain"] * pitch_err + w["gyro_pitch_gain"] * gyro_pitch
    ankle_roll = w["ankle_roll_gain"] * roll + w["gyro_roll_gain"] * gyro_roll
    hip_roll = w["hip_roll_gain"] * roll
    for leg in range(2):
        if leg == swing:
            px, py, ptheta, up = fx, fy, ftheta, lift
        else:
            px, py, ptheta, up = s["feet"][leg, 0], s["feet"][leg, 1], s["feet"][leg, 2], 0.0
        q1, q2, q3, q4, q5, q6 = leg_angles(w["ik"][leg], w["ankle_height"][leg],
                                            w["walk_height"], cp, sp, yaw, tx, ty, px, py, up,
                                            ptheta)
        if leg == swing:
            sign = 1.0 if leg == 0 else -1.0
            q2 += sign * w["swing_hip_roll"] * math.sin(math.pi * phase)
        o = 6 * leg
        out[index[o]] = q1
        out[index[o + 1]] = q2 + hip_roll
        out[index[o + 2]] = q3
        out[index[o + 3]] = q4
        out[index[o + 4]] = q5 + ankle_pitch
        out[index[o + 5]] = q6 + ankle_roll
    return phase
