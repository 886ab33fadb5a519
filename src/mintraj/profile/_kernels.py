"""Compiled kernels of the minimum-time speed profile.

Representation
--------------
The profile is built as a sequence of *knots* (t, s, v, a) in time between
which the input ``u = d2v/dt2`` is constant, so that s(t) is an exact cubic
on every piece.  :class:`mintraj.trajectory.Trajectory` interpolates knots with
quintic Hermite pieces, which reproduce such cubics exactly; the output is
therefore exact kinematics between knots, not only at them.

Kinematics (kappa = curvature, dk = dkappa/ds):
    a_R = v^2 kappa,   j_T = u - v^3 kappa^2,   j_R = 3 v a kappa + v^3 dk.

Algorithm (see ``velocity-profile.md``)
---------------------------------------
1. ``step1``: speed and acceleration only, forward/backward in w = v^2 on the
   arc-length samples -> the envelope U(s) every feasible profile lies under.
2. Jerk.  A greedy pass in time integrates with the largest admissible input
   while a *braking test* (the state reached if we switched to the smallest
   admissible input now) stays under the envelope; where the test fails the
   switch time is found by bisection, which yields the tangent jerk-bounded
   transition of the paper's single-point repair.  Places the greedy cannot
   follow upwards (minima of U, where U touches the limit curve, and the end)
   are prepared beforehand by *cones*: the same greedy pass run backwards on
   the reversed path from the touching state, which lowers the envelope
   before them (the paper's interval repair).  The end cone is spliced on
   exactly, so the end state is met to rounding.

The braking tests are most of the cost, so the greedy runs them lazily: it
commits up to _LAZY_MAX steps untested while a later state of the same pass
passes (its braking manoeuvre is a safe continuation of every state before
it), and on a failure rolls back and halves the run.  A greedy that keeps
switching at the boundary of the safe set by rounding amounts (Zeno) follows
that boundary with a constant input instead, and gives up (ERR_STUCK) if
even that makes no progress.

Everything here is O(N) memory; the braking tests are short (a few samples)
except near switches.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit, types
from numba.types import boolean as B
from numba.types import float64 as F
from numba.types import int64 as I

from .status import (BRAKE_AT_END, BRAKE_GOES_ON, BRAKE_NO_ROOM, BRAKE_ON_CONE, BRAKE_OVER,
                     BRAKE_STOPPED, BRAKE_UNDER, ERR_CAPACITY, ERR_END, ERR_END_CONE, ERR_START,
                     ERR_STALL, ERR_STUCK, ERR_V_END, ERR_V_START, OK)

# Every kernel has an explicit signature (F float, I integer, B flag, V 1-D
# float array), so it is compiled once, at import (or loaded from numba's
# cache).  Without one, numba types a constant argument of a call between
# kernels (n_cone=0, commit=True, stop=False, ...) as a literal and compiles the
# callee, and everything it calls, once more for every such constant.
# A kernel must therefore be defined after the kernels it calls.
#
# The helpers called per piece or per step that take arrays but neither
# allocate nor return one are compiled with _nrt=False: numba's runtime then
# leaves the reference counts of their array arguments alone.  Each count is
# an atomic update, and these calls made them a third of a pass's time
# (benchmarks/kernel_hotspots.py shows where the time goes).  The parts of
# the braking test's loop, which runs for most of a pass's time, are also
# inlined (inline="always", at numba's level): as calls they cost the
# slowest paths about 5 %.
# A helper called once per step from a kernel that does count references
# (the greedy) gets scalars, or is called only where it does real work:
# every array argument of such a call is counted on the way in and out.
V = F[::1]

# The cone the forward pass joins where it reaches it tangentially (the end
# state's backward pass): knots in driving order, arc length s (m), time t
# (s), speed v (m/s), acceleration a (m/s^2), the first n of them used, and
# s0 = s[0] where it begins (1e300 without a cone).
Cone = namedtuple("Cone", ["s", "t", "v", "a", "n", "s0"])
ConeType = types.NamedTuple([V, V, V, V, I, F], Cone)
# The envelope a greedy pass stays under: w = v^2 (m^2/s^2) and the follow
# threshold (m/s^2, see follow_threshold) at the samples.
Envelope = namedtuple("Envelope", ["w", "a_follow"])
EnvelopeType = types.NamedUniTuple(V, 2, Envelope)
# Output buffers of a pass's knots: time (s), arc length (m), speed (m/s),
# acceleration (m/s^2); the input is constant between two knots.
Knots = namedtuple("Knots", ["t", "s", "v", "a"])
KnotsType = types.NamedUniTuple(V, 4, Knots)
# One sample interval of the path: its ends' arc lengths s0 < s1 (m), and
# the curvature (1/m) and dkappa/ds (1/m^2) there, passed by value.  The
# helpers a piece calls many times (a ceiling's root search, a piece's end
# bounds) take it instead of the sample arrays, whose reference counts a
# call updates (see above).
Interval = namedtuple("Interval", ["s0", "s1", "k0", "k1", "d0", "d1"])
IntervalType = types.NamedUniTuple(F, 6, Interval)

# The greedy's state: arc length s (m), speed v (m/s), acceleration a
# (m/s^2) at time t (s); and a piece it plans: constant jerk u (m/s^3) for
# tau (s), whether it ends on the next sample, and the input's bounds at
# its start (m/s^3).
Motion = namedtuple("Motion", ["s", "v", "a", "t"])
MotionType = types.NamedUniTuple(F, 4, Motion)
Piece = namedtuple("Piece", ["u", "tau", "reached", "ulo", "uhi"])
PieceType = types.NamedTuple([F, F, B, F, F], Piece)


_BISECT = 48
# Longest run of greedy steps between two braking tests (see greedy()):
# _LAZY_MAX, or a _LAZY_SHARE-th of the samples the last test spanned.
_LAZY_MAX = 16
_LAZY_SHARE = 4
# Iterations without progress before the greedy stops switching and follows
# the boundary of the safe set with a constant input (see greedy()).
_ZENO = 8
_CHATTER = 8
_ZENO_GIVE_UP = 64
# Rounds of fitting a piece's input to the jerk ellipse at its end.
_END_FIT = 3
# Bisection steps for where a piece's input leaves the jerk ellipse, and the
# least share of the piece kept at full input before it is cut there.
_EVENT_BISECT = 30
_EVENT_MIN_SHARE = 0.05
# Tolerance of the ceiling checks in the braking test, relative to a_t,max.
_CEIL_TOL = 1e-6
# A minimum of U below the limit curve gets a cone when d(a_env)/dt across
# +-_CONE_REACH samples exceeds _CONE_SHARP j_T,max (smooth minima the
# greedy follows by itself are left alone: each cone costs two short passes).
_CONE_REACH = 3
_CONE_SHARP = 0.25
# Floor threshold above the follow threshold by more than this share of
# a_t,max: a kink of U that gets a cone.
_KINK_TOL = 1e-6


@njit((F, F, F, F, F), cache=True, error_model="numpy")
def _lerp(s0, s1, x0, x1, s):
    """x at arc length s, linear between (s0, x0) and (s1, x1), held outside."""
    h = s1 - s0
    if h <= 0.0:
        return x0
    f = (s - s0) / h
    if f < 0.0:
        f = 0.0
    elif f > 1.0:
        f = 1.0
    return x0 + f * (x1 - x0)


@njit((V, V, I, F), cache=True, error_model="numpy", _nrt=False)
def _interp(S, X, i, s):
    return _lerp(S[i], S[i + 1], X[i], X[i + 1], s)


@njit((V, V, V, I), cache=True, error_model="numpy", _nrt=False)
def _interval(S, kappa, dkappa, i):
    """Sample interval i (between samples i and i + 1) by value."""
    return Interval(S[i], S[i + 1], kappa[i], kappa[i + 1], dkappa[i], dkappa[i + 1])


@njit((IntervalType, F), cache=True, error_model="numpy")
def _curvature_in(iv, s):
    """Curvature and dkappa/ds at arc length s in the sample interval iv.

    The curvature is the cubic Hermite interpolant of the known kappa and
    dkappa/ds (linear interpolation would cut the peaks of kappa), and
    dkappa/ds its derivative: a quadratic that also matches the curvature
    change over the interval (linear interpolation misses the bulge of
    dkappa/ds, and so a few per cent of the radial jerk).  Outside the
    interval, the values at its ends.
    """
    h = iv.s1 - iv.s0
    if h <= 0.0:
        return iv.k0, iv.d0
    x = (s - iv.s0) / h
    if x <= 0.0:
        return iv.k0, iv.d0
    if x >= 1.0:
        return iv.k1, iv.d1
    x2 = x * x
    x3 = x2 * x
    k0 = iv.k0
    k1 = iv.k1
    d0 = iv.d0
    d1 = iv.d1
    k = ((2.0 * x3 - 3.0 * x2 + 1.0) * k0 + (x3 - 2.0 * x2 + x) * h * d0
         + (-2.0 * x3 + 3.0 * x2) * k1 + (x3 - x2) * h * d1)
    dk = ((6.0 * x2 - 6.0 * x) * (k0 - k1) / h
          + (3.0 * x2 - 4.0 * x + 1.0) * d0 + (3.0 * x2 - 2.0 * x) * d1)
    return k, dk


@njit((V, V, V, I, F), cache=True, error_model="numpy", _nrt=False)
def _curvature_at(S, kappa, dkappa, i, s):
    """Curvature and dkappa/ds between samples i and i + 1 (see _curvature_in)."""
    return _curvature_in(_interval(S, kappa, dkappa, i), s)


@njit((F, F, F, F, F, F), cache=True, error_model="numpy")
def accel_bounds(v, k, dk, a_t, a_r, j_r):
    """Interval [lo, hi] of tangential acceleration allowed at speed v.

    The acceleration ellipse, and the radial jerk j_R = 3 v a k + v^3 dk
    kept within 0.95 j_R,max so that some tangential jerk stays available.
    """
    r = v * v * abs(k) / a_r
    if r >= 1.0:
        A = 0.0
    else:
        A = a_t * math.sqrt(1.0 - r * r)
    lo = -A
    hi = A
    c = 3.0 * v * k
    if c != 0.0:
        b = v * v * v * dk
        jr = 0.95 * j_r
        x1 = (-jr - b) / c
        x2 = (jr - b) / c
        if x1 > x2:
            x1, x2 = x2, x1
        if x1 > lo:
            lo = x1
        if x2 < hi:
            hi = x2
    return lo, hi


@njit((F, F, F, F, F, F), cache=True, error_model="numpy")
def input_bounds(v, a, k, dk, j_r, j_t):
    """Interval [lo, hi] of u = d2v/dt2 allowed by the jerk ellipse."""
    v3 = v * v * v
    jr = 3.0 * v * a * k + v3 * dk
    q = 1.0 - (jr / j_r) ** 2
    if q > 0.0:
        JT = j_t * math.sqrt(q)
    else:
        JT = 0.0
    c = v3 * k * k
    return c - JT, c + JT


# Limit curve: share of the (already reserved) radial jerk that the
# acceleration window of accel_bounds must leave open at the limit speed.
_LIMIT_CURVE_JR = 0.95
# Where a hard cap of the limit curve (v_max, or the radial acceleration's
# speed) cannot be held, the largest share of the cap by which the limit
# comes down to the speed that can be held (see limit_curve).
_HOLD_SHARE = 0.02


@njit((F, F, F, F, F, F), cache=True, error_model="numpy")
def _window_gap(v, k, dk, a_t, a_r, jr):
    """> 0 when no tangential acceleration keeps |j_R| <= jr at speed v:
    v^3 |dk| - jr - 3 v |k| A(v), A the acceleration-ellipse bound."""
    r = v * v * k / a_r
    A = a_t * math.sqrt(1.0 - r * r) if r < 1.0 else 0.0
    return v * v * v * dk - jr - 3.0 * v * k * A


@njit((V, V, F, F, F, F, F, F), cache=True, error_model="numpy")
def limit_curve(kappa, dkappa, v_max, a_r, j_r, a_t, j_t, hold_share):
    """Speed limit from v_max, the radial acceleration and the radial jerk.

    Radial jerk j_R = 3 v a kappa + v^3 dkappa/ds: some tangential
    acceleration a must keep it within the limit; decelerating into a curve
    (and accelerating out of it) cancels the v^3 dkappa/ds term, so only the
    existence of such an a is required, not |v^3 dkappa/ds| <= j_R,max at
    constant speed.

    The tangential jerk gives no static bound here.  Holding a speed on an
    arc takes u = v^3 kappa^2 (j_T = u - v^3 kappa^2 = 0), so v^3 kappa^2 <=
    j_T,max holds only where the speed must stay constant for long; through
    a short curvature peak the optimum passes above it with a_T rising (a
    single 90-degree turn with the loaded warehouse limits: 0.63 against
    0.52 m/s at the apex).  Where the motion cannot do that, the greedy's
    braking test and the verification-repair loop keep the limit.

    A hard cap is different: v_max, or the radial acceleration's speed
    sqrt(a_r / |kappa|) (there a_T = 0), cannot be passed above.  A state
    held at a cap has a = 0 and needs u = 0, which the jerk ellipse allows
    only while (v^3 kappa^2 / j_T)^2 + (v^3 dkappa / j_R)^2 <= 1; beyond it
    u is forced up (input_bounds' lower end is positive), a rises and the
    speed leaves the cap.  The optimum dips under the cap ahead of such a
    stretch; the greedy's follow threshold does not see the forced rise (its
    fall rate is clamped at 0), so a pass held at the cap broke it and the
    repair loop could not always recover (a feasible lap refused, see
    tests/data/refused_at_coarse_ds).  Where the speed that can be held lies
    within hold_share of the cap (_HOLD_SHARE for the jerk-limited profile;
    0 for step 1 alone, which has no tangential jerk), it is the limit: that
    costs at most that share of the speed along the stretch (the optimum's
    dip is shallower on short stretches).  Further below, the cap comes down
    by less, linearly to nothing where the held speed lies twice that share
    below it, so that the limit curve stays continuous in the path (a jump
    there makes the travel time jump under the optimisers' finite
    differences); from there on the dip is left to the greedy's braking test
    and the repairs, as before: capping there would forbid passing above the
    held speed through a short peak, as above.  Both jerk limits enter with
    the radial jerk's shares.
    """
    n = kappa.shape[0]
    out = np.empty(n)
    jr = 0.95 * _LIMIT_CURVE_JR * j_r
    jt = 0.95 * _LIMIT_CURVE_JR * j_t
    for i in range(n):
        v = v_max
        k = abs(kappa[i])
        if k > 0.0:
            va = math.sqrt(a_r / k)
            if va < v:
                v = va
        dk = abs(dkappa[i])
        hold = (k * k / jt) ** 2 + (dk / jr) ** 2
        if hold > 0.0 and hold_share > 0.0:
            # g: how far below the cap the held speed lies, as a share of
            # it; the cap comes down by g up to hold_share, then by less, to
            # nothing at twice that (continuous in the path: the optimisers
            # difference travel times)
            g = 1.0 - hold ** (-1.0 / 6.0) / v
            if g > 0.0:
                r = g if g <= hold_share else 2.0 * hold_share - g
                if r > 0.0:
                    v *= 1.0 - r
        if dk > 0.0 and _window_gap(v, k, dk, a_t, a_r, jr) > 0.0:
            # g(0) = -jr < 0 < g(v): bisect for the largest admissible speed
            lo = 0.0
            hi = v
            for _b in range(40):
                mid = 0.5 * (lo + hi)
                if _window_gap(mid, k, dk, a_t, a_r, jr) > 0.0:
                    hi = mid
                else:
                    lo = mid
                if hi - lo <= 1e-9 * hi:
                    break
            v = lo
        out[i] = v
    return out


@njit((V, V, V, V, F, F, F, F, F, B), cache=True, error_model="numpy")
def step1(S, kappa, dkappa, vlim, w_start, w_end, a_t, a_r, j_r, optimistic):
    """Speed/acceleration-limited maximum profile in w = v^2 (step 1).

    w_end < 0 leaves the end free.  Returns w at the samples.

    Over a sample interval the acceleration bounds are taken at the end
    where they are tighter: the profile is then one the limits allow
    between samples too (what the jerk step follows).  With `optimistic`
    they are taken where they are looser instead, so that no motion within
    the limits lies above the result (up to the bounds' variation inside an
    interval): a test that a boundary speed can be kept at all, which the
    tighter profile would fail by its discretisation on coarse samples.

    The acceleration window of accel_bounds may exclude a = 0 where the
    radial jerk's v^3 dkappa/ds term must be cancelled (decelerate into a
    tightening curve, accelerate out of an opening one); the passes keep
    that sign instead of clamping to a = 0, so the envelope carries the
    forced slopes the jerk step then follows.
    """
    n = S.shape[0]
    w = np.empty(n)
    for i in range(n):
        w[i] = vlim[i] * vlim[i]
    if w_start < w[0]:
        w[0] = w_start
    for i in range(n - 1):
        ds = S[i + 1] - S[i]
        lo, hi = accel_bounds(math.sqrt(w[i]), kappa[i], dkappa[i], a_t, a_r, j_r)
        # the bound ahead at a speed the limit curve admits there (above it
        # the radial-jerk window may be empty)
        wt = min(max(w[i] + 2.0 * hi * ds, 0.0), w[i + 1])
        lo2, hi2 = accel_bounds(math.sqrt(wt), kappa[i + 1], dkappa[i + 1], a_t, a_r, j_r)
        if hi2 >= lo2 and (hi2 > hi if optimistic else hi2 < hi):
            hi = hi2
        wt = max(w[i] + 2.0 * hi * ds, 0.0)
        if wt < w[i + 1]:
            w[i + 1] = wt
    if w_end >= 0.0 and w_end < w[n - 1]:
        w[n - 1] = w_end
    for i in range(n - 1, 0, -1):
        ds = S[i] - S[i - 1]
        lo, hi = accel_bounds(math.sqrt(w[i]), kappa[i], dkappa[i], a_t, a_r, j_r)
        wt = min(max(w[i] - 2.0 * lo * ds, 0.0), w[i - 1])
        lo2, hi2 = accel_bounds(math.sqrt(wt), kappa[i - 1], dkappa[i - 1], a_t, a_r, j_r)
        if lo2 <= hi2 and (lo2 < lo if optimistic else lo2 > lo):
            lo = lo2
        wt = max(w[i] - 2.0 * lo * ds, 0.0)
        if wt < w[i - 1]:
            w[i - 1] = wt
    return w


@njit((V, V, V, V, V), cache=True, error_model="numpy")
def step1_knots(S, w, out_t, out_v, out_a):
    """Time knots of a step-1 profile (constant acceleration per interval)."""
    n = S.shape[0]
    t = 0.0
    for i in range(n):
        out_v[i] = math.sqrt(max(w[i], 0.0))
    for i in range(n - 1):
        ds = S[i + 1] - S[i]
        a = (w[i + 1] - w[i]) / (2.0 * ds)
        out_a[i] = a
        vs = out_v[i] + out_v[i + 1]
        out_t[i] = t
        if vs <= 0.0:
            return -1.0
        t += 2.0 * ds / vs
    out_t[n - 1] = t
    out_a[n - 1] = out_a[n - 2] if n > 1 else 0.0
    return t


# --------------------------------------------------------------- kinematics
@njit((F, F, F, F), cache=True, error_model="numpy")
def _advance(v, a, u, tau):
    ds = tau * (v + tau * (0.5 * a + tau * u / 6.0))
    return ds, v + tau * (a + 0.5 * u * tau), a + u * tau


@njit((F, F, F), cache=True, error_model="numpy")
def _stop_time(v, a, u):
    """Smallest tau > 0 with v + a tau + u tau^2 / 2 = 0, or -1."""
    if u == 0.0:
        if a < 0.0:
            return -v / a
        return -1.0
    c2 = 0.5 * u
    disc = a * a - 4.0 * c2 * v
    if disc < 0.0:
        return -1.0
    sq = math.sqrt(disc)
    best = -1.0
    r1 = (-a - sq) / (2.0 * c2)
    r2 = (-a + sq) / (2.0 * c2)
    if r1 > 1e-300:
        best = r1
    if r2 > 1e-300 and (best < 0.0 or r2 < best):
        best = r2
    return best


@njit((F, F, F, F), cache=True, error_model="numpy")
def _time_for_distance_robust(v, a, u, d):
    ts = _stop_time(v, a, u)
    if ts > 0.0:
        dd, _, _ = _advance(v, a, u, ts)
        if dd < d:
            return -1.0
        hi = ts
    else:
        # speed stays positive: expand until the distance is covered
        hi = d / v if v > 0.0 else 1.0
        for _ in range(200):
            dd, _, _ = _advance(v, a, u, hi)
            if dd >= d:
                break
            hi *= 2.0
    lo = 0.0
    # initial guess from the quadratic model
    disc = v * v + 2.0 * a * d
    if disc > 0.0 and v + math.sqrt(disc) > 0.0:
        x = 2.0 * d / (v + math.sqrt(disc))
    else:
        x = 0.5 * hi
    if x <= lo or x >= hi:
        x = 0.5 * (lo + hi)
    for _ in range(100):
        dd, vv, _ = _advance(v, a, u, x)
        f = dd - d
        if f > 0.0:
            hi = x
        else:
            lo = x
        if abs(f) <= 1e-15 * d or hi - lo <= 1e-16 * hi:
            return x
        xn = x - f / vv if vv > 0.0 else -1.0
        if xn <= lo or xn >= hi:
            xn = 0.5 * (lo + hi)
        x = xn
    return x


@njit((F, F, F, F), cache=True, error_model="numpy")
def time_for_distance(v, a, u, d):
    """Time to cover distance d from (v, a) under constant u, or -1 if the
    speed reaches zero first."""
    if d <= 0.0:
        return 0.0
    # Fast path: Newton from the constant-acceleration estimate; the robust
    # bracketed search below handles what it cannot prove.
    disc = v * v + 2.0 * a * d
    if disc > 0.0 and v > 0.0:
        x = 2.0 * d / (v + math.sqrt(disc))
        for _it in range(12):
            dd, vv, _ = _advance(v, a, u, x)
            f = dd - d
            if abs(f) <= 1e-14 * d:
                if u >= 0.0 and a >= 0.0:
                    return x
                ts = _stop_time(v, a, u)
                if ts < 0.0 or ts >= x:
                    return x
                break
            if vv <= 0.0:
                break
            xn = x - f / vv
            if xn <= 0.0:
                break
            x = xn
    return _time_for_distance_robust(v, a, u, d)


# ----------------------------------------------------------------- envelope
@njit((V, V, V, V, F, F, F, F), cache=True, error_model="numpy")
def follow_threshold(S, kappa, dkappa, w_env, a_t, a_r, j_r, j_t):
    """At every sample: the largest acceleration from which a state on the
    envelope can still bend down fast enough to stay under it later
    (linear between samples, so the threshold is continuous in s).

    The acceleration ceiling at the envelope speed (where the radial-jerk
    window closes from above it can fall faster than the jerk lets a
    follow) enters the same backward recursion: a state at the threshold
    gets under every ceiling ahead in time.  The ceiling is taken at the
    envelope speed; below the envelope it usually lies higher (a heuristic
    for where to start braking; the limits themselves are checked by the
    braking test and the verification pass)."""
    n = S.shape[0]
    a_follow = np.empty(n)
    a_env = np.empty(n)
    for i in range(n):
        lo = i - 1 if i > 0 else 0
        hi = i + 1 if i < n - 1 else n - 1
        a_env[i] = (w_env[hi] - w_env[lo]) / (2.0 * (S[hi] - S[lo]))
        if hi > i:
            # not more than the slope ahead: where the envelope runs into a
            # plateau (v_max), a state on it must end with a <= 0, else the
            # greedy switches again and again by rounding amounts
            fwd = (w_env[hi] - w_env[i]) / (2.0 * (S[hi] - S[i]))
            if fwd < a_env[i]:
                a_env[i] = fwd
    a_follow[n - 1] = a_env[n - 1]
    for i in range(n - 2, -1, -1):
        ds = S[i + 1] - S[i]
        vm = 0.5 * (math.sqrt(w_env[i]) + math.sqrt(w_env[i + 1]))
        lo, hi = input_bounds(vm, a_env[i], kappa[i], dkappa[i], j_r, j_t)
        tau = ds / vm if vm > 1e-9 else 1e9
        # lo is the fastest fall of a; where v^3 kappa^2 exceeds the
        # tangential jerk limit it is > 0 (j_T = u - v^3 kappa^2: the
        # acceleration rises whatever the input), and the threshold lies
        # below the next one by that rise
        nxt = a_follow[i + 1] - lo * tau
        a_follow[i] = a_env[i] if a_env[i] < nxt else nxt
        _, ahi = accel_bounds(math.sqrt(w_env[i]), kappa[i], dkappa[i], a_t, a_r, j_r)
        if ahi < a_follow[i]:
            a_follow[i] = ahi
    return a_follow


@njit((V, V, V, V, F, F, F, F), cache=True, error_model="numpy")
def floor_threshold(S, kappa, dkappa, w_env, a_t, a_r, j_r, j_t):
    """At every sample: the least acceleration from which a state on the
    envelope can still rise above the deceleration floor ahead in time
    (linear between samples).

    The floor (the lower edge of accel_bounds) rises where the radial
    jerk's window closes from below, and jumps where dkappa/ds jumps (a
    joint of a C2 path: j_R = 3 v a kappa + v^3 dkappa/ds jumps with it).
    A state that reaches such a place below the floor breaks the radial
    jerk there whatever it does next; the backward recursion with the
    largest upward input moves each rise back by the time the jerk needs.
    Taken at the envelope speed, like follow_threshold; where it lies above
    follow_threshold no continuous acceleration follows the envelope, and
    profile_knots puts a cone there."""
    n = S.shape[0]
    aL = np.empty(n)
    lo, _ = accel_bounds(math.sqrt(w_env[n - 1]), kappa[n - 1], dkappa[n - 1], a_t, a_r, j_r)
    aL[n - 1] = lo
    for i in range(n - 2, -1, -1):
        ds = S[i + 1] - S[i]
        vm = 0.5 * (math.sqrt(w_env[i]) + math.sqrt(w_env[i + 1]))
        _, up = input_bounds(vm, aL[i + 1], kappa[i], dkappa[i], j_r, j_t)
        if up < 0.0:
            up = 0.0
        tau = ds / vm if vm > 1e-9 else 1e9
        lo, _ = accel_bounds(math.sqrt(w_env[i]), kappa[i], dkappa[i], a_t, a_r, j_r)
        prev = aL[i + 1] - up * tau
        aL[i] = lo if lo > prev else prev
    return aL


@njit((V, I, F), cache=True, error_model="numpy", _nrt=False)
def _cone_bracket(cone_s, n_cone, s):
    """The cone's knot interval around arc length s (m): (lo, lo + 1) with
    cone_s[lo] <= s < cone_s[lo + 1] where s lies inside the cone's knots, by
    bisection over its n_cone knots (arc lengths cone_s, increasing)."""
    lo = 0
    hi = n_cone - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if cone_s[mid] <= s:
            lo = mid
        else:
            hi = mid
    return lo, hi


@njit((ConeType, F), cache=True, error_model="numpy", _nrt=False)
def _cone_state(cone, s):
    """Exact (t, v, a) of the cone (knots in driving order) at arc length s."""
    cone_s, cone_t, cone_v, cone_a, n_cone, _ = cone
    if s <= cone_s[0]:
        return cone_t[0], cone_v[0], cone_a[0]
    if s >= cone_s[n_cone - 1]:
        return cone_t[n_cone - 1], cone_v[n_cone - 1], cone_a[n_cone - 1]
    lo, _ = _cone_bracket(cone_s, n_cone, s)
    h = cone_t[lo + 1] - cone_t[lo]
    if h <= 0.0:
        return cone_t[lo], cone_v[lo], cone_a[lo]
    u = (cone_a[lo + 1] - cone_a[lo]) / h
    tau = time_for_distance(cone_v[lo], cone_a[lo], u, s - cone_s[lo])
    if tau < 0.0:
        tau = h
    if tau > h:
        tau = h
    _, v, a = _advance(cone_v[lo], cone_a[lo], u, tau)
    return cone_t[lo] + tau, v, a


@njit((V, V, ConeType, I, F), cache=True, error_model="numpy", _nrt=False)
def _threshold(S, a_follow, cone, i, s):
    if cone.n > 0 and s >= cone.s0:
        _, vc, acn = _cone_state(cone, s)
        return acn
    return _interp(S, a_follow, i, s)


@njit((V, V, I, F), cache=True, error_model="numpy", _nrt=False)
def _env_v(S, w_env, i, s):
    return math.sqrt(max(_interp(S, w_env, i, s), 0.0))


@njit((F, F, F, F, F, F, I, B), cache=True, error_model="numpy")
def _illinois(lo, hi, f_lo, f_hi, x, f, side, to_hi):
    """One update of an Illinois regula falsi bracket [lo, hi] (end values
    f_lo, f_hi of opposite signs) by the point x of value f: x replaces the
    end that `to_hi` names, and where the same end is replaced twice running
    the other end's value is halved, so that the secant does not stall on
    one side.  Returns (lo, hi, f_lo, f_hi, side)."""
    if to_hi:
        hi = x
        f_hi = f
        if side == -1:
            f_lo *= 0.5
        side = -1
    else:
        lo = x
        f_lo = f
        if side == 1:
            f_hi *= 0.5
        side = 1
    return lo, hi, f_lo, f_hi, side


@njit((IntervalType, F, F, F, F, F, F, F, F, B), cache=True, error_model="numpy")
def _ceiling_gap(iv, s, v, a, u, tm, a_t, a_r, j_r, upper):
    """How far (m/s^2) the piece (u for tm from (s, v, a) in interval iv) ends
    beyond the acceleration ceiling (upper: above hi, else below lo); > 0:
    beyond it."""
    dd, vm, am = _advance(v, a, u, tm)
    sm = min(s + dd, iv.s1)
    km, dm = _curvature_in(iv, sm)
    lom, him = accel_bounds(max(vm, 0.0), km, dm, a_t, a_r, j_r)
    return am - him if upper else lom - am


@njit((IntervalType, F, F, F, F, F, F, F, F, B), cache=True, error_model="numpy")
def _ceiling_event(iv, s, v, a, u, tau, a_t, a_r, j_r, upper):
    """First time in (0, tau] where a(t) meets the acceleration ceiling
    (upper: a >= hi, else a <= lo) evaluated along the piece; -1 if none.

    The time returned lies on the far side of the ceiling, within 1e-14 of
    the piece in time or 1e-12 a_t,max in acceleration.  The gap to the
    ceiling is smooth along a piece: Illinois regula falsi finds it in a few
    evaluations (plain bisection took 47 and was most of the pass's cost on
    coarse samples, where many pieces end on a ceiling).
    """
    gh = _ceiling_gap(iv, s, v, a, u, tau, a_t, a_r, j_r, upper)
    if gh <= 0.0:
        return -1.0
    gl = _ceiling_gap(iv, s, v, a, u, 0.0, a_t, a_r, j_r, upper)
    tl = 0.0
    th = tau
    if gl >= 0.0:
        # on or beyond the ceiling at the start already: the time is the
        # start's, within 2^-50 of the piece (where the gap stays >= 0 down
        # to there, which is what bisecting towards the start would find)
        t_first = tau * 0.5 ** 50
        if _ceiling_gap(iv, s, v, a, u, t_first, a_t, a_r, j_r, upper) >= 0.0:
            return t_first
        for _b in range(50):
            tm = 0.5 * (tl + th)
            if _ceiling_gap(iv, s, v, a, u, tm, a_t, a_r, j_r, upper) >= 0.0:
                th = tm
            else:
                tl = tm
            if th - tl <= 1e-14 * th:
                break
        return th
    # most pieces that meet a ceiling start on it (the pass holds it, and
    # the ceiling turns away): a probe just after the start brackets those
    h = 1e-6 * tau
    gm = _ceiling_gap(iv, s, v, a, u, h, a_t, a_r, j_r, upper)
    if gm >= 0.0:
        th = h
        gh = gm
    else:
        tl = h
        gl = gm
    side = 0
    for _b in range(60):
        tm = (tl * gh - th * gl) / (gh - gl)
        if not (tm > tl and tm < th):
            tm = 0.5 * (tl + th)
        gm = _ceiling_gap(iv, s, v, a, u, tm, a_t, a_r, j_r, upper)
        tl, th, gl, gh, side = _illinois(tl, th, gl, gh, tm, gm, side, gm >= 0.0)
        if gm >= 0.0 and gm <= 1e-12 * a_t:
            break
        if th - tl <= 1e-14 * tau:
            break
    return th


@njit((IntervalType, F, F, F, F, F, F, F, F, F), cache=True, error_model="numpy")
def _piece_end_bounds(iv, s, v, a, u, tau, a_t, a_r, j_r, j_t):
    """Input bounds of the jerk ellipse where the piece (u for tau from
    (s, v, a) in interval iv) ends: at its end, or where it first meets an
    acceleration ceiling if it would cross one.

    A piece that crosses a ceiling is cut there by the pass, so its end
    state beyond the ceiling is never reached; there the radial jerk
    exceeds its limit and the ellipse leaves no tangential jerk (the bounds
    collapse to u = v^3 kappa^2), which would pin the input for no reason.
    """
    dd, v1, a1 = _advance(v, a, u, tau)
    k1 = iv.k1
    dk1 = iv.d1
    lo1, hi1 = accel_bounds(max(v1, 0.0), k1, dk1, a_t, a_r, j_r)
    if a1 > hi1 or a1 < lo1:
        te = _ceiling_event(iv, s, v, a, u, tau, a_t, a_r, j_r, a1 > hi1)
        if te > 0.0 and te < tau:
            dd, v1, a1 = _advance(v, a, u, te)
            k1, dk1 = _curvature_in(iv, min(s + dd, iv.s1))
    return input_bounds(max(v1, 0.0), a1, k1, dk1, j_r, j_t)


@njit((IntervalType, F, F, F, F, F, B, F, F, F, V), cache=True, error_model="numpy", _nrt=False)
def _fit_input_to_end(iv, s, v, a, u, tau, reached, ulo, uhi, d, lim):
    """Bring a piece's input within the jerk ellipse at the piece's end.

    The piece runs from (s, v, a) with input u for tau (to the next sample
    when `reached`, else to an acceleration ceiling).  Where u lies outside
    the ellipse's input interval at the end, the piece is cut where u
    leaves the interval (if that keeps a useful share of it), else u moves
    to the interval's edge at the end (within [ulo, uhi], the interval at
    the start) and the piece is cut again at the first ceiling it meets.
    _END_FIT rounds: the interval moves only with the end state, and little
    once u is near its edge.  Returns (u, tau, reached).
    """
    a_t, a_r, j_r, j_t = lim[0], lim[1], lim[2], lim[3]
    for _it in range(_END_FIT):
        dd, v1, a1 = _advance(v, a, u, tau)
        s1 = iv.s1 if reached else min(s + dd, iv.s1)
        k1, dk1 = _curvature_in(iv, s1)
        jlo1, jhi1 = input_bounds(max(v1, 0.0), a1, k1, dk1, j_r, j_t)
        if u <= jhi1 and u >= jlo1:
            break
        above = u > jhi1
        if _it == 0:
            # keep u while the ellipse allows it: cut the piece where its
            # input interval, shrinking along the piece, meets u (the next
            # piece starts there with the interval's new edge)
            tl = 0.0
            th = tau
            for _b in range(_EVENT_BISECT):
                tm = 0.5 * (tl + th)
                dd, vm, am = _advance(v, a, u, tm)
                km, dkm = _curvature_in(iv, min(s + dd, iv.s1))
                jlo, jhi = input_bounds(max(vm, 0.0), am, km, dkm, j_r, j_t)
                if (u > jhi) if above else (u < jlo):
                    th = tm
                else:
                    tl = tm
            if tl >= _EVENT_MIN_SHARE * tau:
                return u, tl, False
        u2 = jhi1 if above else jlo1
        if u2 < ulo:
            u2 = ulo
        if u2 > uhi:
            u2 = uhi
        tau2 = time_for_distance(v, a, u2, d)
        if tau2 <= 0.0 or u2 == u:
            break
        u = u2
        tau = tau2
        reached = True
        if u != 0.0:
            te = _ceiling_event(iv, s, v, a, u, tau, a_t, a_r, j_r, u > 0.0)
            if te > 0.0 and te < tau:
                tau = te
                reached = False
    return u, tau, reached


@njit((KnotsType, I, F, F, F, F), cache=True, error_model="numpy", _nrt=False)
def _push(knots, m, t, s, v, a):
    """Write the knot (t s, s m, v m/s, a m/s^2) at index m of the output
    buffers (the caller has checked their capacity); returns m + 1."""
    knot_t, knot_s, knot_v, knot_a = knots
    knot_t[m] = t
    knot_s[m] = s
    knot_v[m] = v
    knot_a[m] = a
    return m + 1


@njit((KnotsType, V, I, I, F, F, F, F, F, B), cache=True, error_model="numpy", _nrt=False)
def _commit(knots, vs, m, i, t, tau, s, v, a, at_sample):
    """Append a piece of tau s that ends in the state (s m, v m/s, a m/s^2):
    its knot, and the speed at sample i + 1 where it ends there.

    Returns (ok, t, i, m): ok is False (nothing written) where the output
    buffers are full; the time, interval and knot count after the piece.
    """
    if m >= knots[0].shape[0]:
        return False, t, i, m
    t += tau
    m = _push(knots, m, t, s, v, a)
    if at_sample:
        i += 1
        vs[i] = v
    return True, t, i, m


@njit((V, V, V, I, F, F, F, F, F, F, F, F, V), cache=True, error_model="numpy", _nrt=False)
def _fitted_piece(S, kappa, dkappa, i, s, v, a, u, tau, ulo, uhi, d, lim):
    """The piece of input u (m/s^3) for tau (s) from (s, v, a) towards
    sample i + 1, fitted to the jerk ellipse at its end
    (:func:`_fit_input_to_end`): (cut, s1, v1, a1, tau1).  cut: the input
    leaves the ellipse first and the piece ends there, short of the sample
    (the pass decides again); else it ends on the sample."""
    uf, tf, at_sample = _fit_input_to_end(_interval(S, kappa, dkappa, i), s, v, a, u, tau, True,
                                          ulo, uhi, d, lim)
    dd, v1, a1 = _advance(v, a, uf, tf)
    if not at_sample and s + dd < S[i + 1] and v1 > 0.0:
        return True, s + dd, v1, a1, tf
    if at_sample:
        u = uf
        tau = tf
    _, v1, a1 = _advance(v, a, u, tau)
    return False, S[i + 1], v1, a1, tau


# Share of its speed a braking piece of _raise_to_floor keeps at the next
# sample when braking as hard as asked would stop it before (see there).
_KEEP_SPEED = 0.5


@njit((F, F, F, F), cache=True, error_model="numpy")
def _keeps_speed(v, a, u, tau):
    """Whether the piece (u for tau from speed v, acceleration a) ends with
    at least _KEEP_SPEED of its speed."""
    _, v1, _ = _advance(v, a, u, tau)
    return v1 >= _KEEP_SPEED * v


@njit((V, V, V, I, F, F, F, F, F, F, F, F), cache=True, error_model="numpy", _nrt=False)
def _raise_to_floor(S, kappa, dkappa, i, v, a, u, uhi, d, a_t, a_r, j_r):
    """Raise u (up to uhi) so that the piece to the next sample does not end
    below the deceleration ceiling.  Returns (u, tau); tau < 0: stall.

    If u stops the motion before the next sample, u is raised first to the
    least input that reaches it with at least _KEEP_SPEED of the speed:
    such a state is slow against what the jerk can brake within one sample
    interval (from rest, or creeping under a low envelope with a large
    j_T,max), braking less keeps it moving, and a piece that only just
    reaches the sample would end there at rest while still decelerating,
    a state no input can continue from.  Only if even uhi stops is it a
    stall."""
    tau = time_for_distance(v, a, u, d)
    if tau < 0.0:
        tau_h = time_for_distance(v, a, uhi, d)
        if tau_h < 0.0:
            return uhi, tau_h
        if _keeps_speed(v, a, uhi, tau_h):
            # the speed at the sample rises with the input here (the piece
            # decelerates): bisect for the least input that keeps it
            ul = u
            uh = uhi
            for _b in range(60):
                um = 0.5 * (ul + uh)
                tm = time_for_distance(v, a, um, d)
                if tm >= 0.0 and _keeps_speed(v, a, um, tm):
                    uh = um
                else:
                    ul = um
                if uh - ul <= 1e-12 * (1.0 + abs(uh)):
                    break
        else:
            uh = uhi
        u = uh
        tau = time_for_distance(v, a, u, d)
        if tau < 0.0:
            return u, tau
    if tau >= 0.0:
        _, v1, a1 = _advance(v, a, u, tau)
        lo1, _ = accel_bounds(max(v1, 0.0), kappa[i + 1], dkappa[i + 1], a_t, a_r, j_r)
        if a1 >= lo1 - 1e-15:
            return u, tau
    # hold the ceiling: iterate from the constant-acceleration piece
    uu = 0.0 if u < 0.0 else u
    if uu > uhi:
        uu = uhi
    tau = time_for_distance(v, a, uu, d)
    for _it in range(3):
        if tau < 0.0:
            return uu, tau
        _, v1, _ = _advance(v, a, uu, tau)
        lo1, _ = accel_bounds(max(v1, 0.0), kappa[i + 1], dkappa[i + 1], a_t, a_r, j_r)
        u2 = (lo1 - a) / tau
        if u2 > uhi:
            u2 = uhi
        if u2 < u:
            u2 = u
        uu = u2
        tau = time_for_distance(v, a, uu, d)
    return uu, tau


@njit((IntervalType, F, F, F, F, F, F, F, F), cache=True, error_model="numpy", _nrt=False,
      inline="always")
def _hold_ceiling(iv, v, a, ulo, uhi, d, a_t, a_r, j_r):
    """The braking test's piece along the deceleration ceiling, from (v m/s,
    a m/s^2, on the ceiling) over the d m to the next sample of interval iv:
    the input that ends on the ceiling there, within [ulo, uhi] (m/s^3).

    Returns (status, u, tau, excess): status BRAKE_GOES_ON (held for tau
    s), BRAKE_STOPPED (the speed reaches zero first) or BRAKE_OVER (the
    ceiling rises faster than the jerk allows: the acceleration ends
    `excess` m/s^2 below it).
    """
    tau = time_for_distance(v, a, 0.0, d)
    if tau < 0.0:
        return BRAKE_STOPPED, 0.0, tau, 0.0
    u = 0.0
    for _it in range(2):
        _, v1, _ = _advance(v, a, u, tau)
        lo1, _ = accel_bounds(max(v1, 0.0), iv.k1, iv.d1, a_t, a_r, j_r)
        u = (lo1 - a) / tau
        if u < ulo:
            u = ulo
        if u > uhi:
            u = uhi
        tau = time_for_distance(v, a, u, d)
        if tau < 0.0:
            return BRAKE_STOPPED, u, tau, 0.0
    _, v1, a1 = _advance(v, a, u, tau)
    lo1, _ = accel_bounds(max(v1, 0.0), iv.k1, iv.d1, a_t, a_r, j_r)
    if a1 < lo1 - _CEIL_TOL * a_t:
        return BRAKE_OVER, u, tau, lo1 - a1
    return BRAKE_GOES_ON, u, tau, 0.0


@njit((IntervalType, F, F, F, F, F, F, F, F, F, F), cache=True, error_model="numpy",
      _nrt=False, inline="always")
def _braking_input(iv, s, v, a, u, uhi, d, a_t, a_r, j_r, j_t):
    """The braking test's input off the ceiling: the jerk ellipse's least
    input u at the piece's start (m/s^3), raised where the ellipse at the
    piece's end needs it (at most to uhi), for the d m to the next sample.

    Returns (u, tau): the input and the piece's duration (s; negative
    where the speed reaches zero first).
    """
    tau = time_for_distance(v, a, u, d)
    if tau >= 0.0:
        lo1, _ = _piece_end_bounds(iv, s, v, a, u, tau, a_t, a_r, j_r, j_t)
        if lo1 > u:
            # the jerk ellipse must hold at the end of the piece too
            u = lo1 if lo1 < uhi else uhi
            tau = time_for_distance(v, a, u, d)
            if tau >= 0.0:
                lo1, _ = _piece_end_bounds(iv, s, v, a, u, tau, a_t, a_r, j_r, j_t)
                if lo1 > u:
                    u = lo1 if lo1 < uhi else uhi
                    tau = time_for_distance(v, a, u, d)
    return u, tau


@njit((V, V, ConeType, I, F, F, F, F, F, B, F), cache=True, error_model="numpy", _nrt=False,
      inline="always")
def _threshold_crossing(S, a_follow, cone, i, s, v, a, u, tau, reached, thr):
    """Where the braking test's piece (input u m/s^3 for tau s from s m,
    v m/s, a m/s^2 in interval i; `reached`: it ends on sample i + 1)
    brings the acceleration down to the threshold, which is `thr` (m/s^2)
    at its start.

    Returns (crossed, tau): whether it does within the piece, and the
    piece's duration up to there (s).
    """
    n = S.shape[0]
    n_cone, cone_s0 = cone[4], cone[5]
    dd, v1, a1 = _advance(v, a, u, tau)
    s1 = s + dd if not reached else S[i + 1]
    # the threshold along the piece: the follow threshold's linear
    # interpolant unless the piece may reach the cone (scalars, as the root
    # search below evaluates it many times)
    near_cone = n_cone > 0 and S[i + 1] >= cone_s0
    s_lo, s_hi, f_lo, f_hi = S[i], S[i + 1], a_follow[i], a_follow[i + 1]
    if near_cone:
        th1 = _threshold(S, a_follow, cone, i, min(s1, S[n - 1]))
    else:
        th1 = _lerp(s_lo, s_hi, f_lo, f_hi, min(s1, S[n - 1]))
    if not a1 <= th1 + 1e-12:
        return False, tau
    # Illinois regula falsi on g = a - threshold, g(0) > 0 >= g(tau)
    tl = 0.0
    th = tau
    gl = a - thr
    gh = a1 - th1
    side = 0
    for _b in range(60):
        tm = (tl * gh - th * gl) / (gh - gl) if gh != gl else 0.5 * (tl + th)
        if not (tm > tl and tm < th):
            tm = 0.5 * (tl + th)
        dd, vm_, am_ = _advance(v, a, u, tm)
        sm_ = min(s + dd, s_hi)
        if near_cone:
            gm = am_ - _threshold(S, a_follow, cone, i, sm_)
        else:
            gm = am_ - _lerp(s_lo, s_hi, f_lo, f_hi, sm_)
        tl, th, gl, gh, side = _illinois(tl, th, gl, gh, tm, gm, side, gm <= 0.0)
        if abs(gm) <= 1e-15:
            th = tm
            break
        if th - tl <= 1e-15 * th:
            break
    return True, th


# ------------------------------------------------------------------ braking
@njit((V, V, V, EnvelopeType, ConeType, V, F, F, F, F, I, B, KnotsType, I),
      cache=True, error_model="numpy", _nrt=False)
def _brake(S, kappa, dkappa, env, cone, lim, s, v, a, t, i, commit, knots, m):
    """The braking manoeuvre: smallest input until a reaches the threshold.

    Returns (status, s, v, a, t, i, m, margin): status one of the BRAKE_
    codes of :mod:`mintraj.profile.status`, the state where it ended, and
    the test's signed margin for root finding (> 0: unsafe; the excess over
    the envelope in m/s, or over an acceleration ceiling in m/s^2).  With
    commit, the knots are appended to the output arrays.
    """
    w_env, a_follow = env
    cone_s, cone_t, cone_v, cone_a, n_cone, cone_s0 = cone
    a_t, a_r, j_r, j_t, tol = lim[0], lim[1], lim[2], lim[3], lim[4]
    n = S.shape[0]
    cap = knots[0].shape[0]
    # The sample where the committed manoeuvre came closest to the envelope
    # (its binding point).  The switch to braking was timed for that point;
    # braking on past it is not needed to stay under the envelope (the
    # threshold it brakes to is taken for a state on the envelope, and can
    # lie far below what a state under it needs, even below what it can
    # reach before the speed is zero), so the commit ends there and the
    # greedy decides again from it.
    b_m = -1
    b_gap = math.inf
    b_s, b_v, b_a, b_t, b_i = s, v, a, t, i
    for _ in range(100000):
        iv = _interval(S, kappa, dkappa, i)
        k, dk = _curvature_in(iv, s)
        in_cone = n_cone > 0 and s >= cone_s0
        vc = 0.0
        if in_cone:
            _, vc, thr = _cone_state(cone, s)
        else:
            thr = _interp(S, a_follow, i, s)
        if a <= thr + 1e-12:
            if in_cone:
                if v > vc + 1e-12 * (1.0 + vc):
                    return BRAKE_OVER, s, v, a, t, i, m, v - vc
                if v >= vc - 1e-12 * (1.0 + vc):
                    return BRAKE_ON_CONE, s, v, a, t, i, m, v - vc
                return BRAKE_UNDER, s, v, a, t, i, m, v - vc
            ve = _env_v(S, w_env, i, s) * (1.0 + tol) + 1e-12
            if v > ve:
                return BRAKE_OVER, s, v, a, t, i, m, v - ve
            if commit and b_m >= 0 and b_gap < ve - v:
                return BRAKE_UNDER, b_s, b_v, b_a, b_t, b_i, b_m, -b_gap
            return BRAKE_UNDER, s, v, a, t, i, m, v - ve
        ulo, uhi = input_bounds(v, a, k, dk, j_r, j_t)
        alo, ahi = accel_bounds(v, k, dk, a_t, a_r, j_r)
        # The braking manoeuvre must keep the acceleration ellipse: a state
        # above a ceiling that shrinks faster than the jerk lets a fall is
        # unsafe (the greedy has to brake earlier).
        if a > ahi + _CEIL_TOL * a_t:
            return BRAKE_OVER, s, v, a, t, i, m, a - ahi
        d = S[i + 1] - s
        u = ulo
        hold = a <= alo + 1e-12
        if hold:
            # on the deceleration ceiling: stay on it
            held, u, tau, excess = _hold_ceiling(iv, v, a, ulo, uhi, d, a_t, a_r, j_r)
            if held == BRAKE_STOPPED:
                if commit and b_m >= 0:
                    return BRAKE_UNDER, b_s, b_v, b_a, b_t, b_i, b_m, -b_gap
                return BRAKE_STOPPED, s, v, a, t, i, m, -1e3
            if held == BRAKE_OVER:
                # the deceleration ceiling rises faster than the jerk allows
                return BRAKE_OVER, s, v, a, t, i, m, excess
        stall = False
        if not hold:
            u, tau = _braking_input(iv, s, v, a, u, uhi, d, a_t, a_r, j_r, j_t)
            if tau < 0.0:
                # the speed would reach zero before the next sample: only an
                # event before that can save the manoeuvre
                tau = _stop_time(v, a, u)
                stall = True
                if tau <= 0.0:
                    if commit and b_m >= 0:
                        return BRAKE_UNDER, b_s, b_v, b_a, b_t, b_i, b_m, -b_gap
                    return BRAKE_STOPPED, s, v, a, t, i, m, -1e3
        reached = not stall
        # events inside the piece: the threshold (continuous in s: bisect in
        # time) or the deceleration ceiling
        if not hold:
            crossed, tau = _threshold_crossing(S, a_follow, cone, i, s, v, a, u, tau, reached,
                                               thr)
            if crossed:
                reached = False
                stall = False
            if u < 0.0:
                te2 = _ceiling_event(iv, s, v, a, u, tau, a_t, a_r, j_r, False)
                if te2 > 0.0 and te2 < tau:
                    tau = te2
                    reached = False
                    stall = False
                    u, tau, reached = _fit_input_to_end(iv, s, v, a, u, tau,
                                                        False, ulo, uhi, d, lim)
        if stall:
            if commit and b_m >= 0:
                return BRAKE_UNDER, b_s, b_v, b_a, b_t, b_i, b_m, -b_gap
            return BRAKE_STOPPED, s, v, a, t, i, m, -1e3
        dd, v1, a1 = _advance(v, a, u, tau)
        if reached:
            s = S[i + 1]
        else:
            s = s + dd
            if s > S[i + 1]:
                s = S[i + 1]
        v = v1
        a = a1
        t = t + tau
        if v < 0.0:
            v = 0.0
        if commit:
            if m >= cap:
                return BRAKE_NO_ROOM, s, v, a, t, i, m, 0.0
            m = _push(knots, m, t, s, v, a)
        if reached:
            i += 1
            if i >= n - 1:
                if n_cone > 0 and v > cone_v[n_cone - 1] + 1e-12 * (1.0 + cone_v[n_cone - 1]):
                    # overshooting the end condition
                    return BRAKE_OVER, s, v, a, t, i, m, v - cone_v[n_cone - 1]
                return BRAKE_AT_END, s, v, a, t, i, m, -1e3
            ve = math.sqrt(w_env[i]) * (1.0 + tol) + 1e-12
            if v > ve:
                return BRAKE_OVER, s, v, a, t, i, m, v - ve
            if commit and ve - v < b_gap:
                b_gap = ve - v
                b_m, b_s, b_v, b_a, b_t, b_i = m, s, v, a, t, i
    return BRAKE_OVER, s, v, a, t, i, m, 1.0


@njit((V, V, V, EnvelopeType, ConeType, V, F, F, F, F, I, KnotsType), cache=True,
      error_model="numpy", _nrt=False)
def _safe(S, kappa, dkappa, env, cone, lim, s, v, a, t, i, knots):
    """Whether the braking test passes, and the samples its manoeuvre spans
    (`knots`: any buffers; the test writes none)."""
    st, _, _, _, _, i_end, _, mg = _brake(S, kappa, dkappa, env, cone, lim, s, v, a, t, i, False,
                                          knots, 0)
    return st != BRAKE_OVER, i_end - i


@njit((V, V, V, EnvelopeType, ConeType, V, F, F, F, F, I, KnotsType), cache=True,
      error_model="numpy", _nrt=False)
def _margin(S, kappa, dkappa, env, cone, lim, s, v, a, t, i, no_knots):
    """Signed margin of the braking test (> 0: unsafe), for root finding."""
    st, _, _, _, _, _, _, mg = _brake(S, kappa, dkappa, env, cone, lim, s, v, a, t, i, False,
                                      no_knots, 0)
    if st == BRAKE_OVER:
        return mg if mg > 1e-300 else 1e-300
    return mg if mg <= 0.0 else 0.0


@njit((V, V, V, I, I, I, V), cache=True, error_model="numpy", _nrt=False)
def _fill_samples(S, knot_s, knot_v, m, i_from, i_to, vs):
    q = m - 1
    for idx in range(min(i_to, S.shape[0] - 1), i_from, -1):
        while q > 0 and knot_s[q] > S[idx] + 1e-12:
            q -= 1
        if abs(knot_s[q] - S[idx]) <= 1e-12 * (1.0 + S[idx]):
            vs[idx] = knot_v[q]


@njit((ConeType, F, F, F, F, F, KnotsType, I, I, I), cache=True, error_model="numpy", _nrt=False)
def _splice(cone, s, v, a, t, tc, knots, m, i, n):
    """Append the cone's knots after the point (s, tc) reached at time t."""
    cone_s, cone_t, cone_v, cone_a, n_cone, _ = cone
    knot_t, knot_s, knot_v, knot_a = knots
    cap = knot_t.shape[0]
    # first cone knot strictly after s
    lo, hi = _cone_bracket(cone_s, n_cone, s)
    first = hi if cone_s[lo] <= s else lo
    if m > 0 and knot_s[m - 1] < s:
        if m >= cap:
            return ERR_CAPACITY, m, i
        m = _push(knots, m, t, s, v, a)
    shift = t - tc
    for q in range(first, n_cone):
        if cone_t[q] + shift <= knot_t[m - 1] + 1e-13:
            continue
        if m >= cap:
            return ERR_CAPACITY, m, i
        knot_t[m] = cone_t[q] + shift
        knot_s[m] = cone_s[q]
        knot_v[m] = cone_v[q]
        knot_a[m] = cone_a[q]
        m += 1
    return OK, m, n - 1


