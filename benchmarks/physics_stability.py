"""Stability evidence for the physics settings in docs/physics.md.

Runs four scenes for each physics case and writes the figures to
``runs/benchmarks/physics_stability.json`` (``--out``), or with ``--record`` (implied by
``--update-docs``) to the recorded ``benchmarks/results/physics_stability.json``:

* ``stand``: one type-0 Nao holds ``STAND_DEG`` for 30 s through the 50 Hz angle loop, fed with
  noisy perceived joint angles (``PerceptionConfig(noise=True)``, seeded).
* ``drop``: the same robot, holding the pose with exact joint angles, released 0.1 m above its
  standing height; 3 s.
* ``sway``: the scene of ``soccer-marl bench physics`` (two Naos, arms and head swinging at 1 Hz,
  the ball between them), 60 s.
* ``ball``: the ball alone, given 1 m/s of rolling motion, until it stops (or 10 s).

Every physics step is checked for NaN/Inf and MuJoCo's bad-acceleration warning, the deepest
contact penetration, the largest joint-limit overshoot and the mechanical energy (potential +
kinetic, MuJoCo's ``mjENBL_ENERGY``).

Usage::

    python benchmarks/physics_stability.py            # all cases, writes the JSON to runs/
    python benchmarks/physics_stability.py --markdown # also print the tables of docs/physics.md
    python benchmarks/physics_stability.py --record   # replace the recorded results
    python benchmarks/physics_stability.py --update-docs  # record, and write the tables into
                                                          # docs/physics.md
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from soccer_marl import files
from soccer_marl.arguments import Parser, output_file
from soccer_marl.bench import common
from soccer_marl.bench.physics import rolling_ball_world, sway_targets, two_robot_world
from soccer_marl.config import load, to_dict
from soccer_marl.physics_config import PhysicsConfig
from soccer_marl.robot.poses import STAND_DEG, pose_vector
from soccer_marl.world.ball import BallConfig
from soccer_marl.world.perception import Perception, PerceptionConfig
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import World

RESULTS = Path(__file__).resolve().parent / "results" / "physics_stability.json"
#: Where a run writes its results unless told otherwise (ignored by git).
DEFAULT_OUT = Path("runs/benchmarks/physics_stability.json")
DOCS = Path(__file__).resolve().parent.parent / "docs" / "physics.md"
BEGIN = "<!-- BEGIN physics_stability tables (benchmarks/physics_stability.py --update-docs) -->"
END = "<!-- END physics_stability tables -->"

#: The first commit's servo settings, which chattered (docs/physics.md).
FIRST_COMMIT_SERVO = {"motor_gain": 50.0, "joint_armature": 0.01, "friction": 1.0}


def cases() -> list[tuple[str, dict[str, Any]]]:
    """(label, PhysicsConfig overrides): the defaults at four timesteps, then variants at 5 ms
    that each change one thing, to show why the defaults are what they are."""
    d = PhysicsConfig()
    other_armature = 0.05 if d.joint_armature != 0.05 else 0.01
    other_gain = 50.0 if d.motor_gain != 50.0 else 10.0
    return [
        ("defaults, timestep 2.5 ms (reference)", {"timestep": 0.0025}),
        (f"defaults, timestep {d.timestep * 1000:.3g} ms (chosen)", {}),
        ("defaults, timestep 6.67 ms (3 steps per cycle)", {"timestep": 0.02 / 3}),
        ("defaults, timestep 10 ms", {"timestep": 0.01}),
        ("5 ms, the first commit's values: motor_gain 50, armature 0.01, friction 1",
         {"timestep": 0.005, **FIRST_COMMIT_SERVO}),
        (f"5 ms, armature {other_armature:g}", {"timestep": 0.005,
                                               "joint_armature": other_armature}),
        (f"5 ms, motor_gain {other_gain:g}", {"timestep": 0.005, "motor_gain": other_gain}),
        (f"10 ms, motor_gain {other_gain:g}", {"timestep": 0.01, "motor_gain": other_gain}),
        ("5 ms, elliptic cone, impratio 10", {"timestep": 0.005, "cone": "elliptic",
                                              "impratio": 10.0}),
        ("5 ms, elliptic cone, impratio 1", {"timestep": 0.005, "cone": "elliptic",
                                             "impratio": 1.0}),
    ]


STAND_CYCLES = 1500  # 30 s
DROP_CYCLES = 150  # 3 s
SWAY_CYCLES = 3000  # 60 s
BALL_MAX_CYCLES = 500  # 10 s
DROP_HEIGHT = 0.1
BALL_SPEED = 1.0
BALL_STOP_SPEED = 1e-3


@dataclass
class Monitor:
    """Worst values seen over the physics steps of one run."""

    model: mujoco.MjModel
    data: mujoco.MjData
    hinge_ids: np.ndarray = field(init=False)
    nan: bool = False
    max_penetration: float = 0.0
    max_limit_violation: float = 0.0
    energy0: float = math.nan
    max_energy: float = -math.inf
    max_kinetic: float = 0.0

    def __post_init__(self) -> None:
        m = self.model
        m.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_ENERGY)
        self.hinge_ids = np.flatnonzero(m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE)
        self._qadr = m.jnt_qposadr[self.hinge_ids]
        self._lo = m.jnt_range[self.hinge_ids, 0]
        self._hi = m.jnt_range[self.hinge_ids, 1]

    def energy(self) -> float:
        return float(self.data.energy[0] + self.data.energy[1])

    def start(self) -> None:
        """Record the initial energy (call after mj_forward)."""
        mujoco.mj_energyPos(self.model, self.data)
        mujoco.mj_energyVel(self.model, self.data)
        self.energy0 = self.energy()

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps, checking after each."""
        m, d = self.model, self.data
        for _ in range(n):
            mujoco.mj_step(m, d)
            if self.nan:
                continue
            bad = d.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number > 0
            if bad or not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
                self.nan = True
                continue
            if d.ncon:
                self.max_penetration = max(self.max_penetration, float(-d.contact.dist.min()))
            q = d.qpos[self._qadr]
            over = np.maximum(self._lo - q, q - self._hi).max(initial=0.0)
            self.max_limit_violation = max(self.max_limit_violation, float(over))
            self.max_energy = max(self.max_energy, self.energy())
            self.max_kinetic = max(self.max_kinetic, float(d.energy[1]))

    def summary(self) -> dict[str, Any]:
        return {
            "nan": self.nan,
            "max_penetration_mm": self.max_penetration * 1e3,
            "max_limit_violation_deg": math.degrees(self.max_limit_violation),
            "energy_rise_J": (self.max_energy - self.energy0) if not self.nan else None,
            "max_kinetic_J": self.max_kinetic if not self.nan else None,
            "final_kinetic_J": float(self.data.energy[1]) if not self.nan else None,
        }


