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
    a_t: np.ndarray | None = None  # tangential acceleration at the samples, if the solver has one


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


def accel_ellipse_on_grid(case: Case, v: np.ndarray, lim: BenchLimits,
                          a_t: np.ndarray | None = None) -> float:
    """Largest (a_R/a_Rmax)^2 + (a_T/a_Tmax)^2 at the samples, and the speed ratio.

    The same check for every solver. For solvers whose acceleration is piecewise
    constant in s (toppra, TPH, copp's TOPP2: v^2 linear between samples), a_T of
    each interval is evaluated at both ends of the interval with a_R = kappa v^2
    there. For solvers with continuous acceleration (mintraj, copp's TOPP3) their
    own a_T at the samples is used. Returns max(ellipse, (v/v_max)^2), so one
    number over 1 means some limit is exceeded on the grid.
    """
    v = np.asarray(v, dtype=np.float64)
    w = v * v
    if a_t is not None:
        e = (case.kappa * w / lim.a_r_max) ** 2 + (np.asarray(a_t) / lim.a_t_max) ** 2
        return float(max(e.max(), (v.max() / lim.v_max) ** 2))
    ds = np.diff(case.s)
    at = np.diff(w) / (2.0 * ds)
    ar0 = case.kappa[:-1] * w[:-1]
    ar1 = case.kappa[1:] * w[1:]
    e0 = (ar0 / lim.a_r_max) ** 2 + (at / lim.a_t_max) ** 2
    e1 = (ar1 / lim.a_r_max) ** 2 + (at / lim.a_t_max) ** 2
    return float(max(e0.max(), e1.max(), (v.max() / lim.v_max) ** 2))


def jerk_ellipse_on_grid(case: Case, v: np.ndarray, a_t: np.ndarray, lim: BenchLimits) -> float:
    """Largest (j_R/j_Rmax)^2 + (j_T/j_Tmax)^2 at the samples, by finite differences in s.

    For solvers with a tangential acceleration a_T at the samples (mintraj,
    copp's TOPP3): dv'/dt = v da_T/ds from each interval's slope of a_T (copp's
    c = db/ds, constant on an interval), evaluated at both ends of the interval
    with j_T = v (da_T/ds) - kappa^2 v^3 and j_R = 3 kappa v a_T + kappa' v^3.
    """
    v = np.asarray(v, dtype=np.float64)
    a_t = np.asarray(a_t, dtype=np.float64)
    slope = np.diff(a_t) / np.diff(case.s)
    worst = 0.0
    for idx in (slice(0, -1), slice(1, None)):
        vv, aa, kk, dk = v[idx], a_t[idx], case.kappa[idx], case.dkappa[idx]
        jt = vv * slope - kk * kk * vv ** 3
        jr = 3.0 * kk * vv * aa + dk * vv ** 3
        worst = max(worst, float(((jt / lim.j_t_max) ** 2 + (jr / lim.j_r_max) ** 2).max()))
    return worst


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
