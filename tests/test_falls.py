"""Fall causes: the codes, the tracker on hand-built scenes, and the infos at a fall."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soccer_marl.tasks.falls import CAUSES, WINDOW, cause_code, cause_name


def test_codes_round_trip_and_refuse_unknowns():
    assert [cause_name(cause_code(c)) for c in CAUSES] == list(CAUSES)
    assert cause_code(None) == 0 and cause_name(0) is None and cause_name(2.0) == "ball"
    with pytest.raises(ValueError, match="unknown fall cause"):
        cause_code("tripped")
    with pytest.raises(ValueError, match="codes are"):
        cause_name(len(CAUSES) + 1)


def _observe(env, step, requests=((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))):
    env.world.forward()  # contacts of the scene as placed
    env.task.falls.observe(step, [(t.x, t.y) for t in env.task.trackers], requests)


def test_causes_follow_what_happened_in_the_last_second(dribble):
    task, world, falls = dribble.task, dribble.world, dribble.task.falls
    task.arrange([(-1.0, 0.0, 0.0), (1.0, 1.0, math.pi)], (0.0, -2.0))
    falls.reset()
    _observe(dribble, 1)
    assert [falls.cause(i) for i in (0, 1)] == ["other", "other"]
    # an abrupt request: a turn faster than FAST_TURN
    _observe(dribble, 2, ((0.0, 0.0, 3.0), (0.0, 0.0, 0.0)))
    assert falls.cause(0) == "request" and falls.cause(1) == "other"
    # the ball against blue's foot
    foot = world.data.geom_xpos[world.robots[0].foot_geoms[0]]
    world.place_ball(float(foot[0]), float(foot[1]))
    _observe(dribble, 3)
    assert falls.cause(0) == "ball" and falls.cause(1) == "other"
    # the robots against each other: the opponent comes first
    task.walkers[1].place(-0.75, 0.0, math.pi)
    task.trackers[1].reset()
    _observe(dribble, 4)
    assert falls.cause(0) == falls.cause(1) == "opponent"
    # a second later all of it is forgotten
    task.walkers[1].place(1.0, 1.0, math.pi)
    task.trackers[1].reset()
    world.place_ball(0.0, -2.0)
    _observe(dribble, 4 + WINDOW + 1)
    assert [falls.cause(i) for i in (0, 1)] == ["other", "other"]


def test_the_infos_report_the_cause_of_the_agents_fall(dribble):
    task, world = dribble.task, dribble.world
    _, _, _, _, infos = dribble.step({a: np.zeros(3) for a in ("blue", "red")})
    assert infos["blue"]["fall_cause"] == infos["red"]["fall_cause"] == 0
    task.arrange([(-1.0, 0.0, 0.0), (-0.75, 0.0, math.pi)], (0.0, -2.0))  # in contact
    root = world.robots[0].root_qpos
    world.data.qpos[root + 2] = 0.12  # blue lying on its front
    world.data.qpos[root + 3:root + 7] = (math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0)
    world.forward()
    _, _, terms, _, infos = dribble.step({a: np.zeros(3) for a in ("blue", "red")})
    assert terms["blue"]
    assert cause_name(infos["blue"]["fall_cause"]) == "opponent"
    assert infos["red"]["fall_cause"] == 0  # red did not fall
    # red knocked blue down: its knockdown term, weighted 0 unless switched on
    assert infos["red"]["reward_raw/knockdown"] == 1.0
    assert infos["blue"]["reward_raw/knockdown"] == 0.0
    assert infos["red"]["reward/knockdown"] == 0.0
