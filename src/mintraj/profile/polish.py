"""The optimisation stage of the fast speed profile (beyond the paper).

:func:`polish_knots` takes the verified greedy profile of
:mod:`mintraj.profile.core` (knot arrays) and returns a faster one that keeps
the same limits, or None.  The optimisation itself, a compiled interior-point
method on the greedy's pieces, is described in
:mod:`mintraj.profile._polish`; this module builds its problem from the knots
and turns its solution back into knots.

When it runs (``polish=None``, the default of
:func:`mintraj.min_time_profile`) is decided in :mod:`mintraj.profile.core`:
where the radial-jerk limit costs the greedy profile time.  Where that limit
never binds, the jerk ellipse acts as a bound on the tangential jerk, for
which the greedy is within a few hundredths of a per cent of the optimum
(Ruckig's on lines, the NLP's on the demo path); where it binds, the greedy
can be several per cent slower (benchmarks/RESULTS_nlp_gap.md).
"""

from __future__ import annotations

import numpy as np

from ..limits import Limits
from . import _polish as polish_kernels
from . import tolerances

__all__ = ["piece_limits", "piece_state", "polish_knots"]

# Pieces of the optimisation: the greedy's knots, merged so that a piece
# lasts at least _MERGE times their median duration (this drops the greedy's
# very short pieces; the interior-point method does not need a feasible
# start).  Merging more (2.5) halved the cost but let the optimum exploit
# the sparser evaluation points.
_MERGE = 1.0
# Caps of the limits in the optimisation (ellipse values, and v/v_max), below
# the verification's 1 + 1e-3 so that an iterate a hair outside them still
# passes it.
_CAP_ACC = 1.0 - 5e-4
_CAP_JERK = 1.0 - 1.5e-3
_CAP_SPEED = 1.0 - 1e-4
# The longest arc length a piece may cover, in sample intervals (or its start
# length, if longer): the limits are imposed at nine points of each piece,
# which must resolve the curvature between the samples.
_SPAN = 1.25
# Bounds of each piece's duration, as shares of its start value.
_H_LO = 0.25
_H_HI = 4.0
_MU0 = 1e-6
# Largest correction of an input (m/s^3) or a duration (s) that making the
# knots exact cubics may need (it is of the order of the continuity residual).
_MAX_CORRECTION = 1e-3
_MAX_ITER = 100
_TOL = 1e-9


def piece_state(x: np.ndarray, theta: float) -> tuple[float, float, float, np.ndarray]:
    """The state at a point of one piece of the optimisation, with its derivatives.

    Parameters
    ----------
    x : array_like, shape (5,)
        The piece's variables (s0 m, v0 m/s, a0 m/s^2, u m/s^3, h s): start
        state, constant jerk and duration.
    theta : float
        Where in the piece, as a share of its duration (0 to 1).

    Returns
    -------
    s, v, a : float
        Arc length (m), speed (m/s) and tangential acceleration (m/s^2) at
        ``theta * h``.
    jacobian : ndarray, shape (4, 5)
        Derivatives of s, v, a and u in x.
    """
    x = np.ascontiguousarray(x, dtype=float)
    jacobian = np.zeros((4, 5))
    s, v, a = polish_kernels._state(x, float(theta), jacobian)
    return float(s), float(v), float(a), jacobian


