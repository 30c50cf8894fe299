"""Parametric description of the RoboCup 3D simulation Nao (SimSpark / rcssserver3d 0.7.3).

All figures are in the MuJoCo frame (x forward, y left, z up), metres, kilograms and degrees,
relative to the torso centre with every joint at zero. The right side is described; the left side
mirrors y. Robot types 0-4 differ only by the parameters of :class:`NaoParams`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

Shape = Literal["box", "sphere", "capsule"]

#: SimSpark's joint velocity clamp (rad/s) and motor torque limit (N m).
MAX_JOINT_SPEED = 6.1395
MAX_JOINT_TORQUE = 10.0
#: Torso centre height above the soles with all joints at zero, type 0 (m).
TYPE0_STANDING_HEIGHT = 0.385


@dataclass(frozen=True)
class NaoParams:
    """The parameters that distinguish SimSpark's heterogeneous robot types."""

    robot_type: int = 0
    hip_half_width: float = 0.055
    thigh_length: float = 0.12
    shank_length: float = 0.10
    elbow_offset: float = 0.07
    ankle_pitch_speed: float = MAX_JOINT_SPEED
    ankle_roll_speed: float = MAX_JOINT_SPEED
    toe: bool = False

    def validate(self) -> None:
        """Raise ``ValueError`` if a parameter is out of its physical range."""
        for name in ("hip_half_width", "thigh_length", "shank_length", "elbow_offset",
                     "ankle_pitch_speed", "ankle_roll_speed"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"NaoParams.{name} must be a positive number, got {value!r}")

    @property
    def standing_height(self) -> float:
        """Torso centre height above the soles with all joints at zero (m)."""
        return TYPE0_STANDING_HEIGHT + (self.thigh_length - 0.12) + (self.shank_length - 0.10)


ROBOT_TYPES: dict[int, NaoParams] = {
    0: NaoParams(0),
    1: NaoParams(1, thigh_length=0.13832, shank_length=0.11832, elbow_offset=0.10664),
    2: NaoParams(2, ankle_pitch_speed=8.80667, ankle_roll_speed=3.47234),
    3: NaoParams(3, hip_half_width=0.072954, thigh_length=0.147868, shank_length=0.127868,
                 elbow_offset=0.125737),
    4: NaoParams(4, toe=True),
}


def robot_type(index: int) -> NaoParams:
    """The parameters of SimSpark robot type ``index`` (0-4)."""
    try:
        return ROBOT_TYPES[index]
    except KeyError:
        raise ValueError(f"unknown robot type {index!r}; SimSpark has types 0-4") from None


@dataclass(frozen=True)
class JointSpec:
    """A hinge joint: SimSpark name suffix, anchor (absolute, torso frame), axis and limits."""

    name: str
    anchor: tuple[float, float, float]
    axis: tuple[float, float, float]
    range_deg: tuple[float, float]
    max_speed: float = MAX_JOINT_SPEED


@dataclass(frozen=True)
class BodySpec:
    """A rigid body of the Nao: its centre (absolute, torso frame), shape, mass and joint."""

    name: str
    parent: str
    centre: tuple[float, float, float]
    shape: Shape
    size: tuple[float, ...]  # full extents for boxes; (radius,) or (radius, length) otherwise
    mass: float
    joint: JointSpec | None
    collides: bool = True


def _mirror(v: tuple[float, float, float]) -> tuple[float, float, float]:
    return (v[0], -v[1], v[2])


def _flip(lo_hi: tuple[float, float]) -> tuple[float, float]:
    return (-lo_hi[1], -lo_hi[0])


