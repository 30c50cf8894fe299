"""Robots of a :class:`World` driven by their own walking engines through their own senses."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from soccer_marl.jit import bound, kernel
from soccer_marl.robot.joint_controller import angle_loop_into
from soccer_marl.walking import leg_targets
from soccer_marl.walking.engine import WalkingEngine
from soccer_marl.walking.params import WalkParams
from soccer_marl.world.perception import (
    Perception,
    PerceptionBatch,
    PerceptionConfig,
    sense_robots,
)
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
    angle-loop update and one motor write (:meth:`World.apply_all_targets`). Where the robots
    are sensed in one call and their motors lie together, the engines only step their state
    machines in Python (:meth:`WalkingEngine.plain_time`, or :meth:`WalkingEngine.advance`
    on the percept when a step ends, the walk starts or a kick plays) and compiled code does
    the rest: one call (:func:`team_cycle`) senses, computes every walking robot's leg
    targets, runs the angle loop and writes the motors; in a cycle where an engine reads its
    percept in Python, the perception is read first and :func:`team_targets` does the rest.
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
        self._fused: Callable[..., Any] | None = None
        world = self.world
        if self.sensors.batched and world.ctrl_view is not None:
            n = len(walkers)
            self._walks = np.zeros(n, leg_targets.WALK)
            self._steps = np.zeros(n, leg_targets.STEP)
            self._times = np.zeros(n)  # each robot's time into its step (-1: kicking)
            self._legs = np.empty((n, 12), dtype=np.int64)  # leg joints in ``targets``
            for k, (engine, part) in enumerate(zip(self._engines, world.controller.slices,
                                                   strict=True)):
                engine.bind_records(self._walks[k:k + 1], self._steps[k:k + 1])
                self._legs[k] = part.start + engine.leg_index
            self._loop = (*world.controller.loop_constants(), world.ctrl_view)
            self._fused = bound(team_targets, self._walks, self._steps, self._times,
                                np.zeros((n, 6)), self._legs, self.targets,
                                np.zeros(len(self.targets)), *self._loop)
            self._team = (self._walks, self._steps, self._times, self._legs, self.targets,
                          *self._loop)
            self._cycle = bound(team_cycle, *self.sensors.arguments, *self._team)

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
        if self._fused is None:
            measured, imu = self.sensors.sense()
            for engine, (roll, pitch, _yaw, gyro_roll, gyro_pitch, _) in zip(
                    self._engines, imu, strict=True):
                engine.tick(roll, pitch, gyro_roll, gyro_pitch)
            self.world.apply_all_targets(self.targets, measured)
            return
        times, engines = self._times, self._engines
        percept_needed = []  # the robots whose engines read the percept this cycle
        for k, engine in enumerate(engines):
            t = engine.plain_time()
            if t is None:
                percept_needed.append(k)
            else:
                times[k] = t
        if not percept_needed:
            self._cycle(*self.sensors.prepared(), *self._team)
            return
        measured, imu = self.sensors.read()
        rows = imu.tolist()
        for k in percept_needed:
            roll, pitch, _yaw, gyro_roll, gyro_pitch, _ = rows[k]
            times[k] = engines[k].advance(roll, pitch, gyro_roll, gyro_pitch)
        self._fused(self._walks, self._steps, times, imu, self._legs, self.targets, measured,
                    *self._loop)


@kernel
def team_cycle(qpos: np.ndarray, xmat: np.ndarray, qvel: np.ndarray, joints: np.ndarray,
               torsos: np.ndarray, gyros: np.ndarray, noisy: bool, noise: np.ndarray,
               row: np.ndarray, sig_q: float, sig_o: float, sig_g: float, quantum: float,
               imu: np.ndarray, walks: np.ndarray, steps: np.ndarray, times: np.ndarray,
               legs: np.ndarray, targets: np.ndarray, low: np.ndarray, high: np.ndarray,
               previous: np.ndarray, seen: np.ndarray, feedforward: bool, gain: float,
               vmin: np.ndarray, vmax: np.ndarray, out: np.ndarray) -> None:
    """A :class:`WalkerTeam`'s cycle in one compiled call when no engine reads the percept
    in Python: the robots sensed (:func:`~soccer_marl.world.perception.sense_robots`, the
    first fourteen arguments), then :func:`team_targets` on the rest."""
    measured = sense_robots(qpos, xmat, qvel, joints, torsos, gyros, noisy, noise, row, sig_q,
                            sig_o, sig_g, quantum, imu)
    team_targets(walks, steps, times, imu, legs, targets, measured, low, high, previous, seen,
                 feedforward, gain, vmin, vmax, out)


@kernel
def team_targets(walks: np.ndarray, steps: np.ndarray, times: np.ndarray, imu: np.ndarray,
                 legs: np.ndarray, targets: np.ndarray, measured: np.ndarray, low: np.ndarray,
                 high: np.ndarray, previous: np.ndarray, seen: np.ndarray, feedforward: bool,
                 gain: float, vmin: np.ndarray, vmax: np.ndarray, out: np.ndarray) -> None:
    """One cycle of a :class:`WalkerTeam` after its engines have advanced (compiled): each
    robot ``k`` with ``times[k] >= 0`` gets its walk's leg targets for that time into the step
    (:func:`~soccer_marl.walking.leg_targets.leg_targets` on ``walks[k]`` and ``steps[k]``,
    with its perceived roll, pitch and gyro rates from ``imu[k]``, into ``targets`` at
    ``legs[k]``); then the angle loop of every joint
    (:func:`~soccer_marl.robot.joint_controller.angle_loop_into`) writes the motor commands
    into ``out``."""
    for k in range(len(times)):
        if times[k] >= 0.0:
            leg_targets.leg_targets(walks[k:k + 1], steps[k:k + 1], times[k], imu[k, 0],
                                    imu[k, 1], imu[k, 3], imu[k, 4], legs[k], targets)
    angle_loop_into(targets, measured, low, high, previous, seen, feedforward, gain, vmin,
                    vmax, out)
