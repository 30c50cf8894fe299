"""Shared fixtures: compiled scenes, robots placed in their stance, name look-ups, the command
line's one-line errors, a command killed with ``kill -9``, the scripts of ``benchmarks/``."""

from __future__ import annotations

import ctypes.util
import importlib.util
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

# Offscreen rendering tests need a headless OpenGL backend, chosen before MuJoCo is imported:
# EGL where its library exists, OSMesa otherwise (CI installs both).
os.environ.setdefault("MUJOCO_GL", "egl" if ctypes.util.find_library("EGL") else "osmesa")

from collections.abc import Callable  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from soccer_marl.robot.poses import STAND_DEG, pose_vector  # noqa: E402
from soccer_marl.world.scene import RobotSpec, SceneSpec  # noqa: E402
from soccer_marl.world.world import World  # noqa: E402


def body_names(model: mujoco.MjModel) -> list[str]:
    """Name of every body, by body id."""
    return [model.body(i).name for i in range(model.nbody)]


def geom_robot(model: mujoco.MjModel) -> list[str | None]:
    """For each geom, the robot prefix ("a", "b", ...) of the body it is attached to, or None."""
    names = body_names(model)
    out: list[str | None] = []
    for g in range(model.ngeom):
        body = names[model.geom_bodyid[g]]
        out.append(body.split("/", 1)[0] if "/" in body else None)
    return out


def stand_world(spec: SceneSpec) -> World:
    """A world of ``spec`` with every robot placed at its x, y, yaw in ``STAND_DEG``, feet down."""
    world = World(spec)
    for i, r in enumerate(spec.robots):
        world.place_robot(i, r.x, r.y, r.yaw, pose_vector(world.robots[i].joint_names, STAND_DEG))
        world.settle_height(i)
    world.forward()
    return world


@pytest.fixture(scope="session", autouse=True)
def _sb3_logdir(tmp_path_factory: pytest.TempPathFactory):
    """Stable-Baselines3's default logger makes a folder in the system's temp folder on every
    ``learn()`` (``SB3_LOGDIR`` unset): keep them in pytest's own."""
    old = os.environ.get("SB3_LOGDIR")
    os.environ["SB3_LOGDIR"] = str(tmp_path_factory.mktemp("sb3-logs"))
    yield
    if old is None:
        os.environ.pop("SB3_LOGDIR", None)
    else:
        os.environ["SB3_LOGDIR"] = old


@pytest.fixture(scope="session")
def two_robot_spec() -> SceneSpec:
    """Two type-0 Naos, "a" at the origin and "b" 1 m ahead facing it, and the ball."""
    return SceneSpec(robots=(RobotSpec("a", colour="blue", x=0.0),
                             RobotSpec("b", colour="red", x=1.0, yaw=np.pi)))


@pytest.fixture(scope="session")
def two_robot_model(two_robot_spec: SceneSpec) -> mujoco.MjModel:
    """The compiled two-robot scene (shared, read-only: do not modify)."""
    return World(two_robot_spec).model


@pytest.fixture
def zero_pose_data(two_robot_model: mujoco.MjModel) -> mujoco.MjData:
    """Fresh data of the two-robot scene at its initial state (all joints zero), kinematics done."""
    data = mujoco.MjData(two_robot_model)
    mujoco.mj_kinematics(two_robot_model, data)
    return data


@pytest.fixture
def make_stand_world() -> Callable[[SceneSpec], World]:
    """Factory: a world of the given spec with its robots standing."""
    return stand_world


@pytest.fixture
def name_of() -> Callable[[mujoco.MjModel, mujoco.mjtObj, str], int]:
    """Factory: id of a named model element, failing the test if it does not exist."""

    def look_up(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
        i = mujoco.mj_name2id(model, kind, name)
        assert i >= 0, f"{kind.name} {name!r} is not in the model"
        return i

    return look_up


@pytest.fixture
def geom_owners() -> Callable[[mujoco.MjModel], list[str | None]]:
    """Factory: for each geom of a model, its robot prefix ("a", "b", ...) or None."""
    return geom_robot


@pytest.fixture
def cli_error(capsys: pytest.CaptureFixture[str]) -> Callable[..., str]:
    """Factory: run ``soccer-marl ARGV...`` and check that it ends with status 2 and one line on
    stderr, no traceback, holding every needle; the line."""
    from soccer_marl import cli

    def run(argv: list[str], *needles: str) -> str:
        code = cli.main(argv)
        err = capsys.readouterr().err
        assert code == 2, err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in err, err
        for needle in needles:
            assert needle in lines[0], (needle, lines[0])
        return lines[0]

    return run


@pytest.fixture
def kill_9_when() -> Callable[[list[str], Path], None]:
    """Factory: run ``soccer-marl ARGV...`` in a process of its own and ``kill -9`` it as soon
    as ``path`` exists (failing the test if it ends first or takes over 120 s)."""

    def run(argv: list[str], path: Path) -> None:
        process = subprocess.Popen([sys.executable, "-m", "soccer_marl.cli", *argv],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 120
        try:
            while not path.exists():
                assert process.poll() is None, process.stderr.read().decode()
                assert time.monotonic() < deadline, f"no {path.name} after 120 s"
                time.sleep(0.05)
        finally:
            if process.poll() is None:
                os.kill(process.pid, signal.SIGKILL)
            process.wait()
            process.stderr.close()

    return run


REPO = Path(__file__).resolve().parent.parent


@pytest.fixture
def benchmark_script(monkeypatch: pytest.MonkeyPatch) -> Callable[[str], object]:
    """``load(name)``: ``benchmarks/<name>.py`` as a module (in ``sys.modules`` as
    ``benchmarks_<name>`` for this test only)."""

    def load(name: str) -> object:
        path = REPO / "benchmarks" / f"{name}.py"
        spec = importlib.util.spec_from_file_location(f"benchmarks_{name}", path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        monkeypatch.setitem(sys.modules, spec.name, module)
        spec.loader.exec_module(module)
        return module

    return load


@pytest.fixture
def dribble():
    """A dribble environment with both robots agents, reset with seed 0: hand-built scenes
    start from it (``Task.arrange``)."""
    import soccer_marl

    env = soccer_marl.parallel_env(task="dribble", opponent="external")
    env.reset(seed=0)
    yield env
    env.close()
