"""The minimum-time speed profile against oracles nobody here wrote.

Tolerances (from issue 3):
- finite-difference check of the output motion at a fixed dt: speed
  <= v_max (1 + 1e-6), acceleration and jerk ellipse values <= 1.0025;
- straight lines: duration within +0.5 % of Ruckig's time-optimal duration and
  never shorter by more than 0.05 %;
- very large jerk limits: within 0.3 % of toppra (acceleration ellipse as a
  64-sided polygon).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mintraj import (
    ArgumentError,
    GeometryError,
    InfeasibleProfileError,
    MintrajError,
    LimitsError,
    Limits,
    check_trajectory,
    min_time_profile,
    travel_time,
)
from mintraj.geometry import Line, Path, QuinticBezier, SampledPath

from _profile_paths import CURVED, clothoid_arc, starts_in_curve, tight_s_curve

PAPER = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)
LIMIT_SETS = [
    PAPER,
    Limits(v_max=3.0, a_r_max=2.0, a_t_max=1.5, j_r_max=4.0, j_t_max=3.0),
    Limits(v_max=1.0, a_r_max=0.5, a_t_max=0.5, j_r_max=40.0, j_t_max=30.0),
    Limits(v_max=2.0, a_r_max=1.0, a_t_max=1.0, j_r_max=2.0, j_t_max=2.0),
]


def ruckig_duration(length, v_max, a_max, j_max, v0=0.0):
    """Ruckig's time-optimal duration (the test calling it is skipped without Ruckig)."""
    ruckig = pytest.importorskip("ruckig")
    inp = ruckig.InputParameter(1)
    out = ruckig.Trajectory(1)
    inp.current_position = [0.0]
    inp.current_velocity = [v0]
    inp.current_acceleration = [0.0]
    inp.target_position = [length]
    inp.target_velocity = [0.0]
    inp.target_acceleration = [0.0]
    inp.max_velocity = [v_max]
    inp.max_acceleration = [a_max]
    inp.max_jerk = [j_max]
    res = ruckig.Ruckig(1).calculate(inp, out)
    assert res in (ruckig.Result.Working, ruckig.Result.Finished)
    return out.duration


def assert_within_limits(traj, limits, dt=1e-3):
    rep = check_trajectory(traj, limits, dt=dt)
    assert rep.speed <= 1.0 + 1e-6, rep
    assert rep.accel <= 1.0025, rep
    assert rep.jerk <= 1.0025, rep
    return rep


