"""``soccer-marl demo``: a short headless simulation that says what it did.

Two Naos in the dribble arena with the ball: one walks a square-ish route (forward, turn,
sideways), the other turns on the spot, each through its own walking engine with noisy
perception. Prints where they are every second.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from soccer_marl.physics_config import CYCLE_DT
from soccer_marl.walking.params import load_walk_params
from soccer_marl.walking.walker import Walker
from soccer_marl.world.perception import PerceptionConfig
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.state import ball_state, robot_state
from soccer_marl.world.world import World

#: (seconds from, request) of the first robot's route.
ROUTE = ((0.0, (0.5, 0.0, 0.0)), (4.0, (0.2, 0.0, 1.0)), (6.0, (0.0, 0.2, 0.0)),
         (8.0, (0.6, 0.0, 0.0)))


def _request_at(t: float) -> tuple[float, float, float]:
    current = ROUTE[0][1]
    for start, request in ROUTE:
        if t >= start:
            current = request
    return current


def run(seconds: float, params_path: str, seed: int) -> int:
    """Simulate and print; returns 0 when no robot fell."""
    spec = SceneSpec(robots=(RobotSpec("blue", colour="blue", x=-2.0),
                             RobotSpec("red", colour="red", x=2.0, yaw=math.pi)))
    world = World(spec)
    params = load_walk_params(params_path)
    rng = np.random.default_rng(seed)
    walkers = [Walker(world, i, params, PerceptionConfig(noise=True), rng) for i in range(2)]
    for w, r in zip(walkers, spec.robots, strict=True):
        w.place(r.x, r.y, r.yaw)
    world.place_ball(0.0, 0.0)
    world.forward()
    falls = [0, 0]
    print(f"demo: {seconds:.0f} s simulated, two Naos, walk parameters {params_path}")
    for c in range(round(seconds / CYCLE_DT)):
        t = c * CYCLE_DT
        walkers[0].set_request(*_request_at(t))
        walkers[1].set_request(0.0, 0.0, 1.5 if t >= 1.0 else 0.0)
        for w in walkers:
            w.tick()
        world.step_cycle()
        for i, w in enumerate(walkers):
            if world.fallen(i):
                falls[i] += 1
                st = robot_state(world, i)
                w.place(float(st.position[0]), float(st.position[1]), st.yaw)
                world.forward()
        if (c + 1) % round(1.0 / CYCLE_DT) == 0:
            parts = []
            for i, r in enumerate(spec.robots):
                st = robot_state(world, i)
                parts.append(f"{r.name} at ({st.position[0]:+.2f}, {st.position[1]:+.2f}) "
                             f"heading {math.degrees(st.yaw):+5.0f} deg")
            ball = ball_state(world).position
            print(f"  t={t + CYCLE_DT:5.1f} s  " + "  ".join(parts)
                  + f"  ball ({ball[0]:+.2f}, {ball[1]:+.2f})")
    print(f"falls: blue {falls[0]}, red {falls[1]}")
    return 0 if sum(falls) == 0 else 1


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``demo`` to the top-level parser."""
    from soccer_marl.arguments import non_negative_int, positive_float

    p = sub.add_parser("demo", help="a short headless two-robot walking simulation")
    p.add_argument("--seconds", type=positive_float, default=12.0, help="simulated seconds")
    p.add_argument("--params", default="walk/default.yaml",
                   help="walk parameters (YAML, a path or relative to configs/)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="perception-noise seed")
    p.set_defaults(func=lambda a: run(a.seconds, a.params, a.seed))