def one_robot_world(physics: PhysicsConfig) -> tuple[World, np.ndarray]:
    spec = SceneSpec(robots=(RobotSpec("nao"),), ball=None, arena="none", physics=physics)
    world = World(spec)
    stand = pose_vector(world.robots[0].joint_names, STAND_DEG)
    world.place_robot(0, 0.0, 0.0, 0.0, stand)
    world.settle_height(0)
    world.forward()
    return world, stand


def run_stand(physics: PhysicsConfig, seed: int = 0) -> dict[str, Any]:
    world, stand = one_robot_world(physics)
    mon = Monitor(world.model, world.data)
    mon.start()
    perception = Perception(world, PerceptionConfig(noise=True), np.random.default_rng(seed))
    xy0 = world.data.qpos[world.robots[0].root_qpos:][:2].copy()
    fell, min_height = False, math.inf
    for _ in range(STAND_CYCLES):
        world.apply_targets(0, stand, perception.sense(0).joint_angles)
        mon.step(world.substeps)
        world.time_cycles += 1
        if mon.nan:
            break
        fell |= world.fallen(0)
        min_height = min(min_height, world.torso_height(0))
    xy = world.data.qpos[world.robots[0].root_qpos:][:2]
    return {**mon.summary(), "fell": fell or mon.nan, "min_torso_height_m": min_height,
            "drift_m": float(np.linalg.norm(xy - xy0)) if not mon.nan else None}


