"""toppra (TOPP-RA, reachability analysis): speed and acceleration only.

Mapping: one canonical linear constraint in toppra's own form
``a_i u + b_i x + c_i = w, F w <= g`` with u = s'' (= a_T) and x = s'^2 (= v^2),
so w = (a_T, a_R) = (u, kappa_i x). F is the acceleration ellipse as the inscribed
64-sided polygon in (a_T/a_Tmax, a_R/a_Rmax) and x is bounded by v_max^2. This is
exact kinematics of a unit-speed planar path (a_R = kappa v^2), with the ellipse
replaced by the polygon. Discretisation: toppra's default collocation on the
case's samples; seidel LP solver (toppra's fastest). No jerk limit exists in toppra.
"""

from __future__ import annotations

import logging

import numpy as np

from .base import Outcome, Prepared, polygon, trapezoid_time
from .case import BenchLimits, Case

SIDES = 64


def version() -> str:
    from importlib.metadata import version as v

    return v("toppra")


def prepare(case: Case, lim: BenchLimits, sides: int = SIDES,
            interpolation: bool = False) -> Prepared:
    """interpolation=False: toppra's default collocation (constraints at each grid
    point with that stage's u); True: its interpolation discretisation (each
    stage's u also checked at the next grid point, feasible at both ends)."""
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as tc

    logging.getLogger("toppra").setLevel(logging.WARNING)

    class EllipsePolygon(tc.LinearConstraint):
        def __init__(self, kappa: np.ndarray) -> None:
            super().__init__()
            self.identical = True  # F and g are the same at every grid point
            if interpolation:
                self.discretization_type = tc.DiscretizationType.Interpolation
            cos_t, sin_t, g = polygon(sides)
            self._F = np.column_stack([cos_t / lim.a_t_max, sin_t / lim.a_r_max])
            self._g = np.full(sides, g)
            self._kappa = kappa

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            n = len(gridpoints)
            a = np.zeros((n, 2))
            a[:, 0] = 1.0
            b = np.zeros((n, 2))
            b[:, 1] = self._kappa
            c = np.zeros((n, 2))
            xbound = np.zeros((n, 2))
            xbound[:, 1] = lim.v_max ** 2
            if interpolation:
                a, b, c, F, g, _, _ = tc.canlinear_colloc_to_interpolate(
                    a, b, c, self._F, self._g, None, None, gridpoints, identical=True)
                return a, b, c, F, g, None, xbound
            return a, b, c, self._F, self._g, None, xbound

    # toppra wants a geometric path object; the constraint above needs only kappa,
    # so the path only carries the gridpoints' range.
    geo = toppra.SplineInterpolator(case.s, np.column_stack([case.x, case.y]))
    s = case.s
    kappa = case.kappa

    def run() -> Outcome:
        inst = algo.TOPPRA([EllipsePolygon(kappa)], geo, gridpoints=s, solver_wrapper="seidel")
        sdd, sd, _ = inst.compute_parameterization(0.0, 0.0)
        if sd is None:
            raise RuntimeError("toppra found no parameterization")
        return Outcome(trapezoid_time(s, sd), sd, jerk_limited=False)

    scheme = "interpolation" if interpolation else "collocation"
    return Prepared(run, f"toppra {version()} (TOPP-RA, seidel, {scheme})",
                    f"acceleration ellipse as inscribed {sides}-gon linear constraint on "
                    f"(a_T, a_R = kappa v^2); v <= v_max; {scheme} discretisation; no jerk limit")
