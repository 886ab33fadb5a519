"""Compiled proof that a profile keeps its limits over the continuous motion.

The profile's pieces have a constant input ``u = d2v/dt2``; within a piece
v(t) is quadratic, a(t) linear and s(t) cubic, and between two samples the
curvature is the cubic Hermite interpolant of the sampled kappa and
dkappa/ds (the one the kernels plan with).  :func:`piece_bounds` splits every
piece where it crosses a sample and bounds the speed, the acceleration
ellipse and the jerk ellipse over each part:

- the speed exactly (the vertex of a quadratic);
- each ellipse value f by the mean-value bound
  ``max f <= (f(t_a) + f(t_b) + D (t_b - t_a)) / 2`` with ``D >= |df/dt|``
  over the part from interval arithmetic on exact ranges of v, a, kappa,
  dkappa/ds and d2kappa/ds2 there (and by the plain interval bound of f,
  whichever is lower).  Where the bound exceeds the limit, the part is
  bisected, at most _MAX_DEPTH times, so the bound tightens quadratically.

These are upper bounds, not samples: a profile whose bounds are within the
limits keeps them at every instant.  Kept apart from ``_kernels`` so that its
numba cache is independent.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._kernels import _advance, time_for_distance

# Bisections of one part of a piece before its bound is taken as it is
# (2^_MAX_DEPTH sub-parts at most; near the limits a few levels suffice).
_MAX_DEPTH = 10


@njit(cache=True, error_model="numpy")
def _mul(alo, ahi, blo, bhi):
    p1 = alo * blo
    p2 = alo * bhi
    p3 = ahi * blo
    p4 = ahi * bhi
    return min(min(p1, p2), min(p3, p4)), max(max(p1, p2), max(p3, p4))


@njit(cache=True, error_model="numpy")
def _sqr(lo, hi):
    if lo >= 0.0:
        return lo * lo, hi * hi
    if hi <= 0.0:
        return hi * hi, lo * lo
    return 0.0, max(lo * lo, hi * hi)


@njit(cache=True, error_model="numpy")
def _scale(c, lo, hi):
    if c >= 0.0:
        return c * lo, c * hi
    return c * hi, c * lo


@njit(cache=True, error_model="numpy")
def _hermite(k0, k1, d0, d1, h):
    """Coefficients of the Hermite curvature on one sample interval in
    x = (s - S_i) / h: kappa = c0 + c1 x + c2 x^2 + c3 x^3."""
    c0 = k0
    c1 = h * d0
    c2 = 3.0 * (k1 - k0) - h * (2.0 * d0 + d1)
    c3 = 2.0 * (k0 - k1) + h * (d0 + d1)
    return c0, c1, c2, c3


@njit(cache=True, error_model="numpy")
def _cubic_range(c0, c1, c2, c3, xa, xb):
    """Exact range of c0 + c1 x + c2 x^2 + c3 x^3 on [xa, xb]."""
    fa = c0 + xa * (c1 + xa * (c2 + xa * c3))
    fb = c0 + xb * (c1 + xb * (c2 + xb * c3))
    lo = min(fa, fb)
    hi = max(fa, fb)
    # critical points: c1 + 2 c2 x + 3 c3 x^2 = 0
    A = 3.0 * c3
    B = 2.0 * c2
    C = c1
    if A != 0.0:
        disc = B * B - 4.0 * A * C
        if disc >= 0.0:
            sq = math.sqrt(disc)
            for r in ((-B - sq) / (2.0 * A), (-B + sq) / (2.0 * A)):
                if xa < r < xb:
                    f = c0 + r * (c1 + r * (c2 + r * c3))
                    lo = min(lo, f)
                    hi = max(hi, f)
    elif B != 0.0:
        r = -C / B
        if xa < r < xb:
            f = c0 + r * (c1 + r * (c2 + r * c3))
            lo = min(lo, f)
            hi = max(hi, f)
    return lo, hi


@njit(cache=True, error_model="numpy")
def _quad_range(c0, c1, c2, xa, xb):
    """Exact range of c0 + c1 x + c2 x^2 on [xa, xb]."""
    fa = c0 + xa * (c1 + xa * c2)
    fb = c0 + xb * (c1 + xb * c2)
    lo = min(fa, fb)
    hi = max(fa, fb)
    if c2 != 0.0:
        r = -c1 / (2.0 * c2)
        if xa < r < xb:
            f = c0 + r * (c1 + r * c2)
            lo = min(lo, f)
            hi = max(hi, f)
    return lo, hi


@njit(cache=True, error_model="numpy")
def _state(s0, v0, a0, u, tau):
    ds, v, a = _advance(v0, a0, u, tau)
    return s0 + ds, v, a


@njit(cache=True, error_model="numpy")
def _values(x, c0, c1, c2, c3, hs, v, a, u, lim):
    """Acceleration- and jerk-ellipse values at one instant."""
    a_t, a_r, j_r, j_t = lim[1], lim[2], lim[3], lim[4]
    if x < 0.0:
        x = 0.0
    elif x > 1.0:
        x = 1.0
    k = c0 + x * (c1 + x * (c2 + x * c3))
    dk = (c1 + x * (2.0 * c2 + 3.0 * x * c3)) / hs
    v2 = v * v
    v3 = v2 * v
    ea = (v2 * k / a_r) ** 2 + (a / a_t) ** 2
    jt = u - v3 * k * k
    jr = 3.0 * v * a * k + v3 * dk
    ej = (jt / j_t) ** 2 + (jr / j_r) ** 2
    return ea, ej


@njit(cache=True, error_model="numpy")
def _part_bound(S0, hs, c0, c1, c2, c3, s0, v0, a0, u, ta, tb, lim):
    """Upper bounds of (accel ellipse, jerk ellipse) over [ta, tb] of a piece
    inside one sample interval (origin S0, length hs)."""
    a_t, a_r, j_r, j_t = lim[1], lim[2], lim[3], lim[4]
    sa, va, aa = _state(s0, v0, a0, u, ta)
    sb, vb, ab = _state(s0, v0, a0, u, tb)
    xa = min(max((sa - S0) / hs, 0.0), 1.0)
    xb = min(max((sb - S0) / hs, 0.0), 1.0)
    if xb < xa:
        xa, xb = xb, xa
    ea_a, ej_a = _values(xa, c0, c1, c2, c3, hs, va, aa, u, lim)
    ea_b, ej_b = _values(xb, c0, c1, c2, c3, hs, vb, ab, u, lim)
    # exact ranges over the part
    vlo = min(va, vb)
    vhi = max(va, vb)
    if u != 0.0:
        tp = -a0 / u
        if ta < tp < tb:
            _, vp, _ = _state(s0, v0, a0, u, tp)
            vlo = min(vlo, vp)
            vhi = max(vhi, vp)
    alo = min(aa, ab)
    ahi = max(aa, ab)
    klo, khi = _cubic_range(c0, c1, c2, c3, xa, xb)
    dlo, dhi = _quad_range(c1 / hs, 2.0 * c2 / hs, 3.0 * c3 / hs, xa, xb)
    ddlo = (2.0 * c2 + 6.0 * c3 * xa) / (hs * hs)
    ddhi = (2.0 * c2 + 6.0 * c3 * xb) / (hs * hs)
    if ddlo > ddhi:
        ddlo, ddhi = ddhi, ddlo
    v2lo, v2hi = _sqr(vlo, vhi)
    v3lo, v3hi = _mul(v2lo, v2hi, vlo, vhi)
    v4lo, v4hi = _sqr(v2lo, v2hi)
    # acceleration ellipse: (a_R / a_r)^2 + (a / a_t)^2, a_R = v^2 kappa
    arlo, arhi = _mul(v2lo, v2hi, klo, khi)
    pa_lo, pa_hi = _sqr(arlo / a_r, arhi / a_r)
    qa_lo, qa_hi = _sqr(alo / a_t, ahi / a_t)
    plain_a = pa_hi + qa_hi
    # d a_R / dt = 2 v a kappa + v^3 dkappa
    x1lo, x1hi = _mul(vlo, vhi, alo, ahi)
    x1lo, x1hi = _mul(x1lo, x1hi, klo, khi)
    x2lo, x2hi = _mul(v3lo, v3hi, dlo, dhi)
    darlo = 2.0 * x1lo + x2lo
    darhi = 2.0 * x1hi + x2hi
    y1lo, y1hi = _mul(arlo, arhi, darlo, darhi)
    y2lo, y2hi = _scale(u, alo, ahi)
    dea_lo = 2.0 * y1lo / (a_r * a_r) + 2.0 * y2lo / (a_t * a_t)
    dea_hi = 2.0 * y1hi / (a_r * a_r) + 2.0 * y2hi / (a_t * a_t)
    D = max(abs(dea_lo), abs(dea_hi))
    w = tb - ta
    bound_a = min(plain_a, 0.5 * (ea_a + ea_b + D * w))
    # jerk ellipse: j_T = u - v^3 kappa^2, j_R = 3 v a kappa + v^3 dkappa
    k2lo, k2hi = _sqr(klo, khi)
    z1lo, z1hi = _mul(v3lo, v3hi, k2lo, k2hi)
    jtlo = u - z1hi
    jthi = u - z1lo
    jrlo = 3.0 * x1lo + x2lo
    jrhi = 3.0 * x1hi + x2hi
    pj_lo, pj_hi = _sqr(jtlo / j_t, jthi / j_t)
    qj_lo, qj_hi = _sqr(jrlo / j_r, jrhi / j_r)
    plain_j = pj_hi + qj_hi
    # d j_T / dt = -3 v^2 a kappa^2 - 2 v^4 kappa dkappa
    w1lo, w1hi = _mul(v2lo, v2hi, alo, ahi)
    w1lo, w1hi = _mul(w1lo, w1hi, k2lo, k2hi)
    w2lo, w2hi = _mul(v4lo, v4hi, klo, khi)
    w2lo, w2hi = _mul(w2lo, w2hi, dlo, dhi)
    djtlo = -3.0 * w1hi - 2.0 * w2hi
    djthi = -3.0 * w1lo - 2.0 * w2lo
    # d j_R / dt = 3 a^2 kappa + 3 u v kappa + 6 v^2 a dkappa + v^4 d2kappa
    a2lo, a2hi = _sqr(alo, ahi)
    r1lo, r1hi = _mul(a2lo, a2hi, klo, khi)
    r2lo, r2hi = _mul(vlo, vhi, klo, khi)
    r2lo, r2hi = _scale(u, r2lo, r2hi)
    r3lo, r3hi = _mul(v2lo, v2hi, alo, ahi)
    r3lo, r3hi = _mul(r3lo, r3hi, dlo, dhi)
    r4lo, r4hi = _mul(v4lo, v4hi, ddlo, ddhi)
    djrlo = 3.0 * r1lo + 3.0 * r2lo + 6.0 * r3lo + r4lo
    djrhi = 3.0 * r1hi + 3.0 * r2hi + 6.0 * r3hi + r4hi
    e1lo, e1hi = _mul(jtlo, jthi, djtlo, djthi)
    e2lo, e2hi = _mul(jrlo, jrhi, djrlo, djrhi)
    dej_lo = 2.0 * e1lo / (j_t * j_t) + 2.0 * e2lo / (j_r * j_r)
    dej_hi = 2.0 * e1hi / (j_t * j_t) + 2.0 * e2hi / (j_r * j_r)
    D = max(abs(dej_lo), abs(dej_hi))
    bound_j = min(plain_j, 0.5 * (ej_a + ej_b + D * w))
    return bound_a, bound_j, vhi


@njit("UniTuple(float64, 2)(float64[::1], float64[::1], float64[::1], float64[::1], float64[::1], "
      "float64[::1], float64[::1], float64[::1], float64[::1], float64[::1], float64[::1], float64)",
      cache=True, error_model="numpy")
def piece_bounds(S, kappa, dkappa, knot_t, knot_s, knot_v, knot_a, lim, e_v, e_a, e_j, target):
    """Upper bounds of the normalised speed and ellipse values.

    Parameters
    ----------
    S, kappa, dkappa : arrays (n,)
        Samples: arc length (m), curvature (1/m), dkappa/ds (1/m^2).
    knot_t, knot_s, knot_v, knot_a : arrays (m,)
        Knots: time (s), arc length (m), speed (m/s), acceleration (m/s^2);
        the input is constant between two knots.
    lim : array (5,)
        v_max, a_t_max, a_r_max, j_r_max, j_t_max (the user's limits).
    e_v, e_a, e_j : arrays (n,), output
        Per sample interval (index of its left sample): upper bounds of
        v / v_max and of the squared acceleration- and jerk-ellipse values
        over all motion inside it.
    target : float
        Squared ellipse value a bound should prove; parts whose bound is
        above it are bisected (up to _MAX_DEPTH times) to tighten it.

    Returns
    -------
    worst, worst_speed : float
        The largest ellipse bound and the largest v / v_max bound.
    """
    n = S.shape[0]
    m = knot_t.shape[0]
    v_max = lim[0]
    for q in range(n):
        e_v[q] = 0.0
        e_a[q] = 0.0
        e_j[q] = 0.0
    worst = 0.0
    worst_v = 0.0
    stack_a = np.empty(_MAX_DEPTH + 2)
    stack_b = np.empty(_MAX_DEPTH + 2)
    stack_d = np.empty(_MAX_DEPTH + 2, dtype=np.int64)
    i = 0
    for p in range(m - 1):
        h = knot_t[p + 1] - knot_t[p]
        if not h > 0.0:
            continue
        s0 = knot_s[p]
        v0 = knot_v[p]
        a0 = knot_a[p]
        u = (knot_a[p + 1] - a0) / h
        while i > 0 and s0 < S[i]:
            i -= 1
        while i < n - 2 and s0 >= S[i + 1]:
            i += 1
        ta = 0.0
        while True:
            tb = h
            last = True
            # most pieces end at or before the next sample (no root to find)
            if i < n - 2 and knot_s[p + 1] > S[i + 1]:
                tc = time_for_distance(v0, a0, u, S[i + 1] - s0)
                if 0.0 <= tc < h:
                    tb = tc
                    last = False
            hs = S[i + 1] - S[i]
            c0, c1, c2, c3 = _hermite(kappa[i], kappa[i + 1], dkappa[i], dkappa[i + 1], hs)
            top = 0
            stack_a[0] = ta
            stack_b[0] = tb
            stack_d[0] = 0
            top = 1
            while top > 0:
                top -= 1
                pa = stack_a[top]
                pb = stack_b[top]
                depth = stack_d[top]
                ba, bj, vh = _part_bound(S[i], hs, c0, c1, c2, c3, s0, v0, a0, u, pa, pb, lim)
                if max(ba, bj) > target and depth < _MAX_DEPTH and pb > pa:
                    mid = 0.5 * (pa + pb)
                    stack_a[top] = mid
                    stack_b[top] = pb
                    stack_d[top] = depth + 1
                    stack_a[top + 1] = pa
                    stack_b[top + 1] = mid
                    stack_d[top + 1] = depth + 1
                    top += 2
                    continue
                ev = vh / v_max
                if ev > e_v[i]:
                    e_v[i] = ev
                if ba > e_a[i]:
                    e_a[i] = ba
                if bj > e_j[i]:
                    e_j[i] = bj
                if ev > worst_v:
                    worst_v = ev
                if ba > worst:
                    worst = ba
                if bj > worst:
                    worst = bj
            if last:
                break
            ta = tb
            i += 1
    return worst, worst_v
