"""A diverged simulation is an error, never a silent reset of the scene."""

from __future__ import annotations

import math

import numpy as np
import pytest

import soccer_marl
from soccer_marl.walking.params import WalkParams
from soccer_marl.walking.trials import constant, run_trial
from soccer_marl.world.scene import RobotSpec, SceneSpec
from soccer_marl.world.world import PhysicsInstabilityError, World


@pytest.fixture(autouse=True)
def _log_in_tmp(tmp_path, monkeypatch):
    """MuJoCo writes its warnings to MUJOCO_LOG.TXT in the working directory."""
    monkeypatch.chdir(tmp_path)


def _break(world: World) -> None:
    """Fault injection: a non-finite joint velocity, as a blown-up solver would leave."""
    world.data.qvel[world.robots[0].qvel[3]] = math.nan


def test_world_raises_when_mujoco_resets_a_diverged_scene(make_stand_world):
    world = make_stand_world(SceneSpec(robots=(RobotSpec("a"),), ball=None, arena="none"))
    world.step_cycle(2)
    _break(world)
    with pytest.raises(PhysicsInstabilityError, match="velocity"):
        world.step_cycle()
    world.step_cycle(3)  # an old divergence is not raised again
    world.reset()
    world.step_cycle()


def test_the_environment_does_not_hide_a_divergence():
    env = soccer_marl.parallel_env(task="racing")
    env.reset(seed=0)
    env.step({"racer": np.zeros(3)})
    _break(env.world)
    with pytest.raises(PhysicsInstabilityError):
        env.step({"racer": np.zeros(3)})
    env.close()


def test_a_walking_trial_counts_a_divergence_as_a_fall(monkeypatch):
    calls = [0]
    step = World.step_cycle

    def breaking_step(self: World, n: int = 1) -> None:
        calls[0] += 1
        if calls[0] == 100:  # 30 settle cycles, then 70 walking ones
            _break(self)
        step(self, n)

    monkeypatch.setattr(World, "step_cycle", breaking_step)
    result = run_trial(WalkParams(), constant((0.3, 0.0, 0.0)), 4.0, seed=0, noise=False)
    assert result.fell and result.falls == 1
    assert result.seconds == pytest.approx(69 * 0.02)
    assert result.distance_x > 0.05  # the last state before the reset, not the origin
