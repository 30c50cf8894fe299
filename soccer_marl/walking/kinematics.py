"""Analytic forward and inverse kinematics of one leg of the SimSpark Nao.

Frames and conventions
----------------------
* Everything is expressed in the **torso frame**: origin at the torso body's centre, MuJoCo axes
  (x forward, y left, z up), the frame of the MuJoCo body ``<prefix>torso``.
* The **ankle point** is the common anchor of lj5 (ankle pitch) and lj6 (ankle roll). In the
  description it coincides with the centre of the ``<side>ankle`` body (so with that body's MuJoCo
  frame); the sole lies :attr:`LegGeometry.ankle_height` below it along the foot's -z axis.
* The **foot orientation** is the rotation of the ``<side>foot`` body frame relative to the torso
  frame. All body frames are parallel to the torso at zero joint angles, so with every joint at
  zero it is the identity. It is given either as a 3x3 matrix (nested tuples, row major, columns =
  foot axes in torso coordinates) or as roll, pitch, yaw with ``R = Rz(yaw) Ry(pitch) Rx(roll)``
  (z-y-x intrinsic).
* Joint angles ``(lj1, ..., lj6)`` are in radians and in **MuJoCo's own sign convention**: positive
  is a right-hand rotation about the axis of the MJCF joint, which is for both legs
  lj1 (0, 0.7071, +-0.7071) (right +, left -), lj2 (1, 0, 0), lj3 (0, -1, 0), lj4 (0, -1, 0),
  lj5 (0, -1, 0), lj6 (1, 0, 0). No sign is flipped between the sides: a walking engine that wants
  mirrored commands must flip lj2 and lj6 itself.

The inverse kinematics is closed form (after Kofinas, Orfanoudakis and Lagoudakis, 2013): the knee
follows from the hip-ankle distance by the law of cosines, the thigh's forward offset of the knee
entering as a constant angle; the ankle pitch and roll follow from the hip seen from the foot; the
hip yaw-pitch, roll and pitch follow from the remaining hip rotation after a 45 degree rotation
about x turns the tilted yaw-pitch axis into a pure z axis (a z-x-y Euler decomposition). The
solution branch is the one inside the joint limits: knee bent backwards, ankle roll within +-90
degrees, hip roll (plus the 45 degree offset) within +-90 degrees.

Foot yaw is one-sided
---------------------
SimSpark's hip yaw-pitch joint lj1 has the range -90..1 degrees on **both** legs, and its axis is
mirrored, so the right foot can only turn outward (negative yaw relative to the torso) and the left
foot only outward (positive yaw); inward yaw is limited to about 0.7 degrees. A walking engine
must turn by rotating the outer foot first (the right foot when turning right, the left when turning
left) and close the feet back together on the next step. :func:`foot_yaw_range` gives the range.

Unreachable targets are handled without NaN: the hip-ankle distance is clamped to the range the
knee can reach within its limits, keeping the direction from the hip to the ankle and the foot
orientation. The other joints are not clipped by :func:`leg_ik`; use :func:`clip_to_limits`.

Everything here takes and returns plain Python floats and tuples (no MuJoCo). The inverse
kinematics and :func:`rpy_to_matrix` are compiled (:mod:`soccer_marl.jit`), because the walking
engine runs them twice per robot and cycle from its own compiled kernel
(:mod:`soccer_marl.walking.leg_targets`); :func:`leg_fk` is plain Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from math import acos, atan2, cos, pi, sin, sqrt

import numpy as np

from soccer_marl.jit import kernel
from soccer_marl.robot.description import BodySpec, NaoParams, nao_bodies

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]
LegAngles = tuple[float, float, float, float, float, float]

_HALF_PI = 0.5 * pi
_TWO_PI = 2.0 * pi
_SQRT_HALF = sqrt(0.5)
#: Expected axes of lj2..lj6 (MuJoCo frame, both sides).
_CHAIN_AXES: tuple[Vec3, ...] = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, -1.0, 0.0),
                                 (0.0, -1.0, 0.0), (1.0, 0.0, 0.0))
_TOL = 1e-9


def _sub(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _close(a: Vec3, b: Vec3, tol: float = 1e-6) -> bool:
    return all(abs(x - y) <= tol for x, y in zip(a, b, strict=True))


@dataclass(frozen=True)
class LegGeometry:
    """Geometry of one leg in the torso frame at zero joint angles (m, rad).

    ``hip`` is the common anchor of lj1-lj3 relative to the torso centre, ``thigh`` the vector
    from the hip to the knee (lj4) anchor, ``shank`` from the knee to the ankle (lj5/lj6) anchor.
    ``axes`` and ``limits`` are those of lj1..lj6 (MuJoCo convention).
    """

    side: str
    hip: Vec3
    thigh: Vec3
    shank: Vec3
    axes: tuple[Vec3, Vec3, Vec3, Vec3, Vec3, Vec3]
    limits: tuple[tuple[float, float], ...]
    ankle_height: float = 0.05
    # Derived constants of the closed-form solution (set in __post_init__).
    yaw_sign: float = field(init=False, repr=False)  # +1 right, -1 left
    knee_offset: float = field(init=False, repr=False)  # knee angle of the straight leg
    min_reach: float = field(init=False, repr=False)  # hip-ankle distance, knee at its limits
    max_reach: float = field(init=False, repr=False)
    #: The closed-form solution's constants (:func:`leg_ik_solve` reads them).
    ik_constants: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {self.side!r}")
        if len(self.axes) != 6 or len(self.limits) != 6:
            raise ValueError("a leg has six joints")
        a1 = self.axes[0]
        if not (abs(a1[0]) < 1e-6 and abs(a1[1] - _SQRT_HALF) < 1e-6
                and abs(abs(a1[2]) - _SQRT_HALF) < 1e-6):
            raise ValueError(f"lj1 axis {a1} is not (0, 0.7071, +-0.7071)")
        for axis, expected in zip(self.axes[1:], _CHAIN_AXES, strict=True):
            if not _close(axis, expected):
                raise ValueError(f"leg joint axes {self.axes[1:]} differ from {_CHAIN_AXES}")
        if abs(self.thigh[1]) > 1e-9 or abs(self.shank[1]) > 1e-9:
            raise ValueError("thigh and shank must lie in the x-z plane at zero angles")
        sign = 1.0 if a1[2] > 0.0 else -1.0
        tx, _, tz = self.thigh
        sx, _, sz = self.shank
        lt = math.hypot(tx, tz)
        ls = math.hypot(sx, sz)
        # |Ry(q4) t + s|^2 = lt^2 + ls^2 + 2 lt ls cos(q4 - offset)
        offset = atan2(sx * tz - sz * tx, sx * tx + sz * tz)
        knee_lo, knee_hi = self.limits[3]
        # q4 = offset - a with a = acos(c) in [0, pi]: clamp a to the knee's range.
        a_min = min(max(0.0, offset - knee_hi), pi)
        a_max = max(min(pi, offset - knee_lo), a_min)
        cos_min, cos_max = cos(a_max), cos(a_min)
        reach = (sqrt(max(lt * lt + ls * ls + 2.0 * lt * ls * cos_min, 0.0)),
                 sqrt(max(lt * lt + ls * ls + 2.0 * lt * ls * cos_max, 0.0)))
        object.__setattr__(self, "yaw_sign", sign)
        object.__setattr__(self, "knee_offset", offset)
        object.__setattr__(self, "min_reach", reach[0])
        object.__setattr__(self, "max_reach", reach[1])
        constants = np.array((self.hip[0], self.hip[1], self.hip[2], tx, tz, sx, sz,
                              lt * lt + ls * ls, 2.0 * lt * ls, offset, a_min, a_max,
                              sign * _SQRT_HALF, sign))
        constants.flags.writeable = False
        object.__setattr__(self, "ik_constants", constants)

    @classmethod
    def from_params(cls, params: NaoParams, side: str) -> LegGeometry:
        """The leg ``side`` ("left" or "right") of a robot described by ``params``."""
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        pre = side[0]
        bodies: dict[str, BodySpec] = {b.name: b for b in nao_bodies(params)}
        names = [f"{pre}hip1", f"{pre}hip2", f"{pre}thigh", f"{pre}shank", f"{pre}ankle",
                 f"{pre}foot"]
        joints = []
        for n in names:
            joint = bodies[n].joint
            if joint is None:
                raise ValueError(f"body {n} has no joint")
            joints.append(joint)
        hip, knee, ankle = joints[0].anchor, joints[3].anchor, joints[4].anchor
        if not all(_close(j.anchor, hip) for j in joints[:3]):
            raise ValueError("lj1, lj2 and lj3 must share one anchor")
        if not _close(joints[5].anchor, ankle):
            raise ValueError("lj5 and lj6 must share one anchor")
        foot = bodies[f"{pre}foot"]
        sole_z = foot.centre[2] - foot.size[2] / 2.0
        axes = tuple(tuple(float(c) for c in j.axis) for j in joints)
        limits = tuple((math.radians(j.range_deg[0]), math.radians(j.range_deg[1]))
                       for j in joints)
        return cls(side=side, hip=hip, thigh=_sub(knee, hip), shank=_sub(ankle, knee),
                   axes=axes, limits=limits,  # type: ignore[arg-type]
                   ankle_height=ankle[2] - sole_z)


def leg_geometries(params: NaoParams) -> tuple[LegGeometry, LegGeometry]:
    """(left, right) leg geometry of one robot."""
    return LegGeometry.from_params(params, "left"), LegGeometry.from_params(params, "right")


# -- rotations ---------------------------------------------------------------------------------
@kernel
def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> Mat3:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` as nested tuples (rows)."""
    cr, sr = cos(roll), sin(roll)
    cp, sp = cos(pitch), sin(pitch)
    cy, sy = cos(yaw), sin(yaw)
    return ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
            (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
            (-sp, cp * sr, cp * cr))


