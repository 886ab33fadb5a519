"""Compiled optimisation stage of the speed profile (beyond the paper).

The greedy passes of :mod:`mintraj.profile._kernels` always take the largest
admissible input.  That is close to optimal where the jerk ellipse acts as a
bound on the tangential jerk alone, but not where the radial-jerk limit binds
(``j_R = 3 v a_T kappa + v^3 kappa'``): through a tight curve the optimum
enters slower so that it can accelerate through the apex, a trade a greedy
pass cannot make (up to ~12 % slower than the optimum on such paths).

This stage takes a clean greedy profile as its starting point and solves the
minimum-time problem as a nonlinear programme, locally, with second-order
steps:

* multiple shooting in time on the greedy's own pieces: per piece the state
  ``s, v, a_T`` at its start, a constant input ``u = da_T/dt`` and a free
  duration ``h`` (within a factor of 4 of the start's); the chain is
  integrated exactly, so continuity is three polynomial equations per piece;
* the speed, acceleration-ellipse and jerk-ellipse limits imposed at nine
  points of every piece (every eighth of it), with the same Hermite
  curvature between samples as the proof of :mod:`mintraj.profile._bound`,
  which then bounds the result over every piece (the output splits every
  piece in two; a result the proof rejects is not kept).  Each piece covers
  a bounded arc length, and at
  a joint where dkappa/ds jumps a knot is pinned and the jerk is imposed
  with the curvature on both sides;
* a primal-dual interior-point method in the manner of IPOPT: slacks with a
  log barrier, Fiacco-McCormick decrease of the barrier parameter, the
  fraction-to-the-boundary rule, a filter line search with second-order
  corrections, and exact second derivatives.  Ordered by piece, the Newton
  system is banded (half bandwidth 7) and is factorised by a banded LDL^T;
  the regularisation of its primal block is raised until the inertia is
  right, so every step is a descent step of the barrier problem.

Cost: O(N) time and memory per iteration for N pieces (about 3 ms per
iteration at 570 pieces), up to 100 iterations.  The iterate with the
shortest duration among those that keep every limit (within the
verification's tolerance) is returned; every 10 iterations a copy of the
current one is projected onto the continuity conditions to count too, and
from rest to rest it may be slowed down uniformly by up to 0.5 % to keep
them.  :func:`consistent_knots` turns the result into knots that are exact
cubics to rounding; the wrapper in :mod:`mintraj.profile.core` verifies them
exactly and keeps them only if they are clean and faster than the greedy
profile.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from ._kernels import _advance, _curvature_at

# What _evaluate needs of the problem, fixed during a solve: the samples (arc
# length m, curvature 1/m, dkappa/ds 1/m^2), lim (a_t, a_r, j_r, j_t), caps
# (see polish), each piece's start duration hstart (s), its longest arc
# length span (m), the joint it ends at s_joint (m, else NaN), and which
# inequalities are active (N, _NI).
Problem = namedtuple("Problem", ["S", "kappa", "dkappa", "lim", "caps", "hstart", "span",
                                 "s_joint", "active"])
# What _evaluate writes (see there): inequality values cI and gradients gI,
# continuity residuals cE and Jacobians JE, Hessian blocks Hb.
Constraints = namedtuple("Constraints", ["cI", "gI", "cE", "JE", "Hb"])

# Status codes.
CONVERGED = 0
MAX_ITER = 1
FAILED = 2  # the line search gave up
SINGULAR = 3  # the inertia correction gave up
STALLED = 4  # the iterates stopped improving, the best is as fast as they are

# Variables of one piece: s, v, a at its start, its input u and duration h;
# then the multipliers of its three continuity conditions.
_NX = 5
_STRIDE = 8
_BAND = 7
# Evaluation points of a piece: theta = 0, 1/8, ..., 1 of its duration.  The
# optimum rides the limits, and between five points per piece (those of the
# verification) its ellipses bulge by up to ~1 % on coarse samples; with
# nine, the wrapper splits every piece in two for the verification, whose
# five points per half are then these nine.
_NP = 9
# Inequalities of one piece: the acceleration ellipse at each point (theta <
# 1; the last piece adds theta = 1), the jerk ellipse at each (j_T jumps with
# u at the knots), v <= v_max and v >= 0 (theta < 1); the two bounds of h;
# v_max on the middle Bezier control point of v(t), v0 + a0 h / 2 (v is a
# quadratic on the piece: with the end values it bounds v everywhere inside,
# where the verification also looks); and the arc length the piece covers
# (a longer piece would leave the curvature between its points unchecked:
# the optimum exploits that); and for a piece that starts at a joint, its
# jerk there with the curvature before the joint as well.
_I_ACC = 0
_I_JERK = _NP
_I_VMAX = 2 * _NP
_I_VNEG = 3 * _NP - 1
_I_HLO = 4 * _NP - 2
_I_HHI = _I_HLO + 1
_I_VCTRL = _I_HLO + 2
_I_SPAN = _I_HLO + 3
_I_JERK_L = _I_HLO + 4
_NI = _I_HLO + 5

# Interior-point parameters (IPOPT's defaults where it has one).
_TAU_BOUNDARY = 0.99
_ARMIJO = 1e-4
_MU_FACTOR = 0.2
_KAPPA_EPS = 10.0
_GAMMA_THETA = 1e-5
_GAMMA_PHI = 1e-8
_S_THETA = 1.1
_S_PHI = 2.3
_SOC_MAX = 4
_BACKTRACK_MAX = 24
_FILTER_SIZE = 1000
# Gauss-Newton steps of the final projection onto the continuity conditions.
_PROJECT_STEPS = 4
# Iterations between two projections of the current iterate (from
# _PROJECT_FROM on); the iterations stop once the iterates' duration moves by
# less than _STALL_GAIN (relative) between two of them and the best profile
# that keeps the limits is as fast.
_PROJECT_EVERY = 10
_PROJECT_FROM = 20
_STALL_GAIN = 1e-4
# The most an iterate may be slowed down to keep the limits.
_DILATION_MAX = 1.005
_DELTA_MIN = 1e-8
_DELTA_MAX = 1e12
_DUAL_REG = 1e-10
# After a failed line search: the regularisation at least, and the number of
# such retries in a row before giving up.
_DELTA_STALL = 1e-2
_STALL_MAX = 6

# Sample intervals shorter than this (m) are the extra ones at joints where
# dkappa/ds jumps (see core._split_joints).
_SHORT_INTERVAL = 1e-4

# How far an iterate may be outside a limit and still count as keeping it
# (the verification allows 1e-3 on the ellipses; the caps are below 1).
_FEAS_ELLIPSE = 1.2e-3
_FEAS_SPEED = 8e-5  # relative to v_max
_FEAS_CONTINUITY = 1e-7
_FEAS_SPAN = 1e-4  # m



# The helpers called per point and per iteration, which neither allocate nor
# return an array, are compiled with _nrt=False (numba's runtime does not
# reference-count their array arguments; see mintraj.profile._kernels).
@njit(cache=True, error_model="numpy", _nrt=False)
def _curvature3(S, kappa, dkappa, s, side):
    """Hermite curvature at s and its first three derivatives in s (the
    interpolant of :func:`mintraj.profile._kernels._curvature_at`).

    The extra sample interval at a joint where dkappa/ds jumps counts as
    the joint itself: a point there gets the values after the joint if it
    starts a piece (``side`` > 0), else those before it."""
    n = S.shape[0]
    if s <= S[0]:
        return kappa[0], dkappa[0], 0.0, 0.0
    if s >= S[n - 1]:
        return kappa[n - 1], dkappa[n - 1], 0.0, 0.0
    i = np.searchsorted(S, s, side="right") - 1
    if i < 0:
        i = 0
    if i > n - 2:
        i = n - 2
    h = S[i + 1] - S[i]
    if h < _SHORT_INTERVAL:
        if side > 0:
            return kappa[i + 1], dkappa[i + 1], 0.0, 0.0
        return kappa[i], dkappa[i], 0.0, 0.0
    k, dk = _curvature_at(S, kappa, dkappa, i, s)
    k0 = kappa[i]
    k1 = kappa[i + 1]
    d0 = dkappa[i]
    d1 = dkappa[i + 1]
    x = (s - S[i]) / h
    ddk = ((12.0 * x - 6.0) * (k0 - k1) / h + (6.0 * x - 4.0) * d0 + (6.0 * x - 2.0) * d1) / h
    d3k = (12.0 * (k0 - k1) / h + 6.0 * d0 + 6.0 * d1) / (h * h)
    return k, dk, ddk, d3k


@njit(cache=True, error_model="numpy", _nrt=False)
def _state(x, theta, Jp):
    """State (S, V, A) at theta*h of a piece with variables x = (s0, v0, a0,
    u, h), and Jp (4, 5): the derivatives of S, V, A and u in x.  (Their
    second derivatives are all in h; see _add_state_hessians.)"""
    v0, a0, u, h = x[1], x[2], x[3], x[4]
    tau = theta * h
    S = x[0] + tau * (v0 + tau * (0.5 * a0 + tau * u / 6.0))
    V = v0 + tau * (a0 + 0.5 * u * tau)
    A = a0 + u * tau
    Jp[:, :] = 0.0
    Jp[0, 0] = 1.0
    Jp[0, 1] = tau
    Jp[0, 2] = 0.5 * tau * tau
    Jp[0, 3] = tau * tau * tau / 6.0
    Jp[0, 4] = theta * V
    Jp[1, 1] = 1.0
    Jp[1, 2] = tau
    Jp[1, 3] = 0.5 * tau * tau
    Jp[1, 4] = theta * A
    Jp[2, 2] = 1.0
    Jp[2, 3] = tau
    Jp[2, 4] = theta * u
    Jp[3, 3] = 1.0
    return S, V, A


@njit(cache=True, error_model="numpy", _nrt=False)
def _add_state_hessians(x, theta, q, Hb):
    """Hb += sum_m q[m] d2(S, V, A)[m]/dx2 at theta (lower triangle)."""
    u, h = x[3], x[4]
    tau = theta * h
    A = x[2] + u * tau
    # S: (v0,h) theta, (a0,h) theta tau, (u,h) theta tau^2/2, (h,h) theta^2 A
    # V: (a0,h) theta, (u,h) theta tau, (h,h) theta^2 u;  A: (u,h) theta
    Hb[4, 1] += q[0] * theta
    Hb[4, 2] += q[0] * theta * tau + q[1] * theta
    Hb[4, 3] += q[0] * 0.5 * theta * tau * tau + q[1] * theta * tau + q[2] * theta
    Hb[4, 4] += q[0] * theta * theta * A + q[1] * theta * theta * u


@njit(cache=True, error_model="numpy", _nrt=False)
def _point(S_, kappa, dkappa, x, theta, lim, mode, Jp, g, wts, Hb, R, s_fix, side):
    """Limits at theta of a piece: returns (acceleration ellipse, jerk
    ellipse, V).  mode >= 1: g (3, 5) gets their gradients in x; mode 2:
    Hb (5, 5, lower triangle) += wts[0] Hess(acc) + wts[1] Hess(jerk) +
    wts[2] Hess(V) + the continuity terms wts[3:6] (theta = 1 only).
    R (8, 5) is scratch."""
    a_t, a_r, j_r, j_t = lim[0], lim[1], lim[2], lim[3]
    S, V, A = _state(x, theta, Jp)
    u = x[3]
    # at a joint (s_fix, when not NaN) the curvature on the given side of it,
    # wherever the continuity residual puts S
    k, dk, ddk, d3k = _curvature3(S_, kappa, dkappa, s_fix if s_fix == s_fix else S, side)
    V2 = V * V
    V3 = V2 * V
    f1 = V2 * k / a_r
    f2 = A / a_t
    f3 = (u - V3 * k * k) / j_t
    f4 = (3.0 * V * A * k + V3 * dk) / j_r
    gacc = f1 * f1 + f2 * f2
    gjerk = f3 * f3 + f4 * f4
    if mode == 0:
        return gacc, gjerk, V
    # gradients of the four residuals in p = (S, V, A, u): rows of R[0:4]
    R[:, :] = 0.0
    R[0, 0] = V2 * dk / a_r
    R[0, 1] = 2.0 * V * k / a_r
    R[1, 2] = 1.0 / a_t
    R[2, 0] = -2.0 * V3 * k * dk / j_t
    R[2, 1] = -3.0 * V2 * k * k / j_t
    R[2, 3] = 1.0 / j_t
    R[3, 0] = (3.0 * V * A * dk + V3 * ddk) / j_r
    R[3, 1] = (3.0 * A * k + 3.0 * V2 * dk) / j_r
    R[3, 2] = 3.0 * V * k / j_r
    # their gradients in x: rows of R[4:8]
    for r in range(4):
        for c in range(_NX):
            R[4 + r, c] = (R[r, 0] * Jp[0, c] + R[r, 1] * Jp[1, c] + R[r, 2] * Jp[2, c]
                           + R[r, 3] * Jp[3, c])
    for c in range(_NX):
        g[0, c] = 2.0 * (f1 * R[4, c] + f2 * R[5, c])
        g[1, c] = 2.0 * (f3 * R[6, c] + f4 * R[7, c])
        g[2, c] = Jp[1, c]
    if mode == 1:
        return gacc, gjerk, V
    wa, wj, wv = wts[0], wts[1], wts[2]
    # Gauss-Newton part: 2 w (grad f)(grad f)^T of each residual
    for r in range(4):
        w = wa if r < 2 else wj
        if w == 0.0:
            continue
        for a in range(_NX):
            ga = 2.0 * w * R[4 + r, a]
            for b in range(a + 1):
                Hb[a, b] += ga * R[4 + r, b]
    # curvature of the residuals in p: Q = sum_r 2 w f_r Hess_p(f_r)
    c1 = 2.0 * wa * f1 / a_r
    c3 = 2.0 * wj * f3 / j_t
    c4 = 2.0 * wj * f4 / j_r
    Q00 = (c1 * V2 * ddk - c3 * 2.0 * V3 * (dk * dk + k * ddk)
           + c4 * (3.0 * V * A * ddk + V3 * d3k))
    Q01 = c1 * 2.0 * V * dk - c3 * 6.0 * V2 * k * dk + c4 * (3.0 * A * dk + 3.0 * V2 * ddk)
    Q11 = c1 * 2.0 * k - c3 * 6.0 * V * k * k + c4 * 6.0 * V * dk
    Q02 = c4 * 3.0 * V * dk
    Q12 = c4 * 3.0 * k
    # Hb += Jp^T Q Jp (Q over S, V, A; u enters the residuals linearly)
    for a in range(_NX):
        qa0 = Q00 * Jp[0, a] + Q01 * Jp[1, a] + Q02 * Jp[2, a]
        qa1 = Q01 * Jp[0, a] + Q11 * Jp[1, a] + Q12 * Jp[2, a]
        qa2 = Q02 * Jp[0, a] + Q12 * Jp[1, a]
        for b in range(a + 1):
            Hb[a, b] += qa0 * Jp[0, b] + qa1 * Jp[1, b] + qa2 * Jp[2, b]
    # first-order terms through the curvature of S, V, A in x
    q0 = 2.0 * wa * f1 * R[0, 0] + 2.0 * wj * (f3 * R[2, 0] + f4 * R[3, 0])
    q1 = 2.0 * wa * f1 * R[0, 1] + 2.0 * wj * (f3 * R[2, 1] + f4 * R[3, 1]) + wv
    q2 = 2.0 * wa * f2 * R[1, 2] + 2.0 * wj * f4 * R[3, 2]
    R[0, 0] = q0 + wts[3]
    R[0, 1] = q1 + wts[4]
    R[0, 2] = q2 + wts[5]
    _add_state_hessians(x, theta, R[0], Hb)
    return gacc, gjerk, V


@njit(cache=True, error_model="numpy")
def _evaluate(prob, X, N, mode, Z, con):
    """Constraint values (mode 0), with gradients (1), and with the Hessian
    blocks of the Lagrangian (2, weighted by Z and the continuity
    multipliers in X).

    cI (N, _NI): inequality values minus their caps (feasible: <= 0; -1 for
    inactive ones); gI (N, _NI, 5) their gradients in the piece's
    variables; cE (N, 3) continuity residuals (state at the end of piece k
    minus knot k + 1); JE (N, 3, 5) their Jacobians (in the next knot's s,
    v, a they are -1); Hb (N, 5, 5) lower triangles.
    """
    S_, kappa, dkappa, lim, caps, hstart, span, s_joint, active = prob
    cI, gI, cE, JE, Hb = con
    Jp = np.zeros((4, _NX))
    g = np.zeros((3, _NX))
    R = np.zeros((8, _NX))
    wts = np.zeros(6)
    x = np.zeros(_NX)
    for k in range(N):
        b = k * _STRIDE
        for c in range(_NX):
            x[c] = X[b + c]
        if mode == 2:
            Hb[k, :, :] = 0.0
        for q in range(_NP):
            theta = q / (_NP - 1.0)
            ja = _I_ACC + q
            jj = _I_JERK + q
            jv = _I_VMAX + q
            jn = _I_VNEG + q
            if mode == 2:
                wts[0] = Z[k, ja] if q < _NP - 1 or k == N - 1 else 0.0
                wts[1] = Z[k, jj]
                wts[2] = Z[k, jv] - Z[k, jn] if q < _NP - 1 else 0.0
                for mm in range(3):
                    wts[3 + mm] = X[b + _NX + mm] if q == _NP - 1 else 0.0
                if q == _NP - 1:
                    wts[3] += Z[k, _I_SPAN]
            if q == _NP - 1:
                s_fix, side = s_joint[k], -1
            else:
                s_fix, side = math.nan, 1 if q == 0 else 0
            gacc, gjerk, V = _point(S_, kappa, dkappa, x, theta, lim, mode, Jp, g, wts, Hb[k], R,
                                    s_fix, side)
            if q < _NP - 1 or k == N - 1:
                cI[k, ja] = gacc - caps[0]
            cI[k, jj] = gjerk - caps[1]
            if q < _NP - 1:
                cI[k, jv] = V - caps[2]
                cI[k, jn] = -V
            if mode >= 1:
                for c in range(_NX):
                    if q < _NP - 1 or k == N - 1:
                        gI[k, ja, c] = g[0, c]
                    gI[k, jj, c] = g[1, c]
                    if q < _NP - 1:
                        gI[k, jv, c] = g[2, c]
                        gI[k, jn, c] = -g[2, c]
            if q == _NP - 1:
                S, V1, A1 = _state(x, 1.0, Jp)
                nb = b + _STRIDE
                cE[k, 0] = S - X[nb]
                cE[k, 1] = V1 - X[nb + 1]
                cE[k, 2] = A1 - X[nb + 2]
                cI[k, _I_SPAN] = S - x[0] - span[k]
                if mode >= 1:
                    for mm in range(3):
                        for c in range(_NX):
                            JE[k, mm, c] = Jp[mm, c]
                    for c in range(1, _NX):
                        gI[k, _I_SPAN, c] = Jp[0, c]
                    gI[k, _I_SPAN, 0] = 0.0
        if k > 0 and s_joint[k - 1] == s_joint[k - 1]:
            # a piece from a joint: its jerk there also with the curvature
            # before the joint (the verification, and the pieces before,
            # look at the joint from that side)
            if mode == 2:
                wts[:] = 0.0
                wts[1] = Z[k, _I_JERK_L]
            _, gjerk, _ = _point(S_, kappa, dkappa, x, 0.0, lim, mode, Jp, g, wts, Hb[k], R,
                                 s_joint[k - 1], -1)
            cI[k, _I_JERK_L] = gjerk - caps[1]
            if mode >= 1:
                for c in range(_NX):
                    gI[k, _I_JERK_L, c] = g[1, c]
        h = x[4]
        cI[k, _I_HLO] = caps[3] * hstart[k] - h
        cI[k, _I_HHI] = h - caps[4] * hstart[k]
        cI[k, _I_VCTRL] = x[1] + 0.5 * x[2] * h - caps[2]
        if mode >= 1:
            for c in range(_NX):
                gI[k, _I_HLO, c] = 0.0
                gI[k, _I_HHI, c] = 0.0
                gI[k, _I_VCTRL, c] = 0.0
            gI[k, _I_HLO, 4] = -1.0
            gI[k, _I_HHI, 4] = 1.0
            gI[k, _I_VCTRL, 1] = 1.0
            gI[k, _I_VCTRL, 2] = 0.5 * h
            gI[k, _I_VCTRL, 4] = 0.5 * x[2]
        if mode == 2:
            Hb[k, 4, 2] += 0.5 * Z[k, _I_VCTRL]
        for j in range(_NI):
            if not active[k, j]:
                cI[k, j] = -1.0


@njit(cache=True, error_model="numpy", _nrt=False)
def _band_ldl(B, m, p):
    """In-place LDL^T of a symmetric band matrix (lower band B[i, d] =
    M[i, i - d], d = 0..p).  Returns the number of negative pivots, or -1
    if a pivot is (near) zero."""
    neg = 0
    for j in range(m):
        d = B[j, 0]
        for k in range(max(0, j - p), j):
            l_ = B[j, j - k]
            d -= l_ * l_ * B[k, 0]
        if not (abs(d) > 1e-300) or not math.isfinite(d):
            return -1
        B[j, 0] = d
        if d < 0.0:
            neg += 1
        for i in range(j + 1, min(m, j + p + 1)):
            acc = B[i, i - j]
            for k in range(max(0, i - p), j):
                acc -= B[i, i - k] * B[j, j - k] * B[k, 0]
            B[i, i - j] = acc / d
    return neg


@njit(cache=True, error_model="numpy", _nrt=False)
def _band_solve(B, m, p, r):
    """Solve with the factor of _band_ldl, in place in r."""
    for i in range(m):
        acc = r[i]
        for k in range(max(0, i - p), i):
            acc -= B[i, i - k] * r[k]
        r[i] = acc
    for i in range(m):
        r[i] /= B[i, 0]
    for i in range(m - 1, -1, -1):
        acc = r[i]
        for k in range(i + 1, min(m, i + p + 1)):
            acc -= B[k, k - i] * r[k]
        r[i] = acc


@njit(cache=True, error_model="numpy")
def _constraint_rows(K, N, m, JE, fixed):
    """Into a lower band K whose primal block is filled: the continuity
    rows (Jacobian JE, -1 in the next knot's s, v, a, a small negative
    diagonal) and identity rows and columns for the fixed variables."""
    for k in range(N):
        b = k * _STRIDE
        for mm in range(3):
            row = b + _NX + mm
            for c in range(_NX):
                K[row, row - (b + c)] = JE[k, mm, c]
            K[row, 0] = -_DUAL_REG
            nb = b + _STRIDE + mm
            K[nb, nb - row] = -1.0
    for i in range(m):
        if fixed[i]:
            for d in range(_BAND + 1):
                K[i, d] = 0.0
            for d in range(1, _BAND + 1):
                if i + d < m:
                    K[i + d, d] = 0.0
            K[i, 0] = 1.0


@njit(cache=True, error_model="numpy")
def _assemble(K, Hb, W, Z, N, m, gI, JE, active, fixed, scale):
    """The condensed, scaled Newton matrix without regularisation, as a
    lower band K[i, d] = M[i, i - d]."""
    K[:, :] = 0.0
    D = np.empty(_NI)
    for k in range(N):
        b = k * _STRIDE
        for j in range(_NI):
            D[j] = Z[k, j] / W[k, j] if active[k, j] else 0.0
        for r in range(_NX):
            for c in range(r + 1):
                acc = Hb[k, r, c]
                for j in range(_NI):
                    if D[j] != 0.0:
                        acc += D[j] * gI[k, j, r] * gI[k, j, c]
                K[b + r, r - c] = acc
    _constraint_rows(K, N, m, JE, fixed)
    for i in range(m):
        for d in range(min(i, _BAND) + 1):
            K[i, d] *= scale[i] * scale[i - d]


@njit(cache=True, error_model="numpy")
def _factor(B, K, N, m, fixed, delta_w):
    """B = the assembled matrix K with primal regularisation delta_w,
    factorised; returns the number of negative pivots (-1: singular)."""
    B[:, :] = K
    for i in range(m):
        if not fixed[i] and (i >= N * _STRIDE or i % _STRIDE < _NX):
            B[i, 0] += delta_w
    return _band_ldl(B, m, _BAND)


@njit(cache=True, error_model="numpy", _nrt=False)
def _step(B, W, Z, N, m, gI, active, fixed, scale, mu, rp, ce, dx, dW):
    """Solve the factorised Newton system for the primal residuals rp (of
    the slack equations c_I + w = 0) and ce (continuity): dx gets the
    primal step and the new continuity multipliers, dW the slack step."""
    for k in range(N):
        b = k * _STRIDE
        for c in range(_NX):
            acc = -1.0 if c == 4 else 0.0
            for j in range(_NI):
                if active[k, j]:
                    acc -= gI[k, j, c] * (mu + Z[k, j] * rp[k, j]) / W[k, j]
            dx[b + c] = acc
        for mm in range(3):
            dx[b + _NX + mm] = -ce[k, mm]
    for c in range(3):
        dx[N * _STRIDE + c] = 0.0
    for i in range(m):
        if fixed[i]:
            dx[i] = 0.0
        dx[i] *= scale[i]
    _band_solve(B, m, _BAND, dx)
    for i in range(m):
        dx[i] *= scale[i]
    for k in range(N):
        b = k * _STRIDE
        for j in range(_NI):
            if not active[k, j]:
                dW[k, j] = 0.0
                continue
            jd = 0.0
            for c in range(_NX):
                jd += gI[k, j, c] * dx[b + c]
            dW[k, j] = -rp[k, j] - jd


@njit(cache=True, error_model="numpy")
def _to_boundary(V, dV, N, active):
    """Largest step in (0, 1] that keeps V + alpha dV >= (1 - tau) V."""
    alpha = 1.0
    for k in range(N):
        for j in range(_NI):
            if active[k, j] and dV[k, j] < 0.0:
                alpha = min(alpha, -_TAU_BOUNDARY * V[k, j] / dV[k, j])
    return alpha


@njit(cache=True, error_model="numpy")
def _trial(X, W, dx, dW, alpha, N, Xt, Wt):
    for k in range(N):
        b = k * _STRIDE
        for c in range(_NX):
            Xt[b + c] = X[b + c] + alpha * dx[b + c]
        for mm in range(3):
            Xt[b + _NX + mm] = X[b + _NX + mm]
        for j in range(_NI):
            Wt[k, j] = W[k, j] + alpha * dW[k, j]
    for c in range(3):
        Xt[N * _STRIDE + c] = X[N * _STRIDE + c] + alpha * dx[N * _STRIDE + c]


@njit(cache=True, error_model="numpy")
def _infeasibility(X, W, cI, cE, N, mu, active):
    """(l1 norm of the primal residuals, barrier objective)."""
    f = 0.0
    bar = 0.0
    theta = 0.0
    for k in range(N):
        f += X[k * _STRIDE + 4]
        for j in range(_NI):
            if active[k, j]:
                if not W[k, j] > 0.0:
                    return math.inf, math.inf
                bar -= math.log(W[k, j])
                theta += abs(cI[k, j] + W[k, j])
        for mm in range(3):
            theta += abs(cE[k, mm])
    return theta, f + mu * bar


@njit(cache=True, error_model="numpy")
def _filter_ok(theta, phi, theta0, phi0, dphi, alpha, theta_min, theta_max, filt, nf):
    """Filter acceptance of a trial point (IPOPT's rules).  Returns
    (acceptable, whether it is an f-type step)."""
    if not (math.isfinite(theta) and math.isfinite(phi)) or theta > theta_max:
        return False, False
    for q in range(nf):
        if theta >= filt[q, 0] and phi >= filt[q, 1]:
            return False, False
    if (dphi < 0.0 and theta0 <= theta_min
            and alpha * (-dphi) ** _S_PHI > theta0 ** _S_THETA):
        return phi <= phi0 + _ARMIJO * alpha * dphi, True
    return (theta <= (1.0 - _GAMMA_THETA) * theta0
            or phi <= phi0 - _GAMMA_PHI * theta0), False


@njit(cache=True, error_model="numpy")
def _errors(X, W, Z, N, mu, cI, gI, cE, JE, active, fixed):
    """(dual infeasibility, primal infeasibility, complementarity against
    mu, complementarity against 0) of the current iterate (max norms)."""
    dual = 0.0
    prev = np.zeros(3)
    for k in range(N + 1):
        b = k * _STRIDE
        n_continuity = _NX if k < N else 3
        for c in range(n_continuity):
            gd = 1.0 if c == 4 else 0.0
            if c < 3:
                gd -= prev[c]
            if k < N:
                for mm in range(3):
                    gd += X[b + _NX + mm] * JE[k, mm, c]
                for j in range(_NI):
                    if active[k, j]:
                        gd += Z[k, j] * gI[k, j, c]
            if not fixed[b + c]:
                dual = max(dual, abs(gd))
        if k < N:
            for mm in range(3):
                prev[mm] = X[b + _NX + mm]
    feas = 0.0
    compl_mu = 0.0
    compl_0 = 0.0
    for k in range(N):
        for mm in range(3):
            feas = max(feas, abs(cE[k, mm]))
        for j in range(_NI):
            if active[k, j]:
                feas = max(feas, abs(cI[k, j] + W[k, j]))
                wz = W[k, j] * Z[k, j]
                compl_mu = max(compl_mu, abs(wz - mu))
                compl_0 = max(compl_0, wz)
    return dual, feas, compl_mu, compl_0


@njit(cache=True, error_model="numpy")
def _keeps_limits(cI, cE, N, active, v_max):
    """Whether an iterate keeps every limit within the verification's
    tolerance (its slacks aside)."""
    for k in range(N):
        for mm in range(3):
            if abs(cE[k, mm]) > _FEAS_CONTINUITY:
                return False
        for j in range(_NI):
            if not active[k, j] or j == _I_HLO or j == _I_HHI:
                continue
            if j == _I_SPAN:
                tol = _FEAS_SPAN
            elif j < _I_VMAX or j == _I_JERK_L:
                tol = _FEAS_ELLIPSE
            elif j < _I_VNEG or j == _I_VCTRL:
                tol = _FEAS_SPEED * v_max
            else:
                tol = 0.0
            if cI[k, j] > tol:
                return False
    return True


@njit(cache=True, error_model="numpy")
def _project(prob, X, N, m, fixed, scale, Z, con, B, dx):
    """Restore the continuity conditions of X to rounding by Gauss-Newton
    projection (the smallest change in scaled variables, the inequalities
    ignored); returns the largest residual left."""
    cE, JE = con.cE, con.JE
    for _ in range(_PROJECT_STEPS):
        _evaluate(prob, X, N, 1, Z, con)
        worst = 0.0
        for k in range(N):
            for mm in range(3):
                worst = max(worst, abs(cE[k, mm]))
        if worst <= _FEAS_CONTINUITY * 1e-3:
            return worst
        B[:, :] = 0.0
        for k in range(N):
            b = k * _STRIDE
            for r in range(_NX):
                B[b + r, 0] = 1.0 / (scale[b + r] * scale[b + r])
        for c in range(3):
            i = N * _STRIDE + c
            B[i, 0] = 1.0 / (scale[i] * scale[i])
        _constraint_rows(B, N, m, JE, fixed)
        if _band_ldl(B, m, _BAND) != 3 * N:
            return math.inf
        for i in range(m):
            dx[i] = 0.0
        for k in range(N):
            for mm in range(3):
                dx[k * _STRIDE + _NX + mm] = -cE[k, mm]
        _band_solve(B, m, _BAND, dx)
        for k in range(N + 1):
            b = k * _STRIDE
            for c in range(_NX if k < N else 3):
                if not fixed[b + c]:
                    X[b + c] += dx[b + c]
    _evaluate(prob, X, N, 0, Z, con)
    worst = 0.0
    for k in range(N):
        for mm in range(3):
            worst = max(worst, abs(cE[k, mm]))
    return worst


# The arrays of one interior-point iteration (see polish): the banded
# Newton matrix K and its factor B; the step dx in the variables and dW in
# the slacks, dZ in the multipliers; the residuals rp of the inequalities;
# the second-order correction's step dsoc, dWs and residuals rps, ces; the
# trial point Xt, Wt.
Workspace = namedtuple("Workspace", ["K", "B", "dx", "dW", "dZ", "rp", "dsoc", "dWs", "rps",
                                     "ces", "Xt", "Wt"])


@njit(cache=True, error_model="numpy")
def _active_limits(N, fixed, s_joint):
    """Which inequalities of each piece are imposed (N, _NI): not the
    acceleration ellipse at the end of a piece (the next one's start has
    it), the jerk ellipse's left limit only at a joint, and nothing on what
    the boundary conditions fix."""
    active = np.ones((N, _NI), dtype=np.bool_)
    for k in range(N - 1):
        active[k, _I_ACC + _NP - 1] = False
    for k in range(N):
        active[k, _I_JERK_L] = k > 0 and s_joint[k - 1] == s_joint[k - 1]
    active[0, _I_VNEG] = not fixed[1]
    active[0, _I_VMAX] = not fixed[1]
    active[0, _I_ACC] = not (fixed[1] and fixed[2])
    return active


@njit(cache=True, error_model="numpy")
def _newton_step(ws, con, W, Z, N, m, active, fixed, scale, mu, delta_w):
    """The primal-dual Newton step at the current iterate, into ws.dx, ws.dW
    and ws.dZ: the matrix regularised by delta_w, raised until its inertia
    is right (3N negative pivots).

    Returns (ok, delta_w): False where the regularisation would pass
    _DELTA_MAX; the regularisation used.
    """
    cI, gI, cE, JE, Hb = con
    _assemble(ws.K, Hb, W, Z, N, m, gI, JE, active, fixed, scale)
    while True:
        neg = _factor(ws.B, ws.K, N, m, fixed, delta_w)
        if neg == 3 * N:
            break
        delta_w = _DELTA_MIN if delta_w == 0.0 else 8.0 * delta_w
        if delta_w > _DELTA_MAX:
            return False, delta_w
    rp, dW, dZ = ws.rp, ws.dW, ws.dZ
    for k in range(N):
        for j in range(_NI):
            rp[k, j] = cI[k, j] + W[k, j] if active[k, j] else 0.0
    _step(ws.B, W, Z, N, m, gI, active, fixed, scale, mu, rp, cE, ws.dx, dW)
    for k in range(N):
        for j in range(_NI):
            if active[k, j]:
                dZ[k, j] = (mu - Z[k, j] * dW[k, j]) / W[k, j] - Z[k, j]
            else:
                dZ[k, j] = 0.0
    return True, delta_w


@njit(cache=True, error_model="numpy")
def _line_search(prob, X, W, Z, N, fixed, scale, mu, con, con_t, ws, filt, nf, theta_limits):
    """The filter line search along the Newton step in ws: the full step to
    the boundary, second-order corrections of it (the Maratos effect), then
    backtracking.  The accepted trial point is left in ws.Xt, ws.Wt (and its
    limits in con_t); a corrected step replaces ws.dx.

    Returns (accepted, ftype, alpha, theta0, phi0): whether a step was
    accepted, whether by the switching condition (no filter entry), its
    length, and the current iterate's infeasibility and barrier objective.
    `theta_limits`: the filter's (theta_min, theta_max).
    """
    m = N * _STRIDE + 3
    active = prob.active
    theta_min, theta_max = theta_limits
    cI, gI, cE, JE, Hb = con
    cIt, cEt = con_t.cI, con_t.cE
    dx, dW, Xt, Wt = ws.dx, ws.dW, ws.Xt, ws.Wt
    rp, rps, ces, dsoc, dWs = ws.rp, ws.rps, ws.ces, ws.dsoc, ws.dWs
    theta0, phi0 = _infeasibility(X, W, cI, cE, N, mu, active)
    dphi = 0.0
    for k in range(N):
        dphi += dx[k * _STRIDE + 4]
        for j in range(_NI):
            if active[k, j]:
                dphi -= mu * dW[k, j] / W[k, j]
    alpha = _to_boundary(W, dW, N, active)
    ftype = False
    accepted = False
    for ls in range(_BACKTRACK_MAX):
        _trial(X, W, dx, dW, alpha, N, Xt, Wt)
        _evaluate(prob, Xt, N, 0, Z, con_t)
        theta1, phi1 = _infeasibility(Xt, Wt, cIt, cEt, N, mu, active)
        accepted, ftype = _filter_ok(theta1, phi1, theta0, phi0, dphi, alpha, theta_min,
                                     theta_max, filt, nf)
        if accepted:
            break
        if ls == 0 and theta1 >= theta0 and math.isfinite(theta1):
            # second-order corrections of the full step (Maratos effect)
            a_soc = alpha
            for k in range(N):
                for mm in range(3):
                    ces[k, mm] = a_soc * cE[k, mm] + cEt[k, mm]
                for j in range(_NI):
                    rps[k, j] = (a_soc * rp[k, j] + cIt[k, j] + Wt[k, j]
                                 if active[k, j] else 0.0)
            theta_prev = theta1
            for q in range(_SOC_MAX):
                _step(ws.B, W, Z, N, m, gI, active, fixed, scale, mu, rps, ces, dsoc, dWs)
                a_soc = _to_boundary(W, dWs, N, active)
                _trial(X, W, dsoc, dWs, a_soc, N, Xt, Wt)
                _evaluate(prob, Xt, N, 0, Z, con_t)
                theta2, phi2 = _infeasibility(Xt, Wt, cIt, cEt, N, mu, active)
                accepted, ftype = _filter_ok(theta2, phi2, theta0, phi0, dphi, alpha,
                                             theta_min, theta_max, filt, nf)
                if accepted or not theta2 <= 0.99 * theta_prev:
                    break
                theta_prev = theta2
                for k in range(N):
                    for mm in range(3):
                        ces[k, mm] = a_soc * ces[k, mm] + cEt[k, mm]
                    for j in range(_NI):
                        if active[k, j]:
                            rps[k, j] = a_soc * rps[k, j] + cIt[k, j] + Wt[k, j]
            if accepted:
                for i in range(m):
                    dx[i] = dsoc[i]
                alpha = a_soc
                break
        alpha *= 0.5
    return accepted, ftype, alpha, theta0, phi0


@njit(cache=True, error_model="numpy")
def _move_to_trial(X, W, Z, ws, N, alpha, alpha_d, active):
    """Take the accepted step: the variables and slacks from the trial
    point, the continuity multipliers a share alpha of the way to the
    step's, the inequality multipliers alpha_d along dZ (kept positive)."""
    Xt, Wt, dx, dZ = ws.Xt, ws.Wt, ws.dx, ws.dZ
    for k in range(N):
        b = k * _STRIDE
        for c in range(_NX):
            X[b + c] = Xt[b + c]
        for mm in range(3):
            y = X[b + _NX + mm]
            X[b + _NX + mm] = y + alpha * (dx[b + _NX + mm] - y)
        for j in range(_NI):
            W[k, j] = Wt[k, j]
            if active[k, j]:
                Z[k, j] = max(Z[k, j] + alpha_d * dZ[k, j], 1e-20)
    for c in range(3):
        X[N * _STRIDE + c] = Xt[N * _STRIDE + c]


@njit(cache=True, error_model="numpy")
def _duration(X, N):
    """The iterate's travel time (s): the sum of its pieces' durations."""
    T = 0.0
    for k in range(N):
        T += X[k * _STRIDE + 4]
    return T


@njit(cache=True, error_model="numpy")
def polish(S_, kappa, dkappa, lim, caps, X0, N, fixed, scale, span, s_joint, dilatable, mu0,
           max_iter, tol):
    """Interior-point solve from the start X0.

    Parameters
    ----------
    S_, kappa, dkappa : arrays (n,)
        Samples: arc length (m), curvature (1/m), dkappa/ds (1/m^2).
    lim : array (4,)
        a_t, a_r, j_r, j_t of the ellipses (m/s^2, m/s^3).
    caps : array (5,)
        Caps of the acceleration-ellipse and jerk-ellipse values, v_max
        (m/s), and the bounds of each piece's duration as shares of its
        start value.
    X0 : array (8N + 3,)
        Piece k's s, v, a, u, h at 8k..8k+4 (its continuity multipliers at
        8k+5..8k+7 are ignored); the last knot's s, v, a at 8N..8N+2.
    fixed : bool array (8N + 3,)
        Variables held at their start values (boundary conditions, knots
        pinned to joints).
    scale : array (8N + 3,)
        Typical size of each variable.
    span : array (N,)
        The longest arc length (m) each piece may cover.
    s_joint : array (N,)
        Arc length (m) of the joint a piece ends at (its next knot pinned
        there), else NaN.
    dilatable : bool
        Whether the motion starts at rest and ends at rest or free, so that
        slowing it down keeps the boundary conditions (the last resort for an
        iterate a hair outside the limits).
    mu0, max_iter, tol
        Initial barrier parameter, iteration limit, convergence tolerance.

    Returns
    -------
    status, X, iterations, found, last
        X is the best iterate that keeps the limits (``found``), else the
        start.
    """
    m = N * _STRIDE + 3
    X = X0.copy()
    for k in range(N):
        for c in range(3):
            X[k * _STRIDE + _NX + c] = 0.0
    hstart = np.empty(N)
    for k in range(N):
        hstart[k] = X0[k * _STRIDE + 4]
    v_max = caps[2]
    active = _active_limits(N, fixed, s_joint)
    cI = np.zeros((N, _NI))
    gI = np.zeros((N, _NI, _NX))
    cE = np.zeros((N, 3))
    JE = np.zeros((N, 3, _NX))
    Hb = np.zeros((N, _NX, _NX))
    prob = Problem(S_, kappa, dkappa, lim, caps, hstart, span, s_joint, active)
    con = Constraints(cI, gI, cE, JE, Hb)
    W = np.ones((N, _NI))
    Z = np.zeros((N, _NI))
    mu = mu0
    _evaluate(prob, X, N, 1, Z, con)
    for k in range(N):
        for j in range(_NI):
            if active[k, j]:
                W[k, j] = max(-cI[k, j], 1e-4)
                Z[k, j] = mu / W[k, j]
    _evaluate(prob, X, N, 2, Z, con)
    best = X0.copy()
    best_T = math.inf
    found = False
    if _keeps_limits(cI, cE, N, active, v_max):
        best_T = _duration(X, N)
        found = True
    ws = Workspace(np.zeros((m, _BAND + 1)), np.zeros((m, _BAND + 1)), np.zeros(m),
                   np.zeros((N, _NI)), np.zeros((N, _NI)), np.zeros((N, _NI)), np.zeros(m),
                   np.zeros((N, _NI)), np.zeros((N, _NI)), np.zeros((N, 3)), np.zeros(m),
                   np.zeros((N, _NI)))
    con_t = Constraints(np.zeros((N, _NI)), gI, np.zeros((N, 3)), JE, Hb)
    filt = np.zeros((_FILTER_SIZE, 2))
    nf = 0
    theta_start, _ = _infeasibility(X, W, cI, cE, N, mu, active)
    theta_max = 1e4 * max(1.0, theta_start)
    theta_min = 1e-4 * max(1.0, theta_start)
    delta_last = 0.0
    stalls = 0
    checked_T = math.inf
    status = MAX_ITER
    it = 0
    while it < max_iter:
        dual, feas, compl_mu, compl_0 = _errors(X, W, Z, N, mu, cI, gI, cE, JE, active, fixed)
        if max(dual, feas, compl_0) <= tol:
            status = CONVERGED
            break
        if max(dual, feas, compl_mu) <= _KAPPA_EPS * mu and mu > tol / 10.0:
            mu = max(tol / 10.0, min(_MU_FACTOR * mu, mu ** 1.5))
            nf = 0
            continue
        it += 1
        if stalls:
            delta_w = delta_last
        else:
            delta_w = 0.0 if delta_last == 0.0 else max(_DELTA_MIN, delta_last / 3.0)
        ok, delta_w = _newton_step(ws, con, W, Z, N, m, active, fixed, scale, mu, delta_w)
        if not ok:
            status = SINGULAR
            break
        delta_last = delta_w
        alpha_d = _to_boundary(Z, ws.dZ, N, active)
        accepted, ftype, alpha, theta0, phi0 = _line_search(
            prob, X, W, Z, N, fixed, scale, mu, con, con_t, ws, filt, nf, (theta_min, theta_max))
        if not accepted:
            # a shorter, more gradient-like step: raise the regularisation
            # (a trust region in effect), forget the filter, try again
            stalls += 1
            if stalls > _STALL_MAX:
                status = FAILED
                break
            delta_last = max(_DELTA_STALL, 100.0 * delta_w)
            nf = 0
            continue
        stalls = 0
        if not ftype and nf < _FILTER_SIZE:
            filt[nf, 0] = (1.0 - _GAMMA_THETA) * theta0
            filt[nf, 1] = phi0 - _GAMMA_PHI * theta0
            nf += 1
        _move_to_trial(X, W, Z, ws, N, alpha, alpha_d, active)
        _evaluate(prob, X, N, 2, Z, con)
        if _keeps_limits(cI, cE, N, active, v_max):
            T = _duration(X, N)
            if T < best_T:
                best_T = T
                best[:] = X
                found = True
        elif it % _PROJECT_EVERY == 0 and it >= _PROJECT_FROM and it < max_iter:
            # the iterates keep the limits only near convergence: a copy
            # with its continuity restored may already
            best_T, found = _try_projected(prob, X, N, m, fixed, scale, dilatable, best, best_T,
                                           found, ws.Xt, con_t, ws.B, ws.dsoc)
            _evaluate(prob, X, N, 2, Z, con)
        if it % _PROJECT_EVERY == 0 and it >= _PROJECT_FROM:
            # converged in effect: the iterates' duration moved by less than
            # _STALL_GAIN over the last _PROJECT_EVERY iterations, and the
            # best profile that keeps the limits is as fast as they are
            T = _duration(X, N)
            if (found and abs(checked_T - T) < _STALL_GAIN * T
                    and best_T <= T * (1.0 + _STALL_GAIN)):
                status = STALLED
                break
            checked_T = T
    best_T, found = _try_projected(prob, X, N, m, fixed, scale, dilatable, best, best_T, found,
                                   ws.Xt, con_t, ws.B, ws.dsoc)
    return status, best, it, found, X


@njit(cache=True, error_model="numpy")
def _try_projected(prob, X, N, m, fixed, scale, dilatable, best, best_T, found, Xp, con, B, dx):
    """Project a copy of X onto the continuity conditions; if it then keeps
    the limits and is faster than the best so far, make it the best.  The
    work arrays are overwritten."""
    caps, active = prob.caps, prob.active
    cI, cE = con.cI, con.cE
    v_max = caps[2]
    Xp[:] = X
    Z = np.zeros((N, _NI))
    if _project(prob, Xp, N, m, fixed, scale, Z, con, B, dx) > _FEAS_CONTINUITY:
        return best_T, found
    if not _keeps_limits(cI, cE, N, active, v_max):
        if not dilatable:
            return best_T, found
        # From rest to rest (or to a free end), the same motion slowed down
        # by a factor lam keeps the boundary conditions: speed, acceleration
        # and jerk scale by 1/lam, 1/lam^2, 1/lam^3, the ellipse values by
        # lam^-4 and lam^-6.  A hair outside the caps costs a hair of time.
        lam = 1.0
        for k in range(N):
            for j in range(_NI):
                if not active[k, j]:
                    continue
                if j < _I_JERK:
                    lam = max(lam, ((cI[k, j] + caps[0]) / caps[0]) ** 0.25)
                elif j < _I_VMAX or j == _I_JERK_L:
                    lam = max(lam, ((cI[k, j] + caps[1]) / caps[1]) ** (1.0 / 6.0))
                elif j < _I_VNEG or j == _I_VCTRL:
                    lam = max(lam, (cI[k, j] + caps[2]) / caps[2])
        if lam > _DILATION_MAX:
            return best_T, found
        for k in range(N + 1):
            b = k * _STRIDE
            Xp[b + 1] /= lam
            Xp[b + 2] /= lam * lam
            if k < N:
                Xp[b + 3] /= lam * lam * lam
                Xp[b + 4] *= lam
        _evaluate(prob, Xp, N, 0, Z, con)
        if not _keeps_limits(cI, cE, N, active, v_max):
            return best_T, found
    T = _duration(Xp, N)
    if T < best_T:
        best[:] = Xp
        return T, True
    return best_T, found


@njit(cache=True, error_model="numpy")
def split_at(knot_t, knot_s, knot_v, knot_a, s_at):
    """Knots with one more at arc length s_at (m), inside the piece that
    crosses it (exact: the piece's cubic is evaluated where it reaches
    s_at).  Returns new (t, s, v, a) arrays; the same ones if a knot is
    already there."""
    m = knot_t.shape[0]
    p = np.searchsorted(knot_s, s_at) - 1
    if p < 0 or p >= m - 1 or abs(knot_s[p] - s_at) <= 1e-12 or abs(knot_s[p + 1] - s_at) <= 1e-12:
        return knot_t, knot_s, knot_v, knot_a
    h = knot_t[p + 1] - knot_t[p]
    u = (knot_a[p + 1] - knot_a[p]) / h
    lo = 0.0
    hi = h
    for _ in range(200):
        tau = 0.5 * (lo + hi)
        if knot_s[p] + _advance(knot_v[p], knot_a[p], u, tau)[0] < s_at:
            lo = tau
        else:
            hi = tau
        if hi - lo <= 1e-15 * max(1.0, knot_t[p]):
            break
    tau = 0.5 * (lo + hi)
    nt = np.empty(m + 1)
    ns = np.empty(m + 1)
    nv = np.empty(m + 1)
    na = np.empty(m + 1)
    nt[:p + 1] = knot_t[:p + 1]
    ns[:p + 1] = knot_s[:p + 1]
    nv[:p + 1] = knot_v[:p + 1]
    na[:p + 1] = knot_a[:p + 1]
    nt[p + 1] = knot_t[p] + tau
    ns[p + 1] = s_at
    _, v_at, a_at = _advance(knot_v[p], knot_a[p], u, tau)
    nv[p + 1] = v_at
    na[p + 1] = a_at
    nt[p + 2:] = knot_t[p + 1:]
    ns[p + 2:] = knot_s[p + 1:]
    nv[p + 2:] = knot_v[p + 1:]
    na[p + 2:] = knot_a[p + 1:]
    return nt, ns, nv, na


@njit(cache=True, error_model="numpy")
def _integrate(X, N, u, h, out):
    """End state (s, v, a) of the pieces' inputs u and durations h from the
    start state in X; out (N + 1, 3) gets every knot's."""
    s = X[0]
    v = X[1]
    a = X[2]
    out[0, 0] = s
    out[0, 1] = v
    out[0, 2] = a
    for k in range(N):
        hk = h[k]
        uk = u[k]
        s = s + hk * (v + hk * (0.5 * a + hk * uk / 6.0))
        v = v + hk * (a + 0.5 * uk * hk)
        a = a + uk * hk
        out[k + 1, 0] = s
        out[k + 1, 1] = v
        out[k + 1, 2] = a


@njit(cache=True, error_model="numpy")
def consistent_knots(X, N, n_end):
    """Knots of the solution X that are exact cubics to rounding.

    A quintic Hermite piece (:class:`mintraj.trajectory.Trajectory`) turns a
    continuity residual d of s into a jerk error of order 60 d / h^3: at
    millisecond pieces even 1e-10 m matters.  So the pieces' inputs u and
    durations h are integrated from the start state, and the inputs of the
    last pieces (and the last duration) are corrected by Newton's method so
    that the integration ends at the end state in X: s only (free end,
    n_end = 1), s and v (free end acceleration, 2), or s, v and a (3).
    Every piece is then split in two (the verification's five points per
    half are the optimisation's nine).

    Returns (t, s, v, a) arrays of 2N + 1 knots, and the largest correction
    made to an input (m/s^3) or duration (s).
    """
    u = np.empty(N)
    h = np.empty(N)
    for k in range(N):
        u[k] = X[k * _STRIDE + 3]
        h[k] = X[k * _STRIDE + 4]
    target = np.array([X[N * _STRIDE], X[N * _STRIDE + 1], X[N * _STRIDE + 2]])
    st = np.empty((N + 1, 3))
    # unknowns: h of the last piece, then u of the last pieces
    nq = min(n_end, N + 1)
    J = np.zeros((3, 3))
    r = np.zeros(3)
    corr = 0.0
    for _ in range(8):
        _integrate(X, N, u, h, st)
        worst = 0.0
        for e in range(nq):
            r[e] = st[N, e] - target[e]
            worst = max(worst, abs(r[e]))
        if worst <= 1e-15 * max(1.0, abs(target[0])):
            break
        for q in range(nq):
            if q == 0:
                step = 1e-7 * h[N - 1]
                h[N - 1] += step
            else:
                kq = N - q
                step = 1e-6 * max(1.0, abs(u[kq]))
                u[kq] += step
            _integrate(X, N, u, h, st)
            for e in range(nq):
                J[e, q] = (st[N, e] - target[e] - r[e]) / step
            if q == 0:
                h[N - 1] -= step
            else:
                u[N - q] -= step
        # a singular Jacobian: the last pieces cannot move the end state,
        # so no consistent knots exist for this solution (it is not used)
        Jq = J[:nq, :nq]
        colnorms = 1.0
        for q in range(nq):
            colnorms *= max(np.abs(Jq[:, q]).max(), 1e-300)
        if not abs(np.linalg.det(Jq)) > 1e-12 * colnorms:
            corr = np.inf
            break
        d = np.linalg.solve(Jq, r[:nq])
        for q in range(nq):
            corr = max(corr, abs(d[q]))
            if q == 0:
                h[N - 1] -= d[q]
            else:
                u[N - q] -= d[q]
    _integrate(X, N, u, h, st)
    t = np.empty(2 * N + 1)
    s = np.empty(2 * N + 1)
    v = np.empty(2 * N + 1)
    a = np.empty(2 * N + 1)
    t[0] = 0.0
    for k in range(N):
        s0, v0, a0 = st[k, 0], st[k, 1], st[k, 2]
        tau = 0.5 * h[k]
        s[2 * k] = s0
        v[2 * k] = v0
        a[2 * k] = a0
        t[2 * k + 1] = t[2 * k] + tau
        s[2 * k + 1] = s0 + tau * (v0 + tau * (0.5 * a0 + tau * u[k] / 6.0))
        v[2 * k + 1] = v0 + tau * (a0 + 0.5 * u[k] * tau)
        a[2 * k + 1] = a0 + u[k] * tau
        t[2 * k + 2] = t[2 * k] + h[k]
    s[2 * N] = st[N, 0]
    v[2 * N] = st[N, 1]
    a[2 * N] = st[N, 2]
    return t, s, v, a, corr
