"""Quintic Bézier curves and the paper's construction (section 5.1, eqs. 9-17)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArgumentError, GeometryError
from . import _kernels as kernels
from ..validation import as_array, as_finite, as_point, as_positive, as_samples

__all__ = ["QuinticBezier", "bernstein_basis", "dkappa0_for_zero_radial_jerk"]

# Bernstein (degree 5) -> power basis: coef = _TO_POWER @ control_points.
_TO_POWER = np.array(
    [
        [1, 0, 0, 0, 0, 0],
        [-5, 5, 0, 0, 0, 0],
        [10, -20, 10, 0, 0, 0],
        [-10, 30, -30, 10, 0, 0],
        [5, -20, 30, -20, 5, 0],
        [-1, 5, -10, 10, -5, 1],
    ],
    dtype=float,
)

# Relative accuracy asked of the arc length: panels are split until a panel's
# Gauss-Legendre value and the sum over its halves agree this closely.
_LENGTH_RTOL = 1e-14
_MAX_DEPTH = 40

# A curve whose parametric speed |dr/dlam| falls to this share of its length
# (its mean speed) has a cusp, or nearly: the radius of curvature there is
# of the order of 1e-10 of the length.  Sharp curves above it are left to the
# sampling, which refines them or refuses them where it cannot follow.
_CUSP_SPEED = 1e-5

# Below this |sin(phi5 - phi1)| the two lines that locate P3 count as parallel.
_PARALLEL_TOL = 1e-9


class QuinticBezier:
    """A planar Bézier curve of degree 5.

    Parameters
    ----------
    control_points : array_like, shape (6, 2)
        P0 ... P5, in metres.

    Raises
    ------
    ArgumentError
        If the array is not finite numbers of shape (6, 2).
    GeometryError
        If all points coincide (a curve of zero length), or the parametric speed
        |dr/dlam| falls to 1e-5 of the length somewhere (a cusp or nearly).

    Notes
    -----
    The curve is ``r(lam) = sum_i B_{i,5}(lam) P_i`` for ``lam`` in [0, 1]
    (paper eq. 8).  Arc length is computed by adaptive Gauss-Legendre
    quadrature (10 points a panel, panels split until they agree with their
    halves to 1e-14 of the length), and points at a given arc length by
    Newton's method on that integral.
    """

    __slots__ = ("_points", "_coef", "_lam_knots", "_s_knots", "_length", "_uniform",
                 "_critical")

    def __init__(self, control_points: ArrayLike) -> None:
        pts = as_array(control_points, "the control points of a quintic Bézier curve", (6, 2))
        if (pts == pts[0]).all():
            raise GeometryError(
                f"all six control points coincide at {pts[0].tolist()}: the curve has zero length"
            )
        self._points = pts
        self._points.setflags(write=False)
        self._coef = np.ascontiguousarray(_TO_POWER @ pts)
        self._uniform: dict = {}
        self._critical: np.ndarray | None = None
        self._build_length_table()
        self._refuse_cusp()

    def _refuse_cusp(self) -> None:
        """Refuse a curve whose parametric speed |dr/dlam| vanishes or nearly.

        There the curvature is unbounded (a cusp: the control polygon folds
        back, or P0 == P5 with short handles), so no motion with bounded
        acceleration follows it.  |dr/dlam|^2 is a polynomial of degree 8;
        its minimum over [0, 1] is at an end or a root of its derivative
        (found where its Bernstein coefficients do not already bound it
        away from the threshold).
        """
        floor = _CUSP_SPEED * self._length
        # most curves are far from a cusp: a lower bound of |dr/dlam| says so
        # without the roots (its relative rounding is far below the margin)
        if self.parametric_speed_lower_bound() > 2.0 * floor:
            return
        slowest, lam = self.slowest_parametric_speed()
        if slowest <= floor:
            raise GeometryError(
                f"the curve's parametric speed |dr/dlam| falls to {slowest:.3g} m at "
                f"lam = {float(lam):.6g} (its length is {self._length:.6g} m): a cusp or a "
                f"fold-back of the control polygon, whose curvature is unbounded; control "
                f"points {self._points.tolist()}"
            )

    def _build_length_table(self) -> None:
        lam, s = kernels.adaptive_arclength_table(
            self._coef, _LENGTH_RTOL, _MAX_DEPTH, kernels.GL_NODES, kernels.GL_WEIGHTS
        )
        self._lam_knots = lam
        self._s_knots = s
        self._length = float(s[-1])

    # ------------------------------------------------------------------ factories
    @classmethod
    def from_construction(
        cls,
        p0: ArrayLike,
        phi1: float,
        d1: float,
        kappa0: float,
        p5: ArrayLike,
        phi5: float,
        d5: float,
        kappa5: float,
        dkappa0: float = 0.0,
    ) -> "QuinticBezier":
        """Build a curve from the paper's intuitive parameters (steps 1-7).

        Parameters
        ----------
        p0, p5 : array_like, shape (2,)
            End points P0 and P5, m.
        phi1 : float
            Direction of P0 -> P1 (the start heading), rad from the +x axis.
        d1 : float
            Distance |P0 P1| > 0, m.
        kappa0 : float
            Signed curvature at P0, 1/m (positive turning left).
        phi5 : float
            Direction of P4 -> P5 (the end heading), rad from the +x axis.
        d5 : float
            Distance |P4 P5| > 0, m.
        kappa5 : float
            Signed curvature at P5, 1/m.
        dkappa0 : float, optional
            ``d(kappa)/d(lam)`` at P0 (eq. 13b), 1/m per unit of the curve
            parameter.  Zero by default; see
            :func:`dkappa0_for_zero_radial_jerk` for the paper's other choice.

        Returns
        -------
        QuinticBezier

        Raises
        ------
        ArgumentError
            If a value is not a finite number (a point not two of them).
        GeometryError
            If ``d1`` or ``d5`` is not positive, or
            the two lines that locate P3 are parallel but distinct (phi1 and
            phi5 equal or opposite), which leaves P3 undefined.

        Notes
        -----
        P1 = P0 + d1 t1 and P2 = P1 + d1/2 t1 + 5/4 d1^2 kappa0 n1 (eqs. 14,
        15, with t1, n1 the unit tangent and left normal at P0).  P3 lies on
        the line at distance 5/12 d1^2 dkappa0 from P2 along n1 (eq. 16) and
        on the line at distance 5/4 d5^2 kappa5 from P4 = P5 - d5 t5 along n5
        (eq. 17); it is their intersection.  When the two lines coincide,
        P3 is the point of that line closest to the midpoint of P2 and P4.
        """
        p0 = as_point(p0, "p0")
        p5 = as_point(p5, "p5")
        phi1 = as_finite(phi1, "phi1")
        phi5 = as_finite(phi5, "phi5")
        kappa0 = as_finite(kappa0, "kappa0")
        kappa5 = as_finite(kappa5, "kappa5")
        dkappa0 = as_finite(dkappa0, "dkappa0")
        d1 = as_positive(d1, "d1", range_error=GeometryError)
        d5 = as_positive(d5, "d5", range_error=GeometryError)

        t1 = np.array([math.cos(phi1), math.sin(phi1)])
        n1 = np.array([-t1[1], t1[0]])
        t5 = np.array([math.cos(phi5), math.sin(phi5)])
        n5 = np.array([-t5[1], t5[0]])

        p1 = p0 + d1 * t1
        p2 = p1 + 0.5 * d1 * t1 + 1.25 * d1 * d1 * kappa0 * n1
        p4 = p5 - d5 * t5
        # P3 satisfies n1 . P3 = c1 (eq. 16) and n5 . P3 = c5 (eq. 17).
        c1 = float(n1 @ p2) + 5.0 / 12.0 * d1 * d1 * dkappa0
        c5 = float(n5 @ p4) + 1.25 * d5 * d5 * kappa5
        det = n1[0] * n5[1] - n1[1] * n5[0]  # = sin(phi5 - phi1)
        if abs(det) > _PARALLEL_TOL:
            p3 = np.array(
                [(c1 * n5[1] - c5 * n1[1]) / det, (n1[0] * c5 - n5[0] * c1) / det]
            )
        else:
            sign = 1.0 if float(n1 @ n5) > 0.0 else -1.0
            gap = abs(c1 - sign * c5)
            if gap > 1e-9 * max(1.0, abs(c1), abs(c5)):
                raise GeometryError(
                    "cannot place P3: phi1 = {:.9g} rad and phi5 = {:.9g} rad are {} "
                    "(|sin(phi5 - phi1)| = {:.3g} <= {:.0e}), so the two lines that "
                    "locate P3 are parallel and {:.6g} m apart".format(
                        phi1, phi5, "equal" if sign > 0 else "opposite", abs(det),
                        _PARALLEL_TOL, gap,
                    )
                )
            mid = 0.5 * (p2 + p4)
            p3 = mid - (float(n1 @ mid) - c1) * n1
        return cls(np.array([p0, p1, p2, p3, p4, p5]))

    # ------------------------------------------------------------------ queries
    @property
    def control_points(self) -> np.ndarray:
        """P0 ... P5 as a new (6, 2) array, m."""
        return self._points.copy()

    @property
    def length(self) -> float:
        """Arc length, m."""
        return self._length

    def curve(self, lam: ArrayLike, order: int = 0) -> np.ndarray:
        """Point or derivative ``d^order r / d lam^order`` at parameter values.

        Parameters
        ----------
        lam : float or array_like
            Curve parameter(s) in [0, 1].
        order : {0, 1, 2, 3}
            Derivative order.

        Returns
        -------
        numpy.ndarray
            Shape (2,) for scalar `lam`, (N, 2) for an array; m / unit^order.
        """
        if isinstance(order, bool) or order not in (0, 1, 2, 3):
            raise ArgumentError(f"derivative order must be 0, 1, 2 or 3, got {order!r}")
        lam_arr = self._check_lam(lam)
        coef = self._coef
        for _ in range(order):
            coef = coef[1:] * np.arange(1, coef.shape[0])[:, None]
        powers = lam_arr.reshape(-1, 1) ** np.arange(coef.shape[0])
        out = powers @ coef
        return out[0] if np.ndim(lam) == 0 else out

    def curvature(self, lam: ArrayLike) -> np.ndarray | float:
        """Signed curvature at parameter values, 1/m (positive turning left)."""
        lam_arr = self._check_lam(lam)
        kappa = kernels.frenet(self._coef, lam_arr)[3]
        return float(kappa[0]) if np.ndim(lam) == 0 else kappa

    def curvature_derivative(self, lam: ArrayLike) -> np.ndarray | float:
        """Derivative of curvature with respect to arc length, dkappa/ds, 1/m^2."""
        lam_arr = self._check_lam(lam)
        dk = kernels.frenet(self._coef, lam_arr)[4]
        return float(dk[0]) if np.ndim(lam) == 0 else dk

    def lam_at(self, s: ArrayLike) -> np.ndarray:
        """Curve parameters at arc lengths ``s`` in [0, length] (m)."""
        s_arr = np.atleast_1d(np.asarray(s, dtype=float))
        return kernels.lam_from_s(
            self._coef, self._lam_knots, self._s_knots, np.ascontiguousarray(s_arr),
            kernels.GL_NODES, kernels.GL_WEIGHTS,
        )

    def evaluate(self, s: ArrayLike):
        """x, y, heading, curvature, dkappa/ds at local arc lengths ``s`` (m).

        Returns five float arrays (m, m, rad, 1/m, 1/m^2).
        """
        lam = self.lam_at(s)
        return kernels.frenet(self._coef, lam)

    def parametric_speed_lower_bound(self) -> float:
        """A lower bound of |dr/dlam| over the curve, m (from the Bernstein
        coefficients of |dr/dlam|^2; cheap, and often close)."""
        return math.sqrt(max(float(kernels.speed_squared_lower_bound(self._points)), 0.0))

    def slowest_parametric_speed(self) -> tuple[float, float]:
        """The smallest |dr/dlam| over the curve (m) and the parameter where it is."""
        value, lam = kernels.slowest_speed_squared(self._coef)
        return math.sqrt(max(float(value), 0.0)), float(lam)

    def speed_critical_parameters(self) -> np.ndarray:
        """Curve parameters where the parametric speed |dr/dlam| has its
        extrema: 0, 1 and where d|dr/dlam|^2/dlam changes sign in (0, 1).

        Every local minimum of the parametric speed is among them; a
        near-cusp (a curvature spike far narrower than any sampling) is one.
        The curve is immutable, so they are found once (a search's corridor
        check and its step check both ask).
        """
        if self._critical is None:
            self._critical = kernels.speed_squared_critical(self._coef)[0]
        return self._critical.copy()

    def uniform_samples(self, n: int):
        """Local arc lengths of `n` equal steps over the curve (m) and
        :meth:`evaluate` there, as read-only arrays.

        The curve is immutable, so the last two step counts asked for are
        remembered: an optimiser that times many paths sharing this curve
        (at one step) evaluates it once.
        """
        got = self._uniform.get(n)
        if got is None:
            local = np.linspace(0.0, self._length, n + 1)
            got = (local, self.evaluate(local))
            for arr in (got[0], *got[1]):
                arr.setflags(write=False)
            if len(self._uniform) >= 2:
                self._uniform.pop(next(iter(self._uniform)))
            self._uniform[n] = got
        return got

    @staticmethod
    def _check_lam(lam: ArrayLike) -> np.ndarray:
        arr = as_samples(lam, "curve parameter lam")
        if arr.min() < 0.0 or arr.max() > 1.0:
            bad = float(arr[(arr < 0.0) | (arr > 1.0)][0])
            raise GeometryError(f"curve parameter lam must lie in [0, 1], got {bad!r}")
        return np.ascontiguousarray(arr)

    # End data used by Path to check joints.
    @property
    def start_point(self) -> np.ndarray:
        return self._points[0].copy()

    @property
    def end_point(self) -> np.ndarray:
        return self._points[5].copy()

    @property
    def start_heading(self) -> float:
        d = self._points[1] - self._points[0]
        return math.atan2(d[1], d[0])

    @property
    def end_heading(self) -> float:
        d = self._points[5] - self._points[4]
        return math.atan2(d[1], d[0])

    @property
    def start_curvature(self) -> float:
        return float(kernels.frenet(self._coef, np.zeros(1))[3][0])

    @property
    def end_curvature(self) -> float:
        return float(kernels.frenet(self._coef, np.ones(1))[3][0])

    def to_dict(self) -> dict:
        """The path-file form of this segment."""
        return {"type": "bezier", "control_points": self._points.tolist()}

    def __repr__(self) -> str:
        return f"QuinticBezier({self._points.tolist()!r})"


def bernstein_basis(lam: ArrayLike, degree: int = 5) -> np.ndarray:
    """The Bernstein polynomials of `degree` at the parameters `lam`, shape
    (N, degree + 1): ``bernstein_basis(lam) @ control_points`` are the
    curve's points there (paper eq. 8), for many curves sampled alike."""
    lam = np.asarray(lam, dtype=float).reshape(-1, 1)
    k = np.arange(degree + 1)[None, :]
    coef = np.array([math.comb(degree, i) for i in range(degree + 1)], dtype=float)[None, :]
    return coef * lam ** k * (1.0 - lam) ** (degree - k)


def dkappa0_for_zero_radial_jerk(kappa0: float, d1: float, v: float, a_t: float) -> float:
    """The start value of dkappa/dlam that makes the radial jerk zero at P0.

    From paper eq. (1c), ``j_R = 3 v a_T kappa + v^3 dkappa/ds``, which is
    zero for ``dkappa/ds = -3 a_T kappa / v^2``.  At P0 ``ds/dlam = 5 d1``,
    so the returned value (for :meth:`QuinticBezier.from_construction`'s
    ``dkappa0``) is ``-15 d1 a_T kappa0 / v^2``.

    Parameters
    ----------
    kappa0 : float
        Curvature at P0, 1/m.
    d1 : float
        Distance |P0 P1|, m (> 0).
    v : float
        Speed at P0, m/s (> 0).
    a_t : float
        Tangential acceleration at P0, m/s^2.

    Returns
    -------
    float
        ``dkappa/dlam`` at lam = 0, 1/m.
    """
    kappa0 = as_finite(kappa0, "kappa0")
    d1 = as_positive(d1, "d1", range_error=GeometryError)
    v = as_positive(v, "v", range_error=GeometryError)
    a_t = as_finite(a_t, "a_t")
    return -15.0 * d1 * a_t * kappa0 / (v * v)
