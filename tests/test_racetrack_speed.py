"""The racetrack study's shortcuts give the answers of the plain computations.

The grid-indexed corridor clearance against the brute force (exactly, and
against an independent matplotlib/numpy check), the remembered slacks and
segments against fresh ones, the remembered uniform samples of a curve
against a fresh evaluation, and continuation without timing the
intermediate chains against the continued table.
"""

from __future__ import annotations


import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mintraj.geometry import Path, QuinticBezier
from mintraj.limits import Limits
from mintraj.optimize.gates import Joint
from mintraj.optimize.receding import SegmentMemo, build_chain
from mintraj.scenarios.racetrack.edgegrid import EdgeGrid
from mintraj.scenarios.racetrack.heuristics import Heuristic
from mintraj.scenarios.racetrack.sampling import motion_steps
from mintraj.scenarios.racetrack.segmentation import segment_track
from mintraj.scenarios.racetrack.study import (
    PAPER_LIMITS,
    corridor_slacks,
    default_bounds,
)
from mintraj.geometry.polyline import points_in_polygon, polyline_distance
from mintraj.scenarios.racetrack.track import (
    circuit_track,
    default_track,
    packaged_track,
)

from test_racetrack_track import _independent_clearance

CAR = Limits(v_max=80.0, a_r_max=15.0, a_t_max=8.0, j_r_max=60.0, j_t_max=40.0)


def _brute_clearance(points, right, left, polygon):
    d = np.minimum(polyline_distance(points, right, False),
                   polyline_distance(points, left, False))
    return np.where(points_in_polygon(points, polygon), d, -d)


def _slacks(track, limits=PAPER_LIMITS, margin=0.0):
    seg = segment_track(track)
    bounds = default_bounds(seg, margin)
    return seg, bounds, corridor_slacks(seg, margin, bounds, motion_steps(limits,
                                                                            bounds.kappa_max))


