"""A robot of a :class:`World` driven by its own walking engine through its own senses."""

from __future__ import annotations

import numpy as np

from soccer_marl.walking.engine import WalkingEngine
from soccer_marl.walking.params import WalkParams
from soccer_marl.world.perception import Perception, PerceptionConfig
from soccer_marl.world.world import World


class Walker:
    """Binds one robot of ``world`` to a walking engine and a (possibly noisy) perception.

    Each :meth:`tick` senses, runs the engine once and sends the joint targets through the
    world's angle loop; the caller then advances the world by one cycle.
    """

    def __init__(self, world: World, robot: int, params: WalkParams | None = None,
                 perception: PerceptionConfig | None = None,
                 rng: np.random.Generator | None = None) -> None:
        self.world = world
        self.robot = robot
        handle = world.robots[robot]
        self.engine = WalkingEngine(params, world.spec.robots[robot].params, handle.joint_names)
        self.perception = Perception(world, perception, rng)

    def place(self, x: float, y: float, yaw: float) -> None:
        """Task reset: put the robot standing in the engine's stance at (x, y, yaw)."""
        self.engine.reset()
        self.world.place_robot(self.robot, x, y, yaw, self.engine.stance())
        self.world.settle_height(self.robot)

    def set_request(self, ux: float, uy: float, utheta: float) -> None:
        """Walking velocity request (m/s, m/s, rad/s) in the robot's frame."""
        self.engine.set_request(ux, uy, utheta)

    def tick(self) -> None:
        """Sense, run the engine one cycle, command the motors."""
        percept = self.perception.sense(self.robot)
        targets = self.engine.tick(percept.roll, percept.pitch, percept.gyro[0],
                                   percept.gyro[1])
        self.world.apply_targets(self.robot, targets, percept.joint_angles)
