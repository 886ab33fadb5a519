"""Paths: joints, sampling, arc length, path files."""

from __future__ import annotations

import json
import re
import math
from pathlib import Path as FsPath

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad

from mintraj import (ArgumentError, ContinuityError, GeometryError, Line, Path, PathFileError, QuinticBezier,
                     demo_path)

DATA = FsPath(__file__).parent / "data"


def chain(params):
    """A C2 chain of constructions: each curve starts where the last ended,
    with the same heading and curvature."""
    segments = []
    p = np.array([0.0, 0.0])
    phi, kappa = 0.0, 0.0
    for turn, dist, k_end, d1f, d5f in params:
        phi5 = phi + turn
        bearing = phi + 0.5 * turn
        p5 = p + dist * np.array([math.cos(bearing), math.sin(bearing)])
        curve = QuinticBezier.from_construction(p, phi, d1f * dist, kappa, p5, phi5, d5f * dist, k_end)
        segments.append(curve)
        p, phi, kappa = p5, phi5, k_end
    return Path(segments)


chain_params = st.lists(
    st.tuples(
        st.floats(0.2, 1.2) | st.floats(-1.2, -0.2),
        st.floats(1.0, 5.0),
        st.floats(-0.8, 0.8),
        st.floats(0.2, 0.4),
        st.floats(0.2, 0.4),
    ),
    min_size=2,
    max_size=5,
)


@given(chain_params)
def test_chains_of_constructions_are_c2_at_every_joint(params):
    path = chain(params)
    eps = 1e-7
    for i in range(len(path.segments) - 1):
        left, right = path.segments[i], path.segments[i + 1]
        pl, pr = left.curve(1 - eps), right.curve(eps)
        assert np.hypot(*(pl - pr)) < 1e-5
        dl, dr = left.curve(1 - eps, 1), right.curve(eps, 1)
        hl, hr = math.atan2(dl[1], dl[0]), math.atan2(dr[1], dr[0])
        assert abs((hl - hr + math.pi) % (2 * math.pi) - math.pi) < 1e-5
        kl, kr = left.curvature(1 - eps), right.curvature(eps)
        assert abs(kl - kr) < 1e-4 * max(1.0, abs(kl))


@given(chain_params, st.floats(0.005, 0.2))
def test_sample_is_uniform_per_segment_with_joints_among_samples(params, ds):
    """Each segment is split into ceil(L / ds) equal steps (a curve into at
    least 8); a curve may have some of them halved (up to 20 times) where its
    curvature needs it."""
    path = chain(params)
    sp = path.sample(ds)
    assert sp.s[0] == 0.0 and sp.s[-1] == pytest.approx(path.length, rel=1e-15)
    steps = np.diff(sp.s)
    assert steps.max() <= ds * (1 + 1e-9)
    assert steps.min() > 0
    np.testing.assert_allclose(sp.s[sp.joint_indices], path.joint_s, rtol=1e-14, atol=1e-14)
    for i, seg in enumerate(path.segments):
        a, b = sp.joint_indices[i], sp.joint_indices[i + 1]
        n = max(1 if isinstance(seg, Line) else 8, math.ceil(seg.length / ds - 1e-9))
        step = seg.length / n
        local = sp.s[a : b + 1] - path.joint_s[i]
        coarse = np.arange(n + 1) * step
        # every point of the uniform grid is a sample ...
        assert np.min(np.abs(local[None, :] - coarse[:, None]), axis=1).max() <= 1e-9 * seg.length
        # ... and every step is the uniform one halved 0 to 20 times
        halvings = np.log2(step / np.diff(local))
        np.testing.assert_allclose(halvings, np.round(halvings), atol=1e-6)
        assert halvings.min() > -1e-6 and halvings.max() < 20 + 1e-6
        if isinstance(seg, Line):
            assert b - a == n
    assert sp.points.shape == (len(sp), 2)


