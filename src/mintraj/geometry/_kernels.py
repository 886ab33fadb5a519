"""Compiled kernels for polynomial curves in the power basis.

A planar curve of degree 5 is stored as ``coef`` of shape (6, 2) with
``r(lam) = sum_i coef[i] * lam**i``.  Arc length is integrated with composite
Gauss-Legendre quadrature; the arc-length inverse uses Newton's method on the
exact integral, so sampling by arc length is accurate to rounding.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(10)
GL_NODES = np.ascontiguousarray(_GL_NODES)
GL_WEIGHTS = np.ascontiguousarray(_GL_WEIGHTS)


@njit(cache=True)
def _derivs(coef, lam):
    """Point and first three derivatives w.r.t. lam at one parameter value."""
    x0 = 0.0
    y0 = 0.0
    x1 = 0.0
    y1 = 0.0
    x2 = 0.0
    y2 = 0.0
    x3 = 0.0
    y3 = 0.0
    # Horner's scheme for the polynomial and its derivatives.
    for i in range(5, -1, -1):
        x3 = x3 * lam + 3.0 * x2
        y3 = y3 * lam + 3.0 * y2
        x2 = x2 * lam + 2.0 * x1
        y2 = y2 * lam + 2.0 * y1
        x1 = x1 * lam + x0
        y1 = y1 * lam + y0
        x0 = x0 * lam + coef[i, 0]
        y0 = y0 * lam + coef[i, 1]
    return x0, y0, x1, y1, x2, y2, x3, y3


@njit(cache=True)
def speed(coef, lam):
    """|dr/dlam| at one parameter value."""
    x1 = 0.0
    y1 = 0.0
    for i in range(5, 0, -1):
        x1 = x1 * lam + i * coef[i, 0]
        y1 = y1 * lam + i * coef[i, 1]
    return np.sqrt(x1 * x1 + y1 * y1)


@njit(cache=True)
def _integral(coef, a, b, nodes, weights):
    half = 0.5 * (b - a)
    mid = 0.5 * (b + a)
    total = 0.0
    for k in range(nodes.shape[0]):
        total += weights[k] * speed(coef, mid + half * nodes[k])
    return total * half


@njit(cache=True)
def adaptive_arclength_table(coef, rtol, max_depth, nodes, weights):
    """Cumulative arc length at adaptively chosen parameter knots.

    A panel is split in two until its Gauss-Legendre value and the sum over
    its halves agree to ``rtol`` times the curve's length, weighted by the
    panel's width; near-cusps (|dr/dlam| close to zero) get small panels
    where uniform panels would converge slowly.
    """
    estimate = 0.0
    for k in range(8):
        estimate += _integral(coef, k / 8.0, (k + 1) / 8.0, nodes, weights)
    lam_out = [0.0]
    s_out = [0.0]
    # Stack of panels (a, b, depth); the left half is popped first, so the
    # panels are accepted in order of increasing parameter.
    stack_a = [0.0]
    stack_b = [1.0]
    stack_d = [0]
    while len(stack_a) > 0:
        a = stack_a.pop()
        b = stack_b.pop()
        d = stack_d.pop()
        m = 0.5 * (a + b)
        whole = _integral(coef, a, b, nodes, weights)
        halves = _integral(coef, a, m, nodes, weights) + _integral(coef, m, b, nodes, weights)
        if abs(whole - halves) <= rtol * estimate * (b - a) or d >= max_depth:
            lam_out.append(b)
            s_out.append(s_out[-1] + halves)
        else:
            stack_a.append(m)
            stack_b.append(b)
            stack_d.append(d + 1)
            stack_a.append(a)
            stack_b.append(m)
            stack_d.append(d + 1)
    return np.array(lam_out), np.array(s_out)


@njit(cache=True)
def lam_from_s(coef, lam_knots, s_knots, s_query, nodes, weights):
    """Parameter values at which the curve has the given arc lengths."""
    n = s_query.shape[0]
    out = np.empty(n)
    last = s_knots.shape[0] - 1
    for q in range(n):
        s = s_query[q]
        if s <= 0.0:
            out[q] = 0.0
            continue
        if s >= s_knots[last]:
            out[q] = 1.0
            continue
        k = np.searchsorted(s_knots, s) - 1
        if k < 0:
            k = 0
        if k >= last:
            k = last - 1
        a = lam_knots[k]
        b = lam_knots[k + 1]
        sa = s_knots[k]
        sb = s_knots[k + 1]
        lam = a + (b - a) * (s - sa) / (sb - sa) if sb > sa else a
        for _ in range(30):
            f = sa + _integral(coef, a, lam, nodes, weights) - s
            df = speed(coef, lam)
            if df <= 0.0:
                break
            step = f / df
            new = lam - step
            # Keep the iterate inside the bracketing panel.
            if new < a:
                new = 0.5 * (a + lam)
            elif new > b:
                new = 0.5 * (b + lam)
            lam = new
            if abs(step) < 1e-15:
                break
        out[q] = lam
    return out


@njit(cache=True)
def frenet(coef, lam):
    """x, y, heading, curvature and d(curvature)/ds at parameter values."""
    n = lam.shape[0]
    x = np.empty(n)
    y = np.empty(n)
    heading = np.empty(n)
    kappa = np.empty(n)
    dkappa = np.empty(n)
    for q in range(n):
        x0, y0, x1, y1, x2, y2, x3, y3 = _derivs(coef, lam[q])
        sp2 = x1 * x1 + y1 * y1
        sp = np.sqrt(sp2)
        cross = x1 * y2 - y1 * x2
        x[q] = x0
        y[q] = y0
        heading[q] = np.arctan2(y1, x1)
        kappa[q] = cross / (sp2 * sp)
        dk_dlam = (x1 * y3 - y1 * x3) / (sp2 * sp) - 3.0 * cross * (
            x1 * x2 + y1 * y2
        ) / (sp2 * sp2 * sp)
        dkappa[q] = dk_dlam / sp
    return x, y, heading, kappa, dkappa


def speed_squared_critical(coef):
    """Where |dr/dlam|^2 may have its extrema over lam in [0, 1], and its
    values there: (lam, value) arrays, the ends 0 and 1 first, then the real
    roots in (0, 1) of its derivative (|imaginary part| < 1e-9 counts as real).

    |dr/dlam|^2 is a polynomial of degree 8, so every local minimum of the
    parametric speed (a near-cusp is one) is among these points.

    Plain numpy on purpose: numba's np.roots and its LAPACK eigenvalue call
    were the largest geometry kernel of a first run (about 4 s of compiling),
    for a call of about 30 microseconds made once per curve.
    """
    coef = np.asarray(coef, dtype=np.float64)
    d = coef[1:6] * np.arange(1.0, 6.0)[:, None]
    sp = np.zeros(9)
    for i in range(5):
        sp[i:i + 5] += d[i, 0] * d[:, 0] + d[i, 1] * d[:, 1]
    # derivative, highest power first (np.roots' order)
    dsp = (sp[1:] * np.arange(1.0, 9.0))[::-1]
    lam = [0.0, 1.0]
    val = [sp[0], float(sp.sum())]
    if np.any(dsp != 0.0):
        for r in np.roots(dsp):
            if abs(r.imag) < 1e-9 and 0.0 < r.real < 1.0:
                x = float(r.real)
                v = 0.0
                for c in sp[::-1]:
                    v = v * x + c
                lam.append(x)
                val.append(v)
    return np.array(lam), np.array(val)


def slowest_speed_squared(coef):
    """Smallest |dr/dlam|^2 over lam in [0, 1], and where: (value, lam)
    (the first of the smallest of :func:`speed_squared_critical`).

    Plain Python, as speed_squared_critical is."""
    lam, val = speed_squared_critical(coef)
    k = 0
    for i in range(1, lam.shape[0]):
        if val[i] < val[k]:
            k = i
    return val[k], lam[k]


@njit(cache=True)
def speed_squared_lower_bound(points):
    """A lower bound of |dr/dlam|^2 over lam in [0, 1] for control points
    P0..P5: the smallest Bernstein coefficient of |dr/dlam|^2 (degree 8; the
    polynomial lies in the convex hull of its coefficients).

    The hodograph is ``sum_i B_{i,4} Q_i`` with ``Q_i = 5 (P_{i+1} - P_i)``,
    so |dr/dlam|^2 has the coefficients
    ``c_k = sum_{i+j=k} C(4,i) C(4,j) / C(8,k) Q_i . Q_j``.
    """
    q = np.empty((5, 2))
    for i in range(5):
        q[i, 0] = 5.0 * (points[i + 1, 0] - points[i, 0])
        q[i, 1] = 5.0 * (points[i + 1, 1] - points[i, 1])
    binom4 = (1.0, 4.0, 6.0, 4.0, 1.0)
    binom8 = (1.0, 8.0, 28.0, 56.0, 70.0, 56.0, 28.0, 8.0, 1.0)
    lowest = np.inf
    for k in range(9):
        c = 0.0
        for i in range(max(0, k - 4), min(4, k) + 1):
            j = k - i
            c += binom4[i] * binom4[j] * (q[i, 0] * q[j, 0] + q[i, 1] * q[j, 1])
        c /= binom8[k]
        if c < lowest:
            lowest = c
    return lowest
