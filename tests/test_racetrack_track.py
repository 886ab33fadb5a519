"""Track model: TUM CSV reading/writing, validation, containment, segmentation, heuristic."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pytest

from mintraj.errors import ArgumentError, MintrajError, TrackError
from mintraj.optimize.gates import Gate, Joint
from mintraj.scenarios.racetrack.heuristics import Heuristic
from mintraj.scenarios.racetrack.segmentation import segment_track
from mintraj.scenarios.racetrack.study import default_bounds
from mintraj.scenarios.racetrack.track import (
    Track,
    default_track,
    packaged_track,
    winding_track,
)

SHARED = Path(__file__).resolve().parents[2] / "shared" / "data" / "tracks"


def _independent_clearance(points, right, left):
    """Signed distance to the corridor edges, written without the library:
    matplotlib's polygon test and a vectorised point-to-segment distance."""
    from matplotlib.path import Path as MplPath

    def dist(p, poly):
        a, b = poly[:-1], poly[1:]
        ab = b - a
        ap = p[:, None, :] - a[None]
        t = np.clip((ap * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
        q = a[None] + t[..., None] * ab[None]
        return np.sqrt(((p[:, None, :] - q) ** 2).sum(-1)).min(axis=1)

    poly = np.vstack([right, left[::-1], right[:1]])
    inside = MplPath(poly).contains_points(points)
    d = np.minimum(dist(points, right), dist(points, left))
    return np.where(inside, d, -d)


def _square_loop(n=40, r=5.0, w=0.5):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    c = np.column_stack([r * np.cos(a), r * np.sin(a)])
    return c, np.full(n, w), np.full(n, w)


# ------------------------------------------------------------------ reading


def test_round_trip_is_exact(tmp_path):
    tr = winding_track()
    f = tmp_path / "t.csv"
    tr.to_csv(f)
    assert f.read_text().splitlines()[0] == "# x_m,y_m,w_tr_right_m,w_tr_left_m"
    back = Track.from_csv(f, closed=False)
    np.testing.assert_array_equal(back.centerline, tr.centerline)
    np.testing.assert_array_equal(back.w_right, tr.w_right)
    np.testing.assert_array_equal(back.w_left, tr.w_left)
    assert back.closed is False


def test_embedded_default_track_is_the_generator_output():
    d = default_track()
    g = winding_track()
    np.testing.assert_allclose(d.centerline, g.centerline, atol=1e-12)
    assert not d.closed
    assert 13.0 < d.length < 16.0


@pytest.mark.parametrize("name", ["aut", "gbr"])
def test_real_tracks_read_with_and_without_header(name, tmp_path):
    tr = packaged_track(name)
    assert tr.closed, "the real tracks are loops (first point not repeated)"
    src = SHARED / f"{name}_centerline.csv"
    if src.exists():
        raw = Track.from_csv(src)
        np.testing.assert_array_equal(raw.centerline, tr.centerline)
    f = tmp_path / "h.csv"
    f.write_text("# x_m,y_m,w_tr_right_m,w_tr_left_m\n" + tr.to_csv_string().split("\n", 1)[1])
    back = Track.from_csv(f)
    assert back.closed and back.n_points == tr.n_points
    lengths = {"aut": 95.3, "gbr": 202.2}  # SOURCE.md
    assert tr.length == pytest.approx(lengths[name], abs=0.1)


def test_repeated_first_point_closes_the_track():
    c, wr, wl = _square_loop()
    rows = np.column_stack([c, wr, wl])
    rows = np.vstack([rows, rows[:1]])
    text = "\n".join(",".join(repr(float(v)) for v in r) for r in rows)
    tr = Track.from_csv(io.StringIO(text))
    assert tr.closed and tr.n_points == len(c)


def test_open_track_is_detected_open():
    c = np.column_stack([np.linspace(0, 10, 50), np.zeros(50)])
    text = "\n".join(f"{x},{y},0.5,0.5" for x, y in c)
    assert not Track.from_csv(io.StringIO(text)).closed


# --------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "text, match",
    [
        ("0,0,1,1\n1,0,1,1\n2,0,1,1\n", "3 point"),
        ("0,0,1,1\n1,0,1,1\n2,0,nan,1\n3,0,1,1\n4,0,1,1\n", "non-finite"),
        ("0,0,1,1\n1,0,1,1\n2,0,-0.25,1\n3,0,1,1\n4,0,1,1\n", "negative w_right -0.25 at point 2"),
        ("0,0,1,1\n1,0,1\n2,0,1,1\n3,0,1,1\n", "line 2: expected 4 columns"),
        ("0,0,1,1\n1,zero,1,1\n2,0,1,1\n3,0,1,1\n", "line 2: not a number"),
        ("0,0,1,1\n1,0,1,1\n1,0,1,1\n3,0,1,1\n4,0,1,1\n", "points 1 and 2 coincide"),
    ],
)
def test_bad_files_are_rejected_clearly(text, match):
    with pytest.raises(TrackError, match=match):
        Track.from_csv(io.StringIO(text), closed=False)
    assert issubclass(TrackError, MintrajError) and issubclass(TrackError, ValueError)


def test_bad_file_on_disk_is_named_by_its_path(tmp_path):
    f = tmp_path / "my-track.csv"
    f.write_text("# x_m,y_m\n0,0\n")
    with pytest.raises(TrackError, match="line 2: expected 4 columns") as info:
        Track.from_csv(f)
    assert repr(str(f)) in str(info.value)


def test_missing_file_is_a_track_error(tmp_path):
    with pytest.raises(TrackError, match="cannot read track file"):
        Track.from_csv(tmp_path / "nope.csv")


def test_figure_eight_is_rejected():
    a = np.linspace(0, 2 * np.pi, 80, endpoint=False)
    c = np.column_stack([6 * np.sin(a), 3 * np.sin(2 * a)])
    w = np.full(len(a), 0.3)
    with pytest.raises(TrackError, match="crosses itself"):
        Track(c, w, w, closed=True)


def test_edges_that_swap_sides_are_rejected():
    # Centerline doubles back on itself within less than the width: edges overlap.
    x = np.arange(0.0, 11.0)
    c = np.vstack([np.column_stack([x, 0 * x]), np.column_stack([x[::-1], 0 * x + 0.3])])
    w = np.full(len(c), 0.5)
    with pytest.raises(TrackError, match="overlaps itself|cross"):
        Track(c, w, w, closed=False)


def test_local_fold_of_inner_edge_is_tolerated():
    # Width larger than the turn radius at one tight corner (as in aut_centerline.csv).
    tr = packaged_track("aut")
    assert len(tr.right_boundary) < tr.n_points  # a loop was cut
    assert tr.contains(tr.centerline)


# ------------------------------------------------------------- containment


@pytest.mark.parametrize("seed", [0, 1])
def test_clearance_matches_an_independent_check(seed):
    tr = default_track()
    rng = np.random.default_rng(seed)
    lo, hi = tr.centerline.min(0) - 0.6, tr.centerline.max(0) + 0.6
    pts = rng.uniform(lo, hi, size=(3000, 2))
    ours = tr.clearance(pts)
    ref = _independent_clearance(pts, tr.right_boundary, tr.left_boundary)
    far = np.abs(ref) > 1e-6
    np.testing.assert_allclose(ours[far], ref[far], atol=1e-9)


def test_contains_with_margin():
    tr = default_track()
    assert tr.contains(tr.centerline, margin=0.449)
    assert not tr.contains(tr.centerline, margin=0.451)
    assert not tr.contains(tr.right_edge[50:60] + 0.01 * tr.right_normals[50:60])


# ----------------------------------------------------------- segmentation


def test_default_track_has_six_segments_at_the_designed_apexes():
    seg = segment_track(default_track())
    assert seg.n_segments == 6
    apex = [g.s for g in seg.gates[1:-1]]
    np.testing.assert_allclose(apex, [2.0, 4.6, 7.3, 10.0, 12.4], atol=0.15)
    signs = [np.sign(g.curvature) for g in seg.gates[1:-1]]
    assert signs == [1, 1, -1, -1, 1]


def test_gates_are_perpendicular_to_the_centerline():
    tr = default_track()
    seg = segment_track(tr)
    for g in seg.gates:
        i = int(np.argmin(np.hypot(*(tr.centerline - g.point).T)))
        assert abs(float(g.right @ tr.tangents[i])) < 0.02
        assert np.hypot(*(tr.centerline[i] - g.point)) < 0.05


def test_closed_track_segmentation_returns_to_the_start():
    tr = packaged_track("aut")
    seg = segment_track(tr)
    assert seg.closed and seg.n_segments >= 8
    assert np.allclose(seg.gates[0].point, seg.gates[-1].point)
    assert seg.gates[-1].s == pytest.approx(tr.length)
    assert all(b.s > a.s for a, b in zip(seg.gates, seg.gates[1:]))


def test_gate_positions_reach_the_edges():
    g = Gate(point=[1.0, 2.0], heading=math.pi / 2, w_right=0.3, w_left=0.7)
    np.testing.assert_allclose(g.position(1.0), [1.3, 2.0])
    np.testing.assert_allclose(g.position(-1.0), [0.3, 2.0])
    assert g.offset_to_p(-0.35) == pytest.approx(-0.5)


# -------------------------------------------------------------- heuristic


def test_heuristic_clamps_to_the_inner_edge_and_stays_on_the_gate():
    tr = default_track()
    seg = segment_track(tr)
    b = default_bounds(seg, margin=0.05)
    h = Heuristic(seg, b.p, edge_fraction=1.0)
    j = Joint(0.0, 0.0, 0.0)
    for i in range(seg.n_segments):
        nxt, d1, d5 = h.paper_guess(i, j)
        lo, hi = b.p(seg.gates[i + 1])
        assert lo - 1e-12 <= nxt.p <= hi + 1e-12
        assert abs(nxt.phi) <= b.phi_max + 1e-12
        assert nxt.kappa == pytest.approx(seg.gates[i + 1].curvature)
        p0, p5 = j.point(seg.gates[i]), nxt.point(seg.gates[i + 1])
        assert d1 == pytest.approx(0.3 * np.hypot(*(p5 - p0)))
        # p5 is where the line l meets m_{i+1}, unless clamped to the edge.
        target = h.target(i)
        u, v = p5 - p0, target - p0
        cross = u[0] * v[1] - u[1] * v[0]
        assert abs(cross) < 1e-9 or nxt.p in (pytest.approx(lo), pytest.approx(hi))
        j = nxt


def test_unusable_heuristic_guesses_fall_back_to_the_centerline():
    """On the aut lap the paper's guess loops on some segments; the checked
    guess replaces those by a centerline start, and the chain of checked
    guesses is a path the speed profile (an independent module) can time."""
    from mintraj.geometry import Path as BPath, QuinticBezier
    from mintraj.limits import Limits
    from mintraj.profile import min_time_profile

    seg = segment_track(packaged_track("aut"))
    b = default_bounds(seg, margin=0.0)
    h = Heuristic(seg, b.p, phi_max=b.phi_max, kappa_max=b.kappa_max)
    j = Joint(0.0, 0.0, 0.0)
    segs, looped = [], []
    for i in range(seg.n_segments):
        ga, gb = seg.gates[i], seg.gates[i + 1]
        pn, p1, p5 = h.paper_guess(i, j)
        raw = QuinticBezier.from_construction(j.point(ga), j.heading(ga), p1, j.kappa,
                                              pn.point(gb), pn.heading(gb), p5, pn.kappa)
        if np.abs(raw.curvature(np.linspace(0.0, 1.0, 1001))).max() > 10.0 * h.curve_kappa_max:
            looped.append(i)  # a loop or cusp, far beyond what the corridor allows
        nxt, d1, d5 = h(i, j)
        bz = QuinticBezier.from_construction(j.point(ga), j.heading(ga), d1, j.kappa,
                                             nxt.point(gb), nxt.heading(gb), d5, nxt.kappa)
        chord = float(np.hypot(*(nxt.point(gb) - j.point(ga))))
        assert bz.length <= 2.5 * chord
        assert np.abs(bz.curvature(np.linspace(0.0, 1.0, 1001))).max() <= h.curve_kappa_max * 1.05
        if i in h.fallbacks:
            assert (nxt.p, nxt.phi) == (0.0, 0.0)
            assert abs(nxt.kappa) <= b.kappa_max
        segs.append(bz)
        j = nxt
    assert looped and set(looped) <= set(h.fallbacks)
    lim = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)
    traj = min_time_profile(BPath(segs, check=True), lim, ds=0.02)
    assert math.isfinite(traj.duration) and traj.duration > 0.0


