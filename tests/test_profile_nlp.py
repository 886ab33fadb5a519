"""The reference NLP speed profile (method="nlp"), checked against oracles.

- Straight lines: Ruckig's closed-form time-optimal 1-DOF profile.
- Curved paths: the limits evaluated independently, densely between the
  knots, with the analytic curvature of the test path (not the solver's
  interpolant).
- The curvature interpolant: scipy's CubicHermiteSpline.
"""

from __future__ import annotations

import functools
import importlib.util
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from mintraj import Limits, travel_time
from mintraj.errors import InfeasibleProfileError, MintrajError
from mintraj.geometry import Line, Path
from mintraj.profile import nlp
from mintraj.profile.nlp import solve_nlp_knots

from _profile_paths import ANALYTIC_CURVES, NLP_PATHS, line

# Only the tests that solve the NLP need CasADi; the input checks run before
# it is imported, and one test is about its absence.
requires_casadi = pytest.mark.skipif(importlib.util.find_spec("casadi") is None,
                                     reason="the NLP needs CasADi (pip install 'mintraj[nlp]')")

# Paper section 6.1 (racetrack) and Table 2 (warehouse, unloaded / loaded).
PAPER = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)
UNLOADED = Limits(v_max=2.25, a_r_max=4.0, a_t_max=2.0, j_r_max=16.0, j_t_max=16.0)
LOADED = Limits(v_max=1.0, a_r_max=2.0, a_t_max=1.0, j_r_max=4.0, j_t_max=4.0)
LIMITS = {"paper": PAPER, "unloaded": UNLOADED, "loaded": LOADED}


# ---------------------------------------------------------------------------
# the analytic test paths (kappa in closed form) are in _profile_paths.ANALYTIC_CURVES


class PathCurvature:
    """Exact curvature of a mintraj Path, for the dense check (not the samples)."""

    def __init__(self, path):
        self.path = path
        self.length = path.length

    def kappa(self, s):
        return self.path.evaluate(np.ravel(s))[3].reshape(np.shape(s))

    def dkappa(self, s):
        return self.path.evaluate(np.ravel(s))[4].reshape(np.shape(s))


PATHS = NLP_PATHS
SAMPLE_DS = 0.01
# Enough for these paths: N = 80 and N = 250 agree within 0.05 % on all of them.
NLP_INTERVALS = 80


@functools.lru_cache(maxsize=None)
def sampled_path(name):
    return PATHS[name]().sample(SAMPLE_DS)


@functools.lru_cache(maxsize=None)
def nlp_reference(name, limits_name):
    """The NLP on a named path (cached: several tests compare against it)."""
    return solve_nlp_knots(sampled_path(name), LIMITS[limits_name], n_intervals=NLP_INTERVALS)


# ---------------------------------------------------------------------------
# oracles


def ruckig_duration(length, lim, v0=0.0, v1=0.0):
    ruckig = pytest.importorskip("ruckig")
    inp = ruckig.InputParameter(1)
    inp.current_position = [0.0]
    inp.current_velocity = [v0]
    inp.target_position = [length]
    inp.target_velocity = [v1]
    inp.max_velocity = [lim.v_max]
    inp.max_acceleration = [lim.a_t_max]
    inp.max_jerk = [lim.j_t_max]
    traj = ruckig.Trajectory(1)
    result = ruckig.Ruckig(1).calculate(inp, traj)
    assert result in (ruckig.Result.Working, ruckig.Result.Finished)
    return traj.duration


def dense_limit_values(sol, path, lim, per_interval=16):
    """Largest normalised speed, acceleration- and jerk-ellipse values between the nodes.

    Integrates the piecewise-constant input exactly on a fine sub-grid of
    every interval and evaluates the limits with the path's analytic
    curvature, so neither the solver's interpolant nor its collocation points
    are trusted.
    """
    tn, sn, vn, an = sol.t[0::2], sol.s[0::2], sol.v[0::2], sol.a_t[0::2]
    tau = np.linspace(0.0, 1.0, per_interval + 1)[None, :] * np.diff(tn)[:, None]
    u = sol.u[:, None]
    s = sn[:-1, None] + vn[:-1, None] * tau + an[:-1, None] * tau**2 / 2 + u * tau**3 / 6
    v = vn[:-1, None] + an[:-1, None] * tau + u * tau**2 / 2
    a = an[:-1, None] + u * tau
    s = np.clip(s, 0.0, path.length)
    k, dk = path.kappa(s), path.dkappa(s)
    acc = np.sqrt((v**2 * k / lim.a_r_max) ** 2 + (a / lim.a_t_max) ** 2)
    j_t = u - v**3 * k**2
    j_r = 3 * v * a * k + v**3 * dk
    jerk = np.sqrt((j_r / lim.j_r_max) ** 2 + (j_t / lim.j_t_max) ** 2)
    return float(v.max() / lim.v_max), float(acc.max()), float(jerk.max()), float(v.min())


