"""The soccer pitch: the goal rule at the line, the posts and the bar; solid goals in the scene
(a ball bounces off a post, stops in the net, flies over the bar); bad dimensions refused."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from soccer_marl.world.ball import BALL_RADIUS
from soccer_marl.world.pitch import PITCHES, Pitch, pitch_named
from soccer_marl.world.scene import SceneSpec, build_model

R = BALL_RADIUS
EPS = 1e-3


@pytest.mark.parametrize("name", ["robocup", "1v1"])
def test_a_goal_is_the_ball_wholly_over_the_line_between_the_posts_under_the_bar(name):
    p = pitch_named(name)
    line, y_in, z_in = p.half_length, p.goal_width / 2 - EPS, R
    assert p.goal((line + R + EPS, 0.0, z_in), R) == 1
    assert p.goal((-(line + R + EPS), 0.0, z_in), R) == -1
    assert p.goal((line + R - EPS, 0.0, z_in), R) == 0  # on the line: not wholly over it
    assert p.goal((line + 0.3, y_in, z_in), R) == 1
    assert p.goal((line + 0.3, p.goal_width / 2 + EPS, z_in), R) == 0  # beside the post
    assert p.goal((line + 0.3, 0.0, p.goal_height - EPS), R) == 1
    assert p.goal((line + 0.3, 0.0, p.goal_height + EPS), R) == 0  # over the bar
    assert p.goal((line + p.goal_depth + EPS, 0.0, z_in), R) == 0  # behind the net
    assert p.goal((0.0, 0.0, z_in), R) == 0


def _roll(pitch: Pitch, start, velocity, steps: int = 600) -> np.ndarray:
    """The ball's path (positions) from ``start`` with ``velocity`` on ``pitch``'s scene."""
    model = build_model(SceneSpec(robots=(), arena="soccer", pitch=pitch))
    data = mujoco.MjData(model)
    joint = next(j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE)
    q, v = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
    data.qpos[q:q + 3] = start
    data.qvel[v:v + 3] = velocity
    path = []
    for _ in range(steps):
        mujoco.mj_step(model, data)
        path.append(data.qpos[q:q + 3].copy())
    return np.array(path)


def test_the_goals_are_solid_for_the_ball():
    p = PITCHES["1v1"]
    line = p.half_length
    into = _roll(p, (line - 1.0, 0.3, R), (4.0, 0.0, 0.0))
    assert any(p.goal(b, R) == 1 for b in into)
    assert into[:, 0].max() < line + p.goal_depth  # stopped by the net
    post_y = p.goal_width / 2 + p.post_radius
    off_post = _roll(p, (line - 1.0, post_y, R), (4.0, 0.0, 0.0))
    assert off_post[:, 0].max() < line + R and off_post[-1, 0] < line  # bounced back
    assert not any(p.goal(b, R) for b in off_post)
    lob = _roll(p, (line - 1.0, 0.0, R), (3.0, 0.0, 5.0))
    assert lob[:, 2].max() > p.goal_height and not any(p.goal(b, R) for b in lob)


def test_both_pitches_build_with_their_goals():
    for p in PITCHES.values():
        model = build_model(SceneSpec(robots=(), arena="soccer", pitch=p))
        names = {model.geom(i).name for i in range(model.ngeom)}
        for side in ("west", "east"):
            assert {f"goal_{side}_post_south", f"goal_{side}_post_north", f"goal_{side}_bar",
                    f"goal_{side}_net_back"} <= names


@pytest.mark.parametrize("change, message", [
    ({"length": -1.0}, "length must be a positive number"),
    ({"goal_width": float("nan")}, "goal_width must be a positive number"),
    ({"width": 2.0}, "does not fit the pitch's width"),
    ({"penalty_length": 16.0}, "penalty areas do not fit"),
])
def test_bad_dimensions_are_refused_by_name(change, message):
    with pytest.raises(ValueError, match=message):
        Pitch(**change)
    with pytest.raises(ValueError, match="unknown pitch 'robocop'; pitches: robocup, 1v1"):
        pitch_named("robocop")