# ------------------------------------------------------------------- greedy
@njit((F, F, F, F, F, F, F, F, F, F, V, B), cache=True, error_model="numpy", _nrt=False)
def _onto_ceiling(k1, dk1, v, a, u, tau, d, c1, ulo, uhi, lim, upper):
    """The greedy's input moved so that its piece from (v m/s, a m/s^2),
    d m long to sample i + 1 (curvature k1 1/m and dkappa/ds dk1 1/m^2
    there), ends on the acceleration ceiling (upper) or the deceleration
    ceiling there: two fixed-point steps from the
    ceiling's value c1 (m/s^2) at the end of the piece (u m/s^3, tau s) as
    it was, never beyond the jerk ellipse's [ulo, uhi] and only ever
    lowering (upper) or raising u.  Returns (u, tau); tau < 0 where the
    speed would reach zero before the sample (a stall)."""
    a_t, a_r, j_r = lim[0], lim[1], lim[2]
    for _it in range(2):
        u2 = (c1 - a) / tau
        if upper:
            if u2 < ulo:
                u2 = ulo
            if u2 < u:
                u = u2
        else:
            if u2 > uhi:
                u2 = uhi
            if u2 > u:
                u = u2
        tau = time_for_distance(v, a, u, d)
        if tau < 0.0:
            return u, tau
        _, v1, _ = _advance(v, a, u, tau)
        lo1, hi1 = accel_bounds(max(v1, 0.0), k1, dk1, a_t, a_r, j_r)
        c1 = hi1 if upper else lo1
    return u, tau


