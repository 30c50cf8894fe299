"""The scripted dribbler's and the blocker's decisions, from observations built out of
hand-placed scenes (an ideal omnidirectional robot stands in for the walking engine)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from policies import Blocker, BlockerConfig, ScriptedConfig, ScriptedDribbler
from policies.scripted import Decisions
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


def rollout(policy: ScriptedDribbler | Blocker, me: tuple[float, float, float],
            ball: tuple[float, float], steps: int = 200,
            opponent: tuple[float, float, float] = FAR,
            done: Callable[[tuple[float, float, float], np.ndarray], bool] | None = None
            ) -> list[tuple[float, float, float]]:
    """An ideal omnidirectional robot following the requests in policy steps of 0.1 s (the
    ball and the opponent stay put), until ``done(pose, action)`` (default: the dribbler
    starts to push) or ``steps`` run out."""
    if done is None:
        def done(_pose, action):
            return action[0] == pytest.approx(policy.config.push_speed)
    x, y, yaw = me
    path = [(x, y, yaw)]
    for _ in range(steps):
        action = policy.act(observe((x, y, yaw), ball, opponent))
        if done((x, y, yaw), action):
            break
        ux, uy, ut = action.tolist()
        x += 0.1 * (math.cos(yaw) * ux - math.sin(yaw) * uy)
        y += 0.1 * (math.sin(yaw) * ux + math.cos(yaw) * uy)
        yaw = wrap(yaw + 0.1 * ut)
        path.append((x, y, yaw))
    return path


@pytest.fixture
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


@pytest.mark.parametrize("make", [ScriptedDribbler, Blocker])
def test_near_a_line_it_never_walks_out(make):
    policy = make()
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


@pytest.mark.parametrize("make", [ScriptedDribbler, Blocker])
def test_requests_stay_in_the_engines_comfortable_range(make):
    policy = make()
    c = policy.config
    obs = np.stack([DRIBBLE.space().sample() for _ in range(200)])
    actions = policy.act_batch(obs)
    assert actions.shape == (200, 3) and np.isfinite(actions).all()
    assert (actions[:, 0] <= max(c.walk_speed, getattr(c, "push_speed", 0.0)) + 1e-6).all()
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
    with pytest.raises(ValueError, match="blocker stand_off must be non-negative"):
        Blocker(BlockerConfig(stand_off=-1.0))
    with pytest.raises(ValueError, match="blocker avoid_gap"):
        Blocker(BlockerConfig(avoid_gap=0.5, avoid_radius=0.4))
    with pytest.raises(ValueError, match="Blocker needs a dribble observation"):
        Blocker().act(np.zeros(7))


# -- decisions kept: an opponent on the line between the ball and the end line ---------------
IN_THE_WAY = [(0.6, 0.0, math.pi), (0.5, 0.02, math.pi), (0.7, -0.03, math.pi)]


@pytest.mark.parametrize("opponent", IN_THE_WAY)
@pytest.mark.parametrize("me", [(-1.0, 0.0, 0.0), (-0.8, 0.05, 0.2), (-1.2, -0.1, 0.0)])
def test_an_opponent_in_the_way_is_gone_round_not_faced(policy, me, opponent):
    """The side was once recomputed every step from the sign of (own y - ball y), which the
    robot's own approach flipped: it stopped behind the ball, turning to and fro, forever."""
    path = rollout(policy, me, (0.0, 0.0), steps=100, opponent=opponent)
    assert len(path) < 60, "never started to push"
    x, y, yaw = path[-1]
    c = policy.config
    assert x < 0.0 and abs(yaw) > c.dodge_cone - c.push_heading  # past the opponent's side
    assert y * yaw < 0  # it pushes from the side away from the push: toward the other side
    sides = {math.copysign(1.0, y) for _, y, _ in path[len(path) // 2:]}
    assert len(sides) == 1, "changed sides on the way"


def test_the_side_round_an_opponent_is_kept_until_reset(policy):
    ball, opponent = (0.0, 0.0), (0.6, 0.0)
    fresh = [policy.push_direction(ball, (-0.5, y), opponent) for y in (0.02, -0.02)]
    assert fresh[0] * fresh[1] < 0  # decided afresh, it flips with its own side of the ball
    decisions = Decisions()
    kept = [policy.push_direction(ball, (-0.5, y), opponent, decisions)
            for y in (0.02, -0.02, 0.03, -0.01)]
    assert kept == pytest.approx([fresh[0]] * 4) and decisions.dodge is not None
    policy.act(observe((-0.5, 0.02, 0.0), ball, (*opponent, math.pi)))
    assert policy.decisions.dodge is not None
    policy.reset()
    assert policy.decisions == Decisions()


def test_decisions_end_with_their_situation(policy):
    decisions = Decisions()
    policy.push_direction((0.0, 0.0), (-0.5, 0.02), (0.6, 0.0), decisions)
    assert decisions.dodge is not None
    policy.push_direction((0.0, 0.0), (-0.5, 0.02), (0.0, 2.5), decisions)  # far: forgotten
    assert decisions.dodge is None
    policy.push_direction((0.0, 0.0), (-0.5, 0.02), (0.6, 0.0), decisions)
    policy.push_direction((0.0, 0.0), (-0.5, 0.02), (-0.9, 0.6), decisions)  # now behind
    assert decisions.dodge is None
    # a new scene (the ball far from where it was): every decision is dropped
    policy.act(observe((-0.5, 0.02, 0.0), (0.0, 0.0), (0.6, 0.0, math.pi)))
    assert policy.decisions.dodge is not None
    policy.act(observe((-0.5, 2.0, 0.0), (1.0, 2.0), FAR))
    assert policy.decisions.dodge is None and policy.decisions.ball == pytest.approx((1.0, 2.0))


@pytest.mark.parametrize("by", [1.0, -1.0])
def test_a_centred_opponent_is_gone_round_toward_the_middle(policy, by):
    theta = policy.push_direction((0.0, by), (-0.5, by + 0.1), (0.6, by))
    assert theta * by < 0


def test_a_kept_side_that_runs_toward_a_side_line_is_dropped(policy):
    decisions = Decisions(dodge=1.0)  # round the opponent on its left, but the ball is near
    theta = policy.push_direction((0.0, 2.0), (-0.5, 2.0), (0.6, 2.0), decisions)  # y = 3
    assert decisions.dodge == -1.0 and theta < 0


def test_each_batch_row_keeps_its_own_decisions():
    scenes = [((-0.5, y, 0.0), (0.0, 0.0), (0.6, 0.0, math.pi)) for y in (0.02, -0.02, 0.01)]
    other = [((-0.5, -y, 0.0), (0.0, 0.0), (0.6, 0.0, math.pi)) for y in (0.02, -0.02, 0.01)]
    batched, alone = ScriptedDribbler(), [ScriptedDribbler(), ScriptedDribbler()]
    for a, b in zip(scenes, other, strict=True):
        rows = batched.act_batch(np.stack([observe(*a), observe(*b)]))
        assert np.array_equal(rows[0], alone[0].act(observe(*a)))
        assert np.array_equal(rows[1], alone[1].act(observe(*b)))
    assert batched.decisions == Decisions()  # act_batch leaves act's decisions alone


# -- the blocker ------------------------------------------------------------------------------
@pytest.mark.parametrize("ball, guard", [((1.0, 0.5), (0.4, 0.5)), ((-3.0, -1.0), (-3.6, -1.0)),
                                         ((0.0, 2.5), None)])
def test_the_guard_point_is_on_the_balls_way_to_the_defended_line(ball, guard):
    blocker = Blocker()
    c, point = blocker.config, blocker.guard_point(ball)
    assert math.hypot(point[0] - ball[0], point[1] - ball[1]) == pytest.approx(c.stand_off)
    if guard is not None:
        assert point == pytest.approx(guard)
    else:  # beyond guard_width: on the line toward the end line's point (x_min, guard_width)
        to_goal = math.atan2(c.guard_width - ball[1], DRIBBLE_AREA.x_min - ball[0])
        assert math.atan2(point[1] - ball[1], point[0] - ball[0]) == pytest.approx(to_goal)


def test_at_its_guard_point_the_blocker_stands_facing_the_ball():
    blocker = Blocker()
    ball = (0.5, 0.2)
    gx, gy = blocker.guard_point(ball)
    ux, uy, ut = blocker.act(observe((gx, gy, 0.0), ball, (1.2, 0.2, math.pi)))
    assert abs(ux) < 1e-6 and abs(uy) < 1e-6 and abs(ut) < 1e-6
    _, _, ut = blocker.act(observe((gx, gy, 0.3), ball, (1.2, 0.2, math.pi)))
    assert ut < 0  # turns back to face the ball


@pytest.mark.parametrize("me", [(1.2, 0.05, math.pi), (1.0, -0.4, 0.5), (-1.5, 1.0, 0.0)])
def test_the_blocker_gets_between_ball_and_line_without_touching_the_ball(me):
    blocker = Blocker()
    ball = (0.3, 0.0)
    guard = blocker.guard_point(ball)

    def there(pose, _action):
        return math.hypot(pose[0] - guard[0], pose[1] - guard[1]) < 0.05

    path = rollout(blocker, me, ball, steps=300, opponent=(2.5, 1.5, math.pi), done=there)
    assert len(path) < 300, "never reached its guard point"
    closest = min(math.hypot(x - ball[0], y - ball[1]) for x, y, _ in path)
    assert closest > 0.25, "walked through the ball (toward the line it defends)"
    x, y, yaw = path[-1]
    assert abs(wrap(math.atan2(ball[1] - y, ball[0] - x) - yaw)) < 1.0  # it faces the ball


def test_the_blocker_does_not_walk_into_the_dribbler():
    blocker = Blocker()  # its guard point lies straight ahead, the dribbler on the way
    ux, _, _ = blocker.act(observe((1.0, 0.0, math.pi), (-1.0, 0.0), (0.7, 0.0, 0.0)))
    assert ux <= 0.0


def test_a_kept_side_gives_way_when_the_opponent_moves_onto_it(policy):
    ball, me = (0.0, 0.0), (-0.5, 0.0)
    c = policy.config
    decisions = Decisions(dodge=1.0)  # going round the opponent's left (counter-clockwise)
    within = 0.6 * math.tan(0.5 * (c.centred + c.keep_cone))  # to its left, inside the cone
    assert policy.push_direction(ball, me, (0.6, within), decisions) > 0
    assert decisions.dodge == 1.0  # kept, though a fresh choice would go right
    assert policy.push_direction(ball, me, (0.6, within)) < 0
    beyond = 0.6 * math.tan(c.keep_cone + 0.1)
    assert policy.push_direction(ball, me, (0.6, beyond), decisions) < 0
    assert decisions.dodge == -1.0


def test_with_aim_clearance_it_aims_past_an_opponent_on_the_aim_line_at_its_open_side():
    from soccer_marl.world.field import Rect

    goal = Rect(-4.5, 4.5, -3.0, 3.0)  # the 1v1 pitch's field; the goal's middle at (4.5, 0)
    plain = ScriptedDribbler(ScriptedConfig(aim_y=0.7), area=goal)
    striker = ScriptedDribbler(ScriptedConfig(aim_y=0.7, aim_clearance=0.5), area=goal)
    ball, me = (2.5, 0.1), (2.0, 0.1)
    keeper = (4.2, 0.0)  # in the goal's mouth, on the line from the ball to the middle
    assert plain.push_direction(ball, me, keeper) == pytest.approx(0.0)  # straight at it
    decisions = Decisions()
    theta = striker.push_direction(ball, me, keeper, decisions)
    assert theta == pytest.approx(math.atan2(0.6, 2.0))  # the open side: the ball's, +y
    assert decisions.aim == 1.0
    # the side is kept while the keeper stands there, even once the other side looks wider
    theta = striker.push_direction((2.5, -0.05), me, keeper, decisions)
    assert theta == pytest.approx(math.atan2(0.75, 2.0))
    mirrored = striker.push_direction((2.5, -0.1), me, keeper)  # afresh: the other side
    assert mirrored == pytest.approx(math.atan2(-0.6, 2.0))
    # an opponent off the line, or behind the ball, leaves the aim as it was
    assert striker.push_direction(ball, me, (4.2, 1.5)) == pytest.approx(0.0)
    assert striker.push_direction(ball, me, (1.0, 0.1)) == pytest.approx(
        plain.push_direction(ball, me, (1.0, 0.1)))
