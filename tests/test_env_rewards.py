"""Reward terms: the pure functions on hand-made numbers, and the tasks on hand-built scenes.

Scenes are built with the task's own placement (``Task.arrange``), then changed by placing
robots or the ball again and reading the new state with ``Task.update``, as a step would.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import soccer_marl
from soccer_marl.envs.infos import outcome_name, reward_terms
from soccer_marl.tasks.observations import DRIBBLE
from soccer_marl.tasks.rewards import (
    DRIBBLE_TERMS,
    RACING_TERMS,
    ROBUST,
    DribbleReward,
    DribbleWeights,
    RacingReward,
    dribble_terms,
    racing_terms,
    weigh,
)

PAPER_RACING = RacingReward()
RELEASED_RACING = RacingReward(variant="released")
PAPER_DRIBBLE = DribbleReward(variant="paper")
ROBUST_DRIBBLE = DribbleReward()  # the environment's default
RELEASED_DRIBBLE = DribbleReward(variant="released")
SHAPED_DRIBBLE = DribbleReward(
    variant="tuned", tuned=DribbleWeights(approach=0.0, proximity=0.0, behind=1.0, facing=0.2))
TUNED_DRIBBLE = DribbleReward(variant="tuned")


# -- pure terms ------------------------------------------------------------------------------
def test_racing_equation_11_term_by_term():
    raw = racing_terms(0.5, 0.1, 0.2, 0.3, (0.9, 0.4, 1.0), False, False, False, PAPER_RACING)
    assert tuple(raw) == RACING_TERMS
    assert raw["forward"] == 0.5
    assert raw["spin_sideways"] == pytest.approx(0.2**2 + 0.1**2)
    assert raw["effort"] == pytest.approx(0.81 + 0.16 + 1.0)
    assert raw["lateral_offset"] == pytest.approx(0.09)
    reward, weighted = weigh(raw, PAPER_RACING.weights)
    assert reward == pytest.approx(0.5 - 0.005 * 0.05 - 0.05 * 1.97 - 0.05 * 0.09)
    assert reward == sum(weighted.values())
    ends = racing_terms(0.0, 0.0, 0.0, 0.0, (0, 0, 0), True, True, True, PAPER_RACING)
    assert weigh(ends, PAPER_RACING.weights)[0] == pytest.approx(50 - 10 - 10)


def test_racing_released_caps_the_forward_term():
    assert racing_terms(1.2, 0, 0, 0, (0, 0, 0), False, False, False,
                        RELEASED_RACING)["forward"] == 0.9
    assert racing_terms(1.2, 0, 0, 0, (0, 0, 0), False, False, False,
                        PAPER_RACING)["forward"] == 1.2


def test_dribble_equation_12_term_by_term():
    raw = dribble_terms(1.0, 0.8, 2.0, 1.5, 0.1, -0.2, False, False, False, PAPER_DRIBBLE)
    assert tuple(raw) == DRIBBLE_TERMS
    assert raw["approach"] == pytest.approx(0.2)
    assert raw["proximity"] == pytest.approx(math.exp(-0.8))
    assert raw["opponent_approach"] == pytest.approx(0.5)
    assert raw["backward"] == -0.2
    reward, weighted = weigh(raw, PAPER_DRIBBLE.weights)
    expected = 0.2 + 0.05 * math.exp(-0.8) - 0.5 + 5 * 0.1
    assert reward == pytest.approx(expected)
    assert weighted["backward"] == 0.0  # not in the paper's equation
    events = dribble_terms(0, 0, 0, 0, 0, 0, True, True, True, PAPER_DRIBBLE)
    assert weigh(events, PAPER_DRIBBLE.weights)[0] == pytest.approx(1.0 * 0.05 + 10 - 10 - 1)


def test_dribble_released_variant():
    far = dribble_terms(1.0, 0.8, 2.0, 1.5, 0.0, -0.2, False, True, False, RELEASED_DRIBBLE)
    assert far["opponent_approach"] == 0.0  # gated: the agent is 0.8 m >= 0.75 m from the ball
    near = dribble_terms(1.0, 0.5, 2.0, 1.5, 0.0, -0.2, False, True, False, RELEASED_DRIBBLE)
    assert near["opponent_approach"] == pytest.approx(0.5)
    _, weighted = weigh(near, RELEASED_DRIBBLE.weights)
    assert weighted["backward"] == pytest.approx(0.1 * -0.2)
    assert weighted["opponent_dribbled"] == 0.0  # no penalty for the opponent winning


def test_dribble_tuned_variant_is_equation_12_without_proximity():
    raw = dribble_terms(1.0, 0.8, 2.0, 1.5, 0.1, -0.2, False, False, False, TUNED_DRIBBLE)
    paper, _ = weigh(raw, PAPER_DRIBBLE.weights)
    tuned, weighted = weigh(raw, TUNED_DRIBBLE.weights)
    assert weighted["proximity"] == 0.0
    assert tuned == pytest.approx(paper - 0.05 * math.exp(-0.8))


def test_dribble_shaped_terms_pay_potential_differences_not_standing():
    raw = dribble_terms(1.0, 0.8, 2.0, 1.5, 0.1, -0.2, False, False, False, SHAPED_DRIBBLE,
                        behind=(1.2, 0.9), facing=(0.5, 0.7))
    assert raw["behind"] == pytest.approx(0.3) and raw["facing"] == pytest.approx(0.2)
    reward, weighted = weigh(raw, SHAPED_DRIBBLE.weights)
    assert weighted["proximity"] == 0.0 and weighted["approach"] == 0.0
    assert reward == pytest.approx(0.3 + 0.2 * 0.2 - 0.5 + 5 * 0.1)
    # standing still next to the ball earns nothing
    still = dribble_terms(0.3, 0.3, 2.0, 2.0, 0.0, 0.0, False, False, False, SHAPED_DRIBBLE,
                          behind=(0.4, 0.4), facing=(1.0, 1.0))
    assert weigh(still, SHAPED_DRIBBLE.weights)[0] == 0.0
    # the paper's equation ignores the shaped terms
    assert weigh(raw, PAPER_DRIBBLE.weights)[1]["behind"] == 0.0


def test_the_robust_default_charges_what_equation_12_leaves_free():
    """"robust" (the default) is "tuned" with falls at 3 times, leaving the area, the ball out,
    body contact and time charged, the approach aimed behind the ball and the ball's progress
    measured toward the middle of the attacked line; the paper's equation has none of them."""
    assert DribbleReward().variant == "robust"
    raw = dribble_terms(1.0, 0.8, 2.0, 1.5, 0.1, -0.2, False, False, True, ROBUST_DRIBBLE,
                        behind=(1.2, 0.9), out=True, ball_out=True, aim=(3.0, 2.92),
                        contact=True, turn=-2.0)
    assert (raw["out"], raw["ball_out"], raw["time"], raw["contact"]) == (1.0, 1.0, 1.0, 1.0)
    assert raw["ball_aim"] == pytest.approx(0.08)
    robust, weighted = weigh(raw, ROBUST_DRIBBLE.weights)
    tuned, _ = weigh(raw, TUNED_DRIBBLE.weights)
    assert robust == pytest.approx(sum(weighted.values()))
    # tuned, less its ball progress, with the robust terms: fall -3 (not -1), behind 0.3,
    # out -10, ball out -3, time -0.01, ball aim 5 x 0.08, contact -0.2
    # and turning -0.02 x 2^2
    assert robust == pytest.approx(tuned - 5 * 0.1 - 2.0 + 0.3 - 10.0 - 3.0 - 0.01 + 0.4 - 0.2
                                   - 0.08)
    assert raw["turning"] == 4.0
    assert weighted["out"] == -10.0 and weighted["ball_out"] == -3.0
    assert weighted["time"] == pytest.approx(-0.01) and weighted["fell"] == -3.0
    assert weighted["ball_progress"] == 0.0 and weighted["contact"] == pytest.approx(-0.2)
    paper = weigh(raw, PAPER_DRIBBLE.weights)[1]
    for term in ("out", "ball_out", "time", "behind", "ball_aim", "contact", "turning"):
        assert paper[term] == 0.0
    assert DribbleWeights(proximity=0.0, ball_progress=0.0, fell=-3.0, behind=1.0,
                                    out=-10.0, ball_out=-3.0, time=-0.01, ball_aim=5.0,
                                    contact=-0.2, turning=-0.02) == ROBUST
    # standing still beside the ball now costs
    still = dribble_terms(0.3, 0.3, 2.0, 2.0, 0.0, 0.0, False, False, False, ROBUST_DRIBBLE,
                          behind=(0.4, 0.4), aim=(3.0, 3.0))
    assert weigh(still, ROBUST_DRIBBLE.weights)[0] == pytest.approx(-0.01)