@njit((V, V, V, V, V, I, F, F, F, B), cache=True, error_model="numpy", _nrt=False)
def _greedy_piece(S, kappa, dkappa, w_env, lim, i, s, v, a, in_cone):
    """The greedy pass's next piece from (s m, v m/s, a m/s^2) in sample
    interval i: the largest input the jerk ellipse allows (on the envelope
    the input that tracks it), cut where it meets the acceleration ceiling,
    raised to keep the deceleration ceiling, and fitted to the jerk ellipse
    at the piece's end; the braking test decides afterwards whether it is
    taken.

    Returns (ok, u, tau, reached, ulo, uhi): the input (m/s^3), the piece's
    duration (s), whether it ends at sample i + 1, and the jerk ellipse's
    input bounds at the start; ok is False where the speed would reach zero
    before the next sample (a stall).
    """
    a_t, a_r, j_r, j_t, tol = lim[0], lim[1], lim[2], lim[3], lim[4]
    n = S.shape[0]
    iv = _interval(S, kappa, dkappa, i)
    k, dk = _curvature_in(iv, s)
    ulo, uhi = input_bounds(v, a, k, dk, j_r, j_t)
    alo, ahi = accel_bounds(v, k, dk, a_t, a_r, j_r)
    d = S[i + 1] - s
    # tracking input: land on the envelope two samples ahead
    j = i + 2 if i + 2 < n else n - 1
    D = S[j] - s
    vt = math.sqrt(w_env[j]) * (1.0 - 2e-6)
    b = (2.0 * v + vt) / 3.0
    disc = b * b + 2.0 * a * D / 3.0
    if disc > 0.0:
        tt = 2.0 * D / (b + math.sqrt(disc))
        upd = 2.0 * (vt - v - a * tt) / (tt * tt)
    else:
        upd = uhi
    # track only when already on the envelope; below it, accelerate
    # fully and let the braking test find the tangent join
    if not in_cone and v > 1e-9 and v >= _env_v(S, w_env, i, s) * (1.0 - 1e-4):
        u = uhi if uhi < upd else upd
        if u < 0.0 and a > 0.0:
            # the speed peaks inside the piece (at a = 0): keep the peak
            # under the envelope there, not only at the samples
            vcap = min(math.sqrt(w_env[i]), math.sqrt(w_env[i + 1])) * (1.0 + tol)
            if vcap > v:
                ucap = -a * a / (2.0 * (vcap - v))
                if ucap < u:
                    tp = -a / ucap
                    dp, _, _ = _advance(v, a, ucap, tp)
                    if dp < d:
                        u = ucap
    else:
        u = uhi
    if u < ulo:
        u = ulo
    tau = time_for_distance(v, a, u, d)
    if tau < 0.0:
        u = uhi
        tau = time_for_distance(v, a, u, d)
        if tau < 0.0:
            return False, u, tau, False, ulo, uhi
    # tighten with the input bound at the end of the piece
    lo1, hi1 = _piece_end_bounds(iv, s, v, a, u, tau, a_t, a_r, j_r, j_t)
    if hi1 < u:
        u = hi1 if hi1 > ulo else ulo
        tau = time_for_distance(v, a, u, d)
        if tau < 0.0:
            return False, u, tau, False, ulo, uhi
    elif lo1 > u and lo1 < uhi:
        u = lo1
        tau = time_for_distance(v, a, u, d)
        if tau < 0.0:
            return False, u, tau, False, ulo, uhi
    reached = True
    # acceleration ceiling
    _, v1, a1 = _advance(v, a, u, tau)
    _, ahi1 = accel_bounds(max(v1, 0.0), iv.k1, iv.d1, a_t, a_r, j_r)
    if a1 > ahi1:
        te = -1.0
        if u > 0.0 and a < ahi - 1e-12:
            te = _ceiling_event(iv, s, v, a, u, tau, a_t, a_r, j_r, True)
        if te > 1e-9 * tau and te < tau:
            tau = te
            reached = False
        else:
            # on the ceiling: hold it (start from the constant-a piece)
            tau0 = time_for_distance(v, a, 0.0, d)
            if tau0 > 0.0:
                tau = tau0
                _, v1, _ = _advance(v, a, 0.0, tau)
                _, ahi1 = accel_bounds(max(v1, 0.0), iv.k1, iv.d1,
                                       a_t, a_r, j_r)
            u, tau = _onto_ceiling(iv.k1, iv.d1, v, a, u, tau, d, ahi1, ulo, uhi, lim, True)
            if tau < 0.0:
                return False, u, tau, False, ulo, uhi
    if reached:
        # the deceleration ceiling (tracking may ask for more braking)
        _, v1, a1 = _advance(v, a, u, tau)
        alo1, _ = accel_bounds(max(v1, 0.0), iv.k1, iv.d1, a_t, a_r, j_r)
        if a1 < alo1:
            u, tau = _onto_ceiling(iv.k1, iv.d1, v, a, u, tau, d, alo1, ulo, uhi, lim, False)
            if tau < 0.0:
                return False, u, tau, False, ulo, uhi
    # the ceilings moved u or cut the piece: the jerk ellipse must still
    # hold where the piece ends (on a ceiling the radial jerk is at its
    # reserved share and leaves the least tangential jerk)
    u, tau, reached = _fit_input_to_end(iv, s, v, a, u, tau, reached,
                                        ulo, uhi, d, lim)
    return True, u, tau, reached, ulo, uhi


