"""The walking engine's step boundary, compiled: where one step ends and the next is planned.

Every step of :class:`~soccer_marl.walking.engine.WalkingEngine` (six cycles with the shipped
walk) ends by moving the swing foot and the torso to the poses planned for it and the CoM to
where the LIPM solution ends; then the engine either stops (a zero request, a zero planned
velocity and the feet side by side) or plans the next step: the balance correction and the tilt
check from the percept, the planner's velocity and landing
(:func:`~soccer_marl.walking.step_planner.accelerated`,
:func:`~soccer_marl.walking.step_planner.landing`), the ZMP knots on the support foot, both
axes' LIPM solutions and the velocity blend, written into the record that
:func:`~soccer_marl.walking.leg_targets.leg_targets` reads every cycle. :func:`end_step` and
:func:`begin_step` do it in one compiled call each, on three records:

* :data:`BOUNDARY` (written once): the walk parameters the boundary uses and the LIPM chain's
  durations and hyperbolic functions;
* :data:`FRAME`: the engine's walk-frame state between steps (torso, planted feet, CoM and its
  velocity, the planner's velocity, where the last step's ZMP ended, the support foot, the step
  count and the torso's planned end pose);
* :data:`~soccer_marl.walking.leg_targets.STEP`: the current step as the cycle kernel reads it.
"""

from __future__ import annotations

import math

import numpy as np

from soccer_marl.jit import kernel
from soccer_marl.walking.leg_targets import SEGMENTS
from soccer_marl.walking.lipm import (
    _solve_knots,
    _table,
    chain_position,
    chain_velocity,
    shifted_solution,
)
from soccer_marl.walking.step_planner import accelerated, landing

#: The planted feet's index of each side, as in the records (left 0, right 1).
LEFT, RIGHT = 0, 1

BOUNDARY = np.dtype([
    ("step_pitch_gain", np.float64), ("step_pitch_rate_gain", np.float64),
    ("step_roll_gain", np.float64), ("step_roll_rate_gain", np.float64),
    ("torso_pitch", np.float64), ("tilt_slowdown", np.float64),
    ("zmp_x_start", np.float64), ("zmp_x_end", np.float64), ("zmp_y", np.float64),
    ("zmp_shift_max", np.float64), ("velocity_blend", np.float64),
    ("foot_separation", np.float64), ("accel_forward", np.float64),
    ("decel_forward", np.float64), ("accel_sideways", np.float64), ("accel_turn", np.float64),
    ("period", np.float64), ("omega", np.float64), ("duration", np.float64),
    ("durations", np.float64, SEGMENTS), ("sinh", np.float64, SEGMENTS),
    ("cosh", np.float64, SEGMENTS), ("ends", np.float64, SEGMENTS),
    ("shifted", np.int64, 2),  # the sagittal ZMP knots the shift moves (single support)
])

FRAME = np.dtype([
    ("torso", np.float64, 3),  # (x, y, theta), walk frame
    ("feet", np.float64, (2, 3)),  # planted feet, left then right
    ("com", np.float64, 2), ("com_velocity", np.float64, 2),
    ("velocity", np.float64, 3),  # the planner's velocity (ux, uy, utheta)
    ("zmp_end", np.float64, 2),  # where the last step's ZMP ended
    ("support", np.int64),  # the support foot of the current step (LEFT or RIGHT)
    ("steps", np.int64),  # steps ended since the reset
    ("torso_end", np.float64, 3),  # the torso's pose planned for the current step's end
])

#: Tolerance of the feet's relative pose for stopping (m and rad; 10 times it for the width).
STOP_TOLERANCE = 1e-3


@kernel
def record_standing(frame: np.ndarray, step: np.ndarray) -> None:
    """Write the standing pose into ``step``: the planted feet, the resting CoM, the torso's
    heading."""
    s, r = frame[0], step[0]
    r["walking"] = False
    r["feet"][:] = s["feet"]
    r["com"][:] = s["com"]
    r["yaw"][:] = s["torso"][2]