def test_ball_aim_pays_toward_the_middle_of_the_line_and_charges_toward_a_side(dribble):
    task, world = dribble.task, dribble.world
    task.arrange([(-1.0, -1.0, 0.0), (1.5, -1.0, math.pi)], (0.0, 2.0))
    world.place_ball(0.0, 2.3)  # 0.3 m toward the +y side line, no progress in x
    world.forward()
    blue, red = _judge_both(dribble)
    # the ball is 0.5 m, then 0.8 m, outside the aimed part (|y| <= 1.5 m) of both end lines
    outward = math.hypot(4.0, 0.5) - math.hypot(4.0, 0.8)
    assert blue.raw["ball_aim"] == pytest.approx(outward) and outward < 0
    assert red.raw["ball_aim"] == pytest.approx(outward)
    assert blue.raw["ball_progress"] == pytest.approx(0.0)
    world.place_ball(0.5, 1.0)  # back inside the aimed part, 0.5 m toward +x
    world.forward()
    blue, red = _judge_both(dribble)
    assert blue.raw["ball_aim"] == pytest.approx(math.hypot(4.0, 0.8) - 3.5)
    assert red.raw["ball_aim"] == pytest.approx(math.hypot(4.0, 0.8) - 4.5)


@pytest.mark.parametrize("variant", ["paper", "released", "tuned"])
def test_paper_configs_keep_equation_12(variant):
    from soccer_marl.training.config import load_config

    config = load_config("train/ppo-dribble-paper.yaml")
    assert config.env["reward"]["variant"] == "paper"
    weights = getattr(DribbleReward(), variant)
    assert weights.out == weights.ball_out == weights.time == 0.0