@njit((V, V, V, EnvelopeType, ConeType, V, F, F, F, F, I, F, F, B), cache=True,
      error_model="numpy")
def _latest_safe_switch(S, kappa, dkappa, env, cone, lim, s, v, a, t, i, u, tau, reached):
    """The latest time (s) within the piece (input u for tau from (s, v, a)
    at time t in interval i; `reached`: it ends on sample i + 1) at which
    switching to braking still passes the braking test: regula falsi on the
    test's margin.  0 if the piece's start already fails it."""
    n = S.shape[0]
    dummy = np.empty(0)
    no_knots = Knots(dummy, dummy, dummy, dummy)
    dd, v1, a1 = _advance(v, a, u, tau)
    s1 = S[i + 1] if reached else min(s + dd, S[i + 1])
    i1 = i + 1 if reached else i
    tl = 0.0
    th = tau
    fl = _margin(S, kappa, dkappa, env, cone, lim,
                 s, v, a, t, i, no_knots)
    fh = _margin(S, kappa, dkappa, env, cone, lim,
                 s1, v1, a1, t + tau, i1 if i1 < n - 1 else n - 2, no_knots)
    if fl > 0.0:
        th = 0.0
    side = 0
    for _b in range(_BISECT):
        if th <= tl:
            break
        tm = (tl * fh - th * fl) / (fh - fl) if fh != fl else 0.5 * (tl + th)
        if not (tm > tl and tm < th) or fl < -1e2:
            tm = 0.5 * (tl + th)
        dd, vm, am = _advance(v, a, u, tm)
        fm = _margin(S, kappa, dkappa, env, cone, lim,
                     min(s + dd, S[i + 1]), vm, am, t + tm, i, no_knots)
        tl, th, fl, fh, side = _illinois(tl, th, fl, fh, tm, fm, side, not fm <= 0.0)
        if th - tl <= 1e-14 * tau or (fm <= 0.0 and fm > -1e-13):
            break
    return tl