# ------------------------------------------------------------ straight lines
def _random_line_cases(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        length = 10 ** rng.uniform(-2.5, 1.5)  # 3 mm .. 30 m: many never reach v_max
        yield (length, 10 ** rng.uniform(-1, 0.7), 10 ** rng.uniform(-1, 0.7),
               10 ** rng.uniform(-0.5, 2))


@pytest.mark.parametrize("case", list(_random_line_cases(60, seed=20261213)))
def test_line_duration_matches_ruckig(case):
    length, v_max, a_max, j_max = case
    lim = Limits(v_max=v_max, a_r_max=1.0, a_t_max=a_max, j_r_max=1.0, j_t_max=j_max)
    traj = min_time_profile(Path([Line((0.0, 0.0), (length, 0.0))]), lim)
    ref = ruckig_duration(length, v_max, a_max, j_max)
    rel = traj.duration / ref - 1.0
    assert -5e-4 <= rel <= 5e-3, (rel, traj.duration, ref)
    assert traj.s[-1] == pytest.approx(length, abs=1e-12)
    assert traj.v[-1] == 0.0 and traj.a_t[-1] == 0.0


@pytest.mark.parametrize("case", list(_random_line_cases(8, seed=7)))
def test_line_output_within_limits_between_knots(case):
    length, v_max, a_max, j_max = case
    lim = Limits(v_max=v_max, a_r_max=1.0, a_t_max=a_max, j_r_max=1.0, j_t_max=j_max)
    traj = min_time_profile(Path([Line((0.0, 0.0), (length, 0.0))]), lim)
    # a step that is not a multiple of anything the profile used
    assert_within_limits(traj, lim, dt=min(1e-3, traj.duration / 1500) * 0.937)


def test_line_from_moving_start_matches_ruckig():
    lim = Limits(v_max=1.5, a_r_max=1.0, a_t_max=0.7, j_r_max=1.0, j_t_max=5.0)
    traj = min_time_profile(Path([Line((0.0, 0.0), (4.0, 0.0))]), lim, v_start=1.0)
    ref = ruckig_duration(4.0, 1.5, 0.7, 5.0, v0=1.0)
    assert -5e-4 <= traj.duration / ref - 1.0 <= 5e-3
    assert traj.v[0] == 1.0


# ------------------------------------------------------------- curved paths
@pytest.mark.parametrize("name", sorted(CURVED))
@pytest.mark.parametrize("lim_index", range(len(LIMIT_SETS)))
def test_curved_output_within_limits(name, lim_index):
    lim = LIMIT_SETS[lim_index]
    traj = min_time_profile(CURVED[name](), lim)
    assert_within_limits(traj, lim, dt=1e-3)


@pytest.mark.parametrize("dt", [1e-3, 3.7e-4, 2.3e-3])
def test_demo_within_limits_at_any_step(dt):
    traj = min_time_profile(CURVED["demo"](), PAPER)
    assert_within_limits(traj, PAPER, dt=dt)


def test_jerk_limit_is_used():
    """The profile uses the jerk ellipse (it is active somewhere) and is
    slower than the acceleration-only profile, as it must be."""
    path = CURVED["demo"]()
    jerky = min_time_profile(path, PAPER)
    smooth = min_time_profile(path, PAPER.replace(j_r_max=1e5, j_t_max=1e5))
    assert jerky.jerk_active.any()
    assert jerky.accel_active.any()
    assert jerky.duration > smooth.duration


# -------------------------------------------------------------------- toppra
def _toppra_duration(s, kappa, lim, sides=64):
    import logging

    toppra = pytest.importorskip("toppra")
    import toppra.algorithm as toppra_algorithm
    from toppra.constraint.constraint import DiscretizationType
    from toppra.constraint.linear_constraint import LinearConstraint

    logging.getLogger("toppra").setLevel(logging.ERROR)

    class EllipseAccel(LinearConstraint):
        """(a_T, a_R) = (u, kappa x) in the circumscribed 64-gon of the ellipse;
        x = sdot^2 <= v_max^2."""

        def __init__(self):
            super().__init__()
            th = np.arange(sides) * 2 * np.pi / sides
            self.F = np.column_stack([np.cos(th) / lim.a_t_max, np.sin(th) / lim.a_r_max])
            self.g = np.ones(sides)
            self.identical = True
            self.discretization_type = DiscretizationType.Collocation

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            k = np.interp(gridpoints, s, kappa)
            n = len(gridpoints)
            a = np.column_stack([np.ones(n), np.zeros(n)])
            b = np.column_stack([np.zeros(n), k])
            xb = np.column_stack([np.zeros(n), np.full(n, lim.v_max**2)])
            return a, b, np.zeros((n, 2)), self.F, self.g, None, xb

    path = toppra.SplineInterpolator(s, s.reshape(-1, 1))
    algo = toppra_algorithm.TOPPRA([EllipseAccel()], path, gridpoints=s, parametrizer="ParametrizeConstAccel")
    _, sd, _, _ = algo.compute_parameterization(0.0, 0.0, return_data=True)
    sd = np.maximum(sd, 0.0)
    return float(np.sum(2.0 * np.diff(s) / (sd[1:] + sd[:-1])))


@pytest.mark.parametrize("name", ["demo", "quarter_turn"])
def test_very_large_jerk_matches_toppra(name):
    lim = PAPER.replace(j_r_max=1e5, j_t_max=1e5)
    sampled = CURVED[name]().sample(0.01)
    ref = _toppra_duration(np.asarray(sampled.s), np.asarray(sampled.curvature), lim)
    traj = min_time_profile(sampled, lim)
    rel = traj.duration / ref - 1.0
    # toppra's polygon circumscribes the ellipse (a relaxation, <= 0.12 %
    # more acceleration), so it may be slightly faster than the true optimum.
    assert -2e-3 <= rel <= 3e-3, rel


# ------------------------------------------------------ boundary conditions
def test_rest_to_rest_boundaries():
    traj = min_time_profile(CURVED["demo"](), PAPER)
    assert traj.t[0] == 0.0 and traj.s[0] == 0.0
    assert traj.v[0] == 0.0 and traj.a_t[0] == 0.0
    assert traj.v[-1] == 0.0 and traj.a_t[-1] == 0.0
    assert traj.s[-1] == pytest.approx(traj.path.length, abs=1e-9)
    end = traj.at_time(traj.duration)
    assert end.v == pytest.approx(0.0, abs=1e-9)


def test_nonzero_start_speed():
    path = CURVED["quarter_turn"]()
    traj = min_time_profile(path, PAPER, v_start=1.2)
    assert traj.v[0] == 1.2
    assert traj.at_time(0.0).v == pytest.approx(1.2, abs=1e-12)
    assert traj.duration < min_time_profile(path, PAPER).duration
    assert_within_limits(traj, PAPER)


def test_nonzero_start_acceleration():
    path = Path([Line((0.0, 0.0), (5.0, 0.0))])
    traj = min_time_profile(path, PAPER, v_start=0.5, a_start=0.4)
    assert traj.a_t[0] == 0.4
    assert_within_limits(traj, PAPER)


def test_free_end():
    path = CURVED["quarter_turn"]()
    stop = min_time_profile(path, PAPER)
    free = min_time_profile(path, PAPER, v_end=None, a_end=None)
    assert free.duration < stop.duration
    assert free.v[-1] > 0.5
    assert_within_limits(free, PAPER)


def test_given_end_speed():
    path = Path([Line((0.0, 0.0), (6.0, 0.0))])
    traj = min_time_profile(path, PAPER, v_start=0.3, v_end=1.0)
    assert traj.v[-1] == 1.0 and traj.a_t[-1] == 0.0
    assert_within_limits(traj, PAPER)


def test_speed_and_acceleration_continuous_at_joints():
    path = CURVED["demo"]()
    traj = min_time_profile(path, PAPER)
    for sj in path.joint_s[1:-1]:
        k = int(np.searchsorted(traj.s, sj))
        tj = float(np.interp(sj, traj.s, traj.t))
        eps = 1e-7
        left, right = traj.at_time(tj - eps), traj.at_time(tj + eps)
        assert abs(left.v - right.v) < 1e-5
        assert abs(left.a_t - right.a_t) < 1e-4
        assert 0 < k < len(traj)


def test_travel_time_is_the_two_step_profiles_duration():
    """travel_time, the optimisers' call, skips the optimisation stage unless
    asked for; with polish=None it is the default profile's duration."""
    path = CURVED["tight_s"]()
    default = min_time_profile(path, PAPER)
    assert default.info.polish_kept  # the stage pays on this path: the two calls differ
    assert travel_time(path, PAPER) == min_time_profile(path, PAPER, polish=False).duration
    assert travel_time(path, PAPER, polish=None) == default.duration
    assert travel_time(path, PAPER) > default.duration
    with pytest.raises(ArgumentError, match="polish"):
        travel_time(path, PAPER, polish="auto")
    with pytest.raises(TypeError):
        travel_time(path, PAPER, method="nlp")


# ---------------------------------------------------------------- bad input
def test_limits_must_be_limits():
    with pytest.raises(ArgumentError, match="limits must be a mintraj.Limits, got dict"):
        min_time_profile(CURVED["demo"](), {"v_max": 1.0})


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), 0.0, -1.0])
def test_bad_limit_values(bad):
    with pytest.raises(LimitsError, match="v_max"):
        Limits(v_max=bad, a_r_max=1.0, a_t_max=1.0, j_r_max=1.0, j_t_max=1.0)