def run_drop(physics: PhysicsConfig) -> dict[str, Any]:
    world, stand = one_robot_world(physics)
    h = world.robots[0]
    settled = world.torso_height(0)
    world.data.qpos[h.root_qpos + 2] += DROP_HEIGHT
    world.forward()
    mon = Monitor(world.model, world.data)
    mon.start()
    for _ in range(DROP_CYCLES):
        world.apply_targets(0, stand, world.joint_angles(0))
        mon.step(world.substeps)
        world.time_cycles += 1
        if mon.nan:
            break
    return {**mon.summary(), "fell": world.fallen(0) or mon.nan,
            "final_torso_height_m": world.torso_height(0),
            "settled_height_error_mm": (world.torso_height(0) - settled) * 1e3}


def run_sway(physics: PhysicsConfig) -> dict[str, Any]:
    world = two_robot_world(physics)
    targets = sway_targets(world, SWAY_CYCLES)
    n = len(world.robots[0].joint_names)
    mon = Monitor(world.model, world.data)
    mon.start()
    fell = False
    for c in range(SWAY_CYCLES):
        for i in range(len(world.robots)):
            world.apply_targets(i, targets[c, i * n:(i + 1) * n], world.joint_angles(i))
        mon.step(world.substeps)
        world.time_cycles += 1
        if mon.nan:
            break
        fell |= any(world.fallen(i) for i in range(len(world.robots)))
    return {**mon.summary(), "fell": fell or mon.nan}


def run_ball(physics: PhysicsConfig) -> dict[str, Any]:
    ball = BallConfig()
    world = rolling_ball_world(ball, BALL_SPEED, physics)
    a, b = world.ball_qpos, world.ball_qvel
    x0 = world.data.qpos[a:a + 2].copy()
    mon = Monitor(world.model, world.data)
    mon.start()
    stopped_at = None
    for c in range(BALL_MAX_CYCLES):
        mon.step(world.substeps)
        if mon.nan:
            break
        if np.linalg.norm(world.data.qvel[b:b + 3]) < BALL_STOP_SPEED:
            stopped_at = (c + 1) * 0.02
            break
    dist = float(np.linalg.norm(world.data.qpos[a:a + 2] - x0))
    target = ball.stopping_distance(BALL_SPEED)
    return {**mon.summary(), "stopping_time_s": stopped_at, "stopping_distance_m": dist,
            "target_distance_m": target, "distance_error_pct": (dist / target - 1.0) * 100}


SCENES = {"stand": run_stand, "drop": run_drop, "sway": run_sway, "ball": run_ball}


def run_case(label: str, overrides: dict[str, Any]) -> dict[str, Any]:
    physics = load(PhysicsConfig, **overrides)
    out: dict[str, Any] = {"label": label, "overrides": overrides, "physics": to_dict(physics)}
    for name, fn in SCENES.items():
        t0 = time.perf_counter()
        out[name] = fn(physics)
        out[name]["wall_s"] = time.perf_counter() - t0
        print(f"  {label}: {name} {'NaN' if out[name]['nan'] else 'ok'} "
              f"({out[name]['wall_s']:.1f} s)", flush=True)
    return out


def _f(value: Any, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)


def _yn(flag: bool) -> str:
    return "**yes**" if flag else "no"


