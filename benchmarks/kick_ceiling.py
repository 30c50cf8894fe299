"""How far any kick of this Nao can send the ball: the physics' ceiling, beside the kick's aim.

A kick gives the ball at most the speed of the foot at the moment of contact, times (1 + e)
for a contact of restitution e (the ball is 0.026 kg, the robot some 5 kg). The foot's speed is
bounded by the joint speed limit (SimSpark's 6.1395 rad/s, ``soccer_marl.robot.description``):
with the hip pitch, knee and ankle pitch of the kicking leg all at the limit and all adding to
the forward speed of the toe, it moves at ``sum_i |d x_toe / d q_i| * 6.1395``, the Jacobian
taken in the standing pose the kick starts from (the leg near vertical, where it meets the
ball). A ball that leaves at v rolls ``v^2 / (2 a)`` on the default deceleration a (``BallConfig
.rolling_deceleration``).

The restitution is measured, not assumed: a ball rolled at ``--speeds`` into the toe of a
standing robot, and its speed away from the foot just after the contact over its speed before.
(Setting the ball's velocity is this probe's; the environment only ever puts the ball at rest.)

Writes ``runs/benchmarks/kick_ceiling.json``, or with ``--record``
``benchmarks/results/kick_ceiling.json``, with the command that made it.

Usage::

    python benchmarks/kick_ceiling.py --record
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from soccer_marl.arguments import Parser, output_dir
from soccer_marl.bench.common import machine_info
from soccer_marl.bench.kick import AIMS
from soccer_marl.files import write_json_atomic
from soccer_marl.robot.description import MAX_JOINT_SPEED
from soccer_marl.world.ball import BallConfig

RESULTS = Path(__file__).resolve().parent / "results"
#: The kicking leg's pitch joints (hip, knee, ankle): the ones that swing the foot forward.
PITCH_JOINTS = ("llj3", "llj4", "llj5")


def _standing_game() -> Any:
    import soccer_marl

    env = soccer_marl.parallel_env(task="game", pitch="robocup", opponent="frozen")
    env.reset(seed=0)
    env.task.arrange([(0.0, 0.0, 0.0), (10.0, 8.0, math.pi)], (5.0, 5.0))
    return env


def _toe(model: Any, data: Any, body: int) -> np.ndarray:
    """The front edge of the foot's sole box, at its middle, in the world."""
    (geom,) = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body]
    local = np.array([model.geom_pos[geom][0] + model.geom_size[geom][0], 0.0,
                      model.geom_pos[geom][2]])
    return data.xpos[body] + data.xmat[body].reshape(3, 3) @ local


def toe_speed_ceiling() -> dict[str, Any]:
    """The toe's forward speed with the kicking leg's pitch joints at the speed limit."""
    env = _standing_game()
    m, d = env.task.world.model, env.task.world.data
    foot = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "blue/lfoot")
    jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jacp, jacr, _toe(m, d, foot), foot)
    heading = d.xmat[foot].reshape(3, 3)[:, 0]
    levers = {}
    for name in PITCH_JOINTS:
        joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"blue/{name}")
        levers[name] = abs(float(heading @ jacp[:, m.jnt_dofadr[joint]]))
    env.close()
    return {"levers_m_per_rad": levers, "joint_speed_limit": MAX_JOINT_SPEED,
            "toe_speed_ceiling": sum(levers.values()) * MAX_JOINT_SPEED}


def restitution(speed: float, cycles: int = 25) -> dict[str, Any]:
    """A ball rolled at ``speed`` (m/s) into the left toe of a standing robot facing it: its
    speed before and away from the foot after the contact."""
    env = _standing_game()
    task = env.task
    world = task.world
    m, d = world.model, world.data
    foot = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "blue/lfoot")
    toe = _toe(m, d, foot)
    radius = BallConfig().radius
    world.place_ball(float(toe[0]) + 0.25, float(toe[1]))
    world.forward()
    ball = world.ball_qvel
    d.qvel[ball:ball + 6] = 0.0
    d.qvel[ball] = -speed
    d.qvel[ball + 4] = speed / radius  # rolling, not sliding: spin about +y for motion along -x
    seen = {"in": speed, "out": 0.0}  # the fastest it comes in, then the fastest it goes away

    def watch() -> None:
        vx = float(d.qvel[ball])
        seen["in"], seen["out"] = max(seen["in"], -vx), max(seen["out"], vx)

    env.team.run(cycles, watch)  # the robot standing, through the walkers' cycle loop
    before, after = seen["in"], seen["out"]
    env.close()
    return {"speed_in": before, "speed_out": after,
            "restitution": after / before if before else None}


def main(argv: list[str] | None = None) -> int:
    parser = Parser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--speeds", type=float, nargs="+", default=[1.0, 2.0],
                        help="the rolled ball's speeds (m/s)")
    parser.add_argument("--record", action="store_true",
                        help="write benchmarks/results/kick_ceiling.json")
    parser.add_argument("--out-dir", type=output_dir, default=Path("runs/benchmarks"),
                        help="folder for the result (without --record)")
    args = parser.parse_args(argv)
    ceiling = toe_speed_ceiling()
    bounces = [restitution(s) for s in args.speeds]
    e = max(b["restitution"] or 0.0 for b in bounces)
    decel = BallConfig().rolling_deceleration
    ball_speed = (1.0 + e) * ceiling["toe_speed_ceiling"]
    distance = ball_speed ** 2 / (2 * decel)
    aim = AIMS["median_distance_m"]
    result = {"toe": ceiling, "rebounds": bounces, "restitution": e,
              "rolling_deceleration": decel, "ball_speed_ceiling": ball_speed,
              "distance_ceiling_m": distance, "aim_median_distance_m": aim,
              "aim_within_ceiling": distance >= aim,
              "ball_speed_for_aim": math.sqrt(2 * decel * aim),
              "command": " ".join(["python benchmarks/kick_ceiling.py", *sys.argv[1:]]),
              "machine": machine_info()}
    print(f"toe speed ceiling {ceiling['toe_speed_ceiling']:.2f} m/s (levers "
          + ", ".join(f"{k} {v:.3f} m/rad" for k, v in ceiling["levers_m_per_rad"].items())
          + f", at {MAX_JOINT_SPEED} rad/s)")
    for b in bounces:
        print(f"ball into the toe at {b['speed_in']:.2f} m/s: away at {b['speed_out']:.2f} m/s "
              f"(restitution {b['restitution']:.2f})")
    print(f"ball speed ceiling {ball_speed:.2f} m/s -> at most {distance:.1f} m rolling at "
          f"{decel} m/s^2; the aim {aim} m needs {result['ball_speed_for_aim']:.2f} m/s: "
          f"{'within' if distance >= aim else 'beyond'} the ceiling")
    out = (RESULTS if args.record else args.out_dir) / "kick_ceiling.json"
    write_json_atomic(out, result)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
