"""Robots of a :class:`World` driven by their own walking engines through their own senses."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from soccer_marl.walking.engine import WalkingEngine
from soccer_marl.walking.params import WalkParams
from soccer_marl.world.perception import Perception, PerceptionBatch, PerceptionConfig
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


class WalkerTeam:
    """Every robot of a world, each with its walker, ticked together once per cycle.

    The same as ticking the walkers one after the other, with the per-cycle array work done
    once for all robots: one read of the joint angles, torso orientations and gyros
    (:class:`PerceptionBatch`), the engines writing their targets into one array, one
    angle-loop update and one motor write (:meth:`World.apply_all_targets`).
    """

    def __init__(self, walkers: Sequence[Walker]) -> None:
        """``walkers[i]`` drives robot ``i`` of their common world (every robot, in order)."""
        if not walkers:
            raise ValueError("a team needs at least one walker")
        self.world = walkers[0].world
        if [(w.world, w.robot) for w in walkers] != [(self.world, i)
                                                     for i in range(len(walkers))]:
            raise ValueError("a team's walkers drive robots 0..n-1 of one world, in order")
        if len(walkers) != len(self.world.robots):
            raise ValueError(f"{len(walkers)} walkers for {len(self.world.robots)} robots")
        self.walkers = list(walkers)
        self.sensors = PerceptionBatch(self.world, [w.perception for w in walkers])
        self.targets = np.zeros(len(self.world.all_joint_qpos))
        for w, part in zip(walkers, self.world.controller.slices, strict=True):
            w.engine.bind_output(self.targets[part])
        self._engines = [w.engine for w in walkers]

    def run(self, cycles: int, after_each: Callable[[], Any] | None = None) -> None:
        """The cycle loop: ``cycles`` times the team ticks and the world steps one 20 ms
        cycle, then ``after_each()`` (when given)."""
        world = self.world
        for _ in range(cycles):
            self.tick()
            world.step_cycle()
            if after_each is not None:
                after_each()

    def tick(self) -> None:
        """Sense, run every engine one cycle, command every robot's motors."""
        measured, imu = self.sensors.sense()
        for engine, (roll, pitch, _yaw, gyro_roll, gyro_pitch, _) in zip(self._engines, imu,
                                                                         strict=True):
            engine.tick(roll, pitch, gyro_roll, gyro_pitch)
        self.world.apply_all_targets(self.targets, measured)