# ---------------------------------------------------------------------------
# straight lines against Ruckig

_rng = np.random.default_rng(20261213)
LINE_CASES = [
    (5.0, Limits(v_max=1.0, a_r_max=1.0, a_t_max=1.0, j_r_max=1.0, j_t_max=4.0)),  # reaches v_max
    (0.3, Limits(v_max=1.0, a_r_max=1.0, a_t_max=1.0, j_r_max=1.0, j_t_max=4.0)),  # too short to reach a_max
    (2.0, PAPER),
    (20.0, Limits(v_max=2.25, a_r_max=4.0, a_t_max=2.0, j_r_max=16.0, j_t_max=16.0)),
] + [
    (float(L), Limits(v_max=float(v), a_r_max=1.0, a_t_max=float(a), j_r_max=1.0, j_t_max=float(j)))
    for L, v, a, j in _rng.uniform([0.1, 0.5, 0.3, 1.0], [30.0, 3.0, 3.0, 20.0], (3, 4))
]


@requires_casadi
@pytest.mark.parametrize("length,lim", LINE_CASES)
def test_line_rest_to_rest_matches_ruckig(length, lim):
    # On a line the optimum is piecewise-constant jerk, which the NLP
    # represents exactly once its free steps align with the switches.
    sol = solve_nlp_knots(line(length).sample(), lim, n_intervals=60)
    ref = ruckig_duration(length, lim)
    rel = sol.duration / ref - 1.0
    assert rel < 1e-3, f"NLP {sol.duration} vs Ruckig {ref}"
    assert rel > -1e-4, f"NLP {sol.duration} shorter than Ruckig {ref}"
    assert sol.s[0] == 0.0 and sol.s[-1] == length
    assert abs(sol.v[0]) < 1e-9 and abs(sol.v[-1]) < 1e-7
    assert np.all(np.diff(sol.t) > 0) and np.all(np.diff(sol.s) >= 0)


@requires_casadi
@pytest.mark.parametrize("v0,v1", [(0.8, 0.0), (0.5, 1.2), (1.7, 0.3)])
def test_line_moving_start_and_end_matches_ruckig(v0, v1):
    length = 6.0  # long enough that the optimum never reverses
    sol = solve_nlp_knots(line(length).sample(), PAPER, v_start=v0, v_end=v1, n_intervals=60)
    ref = ruckig_duration(length, PAPER, v0, v1)
    assert -1e-4 < sol.duration / ref - 1.0 < 1e-3
    assert sol.v[0] == pytest.approx(v0, abs=1e-9)
    assert sol.v[-1] == pytest.approx(v1, abs=1e-7)


@requires_casadi
def test_free_end_is_faster_and_ends_at_full_speed():
    path = line(3.0).sample()
    fixed = solve_nlp_knots(path, PAPER, v_end=0.0, n_intervals=60)
    free = solve_nlp_knots(path, PAPER, v_end=None, a_end=None, n_intervals=60)
    assert free.duration < fixed.duration
    # v_end=None frees the end acceleration too, as in the fast profile: on a
    # line too short to reach v_max the optimum ends accelerating
    short = line(0.5).sample()
    free_short = solve_nlp_knots(short, PAPER, v_end=None, n_intervals=60)
    assert free_short.a_t[-1] > 0.5 * PAPER.a_t_max
    assert free_short.duration == solve_nlp_knots(short, PAPER, v_end=None, a_end=None,
                                                  n_intervals=60).duration
    # Covering 3 m from rest as fast as possible: Ruckig reaching the end at
    # the speed the free-end profile chose is an upper bound for it.
    ref = ruckig_duration(3.0, PAPER, 0.0, min(float(free.v[-1]), PAPER.v_max))
    assert free.duration <= ref * (1 + 1e-4)
    assert free.v[-1] > 0.5 * PAPER.v_max


# ---------------------------------------------------------------------------
# curved paths: limits hold between the knots, with the exact curvature

CURVED = ANALYTIC_CURVES


@requires_casadi
@pytest.mark.parametrize("name", sorted(CURVED))
def test_curved_limits_hold_between_knots(name):
    path = CURVED[name]
    sol = solve_nlp_knots(path.sample(), PAPER, n_intervals=100)
    v_max, acc, jerk, v_min = dense_limit_values(sol, path, PAPER)
    assert v_max <= 1.0 + 1e-6
    assert v_min >= -1e-6
    assert acc <= 1.005, f"acceleration ellipse {acc}"
    assert jerk <= 1.005, f"jerk ellipse {jerk}"
    # Some limit is active: a profile far below every limit is not optimal.
    assert max(v_max, acc, jerk) > 0.99


