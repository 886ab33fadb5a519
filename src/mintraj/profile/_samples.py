"""Compiled validation of a sampled path before it reaches the kernels.

One pass over the samples instead of a dozen numpy temporaries: at a
thousand samples the numpy version cost as much as step 1 itself.  The
wrapper in :mod:`mintraj.profile.core` turns the status into an error message.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

OK = 0
NOT_FINITE = 1
NOT_INCREASING = 2  # index: the first sample whose arc length does not increase
CURVATURE_JUMP = 3  # index k: the jump lies between samples k and k + 1
CURVATURE_JUMP_SPLIT = 4  # index k: a joint sample k + 1 splits the jump in two


@njit(cache=True, error_model="numpy")
def _jumps(s, kappa, dkappa, k):
    """A curvature change over [s_k, s_k+1] not explained by dkappa/ds."""
    step = s[k + 1] - s[k]
    dk_max = max(abs(dkappa[k + 1]), abs(dkappa[k]))
    jump = abs(kappa[k + 1] - kappa[k]) - 2.0 * dk_max * step
    return jump > 1e-4 * max(1.0, abs(kappa[k + 1])) + 1e-3 * step


@njit(cache=True, error_model="numpy")
def check_samples(s, kappa, dkappa):
    """Validate arc length and curvature samples.

    Parameters
    ----------
    s, kappa, dkappa : arrays (n,)
        Arc length (m), curvature (1/m), dkappa/ds (1/m^2).

    Returns
    -------
    status, index : int, int
        One of the codes of this module and the sample it concerns.
    """
    n = s.shape[0]
    for k in range(n):
        if not (math.isfinite(s[k]) and math.isfinite(kappa[k]) and math.isfinite(dkappa[k])):
            return NOT_FINITE, k
    for k in range(n - 1):
        if not s[k + 1] > s[k]:
            return NOT_INCREASING, k + 1
    for k in range(n - 1):
        if _jumps(s, kappa, dkappa, k):
            if k + 2 < n and _jumps(s, kappa, dkappa, k + 1):
                return CURVATURE_JUMP_SPLIT, k
            return CURVATURE_JUMP, k
    return OK, -1


@njit(cache=True, error_model="numpy")
def insert_after(s, kappa, dkappa, at, left, right, eps):
    """Split the joints `at` (sorted sample indices) in two: the joint keeps
    dkappa/ds `left` and a new sample `eps` further holds `right`.

    Returns new (s, kappa, dkappa) arrays of length n + len(at).
    """
    n = s.shape[0]
    m = at.shape[0]
    s2 = np.empty(n + m)
    k2 = np.empty(n + m)
    d2 = np.empty(n + m)
    r = 0
    for q in range(n):
        s2[q + r] = s[q]
        k2[q + r] = kappa[q]
        d2[q + r] = dkappa[q]
        if r < m and at[r] == q:
            d2[q + r] = left[r]
            r += 1
            s2[q + r] = s[q] + eps
            # mean slope = mean of the two one-sided values: no Hermite bulge
            k2[q + r] = kappa[q] + 0.5 * (left[r - 1] + right[r - 1]) * eps
            d2[q + r] = right[r - 1]
    return s2, k2, d2


@njit(cache=True, error_model="numpy", nogil=True)
def tidy_knots(knot_t, knot_s, knot_v, knot_a, L):
    """The kernels' knots without those closer than rounding in time, with
    s non-decreasing and within [0, L] (ends at L) and v >= 0.

    Returns new (t, s, v, a) arrays.
    """
    m = knot_t.shape[0]
    tol = 1e-12 * max(1.0, knot_t[m - 1])
    keep = np.empty(m, dtype=np.bool_)
    keep[0] = True
    for q in range(1, m):
        keep[q] = knot_t[q] - knot_t[q - 1] > tol
    if not keep[m - 1]:
        # the last knot is the end state: drop the one before it instead
        keep[m - 1] = True
        if m > 2:
            keep[m - 2] = False
    k = 0
    for q in range(m):
        if keep[q]:
            k += 1
    t2 = np.empty(k)
    s2 = np.empty(k)
    v2 = np.empty(k)
    a2 = np.empty(k)
    r = 0
    s_run = -np.inf
    for q in range(m):
        if not keep[q]:
            continue
        if knot_s[q] > s_run:
            s_run = knot_s[q]
        t2[r] = knot_t[q]
        s2[r] = s_run if s_run < L else L
        v2[r] = knot_v[q] if knot_v[q] > 0.0 else 0.0
        a2[r] = knot_a[q]
        r += 1
    s2[k - 1] = L
    return t2, s2, v2, a2