def test_racing_has_no_tuned_variant():
    with pytest.raises(ValueError, match="tuned"):
        RacingReward(variant="tuned").validate()


# -- racing scenes ----------------------------------------------------------------------------
@pytest.fixture
def racing():
    env = soccer_marl.parallel_env(task="racing")
    env.reset(seed=0)
    yield env
    env.close()


@pytest.mark.parametrize(("pose", "outcome", "term", "weight"), [
    ((18.05, 0.0, 0.0), "finished", "finish", 50.0),
    ((5.0, 2.2, 0.0), "left_track", "left_track", -10.0),
    ((-0.7, 0.0, 0.0), "left_track", "left_track", -10.0),
])
def test_racing_episode_ends(racing, pose, outcome, term, weight):
    racing.task.arrange([pose])
    obs, rewards, terms, truncs, infos = racing.step({"racer": np.zeros(3)})
    info = infos["racer"]
    assert terms == {"racer": True} and truncs == {"racer": False} and racing.agents == []
    assert outcome_name(info["outcome"]) == outcome
    assert info[f"reward_raw/{term}"] == 1.0
    assert info[f"reward/{term}"] == weight
    assert rewards["racer"] == sum(reward_terms(info).values())


def test_racing_fall_and_velocity_terms(racing):
    task = racing.task
    task.arrange([(5.0, 0.5, 0.0)])
    walker = task.walkers[0]
    walker.place(5.1, 0.5, 0.0)  # 0.1 m forward in one policy step (0.1 s)
    racing.world.data.qpos[racing.world.robots[0].root_qpos + 2] = 0.15  # torso down
    racing.world.forward()
    task.update()
    j = task.judge(0, (0.3, 0.0, 0.0))
    assert j.outcome == "fell" and j.raw["fell"] == 1.0
    assert j.raw["forward"] == pytest.approx(0.5 * 0.1 / 0.1)  # alpha 0.5 of 1 m/s
    assert j.raw["lateral_offset"] == pytest.approx(0.25)
    assert j.raw["effort"] == pytest.approx(0.09)
    obs = task.observe(0)
    assert obs[task.layout.index("vx")] == pytest.approx(0.5)
    assert obs[task.layout.index("z")] == pytest.approx(0.15)


def test_racing_time_limit_is_a_truncation():
    env = soccer_marl.parallel_env(task="racing", max_steps=3)
    env.reset(seed=0)
    for _ in range(3):
        obs, rewards, terms, truncs, infos = env.step({"racer": np.zeros(3)})
    assert truncs == {"racer": True} and terms == {"racer": False}
    assert outcome_name(infos["racer"]) == "time_limit"
    assert infos["racer"]["episode_steps"] == 3
    assert infos["racer"]["episode_seconds"] == pytest.approx(0.3)
    env.close()