@requires_casadi
@pytest.mark.parametrize("name", ["sharp", "chain"])
def test_bezier_paths_limits_hold_between_knots(name):
    sol = nlp_reference(name, "paper")
    v_max, acc, jerk, v_min = dense_limit_values(sol, PathCurvature(PATHS[name]()), PAPER, 32)
    assert v_max <= 1.0 + 1e-6 and v_min >= -1e-6
    assert acc <= 1.005, f"acceleration ellipse {acc}"
    assert jerk <= 1.005, f"jerk ellipse {jerk}"


@requires_casadi
def test_nlp_trajectory_respects_limits_densely():
    sampled = sampled_path("demo")
    sol = nlp_reference("demo", "paper")
    traj = nlp.solution_trajectory(sampled, sol, PAPER)
    assert traj.duration == pytest.approx(sol.duration, rel=1e-12)
    assert traj.s[-1] == pytest.approx(sampled.s[-1], abs=1e-12)
    # The Trajectory's own quintic interpolation, evaluated densely on the real
    # geometry, must show the same motion within the limits (speed to 1e-4:
    # v(t) is imposed at the nodes and quarter points of each interval only).
    fine = traj.sample(2e-3)
    assert np.max(fine.v) <= PAPER.v_max * (1 + 1e-4)
    acc = np.hypot(fine.a_r / PAPER.a_r_max, fine.a_t / PAPER.a_t_max)
    jerk = np.hypot(fine.j_r / PAPER.j_r_max, fine.j_t / PAPER.j_t_max)
    assert acc.max() <= 1.005 and jerk.max() <= 1.005
    assert acc.max() > 0.99  # the motion uses the limits somewhere


@requires_casadi
def test_min_time_profile_dispatches_to_nlp():
    from mintraj.profile import min_time_profile
    from mintraj.trajectory import Trajectory

    path = Path([Line((0.0, 0.0), (2.0, 0.0))])
    traj = min_time_profile(path, PAPER, method="nlp")
    assert isinstance(traj, Trajectory)
    assert traj.duration == pytest.approx(ruckig_duration(2.0, PAPER), rel=1e-3)


@requires_casadi
@pytest.mark.slow
def test_curved_refinement_converges():
    path = CURVED["s-curve"].sample()
    coarse = solve_nlp_knots(path, PAPER, n_intervals=50)
    fine = solve_nlp_knots(path, PAPER, n_intervals=120)
    assert fine.duration <= coarse.duration * (1 + 1e-6)
    assert fine.duration == pytest.approx(coarse.duration, rel=5e-3)


# ---------------------------------------------------------------------------
# pieces


def test_hermite_bspline_matches_scipy():
    from scipy.interpolate import CubicHermiteSpline

    ca = pytest.importorskip("casadi")
    rng = np.random.default_rng(3)
    x = np.concatenate([[0.0], np.sort(rng.uniform(0, 5, 12)), [5.0]])
    y, dy = np.sin(2 * x), 2 * np.cos(2 * x)
    knots, coef = nlp.hermite_bspline(x, y, dy)
    f = ca.Function.bspline("f", [knots.tolist()], coef.tolist(), [3], 1, {})
    q = ca.MX.sym("q")
    df = ca.Function("df", [q], [ca.jacobian(f(q), q)])
    ref = CubicHermiteSpline(x, y, dy)
    xq = np.linspace(0.0, 5.0, 301)
    got = np.array([float(f(xi)) for xi in xq])
    dgot = np.array([float(df(xi)) for xi in xq])
    np.testing.assert_allclose(got, ref(xq), atol=1e-12)
    np.testing.assert_allclose(dgot, ref.derivative()(xq), atol=1e-10)


# ---------------------------------------------------------------------------
# bad input


def test_start_speed_above_v_max_is_rejected():
    with pytest.raises(InfeasibleProfileError, match="v_start"):
        solve_nlp_knots(line(1.0).sample(), PAPER, v_start=2.0)


@requires_casadi
def test_stop_too_short_reports_ipopt_status():
    with pytest.raises(InfeasibleProfileError, match="status"):
        solve_nlp_knots(line(0.05).sample(), PAPER, v_start=1.75, n_intervals=40)


