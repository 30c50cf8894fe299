"""The scripted dribbler's decisions, from observations built out of hand-placed scenes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from policies import ScriptedConfig, ScriptedDribbler
from soccer_marl.tasks.observations import DRIBBLE, to_body, wrap
from soccer_marl.world.field import DRIBBLE_AREA

FAR = (3.5, 2.5, math.pi)  # an opponent out of the way


def observe(me: tuple[float, float, float], ball: tuple[float, float],
            opponent: tuple[float, float, float] = FAR) -> np.ndarray:
    """The dribble observation of a robot at ``me`` (x, y, yaw of its attacking frame)."""
    x, y, yaw = me
    ox, oy, oyaw = opponent
    values = {"x": x, "y": y, "z": 0.33, "yaw": yaw}
    values["ball_x"], values["ball_y"] = to_body(ball[0] - x, ball[1] - y, yaw)
    values["opponent_x"], values["opponent_y"] = to_body(ox - x, oy - y, yaw)
    values["opponent_yaw"] = wrap(oyaw - yaw)
    values["ball_opponent_x"], values["ball_opponent_y"] = to_body(ball[0] - ox, ball[1] - oy,
                                                                   oyaw)
    values["distance_self_ball"] = math.hypot(ball[0] - x, ball[1] - y)
    values["distance_opponent_ball"] = math.hypot(ball[0] - ox, ball[1] - oy)
    values["distance_self_opponent"] = math.hypot(ox - x, oy - y)
    return np.array([values.get(n, 0.0) for n in DRIBBLE.names], dtype=np.float32)


def rollout(policy: ScriptedDribbler, me: tuple[float, float, float],
            ball: tuple[float, float], steps: int = 200) -> list[tuple[float, float, float]]:
    """An ideal omnidirectional robot following the requests in policy steps of 0.1 s (the
    ball and a far opponent stay put), until it starts to push or ``steps`` run out."""
    x, y, yaw = me
    path = [(x, y, yaw)]
    for _ in range(steps):
        ux, uy, ut = policy.act(observe((x, y, yaw), ball)).tolist()
        if ux == pytest.approx(policy.config.push_speed):
            break
        x += 0.1 * (math.cos(yaw) * ux - math.sin(yaw) * uy)
        y += 0.1 * (math.sin(yaw) * ux + math.cos(yaw) * uy)
        yaw = wrap(yaw + 0.1 * ut)
        path.append((x, y, yaw))
    return path


@pytest.fixture(scope="module")
def policy() -> ScriptedDribbler:
    return ScriptedDribbler()


def test_behind_the_ball_it_pushes_and_centres_it(policy):
    ux, uy, ut = policy.act(observe((-1.0, 0.0, 0.0), (-0.75, 0.03)))
    assert ux == pytest.approx(policy.config.push_speed)
    assert uy > 0  # the ball is a little to its left: step left
    assert abs(ut) < 0.1


def test_from_in_front_it_goes_round_without_touching_the_ball(policy):
    ball = (0.5, 0.0)
    path = rollout(policy, (1.2, 0.1, math.pi), ball)
    closest = min(math.hypot(x - ball[0], y - ball[1]) for x, y, _ in path)
    assert closest > 0.2, "walked through the ball"
    assert len(path) < 150, "never started to push"
    x, y, yaw = path[-1]
    c = policy.config
    assert x < ball[0] and abs(y - ball[1]) < c.push_width and abs(yaw) < c.push_heading


def test_facing_away_it_turns_on_the_spot(policy):
    ux, uy, ut = policy.act(observe((-2.0, 0.0, math.pi), (-0.5, 0.0)))
    assert ux == 0.0 and uy == 0.0 and abs(ut) == pytest.approx(policy.config.max_turn)


def test_it_pushes_round_an_opponent_in_front(policy):
    ball, me = (0.0, 0.0), (-0.3, 0.0)
    right = policy.push_direction(ball, me, (0.6, 0.1))
    left = policy.push_direction(ball, me, (0.6, -0.1))
    assert right < -0.5 and left > 0.5  # away from the opponent's side
    assert policy.push_direction(ball, me, (-2.0, 2.0)) == pytest.approx(0.0)


def test_an_opponent_on_the_approach_point_moves_it(policy):
    ball = (0.0, 0.0)
    theta = policy.push_direction(ball, (-1.0, -0.5), (-0.5, 0.02))
    c = policy.config
    point = (ball[0] - c.behind * math.cos(theta), ball[1] - c.behind * math.sin(theta))
    assert math.hypot(point[0] + 0.5, point[1] - 0.02) == pytest.approx(c.avoid_radius)
    assert point[1] < 0  # on the side where the robot is


def test_it_shields_the_ball_from_a_close_opponent(policy):
    me, ball = (-1.0, 0.0, 0.0), (-0.75, 0.0)
    on_left = policy.act(observe(me, ball, (-1.0, 0.65, 0.0)))
    on_right = policy.act(observe(me, ball, (-1.0, -0.65, 0.0)))
    assert on_left[1] > 0 > on_right[1]  # steps toward the opponent's side: ball on the far one


def test_it_does_not_walk_into_an_opponent_ahead(policy):
    ux, _, _ = policy.act(observe((-2.0, 0.0, 0.0), (0.0, 0.0), (-1.7, 0.0, math.pi)))
    assert ux <= 0.0


@pytest.mark.parametrize("ball", [(1.0, -2.75), (1.0, 2.7), (-3.6, 0.5), (-3.65, -0.2)])
def test_the_approach_point_lies_inside_the_area(policy, ball):
    theta = policy.push_direction(ball, (0.0, 0.0), (3.0, 0.0))
    c, a = policy.config, DRIBBLE_AREA
    px, py = ball[0] - c.behind * math.cos(theta), ball[1] - c.behind * math.sin(theta)
    assert px >= a.x_min + c.area_margin - 1e-9
    assert a.y_min + c.area_margin - 1e-9 <= py <= a.y_max - c.area_margin + 1e-9


@pytest.mark.parametrize("ball", [(1.0, -2.95), (-1.0, 2.9)])
def test_a_ball_at_the_side_line_is_pushed_along_it(policy, ball):
    assert policy.push_direction(ball, (0.0, 0.0), (3.0, 0.0)) == pytest.approx(0.0)


def test_near_a_line_it_never_walks_out():
    policy = ScriptedDribbler()
    rng = np.random.default_rng(0)
    a, m = DRIBBLE_AREA, policy.config.area_margin
    for _ in range(300):
        x = rng.choice([rng.uniform(a.x_min, a.x_min + m), rng.uniform(-3, 3)])
        y = rng.choice([rng.uniform(a.y_max - m, a.y_max), rng.uniform(a.y_min, a.y_min + m)])
        yaw = rng.uniform(-math.pi, math.pi)
        ball = (rng.uniform(-3.5, 3.5), rng.uniform(-2.8, 2.8))
        ux, uy, _ = policy.act(observe((x, y, yaw), ball, (rng.uniform(-3, 3), 0.0, 0.0)))
        vx, vy = math.cos(yaw) * ux - math.sin(yaw) * uy, math.sin(yaw) * ux + math.cos(yaw) * uy
        if x < a.x_min + m:
            assert vx >= -1e-6
        assert (vy <= 1e-6) if y > 0 else (vy >= -1e-6)


def test_requests_stay_in_the_engines_comfortable_range():
    policy = ScriptedDribbler()
    c = policy.config
    obs = np.stack([DRIBBLE.space().sample() for _ in range(200)])
    actions = policy.act_batch(obs)
    assert actions.shape == (200, 3) and np.isfinite(actions).all()
    assert (actions[:, 0] <= max(c.walk_speed, c.push_speed) + 1e-6).all()
    assert (np.abs(actions[:, 1]) <= c.side_speed + 1e-6).all()
    assert (np.abs(actions[:, 2]) <= c.max_turn + 1e-6).all()
    assert np.array_equal(actions[3], policy.act(obs[3]))


def test_bad_configs_and_observations_are_refused():
    with pytest.raises(ValueError, match="non-negative"):
        ScriptedDribbler(ScriptedConfig(behind=-0.1))
    with pytest.raises(ValueError, match="avoid_gap"):
        ScriptedDribbler(ScriptedConfig(avoid_gap=0.6, avoid_radius=0.5))
    with pytest.raises(ValueError, match="dribble observation"):
        ScriptedDribbler().act(np.zeros(7))