def _query_points(rng, right, left, poly, n=4000):
    """Points in and around the stretch, and points on and next to its edges
    and vertices (where ties between pieces and cells happen)."""
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    span = hi - lo
    box = rng.uniform(lo - 0.2 * span, hi + 0.2 * span, size=(n, 2))
    verts = np.vstack([right, left])
    on = verts[rng.integers(0, len(verts), n // 4)]
    near = on + rng.normal(0.0, 1e-3, on.shape)
    mids = 0.5 * (right[:-1] + right[1:])[rng.integers(0, len(right) - 1, n // 4)]
    return np.ascontiguousarray(np.vstack([box, on, near, mids]))


@pytest.mark.parametrize("name", ["default", "aut", "gbr", "circuit"])
def test_grid_clearance_is_the_brute_force_exactly(name):
    if name == "circuit":
        track, limits, margin = circuit_track(seed=1), CAR, 1.0
    elif name == "default":
        track, limits, margin = default_track(), PAPER_LIMITS, 0.0
    else:
        track, limits, margin = packaged_track(name), PAPER_LIMITS, 0.0
    seg, _, slacks = _slacks(track, limits, margin)
    rng = np.random.default_rng(7)
    n = len(seg.gates) - 1
    for i0 in sorted({0, 1, n // 2, n - 1}):
        for h in (1, 3):
            right, left, poly, grid = slacks.window(i0, h)
            pts = _query_points(rng, right, left, poly)
            expected = _brute_clearance(pts, right, left, poly)
            assert np.array_equal(grid.clearance(pts), expected), (name, i0, h)


def test_grid_clearance_agrees_with_an_independent_check():
    _, _, slacks = _slacks(packaged_track("aut"))
    right, left, poly, grid = slacks.window(4, 3)
    pts = _query_points(np.random.default_rng(3), right, left, poly, n=2000)
    ref = _independent_clearance(pts, right, left)
    far = np.abs(ref) > 1e-6  # matplotlib's boundary convention differs on the edge
    np.testing.assert_allclose(grid.clearance(pts)[far], ref[far], atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(3, 60))
def test_grid_clearance_on_random_polylines(seed, n):
    """Random zig-zag edges (long and short pieces, coincident vertices at
    the ends) and points anywhere, including far outside the grid."""
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.exponential(1.0, n))
    right = np.column_stack([x, rng.normal(0.0, 0.3, n) - 1.0])
    left = np.column_stack([x, rng.normal(0.0, 0.3, n) + 1.0])
    poly = np.ascontiguousarray(np.vstack([right, left[::-1]]))
    pts = np.vstack([rng.uniform(-5, x[-1] + 5, size=(300, 2)) * [1.0, 0.5],
                     rng.uniform(-1e3, 1e3, size=(20, 2)), right, left])
    pts = np.ascontiguousarray(pts)
    grid = EdgeGrid(right, left, poly)
    assert np.array_equal(grid.clearance(pts), _brute_clearance(pts, right, left, poly))


def _window_segments(seg, bounds, i0, h, joint=Joint(0.0, 0.0, 0.0)):
    heur = Heuristic(seg, bounds.p, phi_max=bounds.phi_max, kappa_max=bounds.kappa_max)
    joints, d1, d5 = [joint], [], []
    for i in range(i0, i0 + h):
        nxt, g1, g5 = heur(i, joints[-1])
        joints.append(nxt)
        d1.append(g1)
        d5.append(g5)
    return heur, joints, d1, d5


def test_remembered_slacks_are_those_of_a_fresh_corridor():
    track = packaged_track("aut")
    seg, bounds, warm = _slacks(track)
    _, _, fresh_maker = _slacks(track)
    _, joints, d1, d5 = _window_segments(seg, bounds, 2, 3)
    segs = build_chain(seg.gates[2:6], joints, d1, d5)
    first = warm(2, segs, extra=0.0)
    again = warm(2, segs, extra=0.01)  # remembered, with another margin
    fresh = fresh_maker(2, segs, extra=0.01)
    assert np.array_equal(again, fresh)
    chunks = warm.chunks
    for w in range(3):
        a = slice(w * warm.per_segment, w * warm.per_segment + chunks)
        np.testing.assert_allclose(first[a] - 0.01, again[a], rtol=0, atol=1e-15)
    # another window over the same segment is timed against its own stretch
    alone = warm(3, segs[1:2])
    assert np.array_equal(alone, fresh_maker(3, segs[1:2]))


def test_segment_memo_builds_the_segments_of_build_chain():
    track = packaged_track("aut")
    seg, bounds, _ = _slacks(track)
    heur, joints, d1, d5 = _window_segments(seg, bounds, 0, 3)
    memo = SegmentMemo(seg.gates, heur, 0.03)
    got = memo.chain(0, joints, d1, d5)
    want = build_chain(seg.gates[0:4], joints, d1, d5)
    for a, b in zip(got, want):
        assert np.array_equal(a.control_points, b.control_points)
    # a change of any one parameter is a different curve
    moved = [Joint(joints[1].p + 1e-3, joints[1].phi, joints[1].kappa), joints[1],
             Joint(joints[1].p, joints[1].phi, joints[1].kappa + 1e-3)]
    for j in moved[::2]:
        b = memo.segment(0, joints[0], j, d1[0], d5[0])
        assert not np.array_equal(b.control_points, got[0].control_points)
    b = memo.segment(0, joints[0], joints[1], d1[0], d5[0] * 1.001)
    assert not np.array_equal(b.control_points, got[0].control_points)
    assert memo.segment(0, joints[0], joints[1], d1[0], d5[0]) is got[0]
    look = memo.lookahead(3, joints[3])
    nxt, g1, g5 = heur(3, joints[3])
    ref = build_chain(seg.gates[3:5], [joints[3], nxt], [g1], [g5])[0]
    assert np.array_equal(look.control_points, ref.control_points)


def _peak_turn(curve, n):
    """Largest |curvature| of `curve` (on a 2e5-point parameter grid)
    times its step at n equal arc-length steps, from the Bernstein
    derivatives (independent of the curve's own evaluation)."""
    from math import comb

    cp = np.asarray(curve.control_points)
    fine = np.linspace(0.0, 1.0, 200001)
    d1 = sum(comb(4, i) * fine[:, None] ** i * (1 - fine[:, None]) ** (4 - i) * 5 * (cp[i + 1] - cp[i])
             for i in range(5))
    d2 = sum(comb(3, i) * fine[:, None] ** i * (1 - fine[:, None]) ** (3 - i) * 20
             * (cp[i + 2] - 2 * cp[i + 1] + cp[i]) for i in range(4))
    speed = np.hypot(*d1.T)
    s = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(fine))])
    kappa = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / speed ** 3
    return float(kappa.max() * s[-1] / n)


@pytest.mark.parametrize("width", [0.5, 0.2, 0.1, 0.05, 0.02])
def test_segment_memo_refuses_curves_the_search_step_cannot_follow(width):
    """A window's curve whose radius of curvature anywhere (between the
    search's samples included) is shorter than their step is refused
    (GeometryError, as the construction refuses a cusp, with the shortfall
    h (k h - 1) for step h and peak curvature k); the kept segment of a
    window is still handed out unchecked; smooth curves pass."""
    from mintraj.errors import GeometryError

    # a hairpin `width` m wide: its turn tightens as the width shrinks
    cp = np.array([(0.0, 0.0), (0.5, 0.0), (0.6, 0.0), (0.6, width), (0.5, width),
                   (0.0, width)])
    curve = QuinticBezier(cp)
    ds = 0.03
    n = max(8, int(np.ceil(curve.length / ds - 1e-9)))
    turn = _peak_turn(curve, n)
    assert abs(turn - 1.0) > 0.1  # clear of the threshold, so the oracle decides
    memo = SegmentMemo([], lambda i, joint: None, ds)
    assert memo.checked(("curve",), lambda: curve, check=False) is curve
    if turn > 1.0:
        with pytest.raises(GeometryError, match="search step") as refused:
            memo.checked(("curve",), lambda: curve)
        h = curve.length / n
        assert refused.value.shortfall == pytest.approx(h * (turn - 1.0), rel=1e-3)
    else:
        assert memo.checked(("curve",), lambda: curve) is curve


def test_remembered_uniform_samples_are_a_fresh_evaluation():
    rng = np.random.default_rng(5)
    curve = QuinticBezier(np.cumsum(rng.uniform(0.2, 1.0, (6, 2)), axis=0))
    for n in (8, 40, 8, 333, 40):
        local, values = curve.uniform_samples(n)
        ref_local = np.linspace(0.0, curve.length, n + 1)
        assert np.array_equal(local, ref_local)
        for got, ref in zip(values, curve.evaluate(ref_local)):
            assert np.array_equal(got, ref)
        assert not local.flags.writeable
    a = Path([curve]).sample(0.01)
    b = Path([QuinticBezier(curve.control_points)]).sample(0.01)
    for name in ("s", "x", "y", "heading", "curvature", "dcurvature"):
        assert np.array_equal(getattr(a, name), getattr(b, name))


def test_a_refused_entry_state_is_replaced_and_the_prefix_moves_on(monkeypatch):
    """When the verified profile refuses a window's entry state (simulated:
    every verified profile that does not start from rest fails), the state
    at the next cut comes from the kept path timed from rest, so each window
    still holds at most `prefix_segments` kept segments before it."""
    import mintraj.profile as profile
    import mintraj.optimize.receding as receding
    from mintraj.errors import InfeasibleProfileError
    from mintraj.scenarios.racetrack.study import run_racetrack

    real = profile.min_time_profile

    def refusing(path, limits, **kw):
        if kw.get("v_start", 0.0) != 0.0:
            raise InfeasibleProfileError("refused (test)")
        return real(path, limits, **kw)

    monkeypatch.setattr(profile, "min_time_profile", refusing)
    windows = []
    real_minimize = receding.minimize_travel_time

    def recording(problem, x0, bounds, **kw):
        windows.append(len(problem.build(np.clip(x0, *np.array(bounds).T)).segments))
        return real_minimize(problem, x0, bounds, **kw)

    monkeypatch.setattr(receding, "minimize_travel_time", recording)
    tr = default_track()
    run_racetrack(tr, n_seg=1, n_free=2, max_iter=2, v_end=None)
    assert len(windows) >= len(segment_track(tr).gates) - 1 == 6
    # prefix (<= 2 kept segments) + the window's segment + the look-ahead
    assert max(windows) <= 2 + 1 + 1, windows
