"""check_trajectory: finite differences of x(t), y(t), against known motions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mintraj import Limits, MintrajError, Trajectory, check_trajectory
from mintraj.geometry import Line, Path, QuinticBezier


def test_constant_acceleration_on_a_line():
    path = Path([Line((0.0, 0.0), (3.0, 4.0))])  # along (0.6, 0.8)
    a0 = 0.5
    t = np.linspace(0.0, 2.0, 5)
    traj = Trajectory(path, t, 0.5 * a0 * t**2, a0 * t, np.full(5, a0))
    lim = Limits(2.0, 1.0, 1.0, 1.0, 1.0)
    rep = check_trajectory(traj, lim, dt=1e-3)
    assert rep.speed == pytest.approx(1.0 / 2.0, rel=1e-6)  # v(2) = 1 m/s
    assert rep.accel == pytest.approx(a0**2, rel=1e-6)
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
    lim = Limits(1.0, 1.0, 1.0, 1.0, 1.0)
    rep = check_trajectory(traj, lim, dt=1e-3)
    kmax = np.abs(path.sample(0.001).curvature).max()
    assert rep.speed == pytest.approx(0.8, rel=1e-5)
    assert rep.accel == pytest.approx((v0**2 * kmax) ** 2, rel=1e-3)


def test_reports_violations():
    path = Path([Line((0.0, 0.0), (10.0, 0.0))])
    t = np.linspace(0.0, 2.0, 5)
    traj = Trajectory(path, t, 2.0 * t**2, 4.0 * t, np.full(5, 4.0))
    rep = check_trajectory(traj, Limits(1.0, 1.0, 1.0, 1.0, 1.0))
    assert rep.speed == pytest.approx(8.0, rel=1e-5)
    assert rep.accel == pytest.approx(16.0, rel=1e-5)
    assert not rep.ok()
    assert set(rep.as_dict()) >= {"max_speed_ratio", "max_accel_ellipse", "max_jerk_ellipse"}


def test_needs_limits_and_good_dt():
    path = Path([Line((0.0, 0.0), (1.0, 0.0))])
    traj = Trajectory(path, [0.0, 1.0], [0.0, 1.0], [1.0, 1.0], [0.0, 0.0])
    with pytest.raises(MintrajError, match="limits"):
        check_trajectory(traj)
    with pytest.raises(MintrajError, match="dt"):
        check_trajectory(traj, Limits(1, 1, 1, 1, 1), dt=0.0)