@njit((V, V, V, EnvelopeType, ConeType, V, F, F, F, F, I, F, F, F), cache=True,
      error_model="numpy")
def _follow_boundary(S, kappa, dkappa, env, cone, lim, s, v, a, t, i, u, ulo, uhi):
    """Where the greedy runs along the boundary of the safe set (its switch
    to braking would chatter), the largest constant input (between the
    deceleration ceiling's least input and the greedy's u, m/s^3) whose
    piece to sample i + 1 still passes the braking test, fitted to the jerk
    ellipse at its end.

    Returns (taken, at_sample, s, v, a, tau): taken is False where no such
    input exists (the greedy brakes instead); at_sample: the piece ends on
    sample i + 1 (else short of it, see _fitted_piece).
    """
    a_t, a_r, j_r = lim[0], lim[1], lim[2]
    n = S.shape[0]
    dummy = np.empty(0)
    no_knots = Knots(dummy, dummy, dummy, dummy)
    d = S[i + 1] - s
    ul, tau_l = _raise_to_floor(S, kappa, dkappa, i, v, a, ulo, uhi, d, a_t, a_r, j_r)
    uh = u if u > ul else ul
    ie = i + 1 if i + 1 < n - 1 else n - 2
    if tau_l <= 0.0:
        return False, False, s, v, a, 0.0
    _, vl, al = _advance(v, a, ul, tau_l)
    fl = _margin(S, kappa, dkappa, env, cone, lim,
                 S[i + 1], vl, al, t + tau_l, ie, no_knots)
    if fl > 0.0:
        return False, False, s, v, a, 0.0
    th_ = time_for_distance(v, a, uh, d)
    fh = 1.0
    if th_ > 0.0:
        _, vh, ah = _advance(v, a, uh, th_)
        fh = _margin(S, kappa, dkappa, env, cone, lim, S[i + 1], vh, ah, t + th_,
                     ie, no_knots)
    if fh <= 0.0:
        ul = uh
    side = 0
    for _b in range(40):
        if uh - ul <= 1e-12 * (1.0 + abs(uh)):
            break
        um = (ul * fh - uh * fl) / (fh - fl) if fh != fl else 0.5 * (ul + uh)
        if not (um > ul and um < uh) or fl < -1e2:
            um = 0.5 * (ul + uh)
        tm = time_for_distance(v, a, um, d)
        if tm < 0.0:
            ul = um
            continue
        _, vm, am = _advance(v, a, um, tm)
        fm = _margin(S, kappa, dkappa, env, cone, lim, S[i + 1], vm, am, t + tm,
                     ie, no_knots)
        ul, uh, fl, fh, side = _illinois(ul, uh, fl, fh, um, fm, side, not fm <= 0.0)
        if fm <= 0.0 and fm > -1e-13:
            break
    tau_l = time_for_distance(v, a, ul, d)
    if tau_l <= 0.0:
        return False, False, s, v, a, 0.0
    # the bisection kept the braking test, not the jerk ellipse at the
    # piece's end: fit it there (where the safe input leaves the ellipse,
    # the piece ends there and the pass decides again)
    cut, s1, v1, a1, tau_l = _fitted_piece(S, kappa, dkappa, i, s, v, a, ul, tau_l, ulo, uhi, d,
                                           lim)
    return True, not cut, s1, v1, a1, tau_l