def matrix_to_rpy(rot: Mat3) -> Vec3:
    """(roll, pitch, yaw) of ``rot = Rz(yaw) Ry(pitch) Rx(roll)``; pitch in [-pi/2, pi/2]."""
    return (atan2(rot[2][1], rot[2][2]),
            atan2(-rot[2][0], math.hypot(rot[0][0], rot[1][0])),
            atan2(rot[1][0], rot[0][0]))


def _axis_angle(axis: Vec3, angle: float) -> Mat3:
    x, y, z = axis
    c, s = cos(angle), sin(angle)
    k = 1.0 - c
    return ((c + x * x * k, x * y * k - z * s, x * z * k + y * s),
            (y * x * k + z * s, c + y * y * k, y * z * k - x * s),
            (z * x * k - y * s, z * y * k + x * s, c + z * z * k))


def _matmul(a: Mat3, b: Mat3) -> Mat3:
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a
    (b00, b01, b02), (b10, b11, b12), (b20, b21, b22) = b
    return ((a00 * b00 + a01 * b10 + a02 * b20, a00 * b01 + a01 * b11 + a02 * b21,
             a00 * b02 + a01 * b12 + a02 * b22),
            (a10 * b00 + a11 * b10 + a12 * b20, a10 * b01 + a11 * b11 + a12 * b21,
             a10 * b02 + a11 * b12 + a12 * b22),
            (a20 * b00 + a21 * b10 + a22 * b20, a20 * b01 + a21 * b11 + a22 * b21,
             a20 * b02 + a21 * b12 + a22 * b22))