#: Markdown columns per scene: (heading, key, format); format "yn" marks a flag.
COLUMNS: dict[str, list[tuple[str, str, str]]] = {
    "stand": [("fell", "fell", "yn"), ("NaN", "nan", "yn"),
              ("min torso z (m)", "min_torso_height_m", ".3f"), ("drift (m)", "drift_m", ".3f"),
              ("max pen. (mm)", "max_penetration_mm", ".2f"),
              ("max limit overshoot (deg)", "max_limit_violation_deg", ".2f"),
              ("max KE (J)", "max_kinetic_J", ".3f")],
    "drop": [("fell", "fell", "yn"), ("NaN", "nan", "yn"),
             ("max pen. (mm)", "max_penetration_mm", ".2f"),
             ("energy rise (J)", "energy_rise_J", ".3f"),
             ("final KE (J)", "final_kinetic_J", ".1e"),
             ("rest height error (mm)", "settled_height_error_mm", ".2f")],
    "sway": [("fell", "fell", "yn"), ("NaN", "nan", "yn"),
             ("max pen. (mm)", "max_penetration_mm", ".2f"),
             ("max limit overshoot (deg)", "max_limit_violation_deg", ".2f"),
             ("max KE (J)", "max_kinetic_J", ".2f")],
    "ball": [("NaN", "nan", "yn"), ("stopping distance (m)", "stopping_distance_m", ".3f"),
             ("error (%)", "distance_error_pct", "+.1f"),
             ("stopped after (s)", "stopping_time_s", ".2f"),
             ("max pen. (mm)", "max_penetration_mm", ".2f")],
}
TITLES = {"stand": "Standing 30 s, perception noise on",
          "drop": "Drop from 0.1 m, 3 s", "sway": "Arms and head swinging, two robots, 60 s",
          "ball": "Ball rolling at 1 m/s (target 1.000 m)"}


def markdown(results: dict[str, Any]) -> str:
    """The summary tables of docs/physics.md, one per scene."""
    out = []
    for scene, cols in COLUMNS.items():
        out += [f"**{TITLES[scene]}**", "",
                "| case | " + " | ".join(h for h, _, _ in cols) + " |",
                "|---" * (len(cols) + 1) + "|"]
        for c in results["cases"]:
            r = c[scene]
            cells = [_yn(r[k]) if fmt == "yn" else _f(r[k], fmt) for _, k, fmt in cols]
            out.append(f"| {c['label']} | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    parser = Parser(description=__doc__.splitlines()[0])
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--out", type=output_file(".json"), default=DEFAULT_OUT,
                       help="JSON results file")
    where.add_argument("--record", action="store_true",
                       help="write the recorded benchmarks/results/physics_stability.json "
                            "instead")
    parser.add_argument("--markdown", action="store_true", help="print the summary tables")
    parser.add_argument("--update-docs", action="store_true",
                        help=f"replace the tables in {DOCS.name} between its markers (implies "
                             f"--record, so that the docs and the recorded results agree)")
    args = parser.parse_args(argv)
    if args.update_docs and args.out != DEFAULT_OUT:
        parser.error("--update-docs writes the recorded results; leave out --out")
    if args.update_docs or args.record:
        args.out = RESULTS
    runs = [run_case(label, overrides) for label, overrides in cases()]
    results = {
        "command": " ".join(["python", "benchmarks/physics_stability.py",
                             *(argv if argv is not None else sys.argv[1:])]),
        "machine": common.machine_info(),
        "scenes": {"stand_s": STAND_CYCLES * 0.02, "drop_height_m": DROP_HEIGHT,
                   "drop_s": DROP_CYCLES * 0.02, "sway_s": SWAY_CYCLES * 0.02,
                   "ball_speed_m_s": BALL_SPEED, "ball_stop_speed_m_s": BALL_STOP_SPEED,
                   "perception": to_dict(PerceptionConfig(noise=True))},
        "defaults": to_dict(PhysicsConfig()),
        "cases": runs,
    }
    files.write_json_atomic(args.out, results)
    print(f"wrote {args.out}")
    if args.update_docs:
        text = DOCS.read_text()
        if BEGIN not in text or END not in text:
            raise SystemExit(f"{DOCS} lacks the table markers")
        head, rest = text.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        DOCS.write_text(f"{head}{BEGIN}\n\n{markdown(results)}\n{END}{tail}")
        print(f"updated {DOCS}")
    if args.markdown:
        print(markdown(results))
    else:
        print(json.dumps({c["label"]: {k: c[k]["nan"] for k in SCENES} for c in runs}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
