"""What every solver adapter returns, and one limit check applied to all of them."""

from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

from .case import BenchLimits, Case


@dataclasses.dataclass
class Outcome:
    """Result of one solver call on one case.

    duration: travel time in s, as the solver's own time law gives it.
    v: speed (m/s) at the case's samples s (for the common limit check).
    jerk_limited: whether the solver bounds jerk at all.
    note: anything the reader must know about this result.
    """

    duration: float
    v: np.ndarray | None
    jerk_limited: bool
    note: str = ""
    knots: tuple | None = None  # (t, s, v, a_T) of a solver with continuous acceleration


@dataclasses.dataclass
class Prepared:
    """A solver bound to one case and one set of limits.

    ``run`` is the timed call: from the case's arrays to a speed profile and its
    travel time. Work that does not depend on the profile problem (imports,
    building a geometric path object that the solver only carries along) is done
    before, in the adapter's ``prepare``.
    """

    run: Callable[[], Outcome]
    label: str
    mapping: str
    quality: Callable[[], Outcome] | None = None  # untimed call adding checks to the note


def accel_ellipse_on_grid(case: Case, v: np.ndarray, lim: BenchLimits) -> float:
    """Largest (a_R/a_Rmax)^2 + (a_T/a_Tmax)^2 at the samples, and the speed ratio.

    For solvers whose acceleration is piecewise constant in s (toppra, TPH,
    copp's TOPP2: v^2 linear between samples): a_T of each interval is evaluated
    at both ends of the interval with a_R = kappa v^2 there. Returns
    max(ellipse, (v/v_max)^2), so one number over 1 means some limit is exceeded
    on the grid.
    """
    v = np.asarray(v, dtype=np.float64)
    w = v * v
    ds = np.diff(case.s)
    at = np.diff(w) / (2.0 * ds)
    ar0 = case.kappa[:-1] * w[:-1]
    ar1 = case.kappa[1:] * w[1:]
    e0 = (ar0 / lim.a_r_max) ** 2 + (at / lim.a_t_max) ** 2
    e1 = (ar1 / lim.a_r_max) ** 2 + (at / lim.a_t_max) ** 2
    return float(max(e0.max(), e1.max(), (v.max() / lim.v_max) ** 2))


def knot_checks(case: Case, knots, lim: BenchLimits) -> tuple[float, float]:
    """Largest acceleration-ellipse and jerk-ellipse values at a solver's own knots.

    knots = (t, s, v, a_T) arrays: the time law as the solver computed it
    (mintraj's Trajectory knots, copp TOPP3's stations with their arrival times).
    kappa and kappa' are interpolated at the knots' s. The acceleration ellipse
    is evaluated at the knots; for the jerk, dv'/dt on each knot interval is the
    finite difference (a_T,k+1 - a_T,k) / (t_k+1 - t_k), and
    j_T = dv'/dt - kappa^2 v^3, j_R = 3 kappa v a_T + kappa' v^3 are evaluated
    at both ends of the interval. A finite-difference estimate, in time, so a
    jerk-limited start from rest is resolved as finely as the solver's knots.
    Returns (max accel ellipse incl. (v/v_max)^2, max jerk ellipse).
    """
    t, s, v, a = (np.asarray(x, dtype=np.float64) for x in knots)
    kap = np.interp(s, case.s, case.kappa)
    dk = np.interp(s, case.s, case.dkappa)
    acc = (kap * v * v / lim.a_r_max) ** 2 + (a / lim.a_t_max) ** 2
    acc_worst = float(max(acc.max(), (v.max() / lim.v_max) ** 2))
    dt = np.diff(t)
    keep = dt > 0.0
    vdd = np.diff(a)[keep] / dt[keep]
    jerk_worst = 0.0
    for idx in (slice(0, -1), slice(1, None)):
        vv, aa, kk, dd = v[idx][keep], a[idx][keep], kap[idx][keep], dk[idx][keep]
        jt = vdd - kk * kk * vv ** 3
        jr = 3.0 * kk * vv * aa + dd * vv ** 3
        jerk_worst = max(jerk_worst, float(((jt / lim.j_t_max) ** 2 + (jr / lim.j_r_max) ** 2).max()))
    return acc_worst, jerk_worst


def trapezoid_time(s: np.ndarray, v: np.ndarray) -> float:
    """Travel time of a v(s) profile with v^2 linear in s between samples:
    dt = 2 ds / (v_k + v_{k+1}), exact for that model (also when v_k = 0)."""
    denom = v[1:] + v[:-1]
    if np.any(denom <= 0.0):
        raise ValueError("speed profile stops inside the path")
    return float(np.sum(2.0 * np.diff(s) / denom))


def polygon(k: int) -> tuple[np.ndarray, np.ndarray, float]:
    """The ellipse as a k-sided polygon in normalised coordinates (x/x_max, y/y_max).

    Rows cos(t_i) X + sin(t_i) Y <= cos(pi/k) with t_i = 2 pi i / k: the polygon
    inscribed in the unit circle, so anything it admits respects the ellipse;
    it cuts at most 1 - cos(pi/k) (0.12 % for k = 64) off the ellipse's radius.
    """
    t = 2.0 * np.pi * np.arange(k) / k
    return np.cos(t), np.sin(t), float(np.cos(np.pi / k))