@kernel
def begin_step(boundary: np.ndarray, frame: np.ndarray, step: np.ndarray, tx: float,
               ty: float, tt: float, roll: float, pitch: float, gyro_roll: float,
               gyro_pitch: float, support: int, stopping: bool, start: bool) -> None:
    """Plan a step with ``support`` on the ground toward the saturated request ``(tx, ty,
    tt)`` (a zero request when the percept is tilted past the limit or ``stopping``), from
    standing when ``start``; write it into ``frame`` and ``step``."""
    b, s, r = boundary[0], frame[0], step[0]
    swing = 1 - support
    s["support"] = support
    correction_x = (b["step_pitch_gain"] * (pitch - b["torso_pitch"])
                    + b["step_pitch_rate_gain"] * gyro_pitch)
    correction_y = b["step_roll_gain"] * roll + b["step_roll_rate_gain"] * gyro_roll
    tilted = max(abs(pitch - b["torso_pitch"]), abs(roll)) > b["tilt_slowdown"]
    if tilted or stopping:
        tx, ty, tt = 0.0, 0.0, 0.0
    v = s["velocity"]
    vx, vy, vt = accelerated(v[0], v[1], v[2], tx, ty, tt, b["accel_forward"],
                             b["decel_forward"], b["accel_sideways"], b["accel_turn"],
                             b["period"])
    v[0], v[1], v[2] = vx, vy, vt
    torso, feet = s["torso"], s["feet"]
    ex, ey, et, sx, sy, st = landing(torso[0], torso[1], torso[2], vx, vy, vt, b["period"],
                                     1.0 if swing == LEFT else -1.0, b["foot_separation"],
                                     correction_x, correction_y)
    end = s["torso_end"]
    end[0], end[1], end[2] = ex, ey, et
    out = 1.0 if support == LEFT else -1.0
    centre = (b["zmp_x_start"] + b["zmp_x_end"]) / 2
    # From standing, the ZMP starts under the foot about to swing, which sends the CoM toward
    # the support foot; otherwise it continues from where the last step left it.
    if start:
        f = feet[swing]
        c, s_ = math.cos(f[2]), math.sin(f[2])
        k0x, k0y = f[0] + c * centre - s_ * 0.0, f[1] + s_ * centre + c * 0.0
    else:
        k0x, k0y = s["zmp_end"][0], s["zmp_end"][1]
    f = feet[support]
    c, s_ = math.cos(f[2]), math.sin(f[2])
    outward = out * b["zmp_y"]  # the support foot's points, as Pose2D.point finds them
    x_start, x_end = b["zmp_x_start"], b["zmp_x_end"]
    k1x, k1y = f[0] + c * x_start - s_ * outward, f[1] + s_ * x_start + c * outward
    k2x, k2y = f[0] + c * x_end - s_ * outward, f[1] + s_ * x_end + c * outward
    ax, ay = f[0] + c * centre, f[1] + s_ * centre
    c, s_ = math.cos(st), math.sin(st)
    bx, by = sx + c * centre - s_ * 0.0, sy + s_ * centre + c * 0.0
    k3x, k3y = (ax + bx) / 2, (ay + by) / 2
    zx = np.array((k0x, k1x, k2x, k3x))
    zy = np.array((k0y, k1y, k2y, k3y))
    # Sagittal: CoM velocity continuous across steps, absorbed by shifting the ZMP along the
    # support foot. Lateral: the periodic boundary values (CoM at the middle of the feet at
    # every step boundary), which steady walking joins without a velocity jump.
    omega, durations, com, com_velocity = b["omega"], b["durations"], s["com"], s["com_velocity"]
    if b["zmp_shift_max"] > 0:
        zx, cx, _ = shifted_solution(omega, durations, zx, com[0], com_velocity[0], k3x,
                                     b["shifted"], b["zmp_shift_max"])
    else:
        cx = _solve_knots(omega, durations, zx, com[0], k3x, b["cosh"], b["sinh"])
    cy = _solve_knots(omega, durations, zy, com[1], k3y, b["cosh"], b["sinh"])
    lipm = r["lipm"]
    lipm[0] = _table(durations, b["sinh"], zx, cx)
    lipm[1] = _table(durations, b["sinh"], zy, cy)
    r["walking"] = True
    r["swing"] = swing
    r["feet"][:] = feet
    r["swing_start"][:] = feet[swing]
    sw = r["swing_end"]
    sw[0], sw[1], sw[2] = sx, sy, st
    r["yaw"][0], r["yaw"][1] = torso[2], et
    r["com"][:] = com
    # Where the boundary-value solution starts at another speed than the last step ended,
    # spread the difference over the step (g(0) = 0, g'(0) = 1, g(T) = g'(T) = 0) instead of
    # jerking the torso at the step boundary.
    for axis in range(2):
        r["blend"][axis] = b["velocity_blend"] * (
            com_velocity[axis] - chain_velocity(lipm[axis], b["ends"], omega, 0.0))
    s["zmp_end"][0], s["zmp_end"][1] = k3x, k3y


