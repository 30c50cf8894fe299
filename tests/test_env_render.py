"""Rendering: PettingZoo's render test through parallel_to_aec, frames, the viewer's error.

MUJOCO_GL is set to a headless backend in conftest.py, before MuJoCo is imported.
"""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import render_test
from pettingzoo.utils.conversions import parallel_to_aec

import soccer_marl
from soccer_marl.envs import rendering


@pytest.mark.parametrize(("task", "opponent"), [("racing", None), ("dribble", "external"),
                                                ("dribble", "scripted")])
def test_pettingzoo_render_test(task, opponent):
    def make(render_mode=None):
        return parallel_to_aec(soccer_marl.parallel_env(task=task, opponent=opponent,
                                                        render_mode=render_mode))

    render_test(make)


def test_rgb_frames_follow_the_play():
    env = soccer_marl.parallel_env(task="racing", render_mode="rgb_array",
                                   render={"width": 320, "height": 240})
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (240, 320, 3) and first.dtype == np.uint8
    assert first.std() > 5  # not a blank image
    for _ in range(20):
        env.step({"racer": np.array([0.9, 0.0, 0.0])})
    later = env.render()
    assert not np.array_equal(first, later)
    focus = env.task.focus()
    assert tuple(env._renderer.camera.lookat[:2]) == pytest.approx(focus)
    env.close()
    env.close()  # closing twice is allowed


def test_human_mode_without_display_says_so(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(rendering.sys, "platform", "linux")
    assert rendering.available_render_modes() == ["rgb_array"]
    env = soccer_marl.parallel_env(task="racing", render_mode="human")
    assert "human" not in env.metadata["render_modes"]
    with pytest.raises(RuntimeError, match="needs a display"):
        env.reset(seed=0)
    env.close()


def test_render_without_mode_warns_and_returns_none():
    env = soccer_marl.parallel_env(task="racing")
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
    env.close()


def test_unknown_render_mode():
    with pytest.raises(ValueError, match="render_mode"):
        soccer_marl.parallel_env(task="racing", render_mode="ansi")
