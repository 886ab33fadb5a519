"""QuinticBezier and the paper's construction, against slow independent oracles.

Oracle: de Casteljau evaluation (no power basis, no code of the package) at
six parameter values; the degree-5 interpolating polynomial through them is
the curve itself, so its derivatives at the ends are exact up to rounding.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given
from hypothesis import strategies as st
from scipy.integrate import quad

from mintraj import ArgumentError, GeometryError, QuinticBezier, dkappa0_for_zero_radial_jerk


def de_casteljau(points: np.ndarray, lam: float) -> np.ndarray:
    pts = np.array(points, dtype=float)
    while len(pts) > 1:
        pts = (1.0 - lam) * pts[:-1] + lam * pts[1:]
    return pts[0]


def oracle_derivatives(points: np.ndarray, lam0: float):
    """r, r', r'', r''' at lam0 from de Casteljau samples (exact interpolation)."""
    nodes = np.linspace(0.0, 1.0, 6)
    values = np.array([de_casteljau(points, t) for t in nodes])
    out = []
    for dim in range(2):
        poly = np.polynomial.Polynomial.fit(nodes, values[:, dim], 5, domain=[0, 1], window=[0, 1])
        out.append([poly.deriv(k)(lam0) if k else poly(lam0) for k in range(4)])
    return [np.array([out[0][k], out[1][k]]) for k in range(4)]


def oracle_frame(points, lam0):
    r, r1, r2, r3 = oracle_derivatives(points, lam0)
    sp = math.hypot(*r1)
    cross = r1[0] * r2[1] - r1[1] * r2[0]
    kappa = cross / sp**3
    dk_dlam = (r1[0] * r3[1] - r1[1] * r3[0]) / sp**3 - 3 * cross * (r1 @ r2) / sp**5
    return r, math.atan2(r1[1], r1[0]), kappa, dk_dlam, sp


def angle_diff(a, b):
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


construction = st.fixed_dictionaries(
    {
        "p0": st.tuples(st.floats(-20, 20), st.floats(-20, 20)),
        "phi1": st.floats(-math.pi, math.pi),
        "turn": st.floats(0.15, math.pi - 0.15) | st.floats(-math.pi + 0.15, -0.15),
        "dist": st.floats(1.0, 10.0),
        "bearing": st.floats(-1.2, 1.2),
        "d1f": st.floats(0.1, 0.45),
        "d5f": st.floats(0.1, 0.45),
        "kappa0": st.floats(-1.0, 1.0),
        "kappa5": st.floats(-1.0, 1.0),
        "dkappa0": st.floats(-3.0, 3.0),
    }
)


def build(params):
    p0 = np.array(params["p0"])
    phi5 = params["phi1"] + params["turn"]
    heading = params["phi1"] + params["bearing"]
    p5 = p0 + params["dist"] * np.array([math.cos(heading), math.sin(heading)])
    d1 = params["d1f"] * params["dist"]
    d5 = params["d5f"] * params["dist"]
    curve = QuinticBezier.from_construction(
        p0, params["phi1"], d1, params["kappa0"], p5, phi5, d5, params["kappa5"],
        dkappa0=params["dkappa0"],
    )
    return curve, p0, p5, phi5, d1, d5


NEAR_PARALLEL = {"p0": (0.0, 10.0), "phi1": 0.5, "turn": 2.96875, "dist": 1.0, "bearing": 0.8515625,
                 "d1f": 0.25, "d5f": 0.1015625, "kappa0": 0.0, "kappa5": 0.0, "dkappa0": 0.0}


# Found by hypothesis: far from the origin, the end curvature's rounding
# error (1.4e-10 1/m) outgrew a tolerance scaled by the polygon alone.
FAR_FROM_ORIGIN = {"p0": (0.0, 13.430237337691555), "phi1": 0.0, "turn": 0.1875, "dist": 1.0,
                   "bearing": 1.125, "d1f": 0.25, "d5f": 0.109375, "kappa0": 0.0,
                   "kappa5": 0.0, "dkappa0": 0.0}


@given(construction)
@example(NEAR_PARALLEL)
@example(FAR_FROM_ORIGIN)
def test_construction_reproduces_its_parameters(params):
    curve, p0, p5, phi5, d1, d5 = build(params)
    pts = curve.control_points
    r0, h0, k0, dk0, sp0 = oracle_frame(pts, 0.0)
    r1, h1, k1, _, sp1 = oracle_frame(pts, 1.0)
    scale = params["dist"]
    np.testing.assert_allclose(r0, p0, atol=1e-9 * scale)
    np.testing.assert_allclose(r1, p5, atol=1e-9 * scale)
    assert angle_diff(h0, params["phi1"]) < 1e-9
    assert angle_diff(h1, phi5) < 1e-9
    assert abs(k0 - params["kappa0"]) < 1e-7 * max(1, abs(params["kappa0"]))
    assert abs(k1 - params["kappa5"]) < 1e-7 * max(1, abs(params["kappa5"]))
    assert abs(dk0 - params["dkappa0"]) < 1e-6 * max(1.0, abs(params["dkappa0"]), abs(k0) / d1 * 10)
    # The paper's distances: |P0 P1| = d1, |P4 P5| = d5.
    assert math.hypot(*(pts[1] - pts[0])) == pytest.approx(d1, rel=1e-12)
    assert math.hypot(*(pts[5] - pts[4])) == pytest.approx(d5, rel=1e-12)
    # The curve's own end queries agree with the oracle, whose rounding error
    # grows with the size of the control polygon (P3 runs far out when the
    # two lines of P3 are nearly parallel) and with the size of the
    # coordinates themselves (differences of points 13 m from the origin).
    extent = max(float(np.abs(pts - pts[0]).max()), float(np.abs(pts).max()))
    k_tol = 1e-10 + 1e-13 * extent / min(d1, d5) ** 2
    assert curve.curvature(0.0) == pytest.approx(k0, rel=1e-8, abs=k_tol)
    assert curve.curvature(1.0) == pytest.approx(k1, rel=1e-8, abs=k_tol)
    assert curve.curvature_derivative(0.0) * sp0 == pytest.approx(dk0, rel=1e-7, abs=1e-8)


@given(construction, st.floats(0.0, 1.0))
def test_curve_and_derivatives_match_de_casteljau(params, lam):
    curve = build(params)[0]
    pts = curve.control_points
    expected = oracle_derivatives(pts, lam)
    scale = float(np.abs(pts).max()) + params["dist"]
    for order in range(4):
        np.testing.assert_allclose(
            curve.curve(lam, order), expected[order], atol=1e-9 * scale * 60**order
        )


def test_curve_vectorised_shapes():
    curve = QuinticBezier(np.arange(12.0).reshape(6, 2) ** 1.1)
    assert curve.curve(0.3).shape == (2,)
    assert curve.curve([0.1, 0.2, 0.3], order=2).shape == (3, 2)
    assert np.shape(curve.curvature(np.linspace(0, 1, 5))) == (5,)
    assert isinstance(curve.curvature(0.5), float)


# A near-cusp (|dr/dlam| = 2e-4 at lam = 0.977) that uniform panels integrate badly.
NEAR_CUSP = {"p0": (0.0, 0.0), "phi1": 0.0, "turn": 2.75, "dist": 1.0, "bearing": -0.625,
             "d1f": 0.3125, "d5f": 0.15625, "kappa0": 0.0, "kappa5": 0.5, "dkappa0": 0.0}


@given(construction)
@example(NEAR_CUSP)
@example({"p0": (0.0, 0.0), "phi1": 0.0, "turn": -2.96875, "dist": 4.0, "bearing": 1.0,
          "d1f": 0.375, "d5f": 0.25, "kappa0": 0.0, "kappa5": 0.0, "dkappa0": -2.0})
def test_length_matches_scipy_quad(params):
    curve = build(params)[0]
    pts = curve.control_points

    expected, _ = quad(lambda t: math.hypot(*_hodo(pts, t)), 0.0, 1.0, epsabs=0, epsrel=1e-13, limit=200)
    assert curve.length == pytest.approx(expected, rel=1e-9)


def _hodo(points, t):
    """First derivative by de Casteljau on the hodograph."""
    return 5.0 * de_casteljau(np.diff(points, axis=0), t)


@given(construction, st.floats(0.05, 0.95))
def test_dkappa_ds_matches_finite_differences_of_curvature(params, lam):
    curve = build(params)[0]
    pts = curve.control_points
    h = 1e-5

    def kappa(t):
        return oracle_frame(pts, t)[2]

    # Near a cusp curvature varies on scales far below h and a central
    # difference is no oracle; such curves (radius < 2 cm) are left out here.
    assume(abs(kappa(lam)) < 50.0)
    dk_dlam = (kappa(lam + h) - kappa(lam - h)) / (2 * h)
    ds_dlam = math.hypot(*_hodo(pts, lam))
    expected = dk_dlam / ds_dlam
    got = curve.curvature_derivative(lam)
    assert got == pytest.approx(expected, rel=1e-4, abs=1e-5 * (1 + abs(kappa(lam))))


@given(construction, st.floats(0.0, 1.0))
def test_points_at_arc_length_have_that_arc_length(params, frac):
    curve = build(params)[0]
    pts = curve.control_points
    s = frac * curve.length
    lam = float(curve.lam_at(s)[0])
    travelled, _ = quad(lambda t: math.hypot(*_hodo(pts, t)), 0.0, lam, epsabs=1e-14, epsrel=1e-13, limit=200)
    assert travelled == pytest.approx(s, rel=1e-9, abs=1e-12)


def test_curvature_sign_is_positive_for_left_turns():
    left = QuinticBezier.from_construction((0, 0), 0.0, 1.0, 0.0, (3, 3), math.pi / 2, 1.0, 0.0)
    right = QuinticBezier.from_construction((0, 0), 0.0, 1.0, 0.0, (3, -3), -math.pi / 2, 1.0, 0.0)
    assert left.curvature(0.5) > 0
    assert right.curvature(0.5) < 0


def test_control_points_is_a_copy():
    curve = QuinticBezier(np.random.default_rng(0).random((6, 2)))
    pts = curve.control_points
    pts[:] = 0
    assert not np.allclose(curve.control_points, 0)


def test_dkappa0_for_zero_radial_jerk_zeroes_radial_jerk():
    kappa0, d1, v, a_t = 0.4, 0.7, 1.2, 0.5
    dk_dlam = dkappa0_for_zero_radial_jerk(kappa0, d1, v, a_t)
    curve = QuinticBezier.from_construction((0, 0), 0.3, d1, kappa0, (4, 3), 1.4, 0.9, -0.2, dk_dlam)
    dk_ds = curve.curvature_derivative(0.0)
    radial_jerk = 3 * v * a_t * kappa0 + v**3 * dk_ds
    assert abs(radial_jerk) < 1e-9


def test_parallel_lines_raise_naming_the_angles():
    with pytest.raises(GeometryError, match=r"phi1 = 0\.3 rad and phi5 = 0\.3 rad are equal"):
        QuinticBezier.from_construction((0, 0), 0.3, 1.0, 0.5, (5, 2), 0.3, 1.0, 0.0)
    with pytest.raises(GeometryError, match="opposite"):
        QuinticBezier.from_construction((0, 0), 0.0, 1.0, 0.2, (0, 2), math.pi, 1.0, 0.2)


def test_coincident_lines_choose_the_documented_point():
    # A straight "curve": both lines of P3 are the x-axis.
    curve = QuinticBezier.from_construction((0, 0), 0.0, 1.0, 0.0, (6, 0), 0.0, 1.0, 0.0)
    pts = curve.control_points
    p2, p4 = pts[2], pts[4]
    np.testing.assert_allclose(pts[3], [(p2[0] + p4[0]) / 2, 0.0], atol=1e-12)
    assert curve.curvature(0.5) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        ({"d1": 0.0}, GeometryError, r"d1 must be > 0, got 0\.0"),
        ({"d5": -1.0}, GeometryError, r"d5 must be > 0, got -1\.0"),
        ({"kappa0": float("nan")}, ArgumentError, r"kappa0 must be finite, got nan"),
        ({"phi5": float("inf")}, ArgumentError, r"phi5 must be finite, got inf"),
        ({"phi1": "0.5"}, ArgumentError, r"phi1 must be a number, got '0\.5'"),
        ({"d1": True}, ArgumentError, r"d1 must be a number, got True"),
        ({"p0": (0, 0, 0)}, ArgumentError, r"p0 must be a point \[x, y\], got an array of shape \(3,\)"),
        ({"p5": "x"}, ArgumentError, r"p5 must be a point \[x, y\], got 'x'"),
        ({"p5": ["1", "2"]}, ArgumentError, r"p5 must be a point \[x, y\], got \['1', '2'\]"),
    ],
)
def test_construction_rejects_bad_values(kwargs, error, message):
    args = dict(p0=(0, 0), phi1=0.0, d1=1.0, kappa0=0.0, p5=(3, 3), phi5=1.5, d5=1.0, kappa5=0.0)
    args.update(kwargs)
    with pytest.raises(error, match=message):
        QuinticBezier.from_construction(**args)


@pytest.mark.parametrize(
    "points, error, message",
    [
        (np.zeros((5, 2)), ArgumentError,
         r"control points of a quintic Bézier curve must be numbers of shape \(6, 2\), got an array of shape \(5, 2\)"),
        (np.array([[0, 0]] * 5 + [[np.nan, 1]]), ArgumentError, r"must be finite, got nan at index \(5, 0\)"),
        ([["a", "b"]] * 6, ArgumentError, r"must be numbers of shape \(6, 2\), got \[\['a', 'b'\]"),
        (np.ones((6, 2)), GeometryError, r"all six control points coincide"),
    ],
)
def test_bad_control_points(points, error, message):
    with pytest.raises(error, match=message):
        QuinticBezier(points)


def test_bad_lam_and_order():
    curve = QuinticBezier(np.random.default_rng(1).random((6, 2)))
    with pytest.raises(GeometryError, match=r"lam must lie in \[0, 1\], got 1\.5"):
        curve.curve(1.5)
    with pytest.raises(ArgumentError, match=r"curve parameter lam must be finite, got nan at index 1"):
        curve.curvature([0.5, float("nan")])
    with pytest.raises(ArgumentError, match=r"curve parameter lam must be a number or a 1-D array"):
        curve.curvature(np.zeros((2, 2)))
    with pytest.raises(ArgumentError, match="order must be 0, 1, 2 or 3, got 4"):
        curve.curve(0.5, order=4)


def _slowest_by_numpy(points: np.ndarray) -> float:
    """min |dr/dlam|^2 on [0, 1]: numpy.polynomial's roots of its derivative
    (the hodograph from de Casteljau's control points, no package code),
    refined by a dense grid so that a missed root would show."""
    hodo = 5.0 * np.diff(points, axis=0)
    to_power = np.array([[math.comb(4, i) * math.comb(4 - i, k - i) * (-1) ** (k - i)
                          if k >= i else 0.0 for i in range(5)] for k in range(5)])
    c = to_power @ hodo
    sp = np.polynomial.Polynomial(c[:, 0]) ** 2 + np.polynomial.Polynomial(c[:, 1]) ** 2
    roots = sp.deriv().roots()
    lam = np.concatenate([[0.0, 1.0], np.linspace(0.0, 1.0, 20001),
                          roots.real[(abs(roots.imag) < 1e-9) & (roots.real > 0) & (roots.real < 1)]])
    return float(sp(lam).min())


@given(construction)
@example(NEAR_CUSP)
# a control polygon reaching four times beyond the chord (P3 at x = 5.4)
@example({"p0": (0.0, 0.0), "phi1": 0.0, "turn": 0.1875, "dist": 1.0, "bearing": -1.0,
          "d1f": 0.25, "d5f": 0.25, "kappa0": 1.0, "kappa5": 0.0, "dkappa0": 0.0})
def test_slowest_parametric_speed_is_the_minimum_over_the_curve(params):
    curve = build(params)[0]
    pts = curve.control_points
    speed, lam = curve.slowest_parametric_speed()
    value = speed ** 2
    expected = _slowest_by_numpy(pts)
    # the compiled minimum is a true value of the curve, and no grid point is
    # lower; to the power basis' rounding, which grows with the hodograph's
    # largest control point (a control polygon reaching far beyond the
    # curve's length), far below the refusal threshold (1e-10 of the
    # squared length)
    hodograph_scale = max(curve.length, float(np.abs(5.0 * np.diff(pts, axis=0)).max()))
    tol = dict(rel=1e-6, abs=1e-12 * hodograph_scale ** 2)
    assert math.hypot(*_hodo(pts, lam)) ** 2 == pytest.approx(value, **tol)
    assert value == pytest.approx(expected, **tol)


def test_straight_evenly_spaced_curve_has_constant_speed_and_is_kept():
    pts = np.column_stack([np.linspace(0.0, 5.0, 6), np.zeros(6)])
    speed, _ = QuinticBezier(pts).slowest_parametric_speed()
    assert speed == pytest.approx(5.0)


def test_fold_back_is_refused_with_where():
    # P0 == P5 with a folded polygon: |dr/dlam| vanishes at lam = 0.5 by symmetry
    pts = np.array([[0, 0], [1, 0], [2, 0], [2, 0], [1, 0], [0, 0]], dtype=float)
    with pytest.raises(GeometryError, match=r"falls to .* at lam = 0\.5 "):
        QuinticBezier(pts)


@given(construction)
@example(NEAR_CUSP)
def test_speed_lower_bound_is_below_the_minimum(params):
    curve = build(params)[0]
    pts = curve.control_points
    bound = curve.parametric_speed_lower_bound() ** 2
    assert bound <= _slowest_by_numpy(pts) + 1e-12 * curve.length ** 2


@given(st.lists(st.floats(0.01, 0.99), min_size=1, max_size=7),
       st.sampled_from([1e-6, 0.01, 1.0, 100.0, 1e6]), st.booleans())
@example([0.1875, 0.3125, 0.5, 0.6875, 0.75, 0.875, 0.9375], 0.01, False)  # on splits
@example([0.25, 0.5, 0.75], 1.0, False)
def test_sign_change_roots_finds_every_simple_root_in_the_unit_interval(roots, scale, flip):
    from mintraj.geometry import _kernels

    roots = sorted(roots)
    # roots closer together lie within the rounding of their polynomial's
    # values (a cluster, whose members come out blurred)
    assume(all(b - a > 0.02 for a, b in zip(roots, roots[1:])))
    coef = np.polynomial.polynomial.polyfromroots(roots) * (-scale if flip else scale)
    found = _kernels.sign_change_roots(np.ascontiguousarray(coef))
    assert found.shape == (len(roots),)
    assert np.allclose(found, roots, rtol=0.0, atol=1e-8)


def test_sign_change_roots_reports_a_root_on_a_split_and_only_roots():
    from mintraj.geometry import _kernels

    # (x - 0.5) (x - 0.25)^2 (x + 1): 0.5 is where the first subdivision
    # splits the interval; the double root at 0.25 is no crossing, and may
    # be reported where rounding shows one
    coef = np.polynomial.polynomial.polyfromroots([0.5, 0.25, 0.25, -1.0])
    found = _kernels.sign_change_roots(np.ascontiguousarray(coef))
    assert np.isclose(found, 0.5, rtol=0, atol=1e-15).sum() == 1
    assert np.all(np.abs(np.polynomial.polynomial.polyval(found, coef)) < 1e-13)
    assert np.all(np.isclose(found, 0.5) | np.isclose(found, 0.25, rtol=0, atol=1e-6))
    # no root inside
    assert _kernels.sign_change_roots(np.array([1.0, 0.0, 1.0])).size == 0
