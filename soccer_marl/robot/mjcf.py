"""MJCF of one Nao, built from its parametric description.

Self-collision is excluded with collision bits: robot ``i`` carries contype bit ``i + 1`` and an
affinity for the world (bit 0) and every other robot's bit, so robots collide with each other,
the ball and the ground but never with themselves.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

from soccer_marl.physics_config import PhysicsConfig
from soccer_marl.robot.description import MAX_JOINT_TORQUE, BodySpec, NaoParams, nao_bodies

#: Collision bit of the world (ground, ball). Robots use bits 1..MAX_ROBOTS.
WORLD_BIT = 1
MAX_ROBOTS = 30


def _fmt(values: tuple[float, ...] | list[float]) -> str:
    return " ".join(f"{v:.9g}" for v in values)


def collision_bits(index: int, n_robots: int) -> tuple[int, int]:
    """(contype, conaffinity) of the collision geoms of robot ``index`` among ``n_robots``."""
    if not 0 <= index < n_robots <= MAX_ROBOTS:
        raise ValueError(f"robot index {index} of {n_robots}: at most {MAX_ROBOTS} robots")
    own = 1 << (index + 1)
    others = sum(1 << (j + 1) for j in range(n_robots) if j != index)
    return own, WORLD_BIT | others


def _geom(parent: ET.Element, body: BodySpec, prefix: str, rgba: str,
          bits: tuple[int, int], physics: PhysicsConfig) -> None:
    attrs = {"name": f"{prefix}{body.name}", "mass": f"{body.mass:.9g}", "rgba": rgba}
    if body.name.endswith(("foot", "toe")):
        # Soles resist spinning about the vertical too (torsional friction, condim 4).
        attrs.update(condim="4", friction=f"{physics.friction:.6g} "
                                          f"{physics.foot_torsional_friction:.6g} 0.0001")
    if body.shape == "box":
        attrs.update(type="box", size=_fmt([s / 2 for s in body.size]))
    elif body.shape == "sphere":
        attrs.update(type="sphere", size=_fmt(body.size))
    else:
        radius, length = body.size
        attrs.update(type="capsule", size=_fmt((radius, length / 2)))
    contype, conaffinity = bits if body.collides else (0, 0)
    attrs.update(contype=str(contype), conaffinity=str(conaffinity))
    if not body.collides:
        attrs["group"] = "3"
    ET.SubElement(parent, "geom", attrs)


def build_robot(worldbody: ET.Element, actuators: ET.Element, prefix: str, params: NaoParams,
                rgba: tuple[float, float, float, float], bits: tuple[int, int],
                pos: tuple[float, float, float], yaw: float, physics: PhysicsConfig) -> None:
    """Append one Nao (bodies under ``worldbody``, velocity motors under ``actuators``).

    Each body frame sits at the body's centre, with identity orientation at zero joint angles;
    joint anchors are expressed relative to it. Names are ``prefix`` + SimSpark's name.
    """
    specs = nao_bodies(params)
    colour = _fmt(rgba)
    grey = "0.75 0.75 0.78 1"
    elements: dict[str, ET.Element] = {}
    centres: dict[str, tuple[float, float, float]] = {}
    half = yaw / 2
    for spec in specs:
        if spec.parent == "":
            body = ET.SubElement(worldbody, "body", name=f"{prefix}{spec.name}", pos=_fmt(pos),
                                 quat=_fmt((math.cos(half), 0.0, 0.0, math.sin(half))))
            ET.SubElement(body, "freejoint", name=f"{prefix}root")
            ET.SubElement(body, "site", name=f"{prefix}imu", size="0.01", group="4")
        else:
            pc = centres[spec.parent]
            rel = tuple(c - q for c, q in zip(spec.centre, pc, strict=True))
            body = ET.SubElement(elements[spec.parent], "body", name=f"{prefix}{spec.name}",
                                 pos=_fmt(rel))
        if spec.joint is not None:
            j = spec.joint
            anchor = tuple(a - c for a, c in zip(j.anchor, spec.centre, strict=True))
            ET.SubElement(body, "joint", name=f"{prefix}{j.name}", type="hinge", pos=_fmt(anchor),
                          axis=_fmt(j.axis), range=_fmt(j.range_deg), limited="true",
                          armature=f"{physics.joint_armature:.9g}",
                          damping=f"{physics.joint_damping:.9g}")
            ET.SubElement(actuators, "velocity", name=f"{prefix}{j.name}",
                          joint=f"{prefix}{j.name}",
                          kv=f"{physics.motor_gain:.9g}", ctrllimited="true",
                          ctrlrange=_fmt((-j.max_speed, j.max_speed)), forcelimited="true",
                          forcerange=_fmt((-MAX_JOINT_TORQUE, MAX_JOINT_TORQUE)))
        tinted = spec.name in ("torso", "rupperarm", "lupperarm", "rthigh", "lthigh")
        _geom(body, spec, prefix, colour if tinted else grey, bits, physics)
        if spec.name in ("rfoot", "lfoot"):
            sole_z = -spec.size[2] / 2
            ET.SubElement(body, "site", name=f"{prefix}{spec.name}_sole",
                          pos=_fmt((0.0, 0.0, sole_z)), size="0.005", group="4")
        elements[spec.name] = body
        centres[spec.name] = spec.centre
