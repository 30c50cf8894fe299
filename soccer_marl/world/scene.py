"""Assemble a MuJoCo scene: the field, the ball and any number of Naos."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import mujoco

from soccer_marl.physics_config import PhysicsConfig
from soccer_marl.robot.description import NaoParams, robot_type
from soccer_marl.robot.mjcf import build_robot, collision_bits
from soccer_marl.world.ball import BallConfig, build_ball
from soccer_marl.world.field import Arena, build_field
from soccer_marl.world.pitch import Pitch

TEAM_COLOURS: dict[str, tuple[float, float, float, float]] = {
    "blue": (0.15, 0.3, 0.9, 1.0),
    "red": (0.9, 0.15, 0.15, 1.0),
    "yellow": (0.95, 0.85, 0.1, 1.0),
    "green": (0.1, 0.7, 0.2, 1.0),
}


@dataclass(frozen=True)
class RobotSpec:
    """One Nao in a scene: its name prefix, robot type, team colour and initial pose."""

    name: str
    params: NaoParams = field(default_factory=lambda: robot_type(0))
    colour: str = "blue"
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0

    @property
    def prefix(self) -> str:
        return f"{self.name}/"


@dataclass(frozen=True)
class SceneSpec:
    """Everything that goes into one MuJoCo model."""

    robots: tuple[RobotSpec, ...] = (RobotSpec("nao0"),)
    arena: Arena = "dribble"
    pitch: Pitch = field(default_factory=Pitch)  # the soccer arena's (RoboCup 3D's by default)
    ball: BallConfig | None = field(default_factory=BallConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    render_width: int = 640
    render_height: int = 480

    def validate(self) -> None:
        names = [r.name for r in self.robots]
        if len(set(names)) != len(names):
            raise ValueError(f"robot names must be unique, got {names}")
        for r in self.robots:
            if r.colour not in TEAM_COLOURS:
                raise ValueError(f"unknown team colour {r.colour!r}; choose from "
                                 f"{sorted(TEAM_COLOURS)}")
            if "/" in r.name or not r.name:
                raise ValueError(f"robot name {r.name!r} must be non-empty without '/'")


def scene_xml(spec: SceneSpec) -> str:
    """The MJCF text of ``spec``."""
    spec.validate()
    ph = spec.physics
    root = ET.Element("mujoco", model="soccer_marl")
    ET.SubElement(root, "compiler", angle="degree", autolimits="true", inertiafromgeom="true")
    ET.SubElement(root, "option", timestep=f"{ph.timestep:.17g}", integrator=ph.integrator,
                  cone=ph.cone, impratio=f"{ph.impratio:.9g}", solver=ph.solver,
                  jacobian=ph.jacobian, iterations=str(ph.iterations),
                  ls_iterations=str(ph.ls_iterations),
                  gravity=f"0 0 {ph.gravity:.9g}")
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth=str(spec.render_width),
                  offheight=str(spec.render_height))
    ET.SubElement(visual, "quality", shadowsize="2048")
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", friction=f"{ph.friction:.6g} 0.005 0.0001",
                  solref=f"{ph.contact_solref[0]:.6g} {ph.contact_solref[1]:.6g}", condim="3")
    asset = ET.SubElement(root, "asset")
    ET.SubElement(asset, "texture", name="grass", type="2d", builtin="checker",
                  rgb1="0.20 0.50 0.22", rgb2="0.22 0.54 0.24", width="512", height="512")
    ET.SubElement(asset, "material", name="grass", texture="grass", texrepeat="40 40",
                  reflectance="0")
    ET.SubElement(asset, "texture", name="sky", type="skybox", builtin="gradient",
                  rgb1="0.6 0.75 0.9", rgb2="0.2 0.3 0.45", width="256", height="256")
    worldbody = ET.SubElement(root, "worldbody")
    ET.SubElement(worldbody, "light", name="sun", pos="0 0 8", dir="0.2 0.2 -1",
                  directional="true", castshadow="true", diffuse="0.8 0.8 0.8")
    build_field(worldbody, spec.arena, ph.friction, spec.pitch)
    if spec.ball is not None:
        build_ball(worldbody, spec.ball, (0.0, 0.0), cone=ph.cone)
    actuators = ET.SubElement(root, "actuator")
    n = len(spec.robots)
    for i, r in enumerate(spec.robots):
        height = r.params.standing_height
        build_robot(worldbody, actuators, r.prefix, r.params, TEAM_COLOURS[r.colour],
                    collision_bits(i, n), (r.x, r.y, height), r.yaw, ph)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


def build_model(spec: SceneSpec) -> mujoco.MjModel:
    """Compile ``spec`` into a MuJoCo model."""
    return mujoco.MjModel.from_xml_string(scene_xml(spec))
