"""Bare physics: MuJoCo stepping only.

Two measurements. :func:`run` (``soccer-marl bench physics``): two Naos and the ball holding their
stance and swinging arms and head through pre-computed joint targets, one vectorised angle-loop
update per cycle. :func:`task_bound` (the bound of ``soccer-marl bench env``): the environment's
own scene, settings and trajectory, recorded once from the benchmark's workload and replayed by
``mj_step`` alone, one call of ``nstep`` substeps per cycle with the recorded motor commands, so
that no controller, engine or Python per physics step is in it; the replay ends in exactly the
recorded state.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from soccer_marl.physics_config import CYCLE_DT, PhysicsConfig
from soccer_marl.robot.poses import STAND_DEG, pose_vector
from soccer_marl.rollout import Stepper
from soccer_marl.world.ball import BallConfig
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


# -- the environment's own scene, MuJoCo alone ---------------------------------------------------
#: Everything ``mj_step`` reads but the motor commands, which are recorded on their own.
_STATE = int(mujoco.mjtState.mjSTATE_INTEGRATION) & ~int(mujoco.mjtState.mjSTATE_CTRL)


@dataclass
class Recording:
    """One run of an environment, cycle by cycle, that MuJoCo alone can replay exactly.

    ``states[c]`` is the integration state before cycle ``c``, ``ctrl[c]`` its motor commands;
    ``starts`` marks the cycles whose state does not follow from the cycle before (resets,
    placements, respawns). Replaying, the state is set at those cycles only; at the others only
    the recorded motor commands are written.
    """

    model: mujoco.MjModel
    substeps: int
    states: np.ndarray  # (cycles, state size)
    ctrl: np.ndarray  # (cycles, nu)
    starts: np.ndarray  # (cycles,) bool
    final: np.ndarray  # the state after the last cycle
    robots: int


def record(task: str, cycles: int, seed: int = 0) -> Recording:
    """Run the bench's workload of ``task`` (:mod:`soccer_marl.bench.workload`) for ``cycles``
    cycles, recording what MuJoCo needs to repeat its physics on its own."""
    from soccer_marl.bench.workload import workload

    env, policy = workload(task)
    world = env.world
    m, d = world.model, world.data
    size = mujoco.mj_stateSize(m, _STATE)
    pre, post = np.zeros((cycles, size)), np.zeros((cycles, size))
    ctrl = np.zeros((cycles, m.nu))
    done = [0]
    step = world.step_cycle

    def recording_step(n: int = 1) -> None:
        for _ in range(n):
            c = done[0]
            if c < cycles:
                mujoco.mj_getState(m, d, pre[c], _STATE)
                ctrl[c] = d.ctrl
            step(1)
            if c < cycles:
                mujoco.mj_getState(m, d, post[c], _STATE)
            done[0] += 1

    world.step_cycle = recording_step  # type: ignore[method-assign]
    (agent,) = env.possible_agents
    stepper = Stepper(env, {agent: policy}, seed=seed)
    while done[0] < cycles:
        stepper.step()
    env.close()
    starts = np.ones(cycles, dtype=bool)
    starts[1:] = np.any(pre[1:] != post[:-1], axis=1)
    return Recording(m, world.substeps, pre, ctrl, starts, post[-1].copy(), len(world.robots))


def replay(rec: Recording) -> tuple[float, float, bool]:
    """Time MuJoCo replaying ``rec``: per cycle the motor commands and one ``mj_step`` with
    ``nstep`` = the substeps (no angle loop, no engine, no Python per physics step). Returns the
    wall-clock and CPU seconds and whether the replay ended in exactly the recorded state."""
    m = rec.model
    d = mujoco.MjData(m)
    sub = rec.substeps
    states, ctrl, starts = rec.states, rec.ctrl, rec.starts.tolist()
    step, set_state = mujoco.mj_step, mujoco.mj_setState
    start, cpu = time.perf_counter(), time.process_time()
    for c, fresh in enumerate(starts):
        if fresh:
            set_state(m, d, states[c], _STATE)
        d.ctrl[:] = ctrl[c]
        step(m, d, nstep=sub)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    final = np.zeros_like(rec.final)
    mujoco.mj_getState(m, d, final, _STATE)
    return seconds, cpu, bool(np.array_equal(final, rec.final))


def task_bound(task: str, cycles: int = 3000, repeats: int = 3, seed: int = 0,
               rec: Recording | None = None) -> dict[str, Any]:
    """The bare-physics bound of ``task``: MuJoCo alone stepping the environment's own scene,
    settings and trajectory (recorded once from the bench's workload, or ``rec``, a
    :func:`record` of it); the best of ``repeats`` replays."""
    rec = record(task, cycles, seed) if rec is None else rec
    runs = [replay(rec) for _ in range(repeats)]
    best = min(s for s, _, _ in runs)
    us_cycle = best / cycles * 1e6
    cpu_us_cycle = min(c for _, c, _ in runs) / cycles * 1e6
    return {
        "scene": f"the {task} environment's scene and trajectory, {rec.robots} walking "
                 f"robot(s), replayed by mj_step alone",
        "timestep_s": rec.model.opt.timestep, "substeps_per_cycle": rec.substeps,
        "cycles": cycles, "repeats": repeats, "episode_starts": int(rec.starts.sum()),
        "replay_exact": all(exact for _, _, exact in runs),
        "us_per_physics_step": us_cycle / rec.substeps, "us_per_cycle": us_cycle,
        "cycles_per_second": 1e6 / us_cycle, "cpu_us_per_cycle": cpu_us_cycle,
    }