@kernel
def end_step(boundary: np.ndarray, frame: np.ndarray, step: np.ndarray, tx: float, ty: float,
             tt: float, roll: float, pitch: float, gyro_roll: float, gyro_pitch: float,
             stopping: bool) -> bool:
    """End the current step: the swing foot and the torso where the step put them, the CoM at
    the end of its LIPM solution. Then stand (return True) when the saturated request ``(tx,
    ty, tt)`` and the planner's velocity are zero (or ``stopping``, for a kick) and the feet
    stand side by side at the stance width; else plan the next step on the other foot, as
    :func:`begin_step` with the percept (return False)."""
    b, s, r = boundary[0], frame[0], step[0]
    swing = 1 - s["support"]
    s["feet"][swing] = r["swing_end"]
    s["torso"][:] = s["torso_end"]
    lipm, ends, omega, end = r["lipm"], b["ends"], b["omega"], b["duration"]
    com, com_velocity = s["com"], s["com_velocity"]
    com[0], com[1] = (chain_position(lipm[0], ends, omega, end),
                      chain_position(lipm[1], ends, omega, end))
    com_velocity[0], com_velocity[1] = (chain_velocity(lipm[0], ends, omega, end),
                                        chain_velocity(lipm[1], ends, omega, end))
    s["steps"] += 1
    if _can_stop(b, s, tx, ty, tt, stopping):
        left, right, torso = s["feet"][LEFT], s["feet"][RIGHT], s["torso"]
        torso[0], torso[1], torso[2] = (left[0] + right[0]) / 2, (left[1] + right[1]) / 2, \
            left[2]
        s["velocity"][:] = 0.0
        com_velocity[:] = 0.0
        record_standing(frame, step)
        return True
    begin_step(boundary, frame, step, tx, ty, tt, roll, pitch, gyro_roll, gyro_pitch, swing,
               stopping, False)
    return False


@kernel
def _can_stop(b: np.void, s: np.void, tx: float, ty: float, tt: float, stopping: bool) -> bool:
    """Zero request, zero planned velocity, and the feet side by side at the stance width
    (the balance corrections may have moved both a little off the planned torso)."""
    if not stopping and (tx != 0.0 or ty != 0.0 or tt != 0.0):
        return False
    for v in s["velocity"]:
        if abs(v) > 1e-9:
            return False
    # The left foot in the right foot's frame (Pose2D.relative_to: the right's inverse
    # composed with the left).
    left, right = s["feet"][LEFT], s["feet"][RIGHT]
    c, s_ = math.cos(right[2]), math.sin(right[2])
    ix, iy, it = -c * right[0] - s_ * right[1], s_ * right[0] - c * right[1], -right[2]
    c, s_ = math.cos(it), math.sin(it)
    rx, ry = ix + c * left[0] - s_ * left[1], iy + s_ * left[0] + c * left[1]
    rt = it + left[2]
    return (abs(rx) < STOP_TOLERANCE and abs(rt) < STOP_TOLERANCE
            and abs(ry - 2 * b["foot_separation"]) < 10 * STOP_TOLERANCE)
