"""The analytic LIPM solution: it satisfies x'' = w^2 (x - p) and its boundary values."""

import math

import numpy as np
import pytest

from soccer_marl.walking.lipm import LipmTrajectory, omega

W = omega(0.26)
DURATIONS = (0.02, 0.16, 0.02)
ZMP = (0.0, 0.05, 0.06, 0.01)


def _second_derivative(f, t, h=1e-4):
    return (f(t + h) - 2 * f(t) + f(t - h)) / (h * h)


@pytest.mark.parametrize("t", [0.005, 0.01, 0.05, 0.1, 0.15, 0.19])
def test_boundary_value_solution_satisfies_lipm_equation(t):
    traj = LipmTrajectory.boundary_value(W, DURATIONS, ZMP, -0.01, 0.03)
    acc = _second_derivative(traj.position, t)
    assert acc == pytest.approx(W * W * (traj.position(t) - traj.zmp(t)), rel=1e-4, abs=1e-4)


def test_boundary_values_and_interior_velocity_continuity():
    traj = LipmTrajectory.boundary_value(W, DURATIONS, ZMP, -0.01, 0.03)
    assert traj.position(0.0) == pytest.approx(-0.01, abs=1e-12)
    assert traj.position(traj.duration) == pytest.approx(0.03, abs=1e-12)
    for knot in (0.02, 0.18):
        assert traj.velocity(knot - 1e-9) == pytest.approx(traj.velocity(knot + 1e-9), abs=1e-6)
        assert traj.position(knot - 1e-9) == pytest.approx(traj.position(knot + 1e-9), abs=1e-9)


def test_velocity_is_derivative_of_position():
    traj = LipmTrajectory.boundary_value(W, DURATIONS, ZMP, 0.0, 0.02)
    for t in np.linspace(0.01, 0.19, 9):
        h = 1e-6
        numeric = (traj.position(t + h) - traj.position(t - h)) / (2 * h)
        assert traj.velocity(t) == pytest.approx(numeric, abs=1e-5)


def test_single_segment_matches_closed_form():
    traj = LipmTrajectory.boundary_value(W, (0.2,), (0.0, 0.0), 0.01, 0.01)
    t = 0.07
    expected = (0.01 * math.sinh(W * (0.2 - t)) + 0.01 * math.sinh(W * t)) / math.sinh(W * 0.2)
    assert traj.position(t) == pytest.approx(expected, rel=1e-12)


def test_symmetric_lateral_sway_joins_steps_without_velocity_jump():
    # ZMP from the middle onto a foot at +a and back: the periodic gait's lateral half-cycle.
    a = 0.05
    step = LipmTrajectory.boundary_value(W, DURATIONS, (0.0, a, a, 0.0), 0.0, 0.0)
    mirrored = LipmTrajectory.boundary_value(W, DURATIONS, (0.0, -a, -a, 0.0), 0.0, 0.0)
    assert step.velocity(step.duration) == pytest.approx(mirrored.velocity(0.0), abs=1e-12)
    assert max(step.position(t) for t in np.linspace(0, 0.2, 50)) > 0  # sways toward the foot


def test_shifted_solution_keeps_start_velocity_and_reaches_end():
    traj = LipmTrajectory.shifted(W, DURATIONS, ZMP, 0.0, 0.3, 0.06, (1, 2), 0.05)
    assert traj.velocity(0.0) == pytest.approx(0.3, abs=1e-9)
    assert traj.position(traj.duration) == pytest.approx(0.06, abs=1e-9)
    assert abs(traj.shift) <= 0.05
    acc = _second_derivative(traj.position, 0.1)
    assert acc == pytest.approx(W * W * (traj.position(0.1) - traj.zmp(0.1)), rel=1e-4)


def test_shift_is_clamped():
    traj = LipmTrajectory.shifted(W, DURATIONS, ZMP, 0.0, 3.0, 0.06, (1, 2), 0.01)
    assert abs(traj.shift) == pytest.approx(0.01)
    assert traj.position(traj.duration) != pytest.approx(0.06, abs=1e-3)


def test_bad_input():
    with pytest.raises(ValueError):
        LipmTrajectory.boundary_value(W, (0.1, 0.1), (0.0, 0.1), 0.0, 0.0)
    with pytest.raises(ValueError):
        LipmTrajectory.boundary_value(W, (0.1, -0.1), (0.0, 0.1, 0.0), 0.0, 0.0)
    with pytest.raises(ValueError):
        omega(0.0)
