"""The compiled kernels (soccer_marl.jit) give the numbers their plain-Python run gives."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from soccer_marl.robot.description import robot_type
from soccer_marl.walking.kinematics import LegGeometry, leg_ik_matrix, leg_ik_solve, rpy_to_matrix
from soccer_marl.walking.swing import swing_progress

#: One dribble episode's worth of cycles (both robots walking, the ball moving) and a racing
#: run, from a fixed seed: a digest of every cycle's joint positions and the last state.
_TRAJECTORY = """
import hashlib, sys
from soccer_marl.bench.env import workload
digest = hashlib.sha256()
for task in ("dribble", "racing"):
    env, policy = workload(task)
    (agent,) = env.possible_agents
    obs, _ = env.reset(seed=3)
    for _ in range(STEPS):
        if not env.agents:
            obs, _ = env.reset()
            policy.reset()
        obs, *_ = env.step({agent: policy.act(obs[agent])})
        digest.update(env.world.data.qpos.tobytes())
        digest.update(env.world.data.ctrl.tobytes())
print(digest.hexdigest())
"""


def _digest(steps: int, disable_jit: bool) -> str:
    env = dict(os.environ, NUMBA_DISABLE_JIT="1" if disable_jit else "0")
    out = subprocess.run([sys.executable, "-c", _TRAJECTORY.replace("STEPS", str(steps))],
                         env=env, capture_output=True, text=True, timeout=600, check=True)
    return out.stdout.strip()


def test_compiled_environment_steps_the_plain_python_trajectory_bit_for_bit():
    compiled, plain = _digest(60, disable_jit=False), _digest(60, disable_jit=True)
    assert len(compiled) == 64
    assert compiled == plain


def test_compiled_inverse_kinematics_equals_its_python_run():
    geom = LegGeometry.from_params(robot_type(0), "left")
    rng = np.random.default_rng(0)
    for _ in range(50):
        rot = rpy_to_matrix(*rng.uniform(-0.3, 0.3, 3))
        ankle = tuple(geom.hip[i] + d for i, d in enumerate(rng.uniform(-0.05, 0.05, 3)))
        ankle = (ankle[0], ankle[1], ankle[2] - 0.18)
        compiled = leg_ik_matrix(geom, ankle, rot)
        plain = leg_ik_solve.py_func(geom.ik_constants, *ankle, *rot[0], *rot[1], *rot[2])
        assert compiled == plain


@pytest.mark.parametrize("phase", [0.0, 0.1, 0.25, 0.5, 0.7, 1.0, 1.5, -0.2])
def test_swing_progress_compiled_equals_python(phase):
    assert swing_progress(phase, 0.25) == swing_progress.py_func(phase, 0.25)


def test_a_bound_kernel_gives_the_kernels_numbers_and_is_the_function_without_the_jit():
    from soccer_marl.jit import bound
    from soccer_marl.robot.joint_controller import angle_loop

    rng = np.random.default_rng(0)
    n = 6
    targets, measured = rng.normal(size=n), rng.normal(size=n)
    low, high, vmin, vmax = np.full(n, -1.0), np.full(n, 1.0), np.full(n, -5.0), np.full(n, 5.0)

    def arguments():
        previous, seen = np.zeros(n), np.array([True, False] * (n // 2))
        return targets, measured, low, high, previous, seen, True, 20.0, vmin, vmax

    fast = bound(angle_loop, *arguments())
    for fn in (fast, angle_loop):
        args = arguments()
        np.testing.assert_array_equal(fn(*args), angle_loop.py_func(*arguments()))
        assert args[5].all()  # every joint marked seen by the kernel
    plain = angle_loop.py_func
    assert bound(plain, targets) is plain  # no numba dispatcher (as with NUMBA_DISABLE_JIT=1)