def test_curvature_slacks_match_the_bezier_curvature():
    from mintraj.geometry import QuinticBezier
    from mintraj.scenarios.racetrack.corridor import CorridorSlacks

    tr = default_track()
    seg = segment_track(tr)
    g0, g1 = seg.gates[0], seg.gates[1]
    sl = CorridorSlacks(seg, 0.0, kappa_max=2.0)
    m = sl.n_points[0]
    lam = np.linspace(0.0, 1.0, m)
    for d in (0.3, 1.0, 3.0):  # the largest d bends the curve sharply near its ends
        bz = QuinticBezier.from_construction(g0.point, g0.heading, d, 0.0,
                                             g1.point, g1.heading + 0.3, d, 0.5)
        k = np.abs(bz.curvature(lam))
        want = (0.1 * (1.0 - k / 2.0)).reshape(sl.kappa_chunks, -1).min(axis=1)
        got = sl(0, [bz])[sl.chunks:]
        if d < 3.0:
            np.testing.assert_allclose(got, want, rtol=1e-7, atol=1e-9)
        else:
            # a spike of |kappa| 253 1/m (more than NEAR_CUSP = 100 times the
            # bound) in the first chunk, whose samples see 135 of it: a near-cusp
            dense = np.linspace(0.0, lam[m // sl.kappa_chunks], 100001)
            peak = np.abs(bz.curvature(dense)).max()
            assert peak > 100 * 2.0 and k[: m // sl.kappa_chunks].max() < 0.6 * peak
            assert got[0] == pytest.approx(0.1 * (1.0 - peak / 2.0), rel=1e-4)
            np.testing.assert_allclose(got[1:], want[1:], rtol=1e-7, atol=1e-9)
    assert sl.per_segment == sl.chunks + sl.kappa_chunks


def test_curvature_slacks_see_a_near_cusp_between_their_samples():
    """A segment of the gbr lap that the window search once kept: its parametric
    speed dips to 1e-3 of its mean near lam = 0.992, where the curvature
    spikes to ~1e6 1/m between two slack points (whose curvature looks fine)."""
    from mintraj.geometry import QuinticBezier
    from mintraj.scenarios.racetrack.corridor import CorridorSlacks

    bz = QuinticBezier([[24.42228097434888, 3.501959941381917],
                        [24.563422769205086, 3.535039156094965],
                        [24.634638811950488, 3.5488260690838436],
                        [28.661879874946695, 4.492685199965492],
                        [26.57419900362651, 2.5064864163239213],
                        [26.640546249349445, 2.5694364329815738]])
    seg = segment_track(packaged_track("gbr"))
    sl = CorridorSlacks(seg, 0.0, spacing=0.04, kappa_max=3.1)
    m = sl.n_points[5]
    k = np.abs(bz.curvature(np.linspace(0.0, 1.0, m)))
    assert k.max() < 3.1  # the samples miss it
    dense = np.abs(bz.curvature(np.linspace(0.99, 0.994, 400001))).max()
    got = sl(5, [bz])[sl.chunks:]
    assert got.min() == pytest.approx(0.1 * (1.0 - dense / 3.1), rel=1e-3)
    assert got.min() < -1e3


def _rows(part, whole):
    """Indices of the rows of `part` in `whole` (each must be there)."""
    return [int(np.flatnonzero((whole == row).all(axis=1))[0]) for row in part]


@pytest.mark.parametrize("side", ["right", "left"])
def test_boundary_stretch_is_the_run_of_vertices_between_two_arc_lengths(side):
    tr = packaged_track("aut")  # closed, and its right boundary has loops cut out
    assert tr.closed
    whole = tr.right_boundary if side == "right" else tr.left_boundary
    L = tr.length
    # the right edge vertex of centerline point i is c_i + w_right n_i: where
    # no loop was cut, a vertex's position tells its centerline point
    edge = tr.right_edge if side == "right" else tr.left_edge
    for s0, s1 in [(10.0, 40.0), (L - 15.0, L + 20.0), (-5.0, 5.0)]:
        got = tr.boundary_stretch(side, s0, s1)
        idx = _rows(got, whole)
        assert np.all(np.diff(idx) % len(whole) == 1)  # one run, in order
        for row in got:
            k = np.flatnonzero((edge == row).all(axis=1))
            if k.size:  # an original edge vertex: its arc length is in the stretch
                s = tr.s[k[0]]
                assert s0 <= s <= s1 or s0 <= s + L <= s1 or s0 <= s - L <= s1
        # and every edge vertex of the stretch is there
        inside = [i for i in range(tr.n_points)
                  if any(s0 <= tr.s[i] + k * L <= s1 for k in (-1, 0, 1))]
        kept = {tuple(r) for r in whole}
        assert {tuple(edge[i]) for i in inside if tuple(edge[i]) in kept} <= {tuple(r) for r in got}
    np.testing.assert_array_equal(tr.boundary_stretch(side, 3.0, 3.0 + L), whole)


def test_boundary_stretch_of_an_open_track_does_not_wrap():
    tr = winding_track()
    assert not tr.closed
    np.testing.assert_array_equal(tr.boundary_stretch("left", 0.0, tr.length), tr.left_boundary)
    assert len(tr.boundary_stretch("left", tr.length + 1.0, tr.length + 5.0)) == 0
    with pytest.raises(ArgumentError, match="side must be 'right' or 'left', got 'up'"):
        tr.boundary_stretch("up", 0.0, 1.0)


def test_an_output_folder_named_like_a_shipped_track_does_not_hide_it(tmp_path, monkeypatch):
    """`mintraj racetrack --track aut --out aut`, run twice: the second run
    finds the folder `aut` beside it and must still load the shipped track,
    while a file of that name is read as a CSV."""
    from mintraj.scenarios.racetrack.track import load_track, packaged_track

    monkeypatch.chdir(tmp_path)
    (tmp_path / "aut").mkdir()
    assert np.array_equal(load_track("aut").centerline, packaged_track("aut").centerline)
    (tmp_path / "gbr").write_text("not, a, track\n")
    with pytest.raises(TrackError):
        load_track("gbr")
    with pytest.raises(TrackError, match="directory"):
        load_track(str(tmp_path / "aut"))