def nao_bodies(params: NaoParams = ROBOT_TYPES[0]) -> list[BodySpec]:
    """All bodies of one Nao, parents before children, described from ``params``."""
    params.validate()
    p = params
    dz_thigh = p.thigh_length - 0.12
    dz_leg = dz_thigh + (p.shank_length - 0.10)
    # The torso sits higher on longer legs, so keep the torso at the origin and move the legs down.
    bodies = [
        BodySpec("torso", "", (0.0, 0.0, 0.0), "box", (0.10, 0.10, 0.18), 1.2171, None),
        BodySpec("neck", "torso", (0.0, 0.0, 0.09), "capsule", (0.015, 0.08), 0.05,
                 JointSpec("hj1", (0.0, 0.0, 0.09), (0.0, 0.0, 1.0), (-120.0, 120.0))),
        BodySpec("head", "neck", (0.0, 0.0, 0.155), "sphere", (0.065,), 0.35,
                 JointSpec("hj2", (0.0, 0.0, 0.15), (0.0, -1.0, 0.0), (-45.0, 45.0))),
    ]
    for side in ("r", "l"):
        left = side == "l"

        def m(v: tuple[float, float, float], left: bool = left) -> tuple[float, float, float]:
            return _mirror(v) if left else v

        def lim(r: tuple[float, float], left: bool = left) -> tuple[float, float]:
            return _flip(r) if left else r

        shoulder = (0.0, -0.098, 0.075)
        elbow = (0.02 + p.elbow_offset, -0.098, 0.084)
        hw = p.hip_half_width
        hip = (-0.01, -hw, -0.115)
        knee = (-0.005, -hw, -0.235 - dz_thigh)
        ankle = (-0.005, -hw, -0.335 - dz_leg)
        a, pre = f"{side}a", f"{side}"
        bodies += [
            BodySpec(f"{pre}shoulder", "torso", m(shoulder), "sphere", (0.01,), 0.07,
                     JointSpec(f"{a}j1", m(shoulder), (0.0, -1.0, 0.0), (-120.0, 120.0)), False),
            BodySpec(f"{pre}upperarm", f"{pre}shoulder", m((0.02, -0.108, 0.075)), "box",
                     (0.08, 0.07, 0.06), 0.15,
                     JointSpec(f"{a}j2", m(shoulder), (0.0, 0.0, 1.0), lim((-95.0, 1.0)))),
            BodySpec(f"{pre}elbow", f"{pre}upperarm", m(elbow), "sphere", (0.01,), 0.035,
                     JointSpec(f"{a}j3", m(elbow), (1.0, 0.0, 0.0), (-120.0, 120.0)), False),
            BodySpec(f"{pre}lowerarm", f"{pre}elbow", m((elbow[0] + 0.05, -0.098, 0.084)), "box",
                     (0.11, 0.05, 0.05), 0.2,
                     JointSpec(f"{a}j4", m(elbow), (0.0, 0.0, 1.0), lim((-1.0, 90.0)))),
        ]
        lj = f"{side}lj"
        yaw_pitch_axis = (0.0, 0.7071067811865476, -0.7071067811865476 if left else
                          0.7071067811865476)
        bodies += [
            BodySpec(f"{pre}hip1", "torso", m(hip), "sphere", (0.01,), 0.09,
                     JointSpec(f"{lj}1", m(hip), yaw_pitch_axis, (-90.0, 1.0)), False),
            BodySpec(f"{pre}hip2", f"{pre}hip1", m(hip), "sphere", (0.01,), 0.125,
                     JointSpec(f"{lj}2", m(hip), (1.0, 0.0, 0.0), lim((-45.0, 25.0))), False),
            BodySpec(f"{pre}thigh", f"{pre}hip2", m((0.0, -hw, -0.155 - dz_thigh / 2)), "box",
                     (0.07, 0.07, 0.14), 0.275,
                     JointSpec(f"{lj}3", m(hip), (0.0, -1.0, 0.0), (-25.0, 100.0))),
            BodySpec(f"{pre}shank", f"{pre}thigh",
                     m((0.005, -hw, -0.28 - dz_thigh - (p.shank_length - 0.10) / 2)), "box",
                     (0.07, 0.08, 0.11), 0.225,
                     JointSpec(f"{lj}4", m(knee), (0.0, -1.0, 0.0), (-130.0, 1.0))),
            BodySpec(f"{pre}ankle", f"{pre}shank", m(ankle), "sphere", (0.01,), 0.125,
                     JointSpec(f"{lj}5", m(ankle), (0.0, -1.0, 0.0), (-45.0, 75.0),
                               p.ankle_pitch_speed), False),
        ]
        foot_joint = JointSpec(f"{lj}6", m(ankle), (1.0, 0.0, 0.0), lim((-25.0, 45.0)),
                               p.ankle_roll_speed)
        sole_z = ankle[2] - 0.05
        heel_x = ankle[0] - 0.05
        if not p.toe:
            bodies.append(BodySpec(f"{pre}foot", f"{pre}ankle", m((ankle[0] + 0.03, -hw,
                                   sole_z + 0.01)), "box", (0.16, 0.08, 0.02), 0.2, foot_joint))
        else:
            toe_joint_x = heel_x + 0.1245
            bodies += [
                BodySpec(f"{pre}foot", f"{pre}ankle", m((heel_x + 0.1245 / 2, -hw, sole_z + 0.01)),
                         "box", (0.1245, 0.08, 0.02), 0.1778, foot_joint),
                BodySpec(f"{pre}toe", f"{pre}foot", m((toe_joint_x + 0.0355 / 2, -hw,
                                                        sole_z + 0.005)),
                         "box", (0.0355, 0.08, 0.01), 0.0222,
                         JointSpec(f"{lj}7", m((toe_joint_x, -hw, sole_z)), (0.0, -1.0, 0.0),
                                   (-1.0, 70.0))),
            ]
    return bodies


def joint_names(params: NaoParams = ROBOT_TYPES[0]) -> list[str]:
    """SimSpark's joint names of one robot in model order (22 for types 0-3, 24 for type 4)."""
    return [b.joint.name for b in nao_bodies(params) if b.joint is not None]