@njit((V, V, V, V, F, F, F, I), cache=True, error_model="numpy", _nrt=False)
def _recover(S, kappa, dkappa, lim, s, v, a, i):
    """The greedy's next piece from a state (s m, v m/s, a m/s^2 in interval
    i) whose braking manoeuvre failed, i.e. already (slightly) above the
    envelope (it was built with a little less authority than the pass has):
    brake as hard as the jerk ellipse allows down to the deceleration
    ceiling, or, on it, hold it to the next sample.

    Returns (ok, at_sample, s, v, a, tau): ok is False where the speed would
    reach zero first (a stall); at_sample: the piece ends on sample i + 1.
    """
    a_t, a_r, j_r, j_t = lim[0], lim[1], lim[2], lim[3]
    d = S[i + 1] - s
    iv = _interval(S, kappa, dkappa, i)
    k, dk = _curvature_in(iv, s)
    ulo, uhi = input_bounds(v, a, k, dk, j_r, j_t)
    alo, ahi = accel_bounds(v, k, dk, a_t, a_r, j_r)
    if a > alo + 1e-12 and ulo < 0.0:
        # brake down to the deceleration ceiling first
        te = (alo - a) / ulo
        # the ceiling rises along the piece when the curvature grows: stop
        # where a meets it, not where it was at the start
        te2 = _ceiling_event(iv, s, v, a, ulo, te, a_t, a_r, j_r, False)
        if te2 > 0.0 and te2 < te:
            te = te2
        ub, te, at_sample = _fit_input_to_end(iv, s, v, a, ulo, te, False, ulo, uhi, d, lim)
        dd, v1, a1 = _advance(v, a, ub, te)
        if not at_sample and s + dd < S[i + 1] and v1 > 0.0:
            return True, False, s + dd, v1, a1, te
    u, tau = _raise_to_floor(S, kappa, dkappa, i, v, a, ulo, uhi, d, a_t, a_r, j_r)
    if tau < 0.0:
        return False, False, s, v, a, tau
    # ulo is the jerk ellipse's bound at the start; where the radial jerk
    # grows along the piece (3 v a kappa with the deceleration) it breaks
    # the ellipse at the end, so the piece is fitted to the ellipse there
    # like every other piece of the pass
    cut, s1, v1, a1, tau = _fitted_piece(S, kappa, dkappa, i, s, v, a, u, tau, ulo, uhi, d, lim)
    return True, not cut, s1, v1, a1, tau