# -- dribble scenes ---------------------------------------------------------------------------
def _judge_both(env):
    env.task.update()
    return [env.task.judge(i, (0.0, 0.0, 0.0)) for i in range(2)]


def test_approach_progress_and_opponent_terms(dribble):
    task, world = dribble.task, dribble.world
    task.arrange([(-1.0, 0.0, 0.0), (1.5, 0.0, math.pi)], (0.0, 0.0))
    task.walkers[0].place(-0.5, 0.0, 0.0)  # blue 0.5 m closer to the ball
    task.walkers[1].place(1.3, 0.0, math.pi)  # red 0.2 m closer
    world.place_ball(0.2, 0.0)  # ball 0.2 m toward +x
    world.forward()
    blue, red = _judge_both(dribble)
    assert blue.raw["approach"] == pytest.approx(1.0 - 0.7)
    assert red.raw["approach"] == pytest.approx(1.5 - 1.1)
    assert blue.raw["opponent_approach"] == pytest.approx(red.raw["approach"])
    assert blue.weighted["opponent_approach"] == pytest.approx(-0.4)
    assert blue.raw["ball_progress"] == pytest.approx(0.2)
    assert red.raw["ball_progress"] == pytest.approx(-0.2)
    assert blue.raw["proximity"] == pytest.approx(math.exp(-0.7))
    assert blue.outcome is None and red.outcome is None
    for j in (blue, red):
        assert j.reward == sum(j.weighted.values())


def test_shaped_terms_aim_behind_the_ball_for_each_side():
    env = soccer_marl.parallel_env(task="dribble", opponent="external", reward={
        "variant": "tuned", "tuned": {"approach": 0.0, "proximity": 0.0, "behind": 1.0,
                                      "facing": 0.2}})
    env.reset(seed=0)
    task, world = env.task, env.world
    task.arrange([(-1.0, 0.5, 0.0), (1.0, -0.5, math.pi / 2)], (0.0, 0.0))
    task.walkers[0].place(-0.2, 0.0, 0.0)  # blue to its kick point (-0.2, 0), still facing +x
    task.walkers[1].place(1.0, -0.5, math.pi)  # red turns to face -x, the line it attacks
    world.forward()
    blue, red = _judge_both(env)
    assert blue.raw["behind"] == pytest.approx(math.hypot(0.8, 0.5), abs=1e-3)
    assert blue.raw["facing"] == pytest.approx(0.0, abs=1e-3)
    assert red.raw["behind"] == pytest.approx(0.0, abs=1e-3)  # red only turned on the spot
    assert red.raw["facing"] == pytest.approx(1.0, abs=1e-3)
    assert blue.weighted["proximity"] == 0.0
    env.close()


@pytest.mark.parametrize(("ball", "blue_outcome", "red_outcome"), [
    ((4.1, 0.5), "dribbled", "opponent_dribbled"),
    ((-4.1, -0.5), "opponent_dribbled", "dribbled"),
    ((0.5, 3.1), "ball_out", "ball_out"),
])
def test_ball_over_a_line_ends_the_episode(dribble, ball, blue_outcome, red_outcome):
    dribble.task.arrange([(-1.0, 0.0, 0.0), (1.0, 1.0, math.pi)], ball)
    obs, rewards, terms, truncs, infos = dribble.step({a: np.zeros(3) for a in ("blue", "red")})
    assert terms == {"blue": True, "red": True} and dribble.agents == []
    assert outcome_name(infos["blue"]) == blue_outcome
    assert outcome_name(infos["red"]) == red_outcome
    blue_terms = reward_terms(infos["blue"])
    assert blue_terms["dribbled"] == (10.0 if blue_outcome == "dribbled" else 0.0)
    assert blue_terms["opponent_dribbled"] == (-10.0 if red_outcome == "dribbled" else 0.0)
    for a in ("blue", "red"):
        assert rewards[a] == sum(reward_terms(infos[a]).values())