def test_malformed_samples_are_rejected():
    bad = SimpleNamespace(s=np.array([0.0, 1.0, 0.5]), curvature=np.zeros(3), dcurvature=np.zeros(3))
    with pytest.raises(MintrajError, match="decreases"):
        solve_nlp_knots(bad, PAPER)
    with pytest.raises(MintrajError, match="SampledPath"):
        solve_nlp_knots(object(), PAPER)
    with pytest.raises(MintrajError, match="n_intervals"):
        solve_nlp_knots(line(1.0).sample(), PAPER, n_intervals=2)


def test_missing_casadi_gives_install_hint(monkeypatch):
    monkeypatch.setitem(sys.modules, "casadi", None)
    with pytest.raises(ImportError, match=r"mintraj\[nlp\]") as info:
        solve_nlp_knots(line(1.0).sample(), PAPER)
    assert isinstance(info.value, MintrajError)


# ---------------------------------------------------------------------------
# the fast solver against the NLP, on the same samples (issue 3)

FAST_CASES = [
    ("demo", "paper"),
    ("demo", "unloaded"),
    ("demo", "loaded"),
    ("chain", "paper"),
    ("sharp", "paper"),
    ("hairpin", "paper"),
]
FAST_CASES_SLOW = [
    (name, lim)
    for name in PATHS
    for lim in LIMITS
    if (name, lim) not in FAST_CASES
]


def _fast_vs_nlp(name, limits_name, **bc):
    from mintraj.profile import min_time_profile

    sampled = sampled_path(name)
    fast = min_time_profile(sampled, LIMITS[limits_name], **bc)
    if bc:
        ref = solve_nlp_knots(sampled, LIMITS[limits_name], n_intervals=NLP_INTERVALS,
                              **bc).duration
    else:
        # IPOPT finds a local optimum of this non-convex NLP, and which one
        # depends on its start (the fast profile): the best of the live solve
        # and the stored one (tests/data/nlp_references.json, the same NLP on
        # the same samples) is the reference.
        ref = min(nlp_reference(name, limits_name).duration,
                  _stored_nlp_s(name, limits_name))
    _assert_within_one_percent(fast.duration, ref)


def _stored_nlp_s(name, limits_name):
    import json
    from pathlib import Path as FsPath

    refs = json.loads((FsPath(__file__).parent / "data" / "nlp_references.json").read_text())
    got = [c["nlp_s"] for c in refs["cases"] if c["path"] == name and c["limits"] == limits_name]
    return got[0] if got else float("inf")


def _assert_within_one_percent(fast, ref):
    """Slower than the optimum by at most 1 %; faster than it only by the
    NLP's own discretisation slack (more would mean the fast profile breaks
    a limit somewhere)."""
    rel = fast / ref - 1.0
    assert rel <= 0.01, f"fast {fast:.5f} s vs NLP {ref:.5f} s ({100 * rel:+.3f} %)"
    assert rel >= -0.005, f"fast {fast:.5f} s shorter than NLP {ref:.5f} s ({100 * rel:+.3f} %)"


def _cases(ci, slow):
    """CI's cases, then the others marked slow (one test covers both)."""
    return ci + [pytest.param(*case, marks=pytest.mark.slow) for case in slow]


@requires_casadi
@pytest.mark.parametrize("name,limits_name", _cases(FAST_CASES, FAST_CASES_SLOW))
def test_fast_profile_within_one_percent_of_nlp(name, limits_name):
    _fast_vs_nlp(name, limits_name)


# The analytic arcs and S-curve (no Path behind them, one dkappa/ds per
# sample as a user's own sampler gives it): the fast profile's duration
# (a Trajectory needs geometry), on the NLP's samples.
ANALYTIC_CASES = [("clothoid-arc", "unloaded"), ("sharp-clothoid", "paper"), ("s-curve", "loaded")]
ANALYTIC_CASES_SLOW = [
    (name, lim) for name in sorted(CURVED) for lim in LIMITS if (name, lim) not in ANALYTIC_CASES
]


def _fast_vs_nlp_analytic(name, limits_name):
    lim = LIMITS[limits_name]
    sampled = CURVED[name].sample()
    fast = travel_time(sampled, lim, polish=None)  # the default profile's duration
    ref = solve_nlp_knots(sampled, lim, n_intervals=NLP_INTERVALS).duration
    _assert_within_one_percent(fast, ref)


@requires_casadi
@pytest.mark.parametrize("name,limits_name", _cases(ANALYTIC_CASES, ANALYTIC_CASES_SLOW))
def test_fast_profile_on_arcs_within_one_percent_of_nlp(name, limits_name):
    _fast_vs_nlp_analytic(name, limits_name)


@requires_casadi
@pytest.mark.parametrize("bc", [{"v_start": 1.0}, {"v_end": None, "a_end": None}])
def test_fast_profile_boundary_conditions_against_nlp(bc):
    _fast_vs_nlp("demo", "paper", **bc)