def _matvec(a: Mat3, v: Vec3) -> Vec3:
    return (a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
            a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
            a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2])


# -- forward kinematics --------------------------------------------------------------------------
def leg_fk(geom: LegGeometry, angles: tuple[float, ...] | list[float]) -> tuple[Vec3, Mat3]:
    """Ankle point and foot rotation matrix in the torso frame for ``angles`` = (lj1..lj6).

    Written from the joint axes of ``geom`` (product of exponentials), independent of the
    closed-form structure :func:`leg_ik` relies on.
    """
    r = [_axis_angle(ax, q) for ax, q in zip(geom.axes, angles, strict=True)]
    hip_rot = _matmul(_matmul(r[0], r[1]), r[2])
    knee_rot = _matmul(hip_rot, r[3])
    knee = _matvec(hip_rot, geom.thigh)
    shank = _matvec(knee_rot, geom.shank)
    hip = geom.hip
    ankle = (hip[0] + knee[0] + shank[0], hip[1] + knee[1] + shank[1],
             hip[2] + knee[2] + shank[2])
    foot = _matmul(_matmul(knee_rot, r[4]), r[5])
    return ankle, foot


def leg_fk_rpy(geom: LegGeometry, angles: tuple[float, ...] | list[float]) -> tuple[Vec3, Vec3]:
    """Ankle point and foot (roll, pitch, yaw) in the torso frame for ``angles``."""
    ankle, rot = leg_fk(geom, angles)
    return ankle, matrix_to_rpy(rot)


