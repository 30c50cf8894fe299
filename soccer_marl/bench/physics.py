"""Bare-physics bound: two moving Naos and the ball, MuJoCo stepping only.

The robots hold their stance and swing arms and head through pre-computed joint targets (no
walking engine, no Python per physics step), so the figure is the floor that environment
benchmarks are compared against.
"""

from __future__ import annotations

import math
import time
from typing import Any

import mujoco
import numpy as np

from soccer_marl.robot.poses import STAND_DEG, pose_vector
from soccer_marl.world.ball import BallConfig
from soccer_marl.world.physics_config import CYCLE_DT, PhysicsConfig
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import World


def two_robot_world(physics: PhysicsConfig | None = None) -> World:
    """The benchmark scene: two type-0 Naos 2 m apart facing each other, the ball between them."""
    spec = SceneSpec(robots=(RobotSpec("left", colour="blue", x=-1.0),
                             RobotSpec("right", colour="red", x=1.0, yaw=math.pi)),
                     arena="dribble", physics=physics or PhysicsConfig())
    world = World(spec)
    for i, r in enumerate(spec.robots):
        world.place_robot(i, r.x, r.y, r.yaw, pose_vector(world.robots[i].joint_names, STAND_DEG))
        world.settle_height(i)
    world.place_ball(0.0, 0.3)
    world.forward()
    return world


def rolling_ball_world(ball: BallConfig, speed: float,
                       physics: PhysicsConfig | None = None) -> World:
    """The ball alone, settled on the ground at the origin for 10 cycles, then set rolling along
    +x at ``speed`` (pure rolling: spin = speed / radius). A measurement's initial condition
    (the ball tests, the stability benchmark), never a task's."""
    world = World(SceneSpec(robots=(), arena="none", ball=ball,
                            physics=physics or PhysicsConfig()))
    world.place_ball(0.0, 0.0)
    world.forward()
    world.step_cycle(10)  # let the contact settle
    b = world.ball_qvel
    world.data.qvel[b:b + 6] = (speed, 0.0, 0.0, 0.0, speed / ball.radius, 0.0)
    world.forward()
    return world


def sway_targets(world: World, cycles: int) -> np.ndarray:
    """Joint targets (cycles x joints): the stance, with arms and head swinging at 1 Hz."""
    stand = np.concatenate([pose_vector(h.joint_names, STAND_DEG) for h in world.robots])
    names = [n for h in world.robots for n in h.joint_names]
    swing = np.array([0.5 if ("aj" in n or n.startswith("hj")) else 0.0 for n in names])
    t = np.arange(cycles)[:, None] * CYCLE_DT
    phase = np.arange(len(names))[None, :] * 0.7
    return stand + swing * np.sin(2 * math.pi * 1.0 * t + phase)


def run(cycles: int = 3000, repeats: int = 3, physics: PhysicsConfig | None = None
        ) -> dict[str, Any]:
    """Time ``cycles`` cycles ``repeats`` times; report the best repeat (least disturbed).

    Per cycle: one vectorised angle-loop update for both robots (numpy), then the physics steps.
    """
    best = math.inf
    for _ in range(repeats):
        world = two_robot_world(physics)
        targets = sway_targets(world, cycles)
        m, d, sub = world.model, world.data, world.substeps
        qadr = np.concatenate([h.qpos for h in world.robots])
        act = np.concatenate([h.actuators for h in world.robots])
        vmax = m.actuator_ctrlrange[act, 1]
        k = world.controller.config.gain / CYCLE_DT
        start = time.perf_counter()
        for c in range(cycles):
            d.ctrl[act] = np.clip((targets[c] - d.qpos[qadr]) * k, -vmax, vmax)
            mujoco.mj_step(m, d, nstep=sub)
        best = min(best, time.perf_counter() - start)
    fallen = [world.fallen(i) for i in range(len(world.robots))]
    us_cycle = best / cycles * 1e6
    return {
        "scene": "two type-0 Naos and the ball, standing, arms and head swinging",
        "timestep_s": m.opt.timestep, "substeps_per_cycle": sub, "cycles": cycles,
        "repeats": repeats,
        "us_per_physics_step": us_cycle / sub, "us_per_cycle": us_cycle,
        "cycles_per_second": 1e6 / us_cycle, "robots_fallen": fallen,
    }