# What the greedy does with a step after its braking test (_tested_step).
_TAKE = 0  # take the step
_ROLL_BACK = 1  # back to the last tested state, repeat the steps more carefully
_SWITCH = 2  # the step fails the test: switch to braking within it
# What the greedy does after a switch to braking (_switch_to_braking).
_GO_ON = 0
_AT_END = 1  # the manoeuvre reached the end of the path
_STOP = 2  # return the status given


@njit((V, V, V, EnvelopeType, ConeType, V, I, F, F, B, KnotsType, V), cache=True,
      error_model="numpy", _nrt=False)
def _start(S, kappa, dkappa, env, cone, lim, i0, v0, a0, stop_on_envelope, knots, vs):
    """The greedy's first knot (v0 m/s, a0 m/s^2 at sample i0), and the
    recovery from it where its braking test fails.

    Returns (status, s, v, a, t, i, m): OK or ERR_START, the state reached
    and the number of knots written.
    """
    s, v, a, t, i = S[i0], v0, a0, 0.0, i0
    m = _push(knots, 0, t, s, v, a)
    vs[i0] = v
    # (the test is given the output buffers but writes none)
    if _safe(S, kappa, dkappa, env, cone, lim, s, v, a, t, i, knots)[0]:
        return OK, s, v, a, t, i, m
    if stop_on_envelope:
        # a cone from a state on the envelope that is not safe: none
        return ERR_START, s, v, a, t, i, m
    # The driving pass starts above the envelope, which is built with less
    # authority than the pass has: so does a start state taken from another
    # pass (of the same path on other samples, e.g. a receding horizon's
    # entry state braking on the deceleration ceiling).  Recover from it as
    # from any state whose braking test fails; a start the recovery cannot
    # slow down is refused.
    ok, at_sample, s, v, a, tau = _recover(S, kappa, dkappa, lim, s, v, a, i)
    if not ok:
        return ERR_START, s, v, a, t, i, m
    ok, t, i, m = _commit(knots, vs, m, i, t, tau, s, v, a, at_sample)
    return OK if ok else ERR_CAPACITY, s, v, a, t, i, m


@njit((V, V, V, EnvelopeType, ConeType, V, MotionType, I, I, I, I, KnotsType),
      cache=True, error_model="numpy", _nrt=False)
