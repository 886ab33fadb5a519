"""Compiled exact evaluation of a profile's constraints (verification-repair).

The profile's pieces have a constant input ``u = d2v/dt2``, so s(t), v(t),
a(t) are exact polynomials on every piece.  :func:`piece_excess` evaluates the
speed, acceleration-ellipse and jerk-ellipse values at both ends and inside
every piece (with the same Hermite curvature between samples as the kernels)
and reports, per sample interval, the largest value found.  The wrapper in
:mod:`mintraj.profile.core` lowers the limit curve where a value exceeds 1
and runs the pass again.

Kept apart from ``_kernels`` so that its numba cache is independent.
"""

from __future__ import annotations

from numba import njit

from ._kernels import _curvature_at

# Points per piece (both ends included).
_POINTS = 5


@njit("UniTuple(float64, 2)(float64[::1], float64[::1], float64[::1], float64[::1], float64[::1], "
      "float64[::1], float64[::1], float64[::1], float64[::1], float64[::1], float64[::1])",
      cache=True, error_model="numpy")
def piece_excess(S, kappa, dkappa, ot, os_, ov, oa, lim, e_v, e_a, e_j):
    """Largest normalised speed/accel/jerk value per sample interval.

    Parameters
    ----------
    S, kappa, dkappa : arrays (n,)
        Samples: arc length (m), curvature (1/m), dkappa/ds (1/m^2).
    ot, os_, ov, oa : arrays (m,)
        Knots: time (s), arc length (m), speed (m/s), acceleration (m/s^2).
    lim : array (5,)
        v_max, a_t_max, a_r_max, j_r_max, j_t_max (the user's limits).
    e_v, e_a, e_j : arrays (n,), output
        Per sample interval (index of its left sample): the largest v/v_max,
        accel-ellipse and jerk-ellipse value met there.

    Returns
    -------
    worst, worst_speed : float
        The largest ellipse value and the largest v/v_max met.
    """
    n = S.shape[0]
    m = ot.shape[0]
    v_max, a_t, a_r, j_r, j_t = lim[0], lim[1], lim[2], lim[3], lim[4]
    for q in range(n):
        e_v[q] = 0.0
        e_a[q] = 0.0
        e_j[q] = 0.0
    worst = 0.0
    worst_v = 0.0
    i = 0
    for p in range(m - 1):
        h = ot[p + 1] - ot[p]
        v0 = ov[p]
        a0 = oa[p]
        u = (oa[p + 1] - a0) / h if h > 0.0 else 0.0
        # the speed peaks (or dips) where a = 0 inside the piece
        tpk = -a0 / u if u != 0.0 else -1.0
        has_pk = tpk > 0.0 and tpk < h
        for c in range(_POINTS + 1):
            if c == _POINTS:
                if not has_pk:
                    break
                tau = tpk
            else:
                tau = h * c / (_POINTS - 1)
            ds = tau * (v0 + tau * (0.5 * a0 + tau * u / 6.0))
            v = v0 + tau * (a0 + 0.5 * u * tau)
            a = a0 + u * tau
            s = os_[p] + ds
            if c == _POINTS - 1:
                s = os_[p + 1]
            elif c == _POINTS:
                # back to the interval of this point (the pointer moved on)
                while i > 0 and s < S[i]:
                    i -= 1
            if s > S[n - 1]:
                s = S[n - 1]
            while i < n - 2 and s > S[i + 1]:
                i += 1
            while i > 0 and s < S[i]:
                i -= 1
            k, dk = _curvature_at(S, kappa, dkappa, i, s)
            v2 = v * v
            v3 = v2 * v
            ev = v / v_max
            ea = (v2 * k / a_r) ** 2 + (a / a_t) ** 2
            jt = u - v3 * k * k
            jr = 3.0 * v * a * k + v3 * dk
            ej = (jt / j_t) ** 2 + (jr / j_r) ** 2
            if ev > e_v[i]:
                e_v[i] = ev
            if ev > worst_v:
                worst_v = ev
            if ea > e_a[i]:
                e_a[i] = ea
            if ej > e_j[i]:
                e_j[i] = ej
            if ea > worst:
                worst = ea
            if ej > worst:
                worst = ej
    return worst, worst_v