@given(chain_params)
def test_sampled_positions_lie_at_their_arc_length(params):
    """Arc length by an independent quadrature to each sample's parameter."""
    path = chain(params)
    sp = path.sample(0.5)
    for i, seg in enumerate(path.segments):
        pts = seg.control_points
        a, b = sp.joint_indices[i], sp.joint_indices[i + 1]
        for k in range(a, b + 1):
            # Find the parameter of the sample by matching the point.
            lam = float(seg.lam_at(sp.s[k] - path.joint_s[i])[0])
            np.testing.assert_allclose(seg.curve(lam), [sp.x[k], sp.y[k]], atol=1e-12)
            hodo = lambda t: 5 * math.hypot(*_casteljau(np.diff(pts, axis=0), t))
            length, _ = quad(hodo, 0, lam, epsabs=1e-14, epsrel=1e-13, limit=200)
            assert path.joint_s[i] + length == pytest.approx(sp.s[k], rel=1e-9, abs=1e-12)


def _casteljau(points, t):
    pts = np.array(points, dtype=float)
    while len(pts) > 1:
        pts = (1 - t) * pts[:-1] + t * pts[1:]
    return pts[0]


def test_sample_curvature_matches_segments_and_dkappa_takes_larger_side():
    path = demo_path()
    sp = path.sample(0.05)
    # Away from the joints, sample values equal segment values.
    x, y, h, k, dk = path.evaluate(sp.s)
    inner = np.setdiff1d(np.arange(len(sp)), sp.joint_indices)
    np.testing.assert_allclose(sp.curvature[inner], k[inner], atol=1e-12)
    # At the joint line -> curve the curve's side has |dkappa/ds| > 0 = the line's.
    j = sp.joint_indices[2]  # curve -> line
    seg = path.segments[1]
    assert sp.dcurvature[j] == pytest.approx(seg.curvature_derivative(1.0))
    assert abs(sp.dcurvature[j]) > 0


def test_joint_dcurvature_holds_both_sides():
    path = demo_path()
    sp = path.sample(0.05)
    for q, seg in enumerate(path.segments):
        d = seg.evaluate(np.array([0.0, seg.length]))[4]
        assert sp.joint_dcurvature[q, 1] == pytest.approx(d[0], abs=1e-12)
        assert sp.joint_dcurvature[q + 1, 0] == pytest.approx(d[1], abs=1e-12)


def test_line_ds_samples_lines_coarser_but_never_curves():
    path = demo_path()
    fine = path.sample(0.005)
    coarse = path.sample(0.005, line_ds=0.05)
    for q, seg in enumerate(path.segments):
        n_fine = np.diff(fine.joint_indices)[q]
        n_coarse = np.diff(coarse.joint_indices)[q]
        if isinstance(seg, Line):
            assert n_coarse == min(n_fine, max(50, math.ceil(seg.length / 0.05 - 1e-9)))
        else:
            assert n_coarse == n_fine
    # curve samples are the same points
    x, y, *_ = path.evaluate(coarse.s)
    np.testing.assert_allclose(coarse.x, x, atol=1e-9)
    with pytest.raises(ArgumentError, match=r"line_ds must be a number >= ds = 0\.005 m, got 0\.001"):
        path.sample(0.005, line_ds=0.001)


def test_demo_path_headings_and_curvature_sign():
    sp = demo_path().sample(0.01)
    assert sp.curvature.max() > 0.5 and sp.curvature.min() < -0.5
    assert sp.heading[0] == pytest.approx(0.0) and sp.heading[-1] == pytest.approx(0.0, abs=1e-12)


def test_line_segments_and_evaluate():
    path = Path([Line((0, 0), (3, 4)), Line((3, 4), (6, 8))])
    assert path.length == pytest.approx(10.0)
    x, y, h, k, dk = path.evaluate([0.0, 5.0, 7.5, 10.0])
    np.testing.assert_allclose(x, [0, 3, 4.5, 6])
    np.testing.assert_allclose(y, [0, 4, 6, 8])
    np.testing.assert_allclose(h, math.atan2(4, 3))
    assert np.all(k == 0) and np.all(dk == 0)


