"""The pursuer and the goal-line guard: their geometry from hand-built observations (an ideal
omnidirectional robot stands in for the walking engine), then short dribble episodes in the
simulator with each of them as the environment's internal opponent (red, attacking -x, so
defending the +x end line; blue's defended line is x = -4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_scripted import observe, rollout

import soccer_marl
from policies import BlockerConfig, make_policy, policy_entry
from policies.guard import GoalLineGuard, GuardConfig
from policies.pursuer import Pursuer, PursuerConfig, clear_direction, tackle
from policies.scripted import Scene, avoid
from soccer_marl.tasks.observations import wrap
from soccer_marl.tasks.spawns import ROBOT_CLEARANCE
from soccer_marl.world.field import DRIBBLE_AREA


# -- the registry and the configs -------------------------------------------------------------
def test_the_defenders_are_built_in_dribble_policies():
    assert type(make_policy("pursuer", seed=1, task="dribble")) is Pursuer
    assert type(make_policy("guard", seed=1, task="dribble")) is GoalLineGuard
    for name in ("pursuer", "guard"):
        entry = policy_entry(name)
        assert entry.built_in and entry.tasks == ("dribble",) and entry.description
        with pytest.raises(ValueError, match=f"'{name}' plays dribble, not racing"):
            make_policy(name, task="racing")
        with pytest.raises(ValueError, match="takes no '=value'"):
            make_policy(f"{name}=3")


@pytest.mark.parametrize("make, message", [
    (lambda: Pursuer(PursuerConfig(walk_speed=-0.1)), "pursuer walk_speed must be non-negative"),
    (lambda: Pursuer(PursuerConfig(chase_radius=math.nan)), "pursuer chase_radius"),
    (lambda: Pursuer(PursuerConfig(through=0.0)), "pursuer through must be positive"),
    (lambda: GoalLineGuard(GuardConfig(reach=-1.0)), "guard reach must be non-negative"),
    (lambda: GoalLineGuard(GuardConfig(tackle_speed=math.inf)), "guard tackle_speed"),
    (lambda: GoalLineGuard(GuardConfig(line_offset=0.1)), "guard line_offset must be at least"),
    (lambda: GoalLineGuard(GuardConfig(lost=2.0)), "guard lost must be below danger"),
])
def test_bad_settings_are_value_errors(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_wrong_observations_are_refused():
    for policy in (Pursuer(), GoalLineGuard()):
        with pytest.raises(ValueError, match=r"needs a dribble observation of shape \(17,\)"):
            policy.act(np.zeros(7, dtype=np.float32))


# -- geometry ---------------------------------------------------------------------------------
@pytest.mark.parametrize("ball, expected", [
    ((0.0, 0.0), 0.0),  # straight toward +x
    ((0.0, 2.5), math.atan2(-1.0, 4.0)),  # toward (4, 1.5): no farther out than aim_y
    ((3.9, -2.9), 1.0),  # steeply toward the middle near the end line: clipped to max_angle
])
def test_the_clearing_direction_points_at_the_line_it_attacks(ball, expected):
    assert clear_direction(ball, 1.5, 1.0) == pytest.approx(expected)


@pytest.mark.parametrize("ball, point", [
    ((0.5, 1.0), (-3.5, 1.0)),  # line_offset in front of the -x line, at the ball's y
    ((-2.0, 2.9), (-3.5, 2.5)),  # y clamped to guard_width
    ((3.0, -2.7), (-3.5, -2.5)),
    ((-3.9, 0.2), (-3.5, 0.2)),  # a ball behind its patrol line: it still waits on the line
])
def test_the_guards_patrol_point(ball, point):
    assert GoalLineGuard().patrol_point(ball) == pytest.approx(point)


def test_at_its_patrol_point_the_guard_stands_facing_the_ball():
    guard = GoalLineGuard()
    ball = (0.0, 1.0)
    x, y = guard.patrol_point(ball)
    facing = math.atan2(ball[1] - y, ball[0] - x)
    ux, uy, ut = guard.act(observe((x, y, facing), ball))
    assert abs(ux) < 1e-6 and abs(uy) < 1e-6 and abs(ut) < 1e-6
    _, _, ut = guard.act(observe((x, y, facing - 0.3), ball))
    assert ut > 0  # turns back to face the ball


def test_the_guard_retreats_to_its_line_without_pushing_the_ball_there():
    guard = GoalLineGuard()
    ball = (-1.0, 0.3)  # between the guard and the line it defends
    point = guard.patrol_point(ball)
    path = np.array(rollout(guard, (0.0, 0.35, 0.0), ball, steps=300,
                            done=lambda pose, _: math.dist(pose[:2], point) < 0.05))
    assert len(path) < 300, "never reached its patrol point"
    gaps = np.hypot(path[:, 0] - ball[0], path[:, 1] - ball[1])
    assert gaps.min() > 0.25, "walked through the ball toward the line it defends"
    heading = math.atan2(ball[1] - path[-1, 1], ball[0] - path[-1, 0])
    assert abs(wrap(heading - path[-1, 2])) < 0.5  # at its patrol point it faces the ball


def test_the_guard_steps_in_only_for_a_ball_within_reach_near_its_line():
    guard, c = GoalLineGuard(), GuardConfig()
    me = (-3.5, 0.0, 0.0)

    def steps_in(ball):
        return guard.steps_in(Scene.of(observe(me, ball).astype(np.float64)))

    assert steps_in((-3.0, 0.0))  # 0.5 m away, 1 m from its line
    assert not steps_in((-3.5 + c.reach + 0.05, 0.0))  # out of reach
    far = Scene.of(observe((-2.4, 0.0, 0.0), (-2.4, 0.3)).astype(np.float64))
    assert not guard.steps_in(far)  # within reach, but farther than danger from its line
    assert not steps_in((DRIBBLE_AREA.x_min + c.lost - 0.05, 0.3))  # too near the line: lost
    ux, uy, _ = guard.act(observe(me, (-3.0, 0.0)))  # behind the ball, facing +x
    assert ux == pytest.approx(c.tackle_speed) and abs(uy) < 1e-6  # walks through it
    ux, uy, _ = guard.act(observe(me, (-1.5, 0.0)))  # far from the line: it keeps its place
    assert abs(ux) < 1e-6 and abs(uy) < 1e-6


def test_far_from_the_ball_the_pursuer_walks_straight_at_it():
    pursuer, c = Pursuer(), PursuerConfig()
    ux, uy, ut = pursuer.act(observe((-2.0, 0.0, 0.0), (0.5, 0.0)))
    assert ux == pytest.approx(c.walk_speed) and abs(uy) < 1e-6 and abs(ut) < 1e-6
    ux, _, ut = pursuer.act(observe((-2.0, 0.0, 0.0), (-2.0, 2.0)))  # ball to its left
    assert ux == 0.0 and ut == pytest.approx(c.max_turn)  # turns on the spot first


@pytest.mark.parametrize("me", [(1.2, 0.05, math.pi), (0.9, -0.5, 2.0), (-1.5, 1.0, 0.0)])
def test_the_pursuer_tackles_from_the_side_of_its_line_without_pushing_the_ball_there(me):
    pursuer, c = Pursuer(), PursuerConfig()
    ball = (0.5, 0.0)
    theta = clear_direction(ball, c.aim_y, c.max_clear_angle)

    def walks_through(pose, _action):
        return tackle(Scene.of(observe(pose, ball).astype(np.float64)), theta, c)[1]

    path = rollout(pursuer, me, ball, steps=300, done=walks_through)
    assert len(path) < 300, "never got to walk through the ball"
    ahead = [math.hypot(x - ball[0], y - ball[1]) for x, y, _ in path if x > ball[0]]
    assert min(ahead, default=1.0) > 0.2, "walked into the ball from the side of the +x line"
    x, y, yaw = path[-1]
    assert x < ball[0] and abs(y - ball[1]) < c.push_width and abs(yaw) < c.push_heading
    ux, _, ut = pursuer.act(observe((x, y, yaw), ball))
    assert ux == pytest.approx(c.tackle_speed)  # through the ball toward +x


def test_the_pursuer_walks_through_the_ball_into_the_dribbler():
    # the ball between them, the dribbler's torso 0.4 m away, within the blocker's avoid_radius:
    # the blocker's avoid would take out most of the step; the pursuer keeps it all
    scene = observe((-0.7, 0.0, 0.0), (-0.5, 0.0), (-0.3, 0.0, math.pi))
    ux, _, _ = Pursuer().act(scene)
    assert ux == pytest.approx(PursuerConfig().tackle_speed)
    c = BlockerConfig()
    held = avoid([ux, 0.0, 0.0], 0.4, 0.0, c.avoid_radius, c)[0]
    assert held < 0.5 * ux  # what manners would have left


@pytest.mark.parametrize("make, me, ball, axis", [
    (Pursuer, (-3.85, 0.5, math.pi), (-5.0, 0.5), 0),  # chasing a ball over the line it defends
    (GoalLineGuard, (-3.45, 2.75, 0.0), (-3.2, 2.85), 1),  # clearing along a side line
])
def test_within_the_margin_the_defenders_walk_no_farther_out(make, me, ball, axis):
    policy = make()
    ux, uy, _ = policy.act(observe(me, ball)).tolist()
    yaw = me[2]
    velocity = (math.cos(yaw) * ux - math.sin(yaw) * uy, math.sin(yaw) * ux + math.cos(yaw) * uy)
    outward = math.copysign(1.0, me[axis])  # the line it is near
    assert outward * velocity[axis] <= 1e-6
    assert abs(ux) + abs(uy) > 0  # but it does walk (along the line)


# -- in the simulator -------------------------------------------------------------------------
def _episode(opponent, poses, ball, steps, blue=None):
    """Blue (standing still, or driven by ``blue``) against ``opponent`` from a hand-placed
    scene; the field-frame state (blue x, y, z, yaw, red x, y, z, yaw, ball x, y) of each step
    until the episode ends."""
    env = soccer_marl.parallel_env(task="dribble", opponent=opponent)
    try:
        obs, _ = env.reset(seed=3)
        env.task.arrange(poses, ball)
        obs = {"blue": env.task.observe(0)}
        states = []
        for _ in range(steps):
            action = np.zeros(3) if blue is None else blue.act(obs["blue"])
            obs, _, terms, truncs, _ = env.step({"blue": action})
            states.append(env.state().astype(np.float64))
            if terms["blue"] or truncs["blue"]:
                break
        return np.array(states)
    finally:
        env.close()


def _distance(states, i, j):
    return np.hypot(states[:, i] - states[:, j], states[:, i + 1] - states[:, j + 1])


BLUE, RED, BALL = 0, 4, 8


def test_the_pursuer_gets_to_the_ball_and_plays_it_toward_blues_line():
    # blue stands out of the way; red starts on the side of the line it defends (+x)
    states = _episode("pursuer", [(-1.5, 1.5, 0.0), (1.5, 0.4, math.pi)], (0.0, 0.0), 150)
    near = np.flatnonzero(_distance(states, RED, BALL) < 0.4)
    assert near.size and near[0] < 60, "never got to the ball"
    assert states[:, BALL].min() < -0.5, "did not play the ball toward blue's end line"


def test_the_pursuer_contests_the_ball_body_to_body():
    # blue stands behind the ball (as a dribbler would); the pursuer comes for the ball anyway,
    # where the blocker keeps its distance
    scene = ([(-0.5, 0.0, 0.0), (1.5, 0.3, math.pi)], (-0.25, 0.0))
    # torso to torso: standing Naos touch below ROBOT_CLEARANCE (0.4 m); with the blocker's
    # avoid (all motion toward the dribbler out at 0.3 m) it came no closer than 0.35 m
    assert _distance(_episode("pursuer", *scene, 150), RED, BLUE).min() < 0.3
    assert _distance(_episode("blocker", *scene, 150), RED, BLUE).min() > ROBOT_CLEARANCE


@pytest.mark.parametrize("ball_y", [0.8, -1.6])
def test_the_guard_retreats_to_its_line_and_tracks_the_ball(ball_y):
    # red starts in front of the ball: it must go round it, back to the +x line it defends
    ball = (1.5, ball_y)
    states = _episode("guard", [(-2.0, -2.0, 0.0), (0.5, 0.0, 0.0)], ball, 200)
    x, y, yaw = states[-1, RED], states[-1, RED + 1], states[-1, RED + 3]
    assert DRIBBLE_AREA.x_max - x < 0.8, "did not retreat to the line it defends"
    assert abs(y - ball_y) < 0.3, "does not stand at the ball's y"
    assert abs(wrap(math.atan2(ball_y - y, ball[0] - x) - yaw)) < 0.5, "does not face the ball"
    assert np.hypot(states[-1, BALL] - ball[0], states[-1, BALL + 1] - ball_y) < 0.1


def test_the_guard_clears_a_ball_near_its_line_and_goes_back():
    # red waits at its patrol point; the ball 1.1 m from its line, within reach
    states = _episode("guard", [(-2.0, -2.0, 0.0), (3.5, 0.0, math.pi)], (2.9, 0.05), 100)
    assert states[-1, BALL] < 2.5, "did not clear the ball away from its line"
    assert states[-1, RED] > states[:, RED].min() + 0.3, "did not go back toward its line"


@pytest.mark.parametrize("opponent", ["pursuer", "guard"])
def test_the_defenders_stay_in_the_area_against_the_dribbler(opponent):
    for seed in (0, 1):
        env = soccer_marl.parallel_env(task="dribble", opponent=opponent, max_steps=400)
        try:
            dribbler = make_policy("scripted")
            obs, _ = env.reset(seed=seed)
            while env.agents:
                obs, _, _, _, infos = env.step({"blue": dribbler.act(obs["blue"])})
                x, y = env.state()[RED:RED + 2]
                assert DRIBBLE_AREA.contains(float(x), float(y)), (seed, float(x), float(y))
        finally:
            env.close()