def piece_limits(s: np.ndarray, kappa: np.ndarray, dkappa: np.ndarray, lim: Limits,
                 x: np.ndarray, theta: float, weights: np.ndarray | None = None,
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The optimisation's limit functions at a point of a piece, with the
    derivatives the interior-point method uses (exposed so that they can be
    checked against finite differences).

    Parameters
    ----------
    s, kappa, dkappa : ndarray, shape (n,)
        Samples of the path: arc length (m), curvature (1/m) and its
        derivative (1/m^2), interpolated as the profile does.
    lim : Limits
        The limits (``v_max`` is not used: the speed is returned as it is).
    x : array_like, shape (5,)
        The piece's variables, as in :func:`piece_state`.
    theta : float
        Where in the piece, as a share of its duration (0 to 1).
    weights : array_like, shape (6,), optional
        Multipliers of the three limit functions and, at ``theta = 1``, of
        the three continuity residuals (s, v, a at the piece's end minus the
        next piece's start); the Hessian returned is the weighted sum of
        theirs.  Without them, no Hessian is computed (zeros).

    Returns
    -------
    values : ndarray, shape (3,)
        The squared acceleration-ellipse value, the squared jerk-ellipse
        value (1 = at the limit) and the speed (m/s).
    gradient : ndarray, shape (3, 5)
        Their gradients in x.
    hessian : ndarray, shape (5, 5)
        The weighted Hessian (symmetric).
    """
    x = np.ascontiguousarray(x, dtype=float)
    order = 1 if weights is None else 2
    w = np.zeros(6) if weights is None else np.ascontiguousarray(weights, dtype=float)
    gradient = np.zeros((3, 5))
    lower = np.zeros((5, 5))
    values = polish_kernels._point(
        np.ascontiguousarray(s, dtype=float), np.ascontiguousarray(kappa, dtype=float),
        np.ascontiguousarray(dkappa, dtype=float), x, float(theta),
        np.array([lim.a_t_max, lim.a_r_max, lim.j_r_max, lim.j_t_max]), order,
        np.zeros((4, 5)), gradient, w, lower, np.zeros((8, 5)), np.nan, 0)
    hessian = np.tril(lower) + np.tril(lower, -1).T
    return np.array(values, dtype=float), gradient, hessian


def polish_knots(s, kappa, dkappa, knots, lim: Limits, v_end, a_end,
                 max_iter: int | None = None):
    """Optimise a clean greedy profile locally.

    Parameters
    ----------
    s, kappa, dkappa : ndarray (n,)
        The kernels' samples: arc length (m), curvature (1/m), dkappa/ds
        (1/m^2), joints split (see :func:`mintraj.profile.core.sampled_arrays`).
    knots : tuple of ndarray
        The greedy profile (t, s, v, a_T): s, m, m/s, m/s^2.
    lim : Limits
    v_end, a_end : float or None
        End conditions (None: free), as given to the profile.
    max_iter : int, optional
        Interior-point iterations (default _MAX_ITER).

    Returns
    -------
    knots : tuple of ndarray or None
        Knots (t, s, v, a_T) of a profile whose limits hold at the
        optimisation's points (to be proven by the caller), or None if the
        optimisation found none.
    iterations : int
        Interior-point iterations run.
    """
    knot_t, knot_s, knot_v, knot_a = (np.ascontiguousarray(a, dtype=np.float64) for a in knots)
    # Joints where dkappa/ds jumps (with the extra sample 1 um after them): a
    # knot pinned to each, so that no evaluation point crosses the jump; the
    # piece from it covers the extra interval at once (a piece that short
    # would be dropped from the output, and its neighbours' jerk with it).
    joints = np.flatnonzero(np.diff(s) < tolerances.JOINT_INTERVAL)
    for j in joints:
        knot_t, knot_s, knot_v, knot_a = polish_kernels.split_at(knot_t, knot_s, knot_v, knot_a, float(s[j]))
    pinned = np.zeros(knot_t.shape[0], dtype=bool)
    inside = np.zeros(knot_t.shape[0], dtype=bool)
    for j in joints:
        pinned |= np.abs(knot_s - s[j]) <= 1e-12
        inside |= (knot_s > s[j] + 1e-12) & (knot_s <= s[j + 1] + 1e-12)
    keep = _merged(knot_t, pinned) & ~inside
    keep[-1] = True
    knot_t, knot_s, knot_v, knot_a, pinned = knot_t[keep], knot_s[keep], knot_v[keep], knot_a[keep], pinned[keep]
    N = knot_t.shape[0] - 1
    if N < 2:
        return None, 0
    h = np.diff(knot_t)
    X0 = np.zeros(8 * N + 3)
    X0[0:8 * N:8] = knot_s[:-1]
    X0[1:8 * N:8] = knot_v[:-1]
    X0[2:8 * N:8] = knot_a[:-1]
    X0[3:8 * N:8] = np.diff(knot_a) / h
    X0[4:8 * N:8] = h
    X0[8 * N:] = knot_s[-1], knot_v[-1], knot_a[-1]
    fixed = np.zeros(8 * N + 3, dtype=np.bool_)
    fixed[0:3] = True  # the start state
    fixed[8 * N] = True  # the end of the path
    fixed[8 * N + 1] = v_end is not None
    fixed[8 * N + 2] = v_end is not None and a_end is not None
    fixed[0:8 * N + 1:8] |= pinned
    scale = np.ones(8 * N + 3)
    scale[1::8] = lim.v_max
    scale[2::8] = lim.a_t_max
    scale[3:8 * N:8] = lim.j_t_max
    scale[4:8 * N:8] = h
    l4 = np.array([lim.a_t_max, lim.a_r_max, lim.j_r_max, lim.j_t_max])
    caps = np.array([_CAP_ACC, _CAP_JERK, lim.v_max * _CAP_SPEED, _H_LO, _H_HI])
    span = _SPAN * np.maximum(np.diff(knot_s), _sample_spacing(s, knot_s[:-1]))
    s_joint = np.where(pinned[1:], knot_s[1:], np.nan)
    at_rest = knot_v[0] == 0.0 and knot_a[0] == 0.0 and v_end in (None, 0.0) and a_end in (None, 0.0)
    _, X, iterations, found, _ = polish_kernels.polish(
        s, kappa, dkappa, l4, caps, X0, N, fixed, scale, span, s_joint, bool(at_rest), _MU0,
        int(_MAX_ITER if max_iter is None else max_iter), _TOL)
    iterations = int(iterations)
    if not found:
        return None, iterations
    n_end = 1 if v_end is None else (2 if a_end is None else 3)
    t, s_k, v_k, a_k, corr = polish_kernels.consistent_knots(X, N, n_end)
    if not (corr < _MAX_CORRECTION and np.all(np.diff(t) > 0.0)
            and np.all(np.diff(s_k) >= -1e-12) and np.all(v_k >= -1e-12)):
        return None, iterations
    return (t, s_k, v_k, a_k), iterations


def _sample_spacing(s, at):
    """Length of the sample interval at each arc length in `at` (m); an
    extra interval at a joint counts as the one after it."""
    gaps = np.diff(s)
    short = np.flatnonzero(gaps < tolerances.JOINT_INTERVAL)
    if short.size:
        gaps = gaps.copy()
        gaps[short] = gaps[np.minimum(short + 1, gaps.shape[0] - 1)]
    i = np.clip(np.searchsorted(s, at, side="right") - 1, 0, gaps.shape[0] - 1)
    return gaps[i]


def _merged(knot_t, pinned):
    """Knots kept for the optimisation: the ends, the pinned ones, and
    others at least _MERGE median piece durations apart."""
    m = knot_t.shape[0]
    keep = np.zeros(m, dtype=bool)
    keep[0] = keep[-1] = True
    keep |= pinned
    gap = _MERGE * float(np.median(np.diff(knot_t)))
    last = knot_t[0]
    end = knot_t[-1]
    for q in range(1, m - 1):
        if keep[q]:
            last = knot_t[q]
        elif knot_t[q] - last >= gap and end - knot_t[q] >= gap:
            keep[q] = True
            last = knot_t[q]
    return keep