def test_joint_errors_name_the_joint_and_values():
    a = Line((0, 0), (1, 0))
    with pytest.raises(ContinuityError, match=r"joint 0 \(between segment 0 and segment 1\) is not continuous in position.*tolerance 1e-06 m"):
        Path([a, Line((1.1, 0), (2, 0))])
    with pytest.raises(ContinuityError, match=r"joint 0 .* heading: 0\.0 rad vs 0\.78539"):
        Path([a, Line((1, 0), (2, 1))])
    curve = QuinticBezier.from_construction((1, 0), 0.0, 0.5, 0.3, (3, 1), 0.8, 0.5, 0.0)
    with pytest.raises(ContinuityError, match=r"curvature: 0\.0 1/m vs 0\.3"):
        Path([a, curve])
    # The caller may turn the check off.
    assert Path([a, curve], check=False).length > 1


def test_path_rejects_empty_and_bad_segments():
    with pytest.raises(GeometryError, match="at least one segment, got none"):
        Path([])
    with pytest.raises(ArgumentError, match="segment 0 must be a Line or a QuinticBezier, got tuple"):
        Path([(0, 1)])
    with pytest.raises(ArgumentError, match=r"line start must be a point \[x, y\], got None"):
        Line(None, (1, 1))
    with pytest.raises(ArgumentError, match="position_tol must be a number, got '1e-3'"):
        Path([Line((0, 0), (1, 0))], position_tol="1e-3")
    with pytest.raises(ArgumentError, match=r"heading_tol must be >= 0, got -1"):
        Path([Line((0, 0), (1, 0))], heading_tol=-1)
    with pytest.raises(GeometryError, match=r"distinct end points, got start = end = \[1\.0, 1\.0\]"):
        Line((1, 1), (1, 1))


@pytest.mark.parametrize("ds, message", [(0.0, "> 0, got 0.0"), (-1.0, "> 0, got -1.0"),
                                         (float("nan"), "finite, got nan"),
                                         (float("inf"), "finite, got inf"), ("a", "a number, got 'a'")])
def test_sample_rejects_bad_steps(ds, message):
    with pytest.raises(ArgumentError, match=re.escape(f"sampling step ds must be {message}")):
        demo_path().sample(ds)


def test_evaluate_rejects_arc_length_outside_path():
    path = demo_path()
    with pytest.raises(GeometryError, match=r"arc length 20\.0 m is outside the path"):
        path.evaluate([1.0, 20.0])
    with pytest.raises(ArgumentError, match=r"arc length s must be finite, got nan at index 0"):
        path.evaluate(float("nan"))
    with pytest.raises(ArgumentError, match=r"arc length s must be a number or a 1-D array of numbers, got \['a'\]"):
        path.evaluate(["a"])


def test_json_round_trip_is_exact(tmp_path):
    path = demo_path()
    f = tmp_path / "p.json"
    path.to_json(f)
    back = Path.from_json(f)
    assert len(back) == len(path)
    for a, b in zip(path.segments, back.segments):
        assert type(a) is type(b)
        assert a.to_dict() == b.to_dict()
    assert back.length == path.length


@pytest.mark.parametrize(
    "doc, message",
    [
        ([1, 2], r'a JSON object with a "segments" list'),
        ({"segments": []}, r'"segments" must be a non-empty list'),
        ({"segments": [{"type": "arc"}]}, r'segment 0 field "type" must be "line" or "bezier", got \'arc\''),
        ({"segments": [{"type": "line", "start": [0, 0]}]}, r'segment 0 \(line\) has no field "end"'),
        ({"segments": [{"type": "line", "start": [0, 0], "end": [1, "a"]}]}, r'segment 0 \(line\) field "end" must be a point \[x, y\], got \[1, \'a\'\]'),
        ({"segments": [{"type": "line", "start": [0, 0], "end": [1, 2, 3]}]}, r'segment 0 \(line\) field "end" must be a point \[x, y\], got an array of shape \(3,\)'),
        ({"segments": [{"type": "line", "start": [0, 0], "end": [0, 0]}]}, r"segment 0: a line needs two distinct end points"),
        ({"segments": [{"type": "line", "start": [0, 0], "end": [1, 0]}, {"type": "bezier", "control_points": [[1, 0]] * 5}]}, r'segment 1 \(bezier\) field "control_points" must be numbers of shape \(6, 2\), got an array of shape \(5, 2\)'),
        ({"segments": [{"type": "bezier"}]}, r'segment 0 \(bezier\) has no field "control_points"'),
        ({"segments": [{"type": "line", "start": [0, 0], "end": [1e400, 0]}]}, r'segment 0 \(line\) field "end" must be finite'),
    ],
)
def test_bad_path_files(tmp_path, doc, message):
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(doc))
    with pytest.raises(PathFileError, match=message):
        Path.from_json(f)


