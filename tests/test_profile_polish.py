"""The fast profile's optimisation stage (mintraj.profile.polish).

Oracles: finite differences for the interior-point method's derivatives; the
finite-difference check of the output positions (mintraj.verify) for the
limits; the two-step profile (the stage may only make it faster); Ruckig's
optimum on straight lines (the stage must not get below it).
"""

from __future__ import annotations

from pathlib import Path as FsPath

import numpy as np
import pytest

from mintraj import Limits, MintrajError, check_trajectory, min_time_profile
from mintraj.geometry import Line, Path
from mintraj.profile.polish import piece_limits, piece_state
from mintraj.scenarios.warehouse.layout import LOADED_LIMITS, UNLOADED_LIMITS

from _profile_paths import demo_path, sharp_path

DATA = FsPath(__file__).parent / "data"


@pytest.mark.parametrize("theta", [0.0, 0.375, 1.0])
def test_derivatives_of_the_limits_match_finite_differences(theta):
    """Gradients and Hessians (weighted as in the Lagrangian, continuity terms
    included) of the acceleration ellipse, jerk ellipse and speed at a point
    of a piece, against central differences."""
    rng = np.random.default_rng(7)
    S = np.linspace(0.0, 1.0, 11)
    kappa = rng.normal(size=11) * 2.0
    dkappa = rng.normal(size=11) * 5.0
    lim = Limits(v_max=10.0, a_t_max=1.0, a_r_max=1.2, j_r_max=2.0, j_t_max=3.0)
    x = np.array([0.43, 0.8, 0.3, -1.2, 0.05])
    wts = np.array([0.7, 1.3, -0.4, 0.3, -0.8, 0.5] if theta == 1.0 else [0.7, 1.3, -0.4, 0, 0, 0])

    def weighted_gradient(x):
        _, g, _ = piece_limits(S, kappa, dkappa, lim, x, theta)
        *_, jacobian = piece_state(x, theta)
        return wts[0] * g[0] + wts[1] * g[1] + wts[2] * g[2] + wts[3:] @ jacobian[:3]

    vals, g, H = piece_limits(S, kappa, dkappa, lim, x, theta, wts)
    eps = 1e-6
    for c in range(5):
        e = np.zeros(5)
        e[c] = eps
        fd_g = (piece_limits(S, kappa, dkappa, lim, x + e, theta)[0]
                - piece_limits(S, kappa, dkappa, lim, x - e, theta)[0]) / (2 * eps)
        fd_H = (weighted_gradient(x + e) - weighted_gradient(x - e)) / (2 * eps)
        np.testing.assert_allclose(g[:, c], fd_g, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(H[:, c], fd_H, rtol=1e-6, atol=1e-4 * np.abs(H).max())


def _faster_and_within(path, lim, **kw):
    two_step = min_time_profile(path, lim, polish=False, **kw)
    polished = min_time_profile(path, lim, polish=True, **kw)
    assert polished.duration <= two_step.duration
    check = check_trajectory(polished, lim)
    assert check.ok(), check
    return two_step, polished


def test_faster_than_the_two_step_profile_on_a_sharp_turn():
    """A 90 degree turn in one short Bézier with the loaded AGV's limits: the
    two-step profile is 1.4 % slower than the NLP there; the stage is within
    0.1 % of it (measured), and keeps the limits between samples."""
    two_step, polished = _faster_and_within(sharp_path(), LOADED_LIMITS, ds=0.01)
    assert polished.duration < two_step.duration * (1.0 - 0.01), (polished.duration,
                                                                 two_step.duration)


@pytest.mark.parametrize("bc", [dict(v_start=0.3, a_start=0.2),
                                dict(v_end=None, a_end=None),
                                dict(v_end=0.2, a_end=None)])
def test_boundary_conditions_are_kept(bc):
    """Non-zero start state, free end, free end acceleration: the stage keeps
    them (no slowing-down fallback applies away from rest)."""
    two_step, polished = _faster_and_within(sharp_path(), UNLOADED_LIMITS, ds=0.01, **bc)
    start = polished.at_time(0.0)
    assert start.v == pytest.approx(bc.get("v_start", 0.0), abs=1e-12)
    assert start.a_t == pytest.approx(bc.get("a_start", 0.0), abs=1e-9)
    if bc.get("v_end", 0.0) is not None:
        assert polished.v[-1] == pytest.approx(bc.get("v_end", 0.0), abs=1e-12)


def test_coarse_samples_through_a_curvature_peak():
    """The regression case of tests/data/polish_coarse_peak.json (see
    SOURCE.md): 2.3 cm samples through a curvature peak."""
    path = Path.from_json(DATA / "polish_coarse_peak.json")
    lim = Limits(v_max=1.0, a_r_max=1.0, a_t_max=0.5, j_r_max=4.0, j_t_max=4.0)
    two_step, polished = _faster_and_within(path, lim, ds=0.0234375)
    assert polished.duration < two_step.duration


def test_not_run_where_the_radial_jerk_stays_low():
    """The demo path with the paper's limits (the speed benchmark's path):
    radial jerk at most ~25 % of its limit, so the default runs the paper's
    algorithm alone (the same profile as polish=False)."""
    lim = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)
    auto = min_time_profile(demo_path(), lim)
    two_step = min_time_profile(demo_path(), lim, polish=False)
    assert auto.duration == two_step.duration
    np.testing.assert_array_equal(auto.t, two_step.t)


def test_not_below_ruckig_on_a_line():
    """On a straight line the two-step profile is Ruckig's optimum to 0.5 %;
    the stage (forced) may close that gap but must not go below the optimum."""
    ruckig = pytest.importorskip("ruckig")
    lim = Limits(v_max=1.0, a_r_max=1.0, a_t_max=0.8, j_r_max=4.0, j_t_max=2.5)
    path = Path([Line((0.0, 0.0), (3.0, 0.0))])
    polished = min_time_profile(path, lim, polish=True)
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [3.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [1.0], [0.8], [2.5]
    traj = ruckig.Trajectory(1)
    ruckig.Ruckig(1).calculate(inp, traj)
    assert polished.duration >= traj.duration * (1.0 - 5e-4)
    assert check_trajectory(polished, lim).ok()


def test_a_bad_polish_argument_is_refused():
    with pytest.raises(MintrajError, match="polish must be True, False or None, got 'yes'"):
        min_time_profile(sharp_path(), LOADED_LIMITS, polish="yes")