def test_start_speed_above_v_max():
    with pytest.raises(InfeasibleProfileError, match=r"v_start = 2\.0"):
        min_time_profile(CURVED["demo"](), PAPER, v_start=2.0)


def test_start_speed_above_curvature_limit():
    with pytest.raises(InfeasibleProfileError, match=r"v_start = 1\.5 m/s is above 1\.26"):
        min_time_profile(starts_in_curve(), PAPER, v_start=1.5)


def test_negative_and_nonfinite_speeds():
    with pytest.raises(InfeasibleProfileError, match="v_start"):
        min_time_profile(CURVED["demo"](), PAPER, v_start=-0.1)
    with pytest.raises(ArgumentError, match="v_end must be finite, got nan"):
        min_time_profile(CURVED["demo"](), PAPER, v_end=float("nan"))
    with pytest.raises(ArgumentError, match="a_start must be a number, got 'fast'"):
        min_time_profile(CURVED["demo"](), PAPER, a_start="fast")


def test_stop_too_short_to_brake():
    with pytest.raises(InfeasibleProfileError, match="v_start = 1.7 m/s cannot be braked down"):
        min_time_profile(Path([Line((0.0, 0.0), (0.5, 0.0))]), PAPER, v_start=1.7)


def test_end_speed_unreachable():
    with pytest.raises(InfeasibleProfileError, match="v_end = 1.7"):
        min_time_profile(Path([Line((0.0, 0.0), (0.5, 0.0))]), PAPER, v_end=1.7)


