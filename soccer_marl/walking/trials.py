"""Walking trials in simulation: one robot, a request schedule, honest physics, optional noise.

Shared by the CMA-ES tuner and the walking benchmark. The robot is placed standing at the origin
facing +x (the task reset), given the schedule's requests, and simulated until the time is up,
it falls, or it has covered the requested distance.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from soccer_marl.physics_config import CYCLE_DT
from soccer_marl.walking.params import REQUEST_LIMITS, Request, WalkParams
from soccer_marl.walking.walker import Walker
from soccer_marl.world.perception import PerceptionConfig
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.state import robot_state
from soccer_marl.world.world import PhysicsInstabilityError, World

#: A schedule maps the cycle index to the request in force.
Schedule = Callable[[int], Request]

#: Cycles with a zero request after the reset, as the paper's tasks do before an episode.
SETTLE_CYCLES = 30


def constant(request: Request) -> Schedule:
    """The same request every cycle."""
    return lambda _cycle: request


def random_requests(seed: int, every_s: float = 1.0) -> Schedule:
    """Requests drawn uniformly over the full ITAndroids command box, redrawn every
    ``every_s`` seconds (negative forward speeds included)."""
    rng = np.random.default_rng(seed)
    fx, fy, ft = REQUEST_LIMITS
    period = max(1, round(every_s / CYCLE_DT))
    draws: dict[int, Request] = {}

    def schedule(cycle: int) -> Request:
        k = cycle // period
        while len(draws) <= k:
            draws[len(draws)] = (float(rng.uniform(-fx, fx)), float(rng.uniform(-fy, fy)),
                                 float(rng.uniform(-ft, ft)))
        return draws[k]

    return schedule


@dataclass
class TrialResult:
    """What happened in one trial. Positions are of the torso centre, world frame."""

    seconds: float  # simulated time after the settle phase
    fell: bool
    falls: int
    distance_x: float
    final_position: tuple[float, float]
    final_yaw: float
    path: list[tuple[float, float, float]] = field(default_factory=list)  # (t, x, y) samples
    mean_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # robot frame, vx vy vyaw
    engine_seconds_per_cycle: float = 0.0  # CPU time of one walking-engine tick

    @property
    def speed_x(self) -> float:
        return self.distance_x / self.seconds if self.seconds > 0 else 0.0


def run_trial(params: WalkParams, schedule: Schedule, seconds: float, seed: int = 0,
              noise: bool = True, stop_at_x: float | None = None,
              get_up: bool = False, average_after: float = 0.0) -> TrialResult:
    """Simulate one trial.

    ``stop_at_x`` ends the trial once the torso passes that x. With ``get_up`` a fall does not
    end the trial: the robot is put back standing where it fell (a task respawn) and the fall
    is counted; otherwise the first fall ends it. ``mean_velocity`` averages over the time
    after ``average_after`` seconds (to leave out the acceleration).
    """
    world = World(SceneSpec(robots=(RobotSpec("nao"),), ball=None, arena="none"))
    walker = Walker(world, 0, params, PerceptionConfig(noise=noise), np.random.default_rng(seed))
    walker.place(0.0, 0.0, 0.0)
    world.forward()
    for _ in range(SETTLE_CYCLES):
        walker.tick()
        world.step_cycle()
    n = round(seconds / CYCLE_DT)
    falls = 0
    path = []
    engine_time = 0.0
    st = robot_state(world, 0)
    yaw_prev = st.yaw
    diverged = False
    yaw_total = 0.0
    vel_sum = np.zeros(2)
    cycles = 0
    first_avg = round(average_after / CYCLE_DT)
    yaw_at_avg = 0.0
    for c in range(n):
        walker.set_request(*schedule(c))
        percept = walker.perception.sense(0)
        t0 = time.perf_counter()
        targets = walker.engine.tick(percept.roll, percept.pitch, percept.gyro[0],
                                     percept.gyro[1])
        engine_time += time.perf_counter() - t0
        world.apply_targets(0, targets, percept.joint_angles)
        try:
            world.step_cycle()
        except PhysicsInstabilityError:  # a candidate walk that broke the physics: a fall,
            falls += 1                    # scored from the last state before MuJoCo's reset
            diverged = True
            break
        cycles = c + 1
        st = robot_state(world, 0)
        dyaw = math.remainder(st.yaw - yaw_prev, 2 * math.pi)
        yaw_total += dyaw
        yaw_prev = st.yaw
        if c == first_avg:
            yaw_at_avg = yaw_total
        if c >= first_avg:
            cy, sy = math.cos(st.yaw), math.sin(st.yaw)
            vx, vy = st.linear_velocity[0], st.linear_velocity[1]
            vel_sum += (cy * vx + sy * vy, -sy * vx + cy * vy)
        if c % 10 == 0:
            path.append((c * CYCLE_DT, float(st.position[0]), float(st.position[1])))
        if world.fallen(0):
            falls += 1
            if not get_up:
                break
            walker.place(float(st.position[0]), float(st.position[1]), st.yaw)
            world.forward()
            yaw_prev = st.yaw
        if stop_at_x is not None and st.position[0] >= stop_at_x:
            break
    if not diverged:
        st = robot_state(world, 0)
    secs = cycles * CYCLE_DT
    if cycles:
        engine_time /= cycles
    averaged = max(cycles - first_avg, 1)
    mean_v = vel_sum / averaged
    avg_secs = averaged * CYCLE_DT
    return TrialResult(seconds=secs, fell=falls > 0, falls=falls,
                       distance_x=float(st.position[0]),
                       final_position=(float(st.position[0]), float(st.position[1])),
                       final_yaw=float(st.yaw), path=path,
                       mean_velocity=(float(mean_v[0]), float(mean_v[1]),
                                      (yaw_total - yaw_at_avg) / avg_secs),
                       engine_seconds_per_cycle=engine_time)