# -- inverse kinematics --------------------------------------------------------------------------
def leg_ik_matrix(geom: LegGeometry, ankle: Vec3, rot: Mat3) -> LegAngles:
    """Joint angles (lj1..lj6, rad) putting the ankle point at ``ankle`` with foot rotation
    ``rot`` (both in the torso frame). Closed form; the knee is kept within its limits."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rot
    return leg_ik_solve(geom.ik_constants, float(ankle[0]), float(ankle[1]), float(ankle[2]),
                        float(r00), float(r01), float(r02), float(r10), float(r11), float(r12),
                        float(r20), float(r21), float(r22))


@kernel
def leg_ik_solve(ik: np.ndarray, ax: float, ay: float, az: float, r00: float, r01: float,
                 r02: float, r10: float, r11: float, r12: float, r20: float, r21: float,
                 r22: float) -> LegAngles:
    """:func:`leg_ik_matrix` on the leg's :attr:`LegGeometry.ik_constants`, the ankle point
    (ax, ay, az) and the rows of the foot rotation (compiled, for the walking engine)."""
    hx, hy, hz, tx, tz, sx, sz = ik[0], ik[1], ik[2], ik[3], ik[4], ik[5], ik[6]
    len2, len_prod2, offset, a_min, a_max, sb, sign = (ik[7], ik[8], ik[9], ik[10], ik[11],
                                                       ik[12], ik[13])
    # Hip seen from the ankle, in the foot frame: depends on lj4..lj6 only.
    dx, dy, dz = hx - ax, hy - ay, hz - az
    vx = r00 * dx + r10 * dy + r20 * dz
    vy = r01 * dx + r11 * dy + r21 * dz
    vz = r02 * dx + r12 * dy + r22 * dz
    d2 = vx * vx + vy * vy + vz * vz
    if d2 < 1e-18:  # hip on the ankle: any direction; pick the hip above the ankle
        vx, vy, vz = 0.0, 0.0, 1.0
    # Knee: law of cosines, the thigh's knee offset entering as the constant angle ``offset``.
    c = (d2 - len2) / len_prod2
    a = acos(1.0 if c > 1.0 else (-1.0 if c < -1.0 else c))
    a = a_min if a < a_min else (a_max if a > a_max else a)
    q4 = offset - a
    c4, s4 = cos(q4), sin(q4)
    wx = tx * c4 + tz * s4 + sx  # knee-bent leg vector hip -> ankle, in the shank frame
    wz = tz * c4 - tx * s4 + sz
    # Ankle roll: the branch within +-90 degrees.
    q6 = atan2(vy, vz)
    if q6 > _HALF_PI:
        q6 -= pi
    elif q6 < -_HALF_PI:
        q6 += pi
    c6, s6 = cos(q6), sin(q6)
    r = vy * s6 + vz * c6
    # Ankle pitch: rotate the leg vector onto the hip direction in the foot's x-z plane.
    q5 = atan2(-vx, -r) - atan2(wx, wz)
    if q5 > pi:
        q5 -= _TWO_PI
    elif q5 < -pi:
        q5 += _TWO_PI
    # Hip: M = Rx(+-45deg) R Rx(-q6) Ry(q4 + q5) = Rz(+-q1) Rx(q2 +- 45deg) Ry(-q3).
    b = q4 + q5
    cb, sn_b = cos(b), sin(b)
    # Columns of Q = Rx(-q6) Ry(b).
    q00, q10, q20 = cb, -s6 * sn_b, -c6 * sn_b
    q11, q21 = c6, -s6
    q02, q12, q22 = sn_b, s6 * cb, c6 * cb
    # Rows of P = Rx(+-45deg) R (cos 45 = sin 45 = sqrt(1/2); sb carries the side's sign).
    p11, p12 = _SQRT_HALF * r11 - sb * r21, _SQRT_HALF * r12 - sb * r22
    p20, p21, p22 = sb * r10 + _SQRT_HALF * r20, sb * r11 + _SQRT_HALF * r21, \
        sb * r12 + _SQRT_HALF * r22
    m01 = r01 * q11 + r02 * q21
    m11 = p11 * q11 + p12 * q21
    m21 = p21 * q11 + p22 * q21
    m20 = p20 * q00 + p21 * q10 + p22 * q20
    m22 = p20 * q02 + p21 * q12 + p22 * q22
    psi = atan2(-m01, m11)
    phi = atan2(m21, sqrt(m01 * m01 + m11 * m11))
    theta = atan2(-m20, m22)
    return (sign * psi, phi - sign * 0.25 * pi, -theta, q4, q5, q6)


def leg_ik(geom: LegGeometry, ankle_position: Vec3, foot_roll: float, foot_pitch: float,
           foot_yaw: float) -> LegAngles:
    """Joint angles (lj1..lj6, rad) for the ankle point ``ankle_position`` and the foot
    orientation ``Rz(foot_yaw) Ry(foot_pitch) Rx(foot_roll)``, both in the torso frame."""
    return leg_ik_matrix(geom, ankle_position, rpy_to_matrix(foot_roll, foot_pitch, foot_yaw))


# -- limits ----------------------------------------------------------------------------------------
def clip_to_limits(geom: LegGeometry, angles: tuple[float, ...] | list[float]) -> LegAngles:
    """``angles`` (lj1..lj6, rad) clipped to the joint limits of ``geom``."""
    return tuple(lo if q < lo else (hi if q > hi else q)  # type: ignore[return-value]
                 for q, (lo, hi) in zip(angles, geom.limits, strict=True))


def within_limits(geom: LegGeometry, angles: tuple[float, ...] | list[float],
                  tol: float = 1e-9) -> bool:
    """Whether every angle of ``angles`` lies within its joint limits (plus ``tol`` rad)."""
    return all(lo - tol <= q <= hi + tol for q, (lo, hi) in zip(angles, geom.limits, strict=True))


def foot_yaw_range(geom: LegGeometry) -> tuple[float, float]:
    """Feasible foot yaw (rad, relative to the torso) of ``geom``'s side: (min, max).

    The range lj1's limits allow with the foot flat (zero roll and pitch) and no hip roll, where
    ``tan(yaw) = tan(lj1) cos 45deg`` whatever the knee bend: about (-90, +0.7) degrees on the
    right and (-0.7, +90) on the left. Hip roll shifts the inward bound by a few tenths of a degree
    (0.5-0.9 degrees for feet 3 cm in or out of the hip); check the lj1 that :func:`leg_ik` gives.
    """
    lo, hi = geom.limits[0]
    ends = []
    for q1 in (lo, hi):
        psi = geom.yaw_sign * q1
        ends.append(atan2(sin(psi) * _SQRT_HALF, cos(psi)))
    return min(ends), max(ends)
