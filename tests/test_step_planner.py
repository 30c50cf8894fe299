"""The step planner keeps the request limits and the acceleration bounds."""

import math

import numpy as np
import pytest

from soccer_marl.walking.params import REQUEST_LIMITS, WalkParams
from soccer_marl.walking.pose2d import Pose2D
from soccer_marl.walking.step_planner import StepPlanner

PARAMS = WalkParams(max_forward=0.7, max_sideways=0.3)


def test_saturation_keeps_component_and_combined_limits():
    planner = StepPlanner(PARAMS)
    fwd, back, side, turn = PARAMS.limits
    rng = np.random.default_rng(0)
    for _ in range(500):
        req = tuple(rng.uniform(-3, 3, size=3))
        vx, vy, vt = planner.saturate(req)
        assert -back - 1e-12 <= vx <= fwd + 1e-12
        assert abs(vy) <= side + 1e-12 and abs(vt) <= turn + 1e-12
        norm = (vx / (fwd if vx >= 0 else back)) ** 2 + (vy / side) ** 2 + (vt / turn) ** 2
        assert norm <= 1.0 + 1e-9


def test_itandroids_limits_apply_even_with_loose_engine_limits():
    params = WalkParams(max_forward=5.0, max_sideways=5.0, max_turn=50.0)
    fwd, _, side, turn = params.limits
    assert (fwd, side, turn) == pytest.approx(REQUEST_LIMITS)
    assert StepPlanner(params).saturate((5.0, 0.0, 0.0))[0] == pytest.approx(0.9)


def test_small_requests_pass_unchanged():
    assert StepPlanner(PARAMS).saturate((0.2, -0.1, 0.3)) == pytest.approx((0.2, -0.1, 0.3))


def test_acceleration_bound_takes_several_steps():
    planner = StepPlanner(PARAMS)
    previous = (0.0, 0.0, 0.0)
    steps = 0
    while planner.velocity[0] < PARAMS.limits[0] - 1e-9:
        v = planner.accelerate((10.0, 0.0, 0.0), 0.2)
        assert abs(v[0] - previous[0]) <= PARAMS.accel_forward * 0.2 + 1e-12
        previous = v
        steps += 1
        assert steps < 100
    assert steps >= math.ceil(PARAMS.limits[0] / (PARAMS.accel_forward * 0.2)) > 3


def test_footsteps_alternate_beside_the_torso():
    planner = StepPlanner(PARAMS)
    torso = Pose2D()
    w = PARAMS.foot_separation
    plan = planner.plan((0.3, 0.0, 0.0), "right", Pose2D(0, -w, 0), Pose2D(0, w, 0), torso, 0.2)
    assert plan.swing == "left"
    rel = plan.swing_end.relative_to(plan.torso_end)
    assert rel.y == pytest.approx(w)
    assert rel.x == pytest.approx(plan.velocity[0] * 0.2 / 2)
    assert plan.torso_end.x == pytest.approx(plan.velocity[0] * 0.2)


def test_leading_foot_opens_and_never_turns_inward():
    # Turning left: the left foot leads (opens), the right one only closes to parallel.
    planner = StepPlanner(PARAMS)
    w = PARAMS.foot_separation
    left = planner.plan((0.0, 0.0, 1.0), "right", Pose2D(0, -w, 0), Pose2D(0, w, 0), Pose2D(),
                        0.2)
    assert left.swing_end.relative_to(left.torso_end).theta > 0
    right = planner.plan((0.0, 0.0, 1.0), "left", left.swing_end, Pose2D(0, -w, 0),
                         left.torso_end, 0.2)
    assert right.swing_end.relative_to(right.torso_end).theta == pytest.approx(0.0)


def test_sideways_steps_never_cross():
    planner = StepPlanner(PARAMS)
    w = PARAMS.foot_separation
    feet = {"left": Pose2D(0, w, 0), "right": Pose2D(0, -w, 0)}
    torso = Pose2D()
    support = "left"  # walking right: the right foot leads
    for i in range(20):
        swing = "left" if support == "right" else "right"
        plan = planner.plan((0.0, -0.4, 0.0), support, feet[support], feet[swing], torso, 0.2)
        feet[swing] = plan.swing_end
        torso = plan.torso_end
        gap = feet["left"].relative_to(torso).y - feet["right"].relative_to(torso).y
        assert gap > 0.08  # the 8 cm wide feet never overlap, even while accelerating
        if i > 10:  # at constant speed the feet are never closer than standing
            assert gap >= 2 * w - 1e-9
        support = swing


def test_non_finite_request_is_rejected():
    with pytest.raises(ValueError, match="finite"):
        StepPlanner(PARAMS).saturate((float("nan"), 0.0, 0.0))