def test_unreadable_and_invalid_json(tmp_path):
    with pytest.raises(PathFileError, match="cannot read path file"):
        Path.from_json(tmp_path / "missing.json")
    f = tmp_path / "x.json"
    f.write_text("{not json")
    with pytest.raises(PathFileError, match="is not valid JSON"):
        Path.from_json(f)


def test_samples_are_refined_where_the_hermite_curvature_is_poor():
    """A near-cusp (random chain 60 of the benchmark's seed 3, curvature up to
    32 1/m): at 5 mm steps the cubic Hermite interpolant of the curvature
    missed dkappa/ds by up to 21 %.  With the refined samples it is within
    1 % of the true dkappa/ds of the curve (evaluated independently at the
    midpoints and quarter points of every interval), relative to the
    interval's |dkappa/ds| plus 5 % of the curve's largest."""
    path = Path.from_json(DATA / "random_chain_seed3_60.json")
    sp = path.sample(0.005)
    uniform = sum(max(1, math.ceil(seg.length / 0.005 - 1e-9)) for seg in path.segments) + 1
    assert uniform < len(sp) < uniform + 200
    for i, seg in enumerate(path.segments):
        if isinstance(seg, Line):
            continue
        a, b = sp.joint_indices[i], sp.joint_indices[i + 1]
        local = sp.s[a : b + 1] - path.joint_s[i]
        # the segment's own values (a joint sample holds one side's dkappa/ds)
        k, dk = seg.evaluate(local)[3:5]
        np.testing.assert_allclose(k[1:-1], sp.curvature[a + 1 : b], rtol=1e-12, atol=1e-12)
        h = np.diff(local)
        for x in (0.25, 0.5, 0.75):
            q = local[:-1] + x * h
            true_dk = seg.evaluate(q)[4]
            herm = ((6 * x * x - 6 * x) * (k[:-1] - k[1:]) / h
                    + (3 * x * x - 4 * x + 1) * dk[:-1] + (3 * x * x - 2 * x) * dk[1:])
            scale = np.maximum(np.abs(dk[:-1]), np.abs(dk[1:])) + 0.05 * np.abs(dk).max()
            assert np.max(np.abs(herm - true_dk) / scale) < 0.01


@given(st.floats(min_value=-1e6, max_value=1e6, allow_nan=False))
def test_wrap_angle_is_the_same_direction_within_one_turn(angle):
    from mintraj.geometry.angle import wrap_angle

    w = wrap_angle(angle)
    assert -math.pi <= w < math.pi
    assert math.cos(w) == pytest.approx(math.cos(angle), abs=1e-9)
    assert math.sin(w) == pytest.approx(math.sin(angle), abs=1e-9)


def test_bernstein_basis_gives_the_curves_points():
    from mintraj.geometry.bezier import bernstein_basis

    curve = QuinticBezier(np.random.default_rng(3).random((6, 2)))
    lam = np.linspace(0.0, 1.0, 17)
    np.testing.assert_allclose(bernstein_basis(lam) @ curve.control_points, curve.curve(lam), atol=1e-14)
    np.testing.assert_allclose(bernstein_basis(lam, 3).sum(axis=1), 1.0, atol=1e-14)
