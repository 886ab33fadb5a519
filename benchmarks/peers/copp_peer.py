"""copp-py (COPP, Tsinghua): TOPP2-RA (speed/acceleration) and TOPP3-SOCP (jerk).

copp works in a = s'^2, b = s'', c = s'''/s' on stations s_k, with raw rows
  1st order: a <= a_max
  2nd order: f_a a + f_b b <= f_max
  3rd order: sqrt(a) (g_a a + g_b b + g_c c + g_d) <= g_max (linearised by copp
             around a reference profile, then solved as an LP/SOCP with Clarabel).
On a unit-speed planar path (v = s'):
  a_T = b, a_R = kappa a,
  j_T = v'' - kappa^2 v^3 = sqrt(a) (c - kappa^2 a),
  j_R = 3 kappa v a_T + kappa' v^3 = sqrt(a) (kappa' a + 3 kappa b),
so both ellipses map exactly onto raw rows; each ellipse becomes the inscribed
64-gon (as for toppra). a_max = v_max^2. Rest to rest.
TOPP3 follows copp's documented pattern: TOPP2-RA first, its profile becomes the
a_max ceiling and the linearisation reference, then one TOPP3-SOCP solve
(a second SCP round changes the travel time by < 1e-6 relative on these paths;
pass refinements=... to add rounds). Clarabel is run single-threaded
(max_threads=1), like mintraj, and to keep the shared machine's load low.
"""

from __future__ import annotations

import numpy as np

from .base import Outcome, Prepared, polygon
from .case import BenchLimits, Case

SIDES = 64


def version() -> str:
    from importlib.metadata import version as v

    return v("copp-py")


def _constraints(case: Case, lim: BenchLimits, sides: int):
    import copp_py as copp

    n = case.n
    cos_t, sin_t, g = polygon(sides)
    c = copp.Constraints(1, capacity=n)
    c.append_s(case.s)
    c.add_constraint_1st(np.full((n, 1), lim.v_max ** 2), 0)
    c.add_constraint_2nd((sin_t / lim.a_r_max)[None, :] * case.kappa[:, None],
                         np.tile(cos_t / lim.a_t_max, (n, 1)),
                         np.full((n, sides), g), 0)
    return c


def _topp2(copp, c, n: int) -> np.ndarray:
    prob = copp.solver.topp2_ra.Problem(c, idx_s_interval=(0, n - 1), a_boundary=(0.0, 0.0))
    return copp.solver.topp2_ra.solve(prob)


def prepare_topp2(case: Case, lim: BenchLimits, sides: int = SIDES) -> Prepared:
    import copp_py as copp

    s = case.s

    def run() -> Outcome:
        c = _constraints(case, lim, sides)
        a = _topp2(copp, c, case.n)
        t_final, _ = copp.interpolation.s_to_t_topp2(s, a)
        return Outcome(float(t_final), np.sqrt(np.maximum(a, 0.0)), jerk_limited=False)

    return Prepared(run, f"copp-py {version()} TOPP2-RA",
                    f"acceleration ellipse as inscribed {sides}-gon raw 2nd-order rows "
                    "on (b = a_T, kappa a = a_R); a <= v_max^2; no jerk limit")


def prepare_topp3(case: Case, lim: BenchLimits, sides: int = SIDES, jerk_sides: int = SIDES,
                  refinements: int = 0, solver: str = "topp3_socp") -> Prepared:
    import copp_py as copp

    s = case.s
    n = case.n
    kap = case.kappa[:, None]
    dkap = case.dkappa[:, None]
    cos_j, sin_j, g_j = polygon(jerk_sides)
    cos_j, sin_j = cos_j[None, :], sin_j[None, :]
    # rows cos_i j_T/j_Tmax + sin_i j_R/j_Rmax <= cos(pi/k), in copp's (a, b, c) form
    jerk_a = -cos_j / lim.j_t_max * kap ** 2 + sin_j / lim.j_r_max * dkap
    jerk_b = sin_j / lim.j_r_max * 3.0 * kap
    jerk_c = np.tile(cos_j / lim.j_t_max, (n, 1))
    jerk_d = np.zeros((n, jerk_sides))
    jerk_max = np.full((n, jerk_sides), g_j)
    module = getattr(copp.solver, solver)
    options = copp.clarabel.Options(clarabel_settings=copp.clarabel.Settings(max_threads=1))
    last = {}

    def run() -> Outcome:
        c = _constraints(case, lim, sides)
        a2 = _topp2(copp, c, n)
        c.add_constraint_3rd(jerk_a, jerk_b, jerk_c, jerk_d, jerk_max, 0)
        c.amax_substitute(a2, 0)
        lin, blin = a2, None
        for _ in range(1 + refinements):
            problem = module.Problem(c, lin, idx_s_start=0, a_boundary=(0.0, 0.0),
                                     b_boundary=(0.0, 0.0), num_stationary_max=1,
                                     b_linearization=blin)
            profile = module.solve(problem, options)
            lin, blin = profile.a, profile.b
        t_final, t_s = copp.interpolation.s_to_t_topp3(s, profile)
        last["exceed"] = c.exceed_topp3(profile)
        ex = last["exceed"]
        note = f"copp's own check exceed (1st, 2nd, 3rd order) = ({ex[0]:.1e}, {ex[1]:.1e}, {ex[2]:.1e})"
        v = np.sqrt(np.maximum(profile.a, 0.0))
        return Outcome(float(t_final), v, jerk_limited=True, note=note,
                       knots=(t_s, s, v, profile.b))

    return Prepared(run, f"copp-py {version()} {solver.upper().replace('_', '-')}",
                    f"both ellipses as inscribed {sides}-gon / {jerk_sides}-gon raw rows "
                    "(exact a_T, a_R, j_T, j_R of a unit-speed path); a <= v_max^2; "
                    f"TOPP2-RA seed + {1 + refinements} linearised solve(s), Clarabel 1 thread")