def test_a_fall_ends_the_episode_for_both_agents(dribble):
    task, world = dribble.task, dribble.world
    task.arrange([(-1.0, 0.0, 0.0), (1.0, 1.0, math.pi)], (0.0, 0.0))
    world.data.qpos[world.robots[0].root_qpos + 2] = 0.15
    world.forward()
    blue, red = _judge_both(dribble)
    assert (blue.outcome, red.outcome) == ("fell", "opponent_fell")
    assert blue.weighted["fell"] == -3.0 and red.weighted["fell"] == 0.0  # robust: 3 x eq. 12


def test_leaving_the_area_and_the_ball_out_cost_in_the_default_reward(dribble):
    task, world = dribble.task, dribble.world
    task.arrange([(-1.0, 0.0, 0.0), (1.0, 1.0, math.pi)], (0.0, 0.0))
    task.walkers[0].place(-4.2, 0.0, 0.0)  # blue over the -x end line: out of the area
    world.forward()
    blue, red = _judge_both(dribble)
    assert blue.outcome == "out" and blue.weighted["out"] == -10.0
    assert red.weighted["out"] == 0.0
    world.place_ball(0.5, 3.2)
    world.forward()
    blue, red = _judge_both(dribble)
    assert blue.weighted["ball_out"] == red.weighted["ball_out"] == -3.0
    paper = soccer_marl.parallel_env(task="dribble", opponent="external",
                                     reward={"variant": "paper"})
    paper.reset(seed=0)
    paper.task.arrange([(-4.2, 0.0, 0.0), (1.0, 1.0, math.pi)], (0.0, 0.0))
    blue, _ = _judge_both(paper)
    assert blue.outcome == "out" and blue.weighted["out"] == 0.0  # equation 12 charges nothing
    paper.close()


def test_observations_are_egocentric_and_symmetric(dribble):
    task = dribble.task
    task.arrange([(-1.2, 0.4, 0.3), (0.9, -0.6, 2.0)], (0.3, 0.2))
    blue = task.observe(0)
    # the mirror image: red where blue was turned by 180 degrees about the centre, and so on
    task.arrange([(-0.9, 0.6, 2.0 - math.pi), (1.2, -0.4, 0.3 + math.pi)], (-0.3, -0.2))
    red = task.observe(1)
    np.testing.assert_allclose(red, blue, atol=1e-5)
    assert blue[DRIBBLE.index("x")] == pytest.approx(-1.2)
    ball = (blue[DRIBBLE.index("ball_x")], blue[DRIBBLE.index("ball_y")])
    d = math.hypot(1.5, -0.2)
    assert math.hypot(*ball) == pytest.approx(d, abs=1e-5)
    assert blue[DRIBBLE.index("distance_self_ball")] == pytest.approx(d, abs=1e-5)
    # the ball straight ahead of a robot facing it reads (d, 0)
    task.arrange([(-1.0, 0.0, 0.0), (1.0, 1.0, math.pi)], (0.5, 0.0))
    obs = task.observe(0)
    assert (obs[DRIBBLE.index("ball_x")], obs[DRIBBLE.index("ball_y")]) == pytest.approx(
        (1.5, 0.0), abs=1e-5)


def test_internal_opponent_is_respawned_and_the_episode_goes_on():
    env = soccer_marl.parallel_env(task="dribble", opponent="frozen")
    env.reset(seed=0)
    env.task.arrange([(-1.0, 0.0, 0.0), (4.9, 0.0, 0.0)], (0.0, 0.0))  # red beyond 1.2 x area
    obs, rewards, terms, truncs, infos = env.step({"blue": np.zeros(3)})
    assert terms == {"blue": False} and env.agents == ["blue"]
    red = env.task.trackers[1]
    assert abs(red.x) < 4.0 and abs(red.y) < 3.0
    # facing the ball
    assert math.cos(red.yaw - math.atan2(-red.y, -red.x)) > 0.99
    assert env._respawns == 1
    env.close()


def test_the_knockdown_term_is_off_until_weighted():
    raw = dribble_terms(1.0, 1.0, 1.0, 1.0, 0.0, 0.0, False, False, False, ROBUST_DRIBBLE,
                        knockdown=True)
    assert raw["knockdown"] == 1.0
    for variant in (ROBUST_DRIBBLE, PAPER_DRIBBLE, TUNED_DRIBBLE):
        assert weigh(raw, variant.weights)[1]["knockdown"] == 0.0
    charged = dataclasses.replace(ROBUST_DRIBBLE.weights, knockdown=-3.0)
    assert weigh(raw, charged)[1]["knockdown"] == -3.0
