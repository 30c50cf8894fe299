"""Ground-truth state for tasks: each robot's torso pose and velocities, the ball's motion."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from soccer_marl.world.world import World, quat_to_yaw


@dataclass(frozen=True)
class RobotState:
    """Torso position (m), yaw (rad), world-frame linear (m/s) and angular (rad/s) velocity."""

    position: np.ndarray
    yaw: float
    linear_velocity: np.ndarray
    angular_velocity: np.ndarray


@dataclass(frozen=True)
class BallState:
    """Ball centre (m) and linear velocity (m/s), world frame."""

    position: np.ndarray
    velocity: np.ndarray


def robot_state(world: World, robot: int) -> RobotState:
    """The true torso state of ``robot`` (the simulator's "wizard" view)."""
    h = world.robots[robot]
    q = world.data.qpos
    v = world.data.qvel
    a, b = h.root_qpos, h.root_qvel
    quat = q[a + 3:a + 7]
    # MuJoCo's free-joint angular velocity is in the body frame; rotate it to the world frame.
    rot = world.data.xmat[h.torso_body].reshape(3, 3)
    return RobotState(position=q[a:a + 3].copy(), yaw=quat_to_yaw(*quat),
                      linear_velocity=v[b:b + 3].copy(), angular_velocity=rot @ v[b + 3:b + 6])


def ball_state(world: World) -> BallState:
    """The true ball position and velocity."""
    if world.ball_qpos < 0:
        raise RuntimeError("this scene has no ball")
    a, b = world.ball_qpos, world.ball_qvel
    return BallState(position=world.data.qpos[a:a + 3].copy(),
                     velocity=world.data.qvel[b:b + 3].copy())
