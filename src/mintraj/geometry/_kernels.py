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


# Depth of the subdivision that isolates sign changes (an interval of 2^-48
# in lam, far below any sampling): an interval that narrow still showing
# several changes (a cluster of roots, or rounding where the polynomial
# touches zero) is reported by its middle.
_ROOT_DEPTH = 48


@njit(cache=True)
def _horner(c, x):
    """Value at x of the polynomial with ascending power coefficients c."""
    v = 0.0
    for k in range(c.shape[0] - 1, -1, -1):
        v = v * x + c[k]
    return v


@njit(cache=True)
def _sign_changes(b):
    """Sign changes along the coefficients b, zeros skipped."""
    n = 0
    last = 0.0
    for v in b:
        if v != 0.0:
            if last != 0.0 and (v > 0.0) != (last > 0.0):
                n += 1
            last = v
    return n


@njit(cache=True)
def sign_change_roots(a):
    """Where the polynomial with ascending power coefficients `a` changes
    sign in (0, 1), ascending.

    The Bernstein coefficients on an interval bound the polynomial there,
    and their sign changes bound (with the same parity) its roots inside
    (Descartes' rule in Bernstein form): an interval without sign change
    has no root of odd multiplicity, one with a single change has exactly
    one, which regula falsi (Illinois) finds between its ends of opposite
    sign; any other is halved by de Casteljau.  Every crossing is found:
    no root is lost to a tolerance on imaginary parts, as with companion
    eigenvalues.  Where the polynomial only touches zero, rounding can
    show changes that are not crossings, and such points may be reported
    too (callers take them as candidates).
    """
    n = a.shape[0] - 1
    out = np.empty(4 * (n + _ROOT_DEPTH))
    m = 0
    if n < 1:
        return out[:0]
    # Bernstein coefficients on [0, 1]: b_k = sum_{i<=k} C(k,i)/C(n,i) a_i
    b = np.zeros(n + 1)
    for k in range(n + 1):
        ck = 1.0  # C(k, i)
        cn = 1.0  # C(n, i)
        s = 0.0
        for i in range(k + 1):
            s += ck / cn * a[i]
            ck = ck * (k - i) / (i + 1)
            cn = cn * (n - i) / (i + 1)
        b[k] = s
    # values this close to zero carry no sign: the rounding of the basis
    # change and of de Casteljau, a few ulps of sum |a_i| (which bounds |p|
    # on [0, 1]); a root there is recorded and the value set to zero, so no
    # interval counts a change that is not there
    scale = 0.0
    for k in range(n + 1):
        scale += abs(a[k])
    tiny = 64.0 * 2.220446049250313e-16 * scale
    for k in (0, n):
        if abs(b[k]) <= tiny:
            b[k] = 0.0
    # depth-first stack of (interval, Bernstein coefficients, depth)
    stack_b = np.empty((_ROOT_DEPTH + 2, n + 1))
    stack_lo = np.empty(_ROOT_DEPTH + 2)
    stack_hi = np.empty(_ROOT_DEPTH + 2)
    stack_d = np.empty(_ROOT_DEPTH + 2, dtype=np.int64)
    stack_b[0] = b
    stack_lo[0] = 0.0
    stack_hi[0] = 1.0
    stack_d[0] = 0
    top = 1
    work = np.empty((n + 1, n + 1))
    while top > 0:
        top -= 1
        c = stack_b[top].copy()
        lo = stack_lo[top]
        hi = stack_hi[top]
        depth = stack_d[top]
        changes = _sign_changes(c)
        if changes == 0:
            continue
        if m == out.shape[0]:
            break  # a guard: far more points than crossings and clusters of degree n
        if np.abs(c).max() <= tiny:
            # the polynomial is zero here to rounding (a multiple root or a
            # cluster): one point for the whole interval
            out[m] = 0.5 * (lo + hi)
            m += 1
            continue
        if changes == 1 and c[0] != 0.0 and c[n] != 0.0:
            # c[0] and c[n] are the values at the ends, of opposite signs
            x_lo, x_hi = lo, hi
            f_lo, f_hi = c[0], c[n]
            side = 0
            x = 0.5 * (lo + hi)
            for _it in range(200):
                x = (x_lo * f_hi - x_hi * f_lo) / (f_hi - f_lo)
                if not (x_lo < x < x_hi):
                    x = 0.5 * (x_lo + x_hi)
                f = _horner(a, x)
                if f == 0.0:
                    break
                if (f > 0.0) == (f_lo > 0.0):
                    x_lo, f_lo = x, f
                    if side == -1:
                        f_hi *= 0.5
                    side = -1
                else:
                    x_hi, f_hi = x, f
                    if side == 1:
                        f_lo *= 0.5
                    side = 1
                if x_hi - x_lo <= 4e-16 * x_hi:
                    break
            out[m] = x
            m += 1
            continue
        if depth >= _ROOT_DEPTH:
            out[m] = 0.5 * (lo + hi)
            m += 1
            continue
        # de Casteljau at the middle: work[r, j] after r averaging rounds
        for j in range(n + 1):
            work[0, j] = c[j]
        for r in range(1, n + 1):
            for j in range(n + 1 - r):
                work[r, j] = 0.5 * (work[r - 1, j] + work[r - 1, j + 1])
        mid = 0.5 * (lo + hi)
        if abs(work[n, 0]) <= tiny and m < out.shape[0]:
            # a root at the split: neither half sees it as a change
            work[n, 0] = 0.0
            out[m] = mid
            m += 1
        # right half first, so that the left is searched first (ascending)
        for j in range(n + 1):
            stack_b[top, j] = work[n - j, j]
        stack_lo[top] = mid
        stack_hi[top] = hi
        stack_d[top] = depth + 1
        top += 1
        for j in range(n + 1):
            stack_b[top, j] = work[j, 0]
        stack_lo[top] = lo
        stack_hi[top] = mid
        stack_d[top] = depth + 1
        top += 1
    return np.sort(out[:m])


@njit(cache=True)
def speed_squared_critical(coef):
    """Where |dr/dlam|^2 may have its extrema over lam in [0, 1], and its
    values there: (lam, value) arrays, the ends 0 and 1 first, then the
    points in (0, 1) where its derivative changes sign
    (:func:`sign_change_roots`).

    |dr/dlam|^2 is a polynomial of degree 8, so every local minimum of the
    parametric speed (a near-cusp is one) is among these points.
    """
    sp = np.zeros(9)
    for i in range(5):
        for j in range(5):
            sp[i + j] += ((i + 1) * (j + 1)) * (coef[i + 1, 0] * coef[j + 1, 0]
                                                + coef[i + 1, 1] * coef[j + 1, 1])
    dsp = np.empty(8)
    for k in range(8):
        dsp[k] = (k + 1) * sp[k + 1]
    roots = sign_change_roots(dsp)
    lam = np.empty(roots.shape[0] + 2)
    val = np.empty(roots.shape[0] + 2)
    lam[0] = 0.0
    lam[1] = 1.0
    val[0] = sp[0]
    val[1] = sp.sum()
    for q in range(roots.shape[0]):
        lam[q + 2] = roots[q]
        val[q + 2] = _horner(sp, roots[q])
    return lam, val


@njit(cache=True)
def slowest_speed_squared(coef):
    """Smallest |dr/dlam|^2 over lam in [0, 1], and where: (value, lam)
    (the first of the smallest of :func:`speed_squared_critical`)."""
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