@pytest.mark.parametrize("v_end,a_end,named", [
    (0.5, 0.25, "v_end = 0.5 m/s, a_end = 0.25 m/s^2"),
    (0.5, None, "v_end = 0.5 m/s (free acceleration)"),
])
def test_every_failure_status_has_a_message_naming_the_values(v_end, a_end, named):
    """Each status a pass can end with reaches the user as one sentence with
    the values involved (the free end spelt out, never 'None'); an unknown
    status is an internal error, not an infeasibility."""
    from mintraj.profile import status as codes

    s = np.linspace(0.0, 2.5, 11)
    expected = {
        codes.ERR_V_START: "v_start = 1.25 m/s", codes.ERR_V_END: "v_end = 0.5 m/s",
        codes.ERR_END_CONE: named, codes.ERR_END: named,
        codes.ERR_START: "a_start = 0.125 m/s^2",
        codes.ERR_STALL: "s = 1.25 m", codes.ERR_STUCK: "s = 1.25 m",
    }
    assert set(expected) == set(codes.FAILURES)
    for status, text in expected.items():
        error = codes.failure(status, 5, s, 1.25, 0.125, v_end, a_end)
        assert isinstance(error, InfeasibleProfileError)
        assert text in str(error) and "None" not in str(error)
    for internal in (codes.OK, codes.ERR_CAPACITY):
        error = codes.failure(internal, 5, s, 1.25, 0.125, v_end, a_end)
        assert isinstance(error, MintrajError) and "internal error" in str(error)
        assert not isinstance(error, InfeasibleProfileError)


def test_curvature_jump_names_the_arc_length():
    turn = QuinticBezier.from_construction(
        p0=(2.0, 0.0), phi1=0.0, d1=0.5, kappa0=1.0,
        p5=(4.0, 2.0), phi5=math.pi / 2, d5=0.5, kappa5=0.0,
    )
    path = Path([Line((0.0, 0.0), (2.0, 0.0)), turn], check=False)
    with pytest.raises(GeometryError, match=r"curvature jumps from 0 to 0\.99\d* 1/m at arc length s = 2 m"):
        min_time_profile(path, PAPER)


