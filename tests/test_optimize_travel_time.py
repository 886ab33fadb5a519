"""Travel-time optimisation over construction parameters (mintraj.optimize)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brute

import mintraj
from mintraj.profile import min_time_profile
from mintraj.errors import GeometryError
from mintraj.geometry import Path, QuinticBezier
from mintraj.optimize.gates import Gate, Joint
from mintraj.optimize.receding import build_chain, optimize_chain
from mintraj.optimize.travel_time import TravelTimeProblem, minimize_travel_time
from mintraj.scenarios.racetrack.corridor import CorridorSlacks
from mintraj.scenarios.racetrack.heuristics import Heuristic
from mintraj.scenarios.racetrack.segmentation import Segmentation, segment_track
from mintraj.scenarios.racetrack.study import PAPER_LIMITS, default_bounds
from mintraj.scenarios.racetrack.track import default_track

LIM = PAPER_LIMITS
DS = 0.03


def _one_curve_problem():
    """A single construction Bezier with fixed ends, free (d1, d5) scaled by the chord."""
    p0, p5 = np.array([0.0, 0.0]), np.array([2.0, 1.5])
    chord = float(np.hypot(*(p5 - p0)))

    def build(x):
        return Path([QuinticBezier.from_construction(p0, 0.0, x[0] * chord, 0.0,
                                                      p5, math.pi / 2, x[1] * chord, 0.0)],
                    check=False)

    return build


def _time(build, x):
    try:
        return min_time_profile(build(np.asarray(x)), LIM, v_end=None, a_end=None,
                                ds=DS).duration
    except mintraj.MintrajError:  # a point the profile cannot time counts as infinitely slow
        return math.inf


def test_result_is_a_minimum_no_worse_than_a_grid_search():
    build = _one_curve_problem()
    prob = TravelTimeProblem(build=build, limits=LIM, ds=DS)
    res = minimize_travel_time(prob, [0.2, 0.2], [(0.05, 0.9), (0.05, 0.9)], max_iter=15)
    assert res.feasible
    assert res.time <= res.time_start
    # Oracle: scipy's brute-force grid (then its own Nelder-Mead polish is off).
    grid_x = brute(lambda x: _time(build, x), ((0.05, 0.9), (0.05, 0.9)), Ns=7, finish=None)
    t_grid = _time(build, grid_x)
    assert res.time <= t_grid + 5e-3  # at least as good as a 7 x 7 grid
    # Local optimality: no small step in the box improves it noticeably.
    for dx in ([0.02, 0], [-0.02, 0], [0, 0.02], [0, -0.02]):
        x = np.clip(res.x + dx, 0.05, 0.9)
        assert _time(build, x) >= res.time - 2e-3


def test_failed_evaluations_are_penalised_not_raised():
    inner = _one_curve_problem()

    def build(x):
        if x[0] > 0.4:
            raise GeometryError("forbidden region for the test")
        return inner(x)

    res = minimize_travel_time(TravelTimeProblem(build=build, limits=LIM, ds=DS),
                               [0.3, 0.3], [(0.05, 0.9), (0.05, 0.9)])
    assert res.feasible and res.x[0] <= 0.4
    assert math.isfinite(res.time)


def test_inequality_constraint_is_respected():
    build = _one_curve_problem()
    prob = TravelTimeProblem(build=build, limits=LIM, ds=DS, n_slacks=1,
                             slacks=lambda path, x: np.array([0.25 - x[1]]))
    res = minimize_travel_time(prob, [0.1, 0.1], [(0.05, 0.9), (0.05, 0.9)])
    assert res.feasible and res.x[1] <= 0.25 + 1e-9
    assert res.worst_slack >= 0.0


@pytest.mark.parametrize("seed", range(3))
def test_chain_is_c2_at_every_joint(seed):
    rng = np.random.default_rng(seed)
    # Gates on a winding line whose heading changes by 0.5-1 rad between gates (the
    # construction needs different start and end headings on every segment).
    heading = np.concatenate([[0.0], np.cumsum(rng.choice([-1, 1], 4) * rng.uniform(0.5, 1.0, 4))])
    pts = np.cumsum(2.5 * np.column_stack([np.cos(heading), np.sin(heading)]), axis=0)
    gates = [Gate(point=pts[i], heading=heading[i], w_right=0.5, w_left=0.5) for i in range(5)]
    joints = [Joint(rng.uniform(-1, 1), rng.uniform(-0.2, 0.2), rng.uniform(-0.5, 0.5))
              for _ in gates]
    segs = build_chain(gates, joints, rng.uniform(0.4, 1.0, 4), rng.uniform(0.4, 1.0, 4))
    Path(segs, check=True)  # the library's own G2 check
    for i, (a, b) in enumerate(zip(segs, segs[1:])):
        np.testing.assert_allclose(a.curve(1.0), b.curve(0.0), atol=1e-12)
        ta, tb = a.curve(1.0, 1), b.curve(0.0, 1)
        assert abs(math.atan2(ta[1], ta[0]) - math.atan2(tb[1], tb[0])) < 1e-12
        assert a.curvature(1.0) == pytest.approx(b.curvature(0.0), abs=1e-9)
        assert b.curvature(0.0) == pytest.approx(joints[i + 1].kappa, abs=1e-9)
        # Second-order one-sided finite differences at the joint, from the points alone.
        h = 1e-4
        for p, sign in ((a.curve(1.0 - h * np.arange(4.0)), -1.0), (b.curve(h * np.arange(4.0)), 1.0)):
            d1 = sign * (-3 * p[0] + 4 * p[1] - p[2]) / (2 * h)
            d2 = (2 * p[0] - 5 * p[1] + 4 * p[2] - p[3]) / h**2
            k = (d1[0] * d2[1] - d1[1] * d2[0]) / np.hypot(*d1) ** 3
            assert k == pytest.approx(joints[i + 1].kappa, abs=1e-5)


def _sub_segmentation(n_segments: int) -> Segmentation:
    tr = default_track()
    seg = segment_track(tr)
    return Segmentation(track=tr, centerline=seg.centerline,
                        gates=seg.gates[: n_segments + 1], closed=False)


def _final_time(segments):
    return min_time_profile(Path(segments, check=True), LIM, v_end=None, a_end=None,
                                    ds=DS).duration


def test_n_free_5_is_never_slower_than_n_free_2_from_the_same_start():
    seg = _sub_segmentation(2)
    b = default_bounds(seg, 0.0)
    heur = Heuristic(seg, b.p)
    sl = CorridorSlacks(seg, 0.0)
    kw = dict(guess=heur, slacks=sl, n_slacks_per_segment=sl.per_segment, bounds=b, ds=DS,
              max_iter=6)
    r2 = optimize_chain(seg.gates, Joint(0, 0, 0), LIM, n_seg=2, n_free=2, **kw)
    r5 = optimize_chain(seg.gates, Joint(0, 0, 0), LIM, n_seg=2, n_free=5,
                        initial=(r2.joints, r2.d1, r2.d5), **kw)
    assert r2.feasible and r5.feasible
    t2, t5 = _final_time(r2.segments), _final_time(r5.segments)
    assert t5 <= t2 + 1e-9
    for r in (r2, r5):
        pts = np.vstack([s.curve(np.linspace(0, 1, 400)) for s in r.segments])
        assert seg.track.contains(pts)


def test_invalid_settings_are_rejected():
    seg = _sub_segmentation(1)
    b = default_bounds(seg, 0.0)
    with pytest.raises(mintraj.MintrajError, match="n_free must be 2 or 5, got 3"):
        optimize_chain(seg.gates, Joint(0, 0, 0), LIM, n_seg=1, n_free=3,
                       guess=Heuristic(seg, b.p), bounds=b)
    with pytest.raises(mintraj.MintrajError, match="n_seg"):
        optimize_chain(seg.gates, Joint(0, 0, 0), LIM, n_seg=0, n_free=2,
                       guess=Heuristic(seg, b.p), bounds=b)


@pytest.mark.parametrize("graded", [True, False])
def test_a_search_started_where_the_build_refuses_leaves_by_the_shortfall(graded):
    """A build that refuses its parameters with OutsideBuildableRegion tells
    the search how far outside they are: started there, it reaches the
    optimum (a line whose length 1 + (x - 0.7)^2 is shortest at x = 0.7,
    buildable for x >= 0.5); a plain GeometryError gives it no direction."""
    from mintraj.geometry import Line
    from mintraj.optimize.travel_time import OutsideBuildableRegion

    def build(x):
        if x[0] < 0.5:
            if graded:
                raise OutsideBuildableRegion("too small", shortfall=0.5 - float(x[0]))
            raise GeometryError("too small")
        return Path([Line((0.0, 0.0), (1.0 + (float(x[0]) - 0.7) ** 2, 0.0))])

    prob = TravelTimeProblem(build=build, limits=LIM, slacks=lambda path, x: np.ones(1),
                             n_slacks=1, ds=DS)
    res = minimize_travel_time(prob, [0.2], [(0.0, 1.0)], max_iter=30)
    if graded:
        assert res.feasible
        assert res.x[0] == pytest.approx(0.7, abs=0.02)
        line = min_time_profile(Path([Line((0.0, 0.0), (1.0, 0.0))]), LIM, v_end=None,
                                a_end=None).duration
        assert res.time == pytest.approx(line, rel=1e-3)
    else:
        assert not res.feasible


def test_forward_differences_take_scipys_steps_at_the_bounds():
    from scipy.optimize._numdiff import approx_derivative

    from mintraj.optimize.travel_time import _ForwardDifferences

    lo = np.array([0.0, 0.0, -1.0, 0.0])
    hi = np.array([1.0, 1.0, 1.0, 1e-4])  # the last box is narrower than the step
    eps = 2e-3
    diff = _ForwardDifferences(None, lambda z: z, lo, hi, eps, pool=None)

    def f(z):
        return np.array([np.sin(3.0 * z).sum() + z[0] * z[1], np.exp(z).prod()])

    for z in (np.array([0.5, 0.9995, -1.0, 5e-5]), np.array([1.0, 0.0, 0.999, 1e-4])):
        # oracle: the differences scipy's SLSQP takes when it differences itself
        expected = approx_derivative(f, z, method="2-point", abs_step=eps, bounds=(lo, hi))
        assert np.array_equal(diff.jacobian(f, z), expected)
        assert np.array_equal(diff.jacobian(lambda q: f(q)[0], z), expected[0])


@pytest.mark.parametrize("fixed", [False, True])
def test_timing_a_gradient_in_parallel_threads_changes_nothing(fixed):
    build = _one_curve_problem()
    prob = TravelTimeProblem(build=build, limits=LIM, ds=DS, n_slacks=1,
                             slacks=lambda path, x: np.array([0.6 - x[1]]))
    bounds = [(0.05, 0.9), (0.3, 0.3) if fixed else (0.05, 0.9)]
    one = minimize_travel_time(prob, [0.2, 0.3], bounds, max_iter=10, workers=1)
    two = minimize_travel_time(prob, [0.2, 0.3], bounds, max_iter=10, workers=2)
    assert one.n_eval == two.n_eval > 3
    assert np.array_equal(one.x, two.x) and one.time == two.time
    assert one.message == two.message and one.failures == two.failures
    if fixed:
        assert one.x[1] == 0.3


def test_a_build_that_raises_stops_the_search_the_same_way_in_parallel():
    inner = _one_curve_problem()

    def build(x):
        if x[1] > 0.301:  # the first gradient's second point; not a refusal mintraj knows
            raise ValueError("the build of the test fails here")
        return inner(x)

    prob = TravelTimeProblem(build=build, limits=LIM, ds=DS)
    runs = [minimize_travel_time(prob, [0.2, 0.3], [(0.05, 0.9), (0.05, 0.9)], max_iter=10,
                                 workers=w) for w in (1, 2)]
    assert runs[0].message.startswith("optimiser stopped")
    assert runs[0].n_eval == runs[1].n_eval and runs[0].message == runs[1].message
    assert np.array_equal(runs[0].x, runs[1].x) and runs[0].time == runs[1].time
