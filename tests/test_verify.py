"""check_trajectory: finite differences of x(t), y(t), against known motions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mintraj import ArgumentError, Limits, MintrajError, Trajectory, check_trajectory, min_time_profile
from mintraj.feasibility import limit_violation
from mintraj.geometry import Line, Path, QuinticBezier
from mintraj.verify import ELLIPSE_TOL, TrajectoryCheck

PAPER = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)


def test_constant_acceleration_on_a_line():
    path = Path([Line((0.0, 0.0), (3.0, 4.0))])  # along (0.6, 0.8)
    a0 = 0.5
    t = np.linspace(0.0, 2.0, 5)
    traj = Trajectory(path, t, 0.5 * a0 * t**2, a0 * t, np.full(5, a0))
    lim = Limits(v_max=2.0, a_r_max=1.0, a_t_max=1.0, j_r_max=1.0, j_t_max=1.0)
    rep = check_trajectory(traj, lim, dt=1e-3)
    assert rep.speed == pytest.approx(1.0 / 2.0, rel=1e-6)  # v(2) = 1 m/s
    assert rep.accel == pytest.approx(a0, rel=1e-6)
    assert rep.jerk < 1e-6


def test_constant_speed_on_a_curve_sees_radial_acceleration():
    bez = QuinticBezier.from_construction(
        p0=(0.0, 0.0), phi1=0.0, d1=0.5, kappa0=0.5,
        p5=(2.0, 2.0), phi5=math.pi / 2, d5=0.5, kappa5=0.5,
    )
    path = Path([bez])
    v0 = 0.8
    T = path.length / v0
    traj = Trajectory(path, [0.0, T], [0.0, path.length], [v0, v0], [0.0, 0.0])
    lim = Limits(v_max=1.0, a_r_max=1.0, a_t_max=1.0, j_r_max=1.0, j_t_max=1.0)
    rep = check_trajectory(traj, lim, dt=1e-3)
    kmax = np.abs(path.sample(0.001).curvature).max()
    assert rep.speed == pytest.approx(0.8, rel=1e-5)
    assert rep.accel == pytest.approx(v0**2 * kmax, rel=1e-3)


def test_reports_violations():
    path = Path([Line((0.0, 0.0), (10.0, 0.0))])
    t = np.linspace(0.0, 2.0, 5)
    traj = Trajectory(path, t, 2.0 * t**2, 4.0 * t, np.full(5, 4.0))
    rep = check_trajectory(traj, Limits(v_max=1.0, a_r_max=1.0, a_t_max=1.0, j_r_max=1.0, j_t_max=1.0))
    assert rep.speed == pytest.approx(8.0, rel=1e-5)
    assert rep.accel == pytest.approx(4.0, rel=1e-5)
    assert not rep.ok()
    assert set(rep.as_dict()) >= {"max_speed_ratio", "max_accel_ellipse", "max_jerk_ellipse"}


def test_needs_limits_and_good_dt():
    path = Path([Line((0.0, 0.0), (1.0, 0.0))])
    traj = Trajectory(path, [0.0, 1.0], [0.0, 1.0], [1.0, 1.0], [0.0, 0.0])
    with pytest.raises(MintrajError, match="limits"):
        check_trajectory(traj)
    with pytest.raises(MintrajError, match="dt"):
        check_trajectory(traj, Limits(v_max=1, a_r_max=1, a_t_max=1, j_r_max=1, j_t_max=1), dt=0.0)


def test_wrong_argument_types_are_argument_errors_naming_them():
    path = Path([Line((0.0, 0.0), (1.0, 0.0))])
    traj = Trajectory(path, [0.0, 1.0], [0.0, 1.0], [1.0, 1.0], [0.0, 0.0])
    with pytest.raises(ArgumentError, match="Trajectory, got Path"):
        check_trajectory(path, PAPER)
    with pytest.raises(ArgumentError, match="limits.*got dict"):
        check_trajectory(traj, PAPER.as_dict())
    with pytest.raises(ArgumentError, match="dt must be a number, got '1ms'"):
        check_trajectory(traj, PAPER, dt="1ms")


def test_a_profile_at_the_acceleration_limit_reads_one():
    """On a line long enough to reach v_max the profile accelerates at
    a_t_max: the ellipse value (not its square) is 1 within the profile's
    planning margin and the check's truncation error."""
    traj = min_time_profile(Path([Line((0.0, 0.0), (6.0, 0.0))]), PAPER)
    rep = check_trajectory(traj, PAPER)
    assert abs(rep.accel - 1.0) <= 1e-3, rep
    assert abs(rep.speed - 1.0) <= 1e-6, rep
    assert rep.ok()


def test_ellipse_values_are_not_squared_on_a_curve():
    """Constant speed on an arc: the acceleration ellipse value is
    v^2 kappa / a_r_max, half the limit here (its square would be 1/4)."""
    bez = QuinticBezier.from_construction(
        p0=(0.0, 0.0), phi1=0.0, d1=0.5, kappa0=0.5,
        p5=(2.0, 2.0), phi5=math.pi / 2, d5=0.5, kappa5=0.5,
    )
    path = Path([bez])
    kmax = float(np.abs(path.sample(0.001).curvature).max())
    lim = Limits(v_max=10.0, a_r_max=1.0, a_t_max=1.0, j_r_max=100.0, j_t_max=100.0)
    v0 = math.sqrt(0.5 * lim.a_r_max / kmax)
    traj = Trajectory(path, [0.0, path.length / v0], [0.0, path.length], [v0, v0], [0.0, 0.0])
    assert check_trajectory(traj, lim).accel == pytest.approx(0.5, rel=1e-3)
    assert traj.sample(1e-3).accel_ellipse(lim).max() == pytest.approx(0.5, rel=1e-3)


@pytest.mark.parametrize("accel, ok", [(1.0 + 0.9 * ELLIPSE_TOL, True), (1.0 + 1.1 * ELLIPSE_TOL, False)])
def test_ok_and_the_violation_sentence_agree(accel, ok):
    check = TrajectoryCheck(speed=1.0, accel=accel, jerk=0.5, t_speed=0.0, t_accel=1.0,
                            t_jerk=0.0, dt=1e-3, samples=10)
    assert check.ok() is ok
    assert (limit_violation(check) is None) is ok