def _tested_step(S, kappa, dkappa, env, cone, lim, end, i1, pending, stride, careful_to, knots):
    """The braking test of the greedy's step to the state `end` (in
    interval i1), and what the pass does after it.

    The greedy tests lazily: a step is taken untested while a later state
    of the same pass passes the test (that state's braking manoeuvre is
    then a safe continuation of every state before it).  A failing test
    rolls the pass back to the last tested state and repeats the steps one
    by one up to where it failed.  `pending` steps are untested, the next
    test comes after `stride` of them, and the samples up to `careful_to`
    are tested one by one.  `knots`: the output buffers (the test writes
    none).

    Returns (verdict, pending, stride, careful_to): _TAKE, _ROLL_BACK or
    _SWITCH, and the bookkeeping after it.
    """
    s1, v1, a1, t1 = end
    ok, reach = _safe(S, kappa, dkappa, env, cone, lim, s1, v1, a1, t1, i1, knots)
    if ok:
        # a test costs the samples its manoeuvre spans: test that much more
        # rarely, so that fine sampling costs O(1) tests per braking
        # distance, not per sample
        if stride < max(_LAZY_MAX, reach // _LAZY_SHARE) and i1 > careful_to:
            stride *= 2
        return _TAKE, 0, stride, careful_to
    if pending > 0:
        # halve the run length until the failing step is passed (a
        # bisection for it)
        return _ROLL_BACK, 0, max((pending + 1) // 2, 1), i1
    return _SWITCH, pending, 1, careful_to


@njit((V, V, V, EnvelopeType, ConeType, V, MotionType, I, I, PieceType, B, B, KnotsType, V),
      cache=True, error_model="numpy", _nrt=False)
def _switch_to_braking(S, kappa, dkappa, env, cone, lim, state, i, m, piece, chatters,
                       stop_on_envelope, knots, vs):
    """The greedy's step from `state` (in interval i, m knots written) when
    its piece fails the braking test: run the piece up to the latest safe
    switch and brake from there, or, where the switch chatters along the
    boundary of the safe set, follow that boundary with a constant input.

    Returns (action, status, s, v, a, t, i, m, on_envelope): _GO_ON,
    _AT_END or _STOP (return `status`), the state reached, and whether it
    ends on the envelope.
    """
    n = S.shape[0]
    w_env = env[0]
    knot_s, knot_v = knots[1], knots[2]
    s, v, a, t = state
    u, tau, reached, ulo, uhi = piece
    tl = _latest_safe_switch(S, kappa, dkappa, env, cone, lim, s, v, a, t, i, u, tau, reached)
    if (tl <= 1e-9 * tau or chatters) and reached:
        # Running along the boundary of the safe set (a bang-bang switch
        # would chatter): take the largest safe constant input instead.
        taken, at_sample, s_b, v_b, a_b, tau_b = _follow_boundary(
            S, kappa, dkappa, env, cone, lim, s, v, a, t, i, u, ulo, uhi)
        if taken:
            ok, t, i, m = _commit(knots, vs, m, i, t, tau_b, s_b, v_b, a_b, at_sample)
            if not ok:
                return _STOP, ERR_CAPACITY, s, v, a, t, i, m, False
            return _GO_ON, OK, s_b, v_b, a_b, t, i, m, False
    if tl > 0.0:
        dd, v, a = _advance(v, a, u, tl)
        s = min(s + dd, S[i + 1])
        ok, t, i, m = _commit(knots, vs, m, i, t, tl, s, v, a, False)
        if not ok:
            return _STOP, ERR_CAPACITY, s, v, a, t, i, m, False
    i_before = i
    s_before = s
    st, s, v, a, t, i, m, _mg = _brake(S, kappa, dkappa, env, cone, lim, s, v, a, t, i, True,
                                       knots, m)
    # record speeds at the samples passed while braking
    _fill_samples(S, knot_s, knot_v, m, i_before, i, vs)
    if st == BRAKE_NO_ROOM:
        return _STOP, ERR_CAPACITY, s, v, a, t, i, m, False
    if ((st == BRAKE_OVER or st == BRAKE_STOPPED or (st == BRAKE_UNDER and s <= s_before))
            and i < n - 1):
        # Already (slightly) above the envelope: recover from there.
        ok, at_sample, s, v, a, tau = _recover(S, kappa, dkappa, lim, s, v, a, i)
        if not ok:
            return _STOP, ERR_STALL, s, v, a, t, i, m, False
        ok, t, i, m = _commit(knots, vs, m, i, t, tau, s, v, a, at_sample)
        if not ok:
            return _STOP, ERR_CAPACITY, s, v, a, t, i, m, False
        return _GO_ON, OK, s, v, a, t, i, m, False
    if st == BRAKE_ON_CONE:
        tc, vc, acn = _cone_state(cone, s)
        if abs(a - acn) > 1e-6 * (1.0 + abs(acn)):
            return _GO_ON, OK, s, v, a, t, i, m, False
        status, m, i = _splice(cone, s, v, a, t, tc, knots, m, i, n)
        return _STOP, status, s, v, a, t, i, m, False
    if st == BRAKE_AT_END:
        return _AT_END, OK, s, v, a, t, i, m, False
    on_envelope = (stop_on_envelope and i < n - 1
                   and v >= math.sqrt(w_env[i]) * (1.0 - 1e-7))
    return _GO_ON, OK, s, v, a, t, i, m, on_envelope


@njit((V, V, V, EnvelopeType, ConeType, V, I, F, F, B, KnotsType, V), cache=True,
      error_model="numpy")
def greedy(S, kappa, dkappa, env, cone, lim, i0, v0, a0, stop_on_envelope, knots, vs):
    """Greedy jerk-limited pass in time from sample i0 with state (v0, a0).

    Writes knots (t, s, v, a) and the speed at every sample reached into vs.
    With stop_on_envelope it stops once the pass runs on the envelope (used
    for cones).  A cone (n_cone > 0, knots in driving order) is spliced on when
    reached tangentially.  Returns (status, number of knots, last sample).
    """
    a_t, a_r, j_r, tol = lim[0], lim[1], lim[2], lim[4]
    n = S.shape[0]
    w_env = env[0]
    n_cone, cone_s0 = cone[4], cone[5]
    cap = knots[0].shape[0]
    st, s, v, a, t, i, m = _start(S, kappa, dkappa, env, cone, lim, i0, v0, a0,
                                  stop_on_envelope, knots, vs)
    if st != OK:
        return st, m, i
    on_count = 0
    s_prev = -1.0
    stuck = 0
    # the lazy braking tests' bookkeeping (see _tested_step) and the last
    # tested state, which a failing test rolls the pass back to
    pending = 0
    stride = 1
    careful_to = -1
    ck_s, ck_v, ck_a, ck_t, ck_i, ck_m, ck_on = s, v, a, t, i, m, on_count
    zeno = 0
    s_iter = -1.0
    i_iter = -1
    in_interval = 0
    while i < n - 1:
        # Iterations spent inside one sample interval: with very large jerk
        # limits a bang-bang switch at the boundary of the safe set chatters
        # in pieces of nanoseconds that do advance (not Zeno by the test
        # below); past _CHATTER of them the boundary is followed as for Zeno.
        if i == i_iter:
            in_interval += 1
        else:
            i_iter = i
            in_interval = 0
        # Iterations that advance by rounding only (a switch found at the
        # boundary of the safe set, again and again): see below.
        if 0.0 <= s - s_iter < 1e-10:
            zeno += 1
            if zeno >= _ZENO_GIVE_UP:
                # the boundary following did not help either: give up here
                # (the wrapper lowers the limit curve around sample i)
                return ERR_STUCK, m, i
        else:
            zeno = 0
        s_iter = s
        if pending == 0:
            ck_s, ck_v, ck_a, ck_t, ck_i, ck_m, ck_on = s, v, a, t, i, m, on_count
        if s <= s_prev:
            stuck += 1
            if stuck > 200:
                return ERR_STUCK, m, i
        else:
            stuck = 0
            s_prev = s
        # splice when the state coincides with the cone
        in_cone = n_cone > 0 and s >= cone_s0
        if in_cone:
            tc, vc, acn = _cone_state(cone, s)
            if (v >= vc - 1e-12 * (1.0 + vc) and v <= vc + 1e-10 * (1.0 + vc)
                    and abs(a - acn) <= 1e-6 * (1.0 + abs(acn))):
                return _splice(cone, s, v, a, t, tc, knots, m, i, n)
        ok, u, tau, reached, ulo, uhi = _greedy_piece(S, kappa, dkappa, w_env, lim, i, s, v, a,
                                                      in_cone)
        if not ok:
            return ERR_STALL, m, i
        dd, v1, a1 = _advance(v, a, u, tau)
        s1 = S[i + 1] if reached else min(s + dd, S[i + 1])
        i1 = i + 1 if reached else i
        # the braking test, lazily (see _tested_step)
        verdict = _TAKE
        if i1 >= n - 1:
            if pending > 0:
                # the end is never tested: the steps before it must be
                verdict, pending, stride, careful_to = _ROLL_BACK, 0, 1, n
        else:
            lazy = pending + 1 < stride and not (stop_on_envelope and on_count > 0)
            if lazy:
                # the checks the braking test makes at its very first state
                ve1 = _env_v(S, w_env, i1, s1) * (1.0 + tol) + 1e-12
                k1, dk1 = _curvature_at(S, kappa, dkappa, i1, s1)
                _, ahi1 = accel_bounds(max(v1, 0.0), k1, dk1, a_t, a_r, j_r)
                lazy = v1 <= ve1 and a1 <= ahi1 + _CEIL_TOL * a_t
            if lazy:
                pending += 1
            else:
                verdict, pending, stride, careful_to = _tested_step(
                    S, kappa, dkappa, env, cone, lim, Motion(s1, v1, a1, t + tau), i1, pending,
                    stride, careful_to, knots)
        if verdict == _ROLL_BACK:
            for q in range(ck_i + 1, i + 1):
                vs[q] = math.inf
            s, v, a, t, i, m, on_count = ck_s, ck_v, ck_a, ck_t, ck_i, ck_m, ck_on
            s_prev = -1.0
            continue
        if verdict == _TAKE:
            if m >= cap:
                return ERR_CAPACITY, m, i
            t += tau
            s, v, a = s1, v1, a1
            m = _push(knots, m, t, s, v, a)
            if reached:
                i += 1
                vs[i] = v
                if stop_on_envelope:
                    if v >= math.sqrt(w_env[i]) * (1.0 - 1e-5):
                        on_count += 1
                        if on_count >= 3:
                            return OK, m, i
                    else:
                        on_count = 0
            continue
        action, st, s, v, a, t, i, m, on_envelope = _switch_to_braking(
            S, kappa, dkappa, env, cone, lim, Motion(s, v, a, t), i, m,
            Piece(u, tau, reached, ulo, uhi), zeno >= _ZENO or in_interval >= _CHATTER,
            stop_on_envelope, knots, vs)
        if action == _STOP:
            return st, m, i
        if action == _AT_END:
            break
        if on_envelope:
            on_count += 1
    if n_cone > 0:
        return ERR_END, m, i
    return OK, m, n - 1


# ------------------------------------------------------------------- driver


@njit((V, V, V, V, ConeType, V, I, F, F, B), cache=True, error_model="numpy")
def _run_greedy(S, kappa, dkappa, w_env, cone, lim, i0, v0, a0, stop):
    n = S.shape[0]
    a_follow = follow_threshold(S, kappa, dkappa, w_env, lim[0], lim[1], lim[2], lim[3])
    cap = 4 * n + 64
    while True:
        knot_t = np.empty(cap)
        knot_s = np.empty(cap)
        knot_v = np.empty(cap)
        knot_a = np.empty(cap)
        vs = np.full(n, np.inf)
        st, m, last = greedy(S, kappa, dkappa, Envelope(w_env, a_follow), cone, lim, i0, v0, a0,
                             stop, Knots(knot_t, knot_s, knot_v, knot_a), vs)
        if st == ERR_CAPACITY and cap < 200 * n + 10000:
            cap *= 4
            continue
        return st, knot_t[:m], knot_s[:m], knot_v[:m], knot_a[:m], vs, last


@njit((V, V, F, V, F, V, F, B, F), cache=True, error_model="numpy")
def _scaled_limit_curve(kappa, dkappa, v_max, lim, hold_share, vscale, v_start, has_end, v_end):
    """The limit curve with the authority `lim` (a_t, a_r, j_r, j_t, ...),
    lowered by the repair loop's `vscale`.  The boundary speeds passed the
    hard checks; the radial-jerk part of the limit curve must not reject
    them (the profile leaves them at once), so it is raised to them."""
    n = kappa.shape[0]
    vlim = limit_curve(kappa, dkappa, v_max, lim[1], lim[2], lim[0], lim[3], hold_share)
    for q in range(n):
        vlim[q] *= vscale[q]
    if v_start > vlim[0]:
        vlim[0] = v_start
    if has_end and v_end > vlim[n - 1]:
        vlim[n - 1] = v_end
    return vlim


# nogil: optimisers time candidates in parallel threads
@njit((V, V, V, V, V, F, V, F, F, B, F, B, F), cache=True, error_model="numpy", nogil=True)
def profile_knots(S, kappa, dkappa, lim_fwd, lim_env, v_max, vscale, v_start, a_start,
                  has_end, v_end, has_a_end, a_end):
    """The whole jerk-limited profile (steps 1 and 2) in one compiled call.

    ``vscale`` (one factor per sample, <= 1) lowers the limit curve locally:
    the verification-repair loop of the wrapper uses it where a pass came
    out above the limits.

    Returns (status, t, s, v, a, last sample index).
    """
    n = S.shape[0]
    L = S[n - 1]
    a_t, a_r, j_r, j_t = lim_env[0], lim_env[1], lim_env[2], lim_env[3]
    empty = np.zeros(0)
    no_cone = Cone(empty, empty, empty, empty, 0, 1e300)
    vlim = _scaled_limit_curve(kappa, dkappa, v_max, lim_env, _HOLD_SHARE, vscale, v_start,
                               has_end, v_end)
    w_end = v_end * v_end if has_end else -1.0
    if v_start > 0.0 or (has_end and v_end > 0.0):
        # (from rest to rest or to a free end neither check can fail)
        # Whether the boundary speeds can be kept is decided by a necessary
        # condition: step 1 with the pass's own authority (not the
        # envelope's), each interval's looser bound, and the hard caps
        # without the hold share.  A state another pass planned (a window's
        # entry state, a joint of a proven trajectory) brakes at that
        # authority, and the envelope's step 1 on other samples can lie a
        # little below it; the pass then starts above its envelope and
        # recovers (see greedy).
        vlim_pass = _scaled_limit_curve(kappa, dkappa, v_max, lim_fwd, 0.0, vscale, v_start,
                                        has_end, v_end)
        U = step1(S, kappa, dkappa, vlim_pass, v_start * v_start, w_end, lim_fwd[0], lim_fwd[1],
                  lim_fwd[2], True)
        if U[0] < v_start * v_start * (1.0 - 1e-12):
            return ERR_V_START, empty, empty, empty, empty, 0
        if has_end and U[n - 1] < v_end * v_end * (1.0 - 1e-9) - 1e-12:
            return ERR_V_END, empty, empty, empty, empty, n - 1
    # The envelope for the jerk step leaves both ends free: the start enters
    # only through the final forward pass, the end only through its cone.
    U = step1(S, kappa, dkappa, vlim, 1e300, -1.0, a_t, a_r, j_r, False)
    Sr = np.empty(n)
    Kr = np.empty(n)
    DKr = np.empty(n)
    for q in range(n):
        Sr[q] = L - S[n - 1 - q]
        Kr[q] = -kappa[n - 1 - q]
        DKr[q] = dkappa[n - 1 - q]
    w_env = U.copy()
    wr = np.empty(n)
    # Cones from the minima of U, last first: where U touches the limit
    # curve, and where its slope turns from falling to rising faster than
    # the jerk can turn the acceleration (e.g. after a curvature peak whose
    # radial jerk forces a > 0, a minimum step 1 makes below the curve).
    # Kinks of U where the floor threshold lies above the follow threshold
    # (typically a joint where dkappa/ds jumps: U decelerates into it at the
    # floor of one side and the floor of the other side is higher, so no
    # continuous acceleration follows U there) get a backward cone from
    # the floor threshold's acceleration too.
    follow0 = follow_threshold(S, kappa, dkappa, U, a_t, a_r, j_r, j_t)
    floor0 = floor_threshold(S, kappa, dkappa, U, a_t, a_r, j_r, j_t)
    for c in range(n - 2, 0, -1):
        kink = (floor0[c] > follow0[c] + _KINK_TOL * a_t
                and not floor0[c + 1] > follow0[c + 1] + _KINK_TOL * a_t)
        if kink and not (U[c] < U[c - 1] and U[c] <= U[c + 1]):
            for q in range(n):
                wr[q] = w_env[n - 1 - q]
            st, _, _, _, _, vs, _ = _run_greedy(Sr, Kr, DKr, wr, no_cone, lim_env, n - 1 - c,
                                                math.sqrt(U[c]), -floor0[c], True)
            if st == OK:
                for q in range(n):
                    x = vs[n - 1 - q]
                    if x < math.inf and x * x < w_env[q]:
                        w_env[q] = x * x
            continue
        if not (U[c] < U[c - 1] and U[c] <= U[c + 1]):
            continue
        vc = math.sqrt(U[c])
        if U[c] < vlim[c] * vlim[c] * (1.0 - 1e-9):
            l_ = c - _CONE_REACH if c - _CONE_REACH > 0 else 1
            h_ = c + _CONE_REACH if c + _CONE_REACH < n - 1 else n - 2
            if h_ <= l_:
                continue
            a_l = (U[l_ + 1] - U[l_ - 1]) / (2.0 * (S[l_ + 1] - S[l_ - 1]))
            a_h = (U[h_ + 1] - U[h_ - 1]) / (2.0 * (S[h_ + 1] - S[h_ - 1]))
            if (a_h - a_l) / (S[h_] - S[l_]) * vc < _CONE_SHARP * j_t:
                continue
        for q in range(n):
            wr[q] = w_env[n - 1 - q]
        st, _, _, _, _, vs, _ = _run_greedy(Sr, Kr, DKr, wr, no_cone, lim_env, n - 1 - c, vc, 0.0,
                                            True)
        if st == OK:
            for q in range(n):
                x = vs[n - 1 - q]
                if x < math.inf and x * x < w_env[q]:
                    w_env[q] = x * x
        st, _, _, _, _, vs, _ = _run_greedy(S, kappa, dkappa, w_env, no_cone, lim_env, c, vc, 0.0,
                                            True)
        if st == OK:
            for q in range(n):
                x = vs[q]
                if x < math.inf and x * x < w_env[q]:
                    w_env[q] = x * x
    cone_s = empty
    cone_t = empty
    cone_v = empty
    cone_a = empty
    n_cone = 0
    if has_end:
        for q in range(n):
            wr[q] = w_env[n - 1 - q]
        if has_a_end:
            a_rev = -a_end
        else:
            lo, hi = accel_bounds(v_end, Kr[0], DKr[0], a_t, a_r, j_r)
            a_rev = hi
        st, knot_t, knot_s, knot_v, knot_a, vs, last_rev = _run_greedy(
            Sr, Kr, DKr, wr, no_cone, lim_env, 0, v_end, a_rev, True)
        if st != OK:
            # the sample where the backward pass gave up, in driving order
            return ERR_END_CONE, empty, empty, empty, empty, max(n - 1 - last_rev, 0)
        n_cone = knot_t.shape[0]
        T = knot_t[n_cone - 1]
        cone_s = np.empty(n_cone)
        cone_t = np.empty(n_cone)
        cone_v = np.empty(n_cone)
        cone_a = np.empty(n_cone)
        for q in range(n_cone):
            r = n_cone - 1 - q
            cone_s[q] = L - knot_s[r]
            cone_t[q] = T - knot_t[r]
            cone_v[q] = knot_v[r]
            cone_a[q] = -knot_a[r]
        for q in range(n):
            x = vs[n - 1 - q]
            if x < math.inf and x * x < w_env[q]:
                w_env[q] = x * x
    cone_s0 = cone_s[0] if n_cone > 0 else 1e300
    end_cone = Cone(cone_s, cone_t, cone_v, cone_a, n_cone, cone_s0)
    st, knot_t, knot_s, knot_v, knot_a, vs, last = _run_greedy(S, kappa, dkappa, w_env, end_cone,
                                                               lim_fwd, 0, v_start, a_start, False)
    return st, knot_t, knot_s, knot_v, knot_a, last