def test_samples_without_joints_get_both_one_sided_slopes_at_a_kink():
    from mintraj.profile.core import sampled_arrays

    samples = clothoid_arc(0.2, 1.0, 2.0).sample()  # 1 cm steps, joints at samples
    _, s, kappa, dkappa = sampled_arrays(samples)
    # exactly one extra sample per joint (1 um after it), nowhere else
    extra = np.setdiff1d(s, samples.s)
    np.testing.assert_allclose(extra, [0.2 + 1e-6, 1.2 + 1e-6], atol=1e-9)
    for joint, left, right in [(0.2, 10.0, 0.0), (1.2, 0.0, -10.0)]:
        q = int(np.argmin(np.abs(s - joint)))
        assert dkappa[q] == pytest.approx(left, abs=1e-6)
        assert dkappa[q + 1] == pytest.approx(right, abs=1e-6)
    # the curvature the kernels interpolate has no bulge: its slope never
    # exceeds the true 10 1/m^2 between the samples (without the split it
    # reaches 13.3 next to each joint)
    from mintraj.profile.curvature import planned_curvature

    _, slope = planned_curvature(s, kappa, dkappa, np.linspace(0.0, s[-1], 20001))
    assert np.abs(slope).max() <= 10.0 * (1 + 1e-3)


def test_smooth_samples_without_joints_are_left_alone():
    from mintraj.profile.core import sampled_arrays

    seg = QuinticBezier.from_construction(p0=(0.0, 0.0), phi1=0.0, d1=0.4, kappa0=0.0,
                                          p5=(1.0, 1.0), phi5=math.pi / 2, d5=0.4, kappa5=0.0)
    own = Path([seg]).sample(0.005)
    bare = SampledPath(s=own.s, x=own.x, y=own.y, heading=own.heading, curvature=own.curvature,
                       dcurvature=own.dcurvature, joint_indices=own.joint_indices, path=None)
    _, s, _, dkappa = sampled_arrays(bare)
    np.testing.assert_array_equal(s, own.s)
    np.testing.assert_array_equal(dkappa, own.dcurvature)


def _samples(s):
    z = np.zeros_like(s)
    return SampledPath(s=s, x=s, y=z, heading=z, curvature=z, dcurvature=z,
                       joint_indices=np.array([0, max(len(s) - 1, 0)]), path=None)


def test_zero_length_and_empty_paths():
    with pytest.raises(GeometryError, match="at least 2 samples"):
        min_time_profile(_samples(np.zeros(0)), PAPER)
    with pytest.raises(GeometryError, match="increase"):
        min_time_profile(_samples(np.zeros(2)), PAPER)


def test_unknown_method():
    with pytest.raises(ValueError, match="method"):
        min_time_profile(CURVED["demo"](), PAPER, method="magic")


def test_a_end_needs_v_end():
    with pytest.raises(ArgumentError, match="a_end = 0.0 m/s.2 needs a v_end"):
        min_time_profile(CURVED["demo"](), PAPER, v_end=None, a_end=0.0)


def test_tight_curve_is_slow_but_feasible():
    lim = Limits(v_max=3.0, a_r_max=2.0, a_t_max=1.5, j_r_max=4.0, j_t_max=3.0)
    traj = min_time_profile(tight_s_curve(), lim)
    rep = assert_within_limits(traj, lim)
    assert rep.speed < 0.6  # the tight bend keeps it well under v_max


# ------------------------------------------------------- property (lines)
from hypothesis import given, strategies as st  # noqa: E402


@given(
    length=st.floats(0.002, 40.0),
    v_max=st.floats(0.05, 5.0),
    a_max=st.floats(0.05, 5.0),
    j_max=st.floats(0.2, 200.0),
)
def test_line_property_ruckig(length, v_max, a_max, j_max):
    lim = Limits(v_max=v_max, a_r_max=1.0, a_t_max=a_max, j_r_max=1.0, j_t_max=j_max)
    traj = min_time_profile(Path([Line((0.0, 0.0), (length, 0.0))]), lim)
    ref = ruckig_duration(length, v_max, a_max, j_max)
    assert -5e-4 <= traj.duration / ref - 1.0 <= 5e-3
    # the published speed guarantee is v_max (1 + 1e-6); the planning
    # itself overshoots by rounding only
    assert traj.v.max() <= v_max * (1.0 + 1e-9) + 1e-12
