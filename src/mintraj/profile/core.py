"""Minimum-time speed profile along a fixed path (the paper's section 6, Ref. [5]).

Public entry points: :func:`min_time_profile` (the jerk-limited profile as a
:class:`~mintraj.trajectory.Trajectory`), :func:`travel_time` (the duration
of its two-step profile: what optimisers call) and
:func:`accel_limited_speed` (step 1 alone: speed and acceleration limits, no
jerk).  Their boundary conditions are checked by
:class:`~mintraj.profile.boundary.BoundaryConditions`.  The algorithm is described in
:mod:`mintraj.profile._kernels`.

Guarantee: every pass of the kernels is proven or rejected
(:mod:`mintraj.profile._bound`: upper bounds of the speed and of both
ellipses over every piece, between knots included; the margins and how
they add up to the published guarantee are in
:mod:`mintraj.profile.tolerances`).  Where a bound exceeds its limit the
limit curve is lowered locally (the paper's interval repair as an outer
loop, at most _REPAIR_MAX passes) and the pass is run again; a profile that
cannot be proven is refused with an InfeasibleProfileError naming the arc
length, never returned.  A pass that gives up (it stalls, makes no
progress, or cannot meet the end state) is treated alike: the limit curve
is lowered around the place it gave up and the pass runs again
(_RECOVER_MAX times) before the error is raised.  Once a repaired pass is
proven, a few more passes look for shallower dents that keep it proven and
make it faster: _RELAX_PASSES bisect one depth factor of all dents, then up
to _RELAX_DENT_PASSES drop or halve single dents.  What was done is counted
in the result's ``info`` (:class:`~mintraj.profile.diagnostics.ProfileInfo`).

Beyond the paper, where the two-step profile's radial jerk comes close to its
limit (there it can be several per cent slower than the optimum), an
optimisation stage (:mod:`mintraj.profile.polish`) starts from it and solves
the minimum-time problem locally; its result is kept only if it passes the
same exact verification and is faster.
"""

from __future__ import annotations

import functools
import math
import weakref
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..errors import (
    ArgumentError, GeometryError, InfeasibleProfileError, MintrajError,
)
from ..geometry import Line, Path, SampledPath
from ..limits import Limits
from ..trajectory import Trajectory
from ..validation import as_count
from . import _bound
from . import _kernels as kernels
from . import _samples as sample_kernels
from . import polish as polish_stage
from . import status as pass_status
from . import tolerances
from .boundary import END_DEFAULT, BoundaryConditions
from .diagnostics import Counts, ProfileInfo

__all__ = ["AccelLimitedSpeed", "END_DEFAULT", "accel_limited_speed", "min_time_profile",
           "prepare_profile_knots", "profile_knots", "sampled_arrays", "travel_time"]

# Planning margins and the proof's acceptance levels: see tolerances.
_ACC_MARGIN = tolerances.PLAN_ACCEL
_JERK_MARGIN = tolerances.PLAN_JERK
_ENV_TOL = tolerances.ENVELOPE_SPEED
_ENV_ACC = tolerances.ENVELOPE_ACCEL
_ENV_JERK = tolerances.ENVELOPE_JERK

# Default sampling: steps of at most 5 mm and at least 1000 steps.  On
# straight lines the cost grows with the samples a braking test spans while
# the curvature needs none, so they get steps of up to 2 cm and a tenth of
# v_max a_t_max / j_t_max (finer than the motion's own length scale, so the
# greedy's switches lose nothing: on 600 random lines the durations against
# Ruckig are the same as with 5 mm steps), and at least 50 steps a line.
_DEFAULT_MAX_DS = 0.005
_DEFAULT_MIN_STEPS = 1000
_DEFAULT_LINE_DS = 0.02


def _default_line_ds(lim: Limits) -> float:
    return min(_DEFAULT_LINE_DS, 0.1 * lim.v_max * lim.a_t_max / lim.j_t_max)


_GEOMETRY_SHARE = tolerances.GEOMETRY_SHARE


def curvature_tolerance(lim: Limits) -> tuple[float, float]:
    """How closely the sampled curvature must follow the path (1/m, 1/m^2).

    A curvature miss dk changes a_R = v^2 kappa by up to v_max^2 dk, j_T by
    2 v^3 kappa dk <= 2 v_max a_r_max dk and j_R by 3 v a kappa-term <=
    3 v_max a_t_max dk; a slope miss ddk changes j_R by up to v_max^3 ddk.
    Each is held to _GEOMETRY_SHARE of its limit.
    """
    e = _GEOMETRY_SHARE
    k_tol = e * min(lim.a_r_max / lim.v_max ** 2,
                    lim.j_t_max / (2.0 * lim.v_max * lim.a_r_max),
                    lim.j_r_max / (3.0 * lim.v_max * lim.a_t_max))
    return k_tol, e * lim.j_r_max / lim.v_max ** 3


# SampledPaths checked to follow their curve, with the tolerance they were
# checked to: the same samples timed again (a benchmark, an optimiser that
# keeps its samples) are not checked again.
_FOLLOWING: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _close_enough(sampled, refine: bool, curvature_tol: tuple[float, float]):
    """A SampledPath of mintraj's whose Hermite curvature follows the curve
    within `curvature_tol` (as recorded by its sampling, or checked at the
    interval midpoints), else resampled at the same steps with that
    refinement; samples from elsewhere (no record of their sampling) are
    taken as they are."""
    how = getattr(sampled, "sampling", None)
    if not refine or how is None:
        return sampled
    if (how["refine"] and how["kappa_tol"] <= curvature_tol[0]
            and how["dkappa_tol"] <= curvature_tol[1]):
        return sampled
    known = _FOLLOWING.get(sampled)
    if known is not None and known[0] <= curvature_tol[0] and known[1] <= curvature_tol[1]:
        return sampled
    if sampled.follows_curve(*curvature_tol):
        _FOLLOWING[sampled] = curvature_tol
        return sampled
    return sampled.path.sample(how["ds"], line_ds=how["line_ds"], refine=True,
                               kappa_tol=min(how["kappa_tol"], curvature_tol[0]),
                               dkappa_tol=min(how["dkappa_tol"], curvature_tol[1]))


def _default_ds(length: float) -> float:
    return min(_DEFAULT_MAX_DS, length / _DEFAULT_MIN_STEPS)


def sampled_arrays(path: Any, ds: float | None = None, split_joints: bool = True,
                   line_ds: float | None = None, refine: bool = True,
                   curvature_tol: tuple[float, float] = (math.inf, math.inf)):
    """Sample a Path (or accept a SampledPath) and validate its arrays.

    With the default `ds`, straight lines are sampled with steps of up to
    `line_ds` (m; default: like the curves).

    `curvature_tol` = (kappa_tol, dkappa_tol) is passed to
    :meth:`~mintraj.geometry.Path.sample` (1/m, 1/m^2).

    With `split_joints`, a joint where dkappa/ds jumps gets an extra sample
    1 um after it so that both one-sided values are present (the jerk
    profile needs them; step 1 alone does not).

    Returns
    -------
    sampled, s, kappa, dkappa
        The SampledPath-like object and contiguous float64 copies of its
        arc length (m), curvature (1/m) and dkappa/ds (1/m^2).

    Raises
    ------
    ArgumentError
        `path` is neither a Path nor a SampledPath.
    GeometryError
        Empty or zero-length path, non-finite samples, or a curvature jump
        (the message names the arc length).
    """
    if isinstance(path, Path):
        length = float(path.length)
        if not math.isfinite(length) or length <= 0.0:
            raise GeometryError(f"the path has zero length ({length!r} m)")
        if ds is None:
            ds = _default_ds(length)
            sampled = path.sample(ds, line_ds=None if line_ds is None else max(ds, line_ds),
                                  refine=refine, kappa_tol=curvature_tol[0],
                                  dkappa_tol=curvature_tol[1])
        else:
            sampled = path.sample(ds, refine=refine, kappa_tol=curvature_tol[0],
                                  dkappa_tol=curvature_tol[1])
    elif isinstance(path, SampledPath):
        if ds is not None:
            raise ArgumentError("ds cannot be given with an already sampled path")
        sampled = _close_enough(path, refine, curvature_tol)
    else:
        raise ArgumentError(
            f"path must be a mintraj Path (sampled here, at steps ds) or a SampledPath "
            f"(from Path.sample, or built from your own arc length, curvature and "
            f"dkappa/ds arrays), got {type(path).__name__}"
        )
    try:
        # Writable float64 copies: read-only arrays (a frozen SampledPath's)
        # would make numba compile every kernel a second time.
        s = np.array(sampled.s, dtype=np.float64, order="C")
        kappa = np.array(sampled.curvature, dtype=np.float64, order="C")
        dkappa = np.array(sampled.dcurvature, dtype=np.float64, order="C")
    except (TypeError, ValueError):
        raise GeometryError("the SampledPath's s, curvature and dcurvature must be arrays "
                            "of numbers") from None
    n = s.shape[0]
    if n < 2 or kappa.shape != (n,) or dkappa.shape != (n,):
        raise GeometryError(f"a sampled path needs at least 2 samples, got {n}")
    status, k = sample_kernels.check_samples(s, kappa, dkappa)
    if status == sample_kernels.NOT_FINITE:
        raise GeometryError(
            f"the sampled path has a non-finite arc length or curvature at sample {k}"
        )
    if status == sample_kernels.NOT_INCREASING:
        raise GeometryError(f"arc length must increase strictly; sample {k} at s = {s[k]!r} m")
    if status in (sample_kernels.CURVATURE_JUMP, sample_kernels.CURVATURE_JUMP_SPLIT):
        # A curvature change not explained by dkappa/ds: a jerk-limited
        # motion would have to stop there.
        if status == sample_kernels.CURVATURE_JUMP_SPLIT:
            k0, k1, where = k, k + 2, s[k + 1]
        else:
            k0, k1, where = k, k + 1, 0.5 * (s[k] + s[k + 1])
        raise GeometryError(
            f"the curvature jumps from {kappa[k0]:.6g} to {kappa[k1]:.6g} 1/m at arc length "
            f"s = {where:.6g} m; jerk-limited motion would have to stop there (the path must "
            f"be curvature-continuous)"
        )
    if s[0] != 0.0:
        s -= s[0]
    if split_joints:
        s, kappa, dkappa = _split_joints(sampled, s, kappa, dkappa)
    return sampled, s, kappa, dkappa


# Length of the extra interval at a joint where dkappa/ds jumps, m.
_JOINT_EPS = tolerances.JOINT_SPLIT


def _split_joints(sampled, s, kappa, dkappa):
    """Give the kernels both one-sided dkappa/ds at a joint where it jumps.

    A SampledPath holds one value at a joint sample (the side of larger
    magnitude); the Hermite curvature between samples (kernels and
    verification) then bends the wrong way on the other side.  The joint
    sample keeps the left value and a sample _JOINT_EPS further holds the
    right one.  Samples without their Path get the same from the samples
    alone (:func:`_split_kinks`).
    """
    geom = getattr(sampled, "path", None)
    ji = getattr(sampled, "joint_indices", None)
    segs = getattr(geom, "segments", None)
    if geom is None:
        return _split_kinks(s, kappa, dkappa)
    if ji is None or segs is None or len(segs) < 2 or len(ji) != len(segs) + 1:
        return s, kappa, dkappa
    joint_dk = getattr(sampled, "joint_dcurvature", None)
    if joint_dk is None or joint_dk.shape != (len(segs) + 1, 2):
        joint_dk = _joint_dcurvature(segs)
    j = np.asarray(ji[1:-1], dtype=np.int64)
    dl = joint_dk[1:-1, 0]
    dr = joint_dk[1:-1, 1]
    n = s.shape[0]
    inside = (j > 0) & (j < n - 1)
    j, dl, dr = j[inside], dl[inside], dr[inside]
    split = (s[j + 1] - s[j] > 4.0 * _JOINT_EPS) & (
        np.abs(dl - dr) > 1e-9 * (1.0 + np.abs(dl) + np.abs(dr)))
    if not split.any():
        return s, kappa, dkappa
    return sample_kernels.insert_after(s, kappa, dkappa, j[split], np.ascontiguousarray(dl[split]),
                           np.ascontiguousarray(dr[split]), _JOINT_EPS)


# An interval whose chord slope of kappa differs from the mean of its end
# slopes by more than this share of them holds a jump of dkappa/ds (on
# smooth curves they agree to O(ds^2)); it is taken for a joint at the end
# whose slope matches the chord (within _KINK_AT_END of the jump).
_KINK_REL = 0.05
_KINK_ABS = 1e-6  # 1/m^2
_KINK_AT_END = 0.1


def _split_kinks(s, kappa, dkappa):
    """Both one-sided dkappa/ds at the joints of samples that carry none.

    Samples from outside mintraj (a SampledPath-like object without its
    Path) hold one dkappa/ds per sample; where it jumps at a sample (a
    clothoid meeting an arc), the Hermite curvature of the interval on the
    other side bulges (its slope a third above the true one), and the
    profile would brake for curvature the path does not have.  Such a
    joint is split as for a Path: the sample keeps its own value on the
    side it belongs to, the other side gets the slope that makes the
    interval's Hermite curvature a quadratic through its ends.
    """
    n = s.shape[0]
    if n < 3:
        return s, kappa, dkappa
    h = np.diff(s)
    chord = np.diff(kappa) / h
    d0, d1 = dkappa[:-1], dkappa[1:]
    jump = np.abs(d1 - d0)
    scale = np.maximum(np.abs(chord), np.maximum(np.abs(d0), np.abs(d1)))
    bad = np.abs(chord - 0.5 * (d0 + d1)) > _KINK_REL * scale + _KINK_ABS
    bad &= h > 4.0 * _JOINT_EPS
    if not bad.any():
        return s, kappa, dkappa
    q = np.flatnonzero(bad)
    at_right = np.abs(d0[q] - chord[q]) <= _KINK_AT_END * jump[q]
    at_left = np.abs(d1[q] - chord[q]) <= _KINK_AT_END * jump[q]
    joints = {}
    for qq, r, lft in zip(q, at_right, at_left):
        if r and not lft:
            # joint at sample qq + 1, whose own value is the right-hand slope
            joints.setdefault(qq + 1, (2.0 * chord[qq] - d0[qq], d1[qq]))
        elif lft and not r:
            # joint at sample qq, whose own value is the left-hand slope
            joints.setdefault(qq, (d0[qq], 2.0 * chord[qq] - d1[qq]))
    joints = {j: v for j, v in joints.items() if 0 < j < n - 1}
    if not joints:
        return s, kappa, dkappa
    j = np.array(sorted(joints), dtype=np.int64)
    dl = np.array([joints[x][0] for x in j])
    dr = np.array([joints[x][1] for x in j])
    return sample_kernels.insert_after(s, kappa, dkappa, j, dl, dr, _JOINT_EPS)


def _joint_dcurvature(segs):
    """dkappa/ds on both sides of every segment boundary (see SampledPath)."""
    out = np.empty((len(segs) + 1, 2))
    for q, seg in enumerate(segs):
        if isinstance(seg, Line):
            d = (0.0, 0.0)
        else:
            d = seg.evaluate(np.array([0.0, float(seg.length)]))[4]
        out[q, 1] = d[0]
        out[q + 1, 0] = d[1]
    out[0, 0] = out[0, 1]
    out[-1, 1] = out[-1, 0]
    return out


def _check_limits(limits) -> Limits:
    if not isinstance(limits, Limits):
        raise ArgumentError(f"limits must be a mintraj.Limits, got {type(limits).__name__}")
    return limits


def _internal(lim: Limits):
    return (
        lim.v_max,
        lim.a_t_max * _ACC_MARGIN,
        lim.a_r_max * _ACC_MARGIN,
        lim.j_r_max * _JERK_MARGIN,
        lim.j_t_max * _JERK_MARGIN,
    )


# Verification-repair: every pass is evaluated exactly (at the knots and
# inside the pieces); where a value exceeds 1 + _REPAIR_TOL the limit curve is
# lowered there and the pass is run again.
_REPAIR_TOL = tolerances.PROOF_ELLIPSE_SQ
_REPAIR_SPEED_TOL = tolerances.PROOF_SPEED
_REPAIR_MAX = 40


def _profile_knots(s, kappa, dkappa, lim: Limits, v_start, a_start, v_end, a_end,
                   repairs: int | None = None, polish: bool | None = None,
                   counts: Counts | None = None):
    """The jerk-limited profile as knot arrays (t, s, v, a), verified.

    Raises InfeasibleProfileError (naming the arc length) if the repair loop
    cannot bring the exact constraint values under the limits.

    ``repairs=k`` (search objectives only, :mod:`mintraj.profile.search`)
    returns the pass after k repairs *unverified*, clean or not.

    ``polish``: run the optimisation stage of :mod:`mintraj.profile.polish`
    on the verified profile (None: where it is worth it; never with a
    repair budget below the full one).

    ``counts`` (a :class:`~mintraj.profile.diagnostics.Counts`) receives the
    tallies of what was done and the proof's bounds of the result.
    """
    if counts is None:
        counts = Counts()
    n = s.shape[0]
    v_max, a_t, a_r, j_r, j_t = _internal(lim)
    lim_fwd = np.array([a_t, a_r, j_r, j_t, _ENV_TOL])
    # The envelope (step 1 and the cones) is built with a little less
    # authority than the final pass has, so that the final pass can always
    # get back under it after rounding.
    lim_env = np.array([a_t * _ENV_ACC, a_r * _ENV_ACC, j_r * _ENV_JERK, j_t * _ENV_JERK,
                        _ENV_TOL])
    lim_true = np.array([lim.v_max, lim.a_t_max, lim.a_r_max, lim.j_r_max, lim.j_t_max])
    vscale = np.ones(n)
    vlim = None
    e_v, e_a, e_j = np.empty(n), np.empty(n), np.empty(n)
    stuck = 0
    # Where the first pass gave up and where the latest recovered pass did,
    # and the last repair's excess (None until a repair): a limit curve
    # lowered by them can make a later pass fail for another reason (at
    # v_start, say), and the error names them instead.
    gave_up = latest = None
    bad = None
    for it in range(_REPAIR_MAX):
        st, last, knot_t, knot_s, knot_v, knot_a = _one_pass(
            s, kappa, dkappa, lim_fwd, lim_env, v_max, vscale, v_start, a_start, v_end, a_end)
        counts.passes += 1
        if st != pass_status.OK:
            if st not in _RECOVERABLE or stuck >= _RECOVER_MAX:
                if bad is not None:
                    raise _not_within(s, e_v, e_a, e_j, bad, counts.repairs)
                raise _gave_up(st, last, latest, gave_up, stuck, s, v_start, a_start, v_end,
                               a_end)
            gave_up = gave_up or (st, last)
            latest = (st, last)
            # The pass could not follow the envelope through a dip (it
            # stalled, or missed the end state): lower the limit curve
            # around the place, more widely on every attempt, and retry.
            stuck += 1
            counts.recoveries += 1
            _lower_around(s, vscale, last, stuck)
            continue
        if repairs is not None and it - stuck >= repairs:
            return knot_t, knot_s, knot_v, knot_a
        if _clean(s, kappa, dkappa, knot_t, knot_s, knot_v, knot_a, lim_true, e_v, e_a, e_j,
                  counts):
            full = repairs is None or repairs >= _REPAIR_MAX
            if it > 0 and full:
                knot_t, knot_s, knot_v, knot_a = _relax_dents(
                    s, kappa, dkappa, lim_fwd, lim_env, v_max, vscale, v_start, a_start,
                    v_end, a_end, lim_true, (knot_t, knot_s, knot_v, knot_a), counts)
            knots = (knot_t, knot_s, knot_v, knot_a)
            if full and polish is not False:
                worth = polish is True or _radial_jerk_costs_time(
                    s, kappa, dkappa, lim_fwd, lim_env, v_max, v_start, a_start, v_end, a_end,
                    float(knot_t[-1]))
                if worth:
                    knots = _polished(s, kappa, dkappa, lim, knots, v_end, a_end, lim_true,
                                      counts=counts)
            return knots
        counts.repairs += 1
        over = np.maximum(e_a, e_j) - 1.0
        bad = (over > _REPAIR_TOL) | (e_v > 1.0 + _REPAIR_SPEED_TOL)
        if vlim is None:
            vlim = kernels.limit_curve(kappa, dkappa, v_max, lim_env[1], lim_env[2], lim_env[0],
                                       lim_env[3], kernels._HOLD_SHARE)
        _lower(s, vlim, vscale, knot_s, knot_v, bad, over, it >= _REPAIR_SCALED)
    raise _not_within(s, e_v, e_a, e_j, bad, _REPAIR_MAX)


def _gave_up(st, last, latest, first, recoveries: int, s, v_start, a_start, v_end,
             a_end) -> MintrajError:
    """The refusal of a pass that failed (status `st` at sample `last`)
    after `recoveries` recovered ones, the latest at `latest` and the first
    at `first` ((status, sample) or None): a failure the recoveries cannot
    treat names the latest recovered one instead (the lowered limit curve
    made it fail); where the trouble moved on, the first is named too."""
    if st not in _RECOVERABLE and latest is not None:
        st, last = latest
    exc = pass_status.failure(st, last, s, v_start, a_start, v_end, a_end)
    if first is None or first[1] == last or not isinstance(exc, InfeasibleProfileError):
        return exc
    return InfeasibleProfileError(
        f"{exc} (after {recoveries} recoveries of the pass; the first pass had stopped at "
        f"s = {float(s[min(first[1], len(s) - 1)]):.6g} m)")


def _not_within(s, e_v, e_a, e_j, bad, repairs: int) -> InfeasibleProfileError:
    """The error of a profile the repairs could not prove: where, and by how much."""
    k = int(np.argmax(bad))
    return InfeasibleProfileError(
        f"the speed profile could not be brought within the limits near arc length "
        f"s = {s[k]:.6g} m (speed {e_v[k]:.6g} v_max, acceleration ellipse "
        f"{math.sqrt(max(e_a[k], 0.0)):.6g}, jerk ellipse {math.sqrt(max(e_j[k], 0.0)):.6g} "
        f"after {repairs} repairs)"
    )


# The optimisation stage runs by default where the greedy profile is slower
# than the same pass with the radial-jerk limit lifted by more than this
# share: that pass bounds the optimum from below (up to the greedy's own
# gap where the radial jerk does not bind, a few hundredths of a per cent:
# Ruckig on lines, the NLP cases), so below it the stage cannot gain more.
_RADIAL_JERK_COST = 2e-3
# "Lifted": j_r,max times this (the radial jerk of any motion of the
# sampled path stays far below it).
_LIFT = 1e9


def _radial_jerk_costs_time(s, kappa, dkappa, lim_fwd, lim_env, v_max, v_start, a_start,
                            v_end, a_end, duration: float) -> bool:
    """Whether the radial-jerk limit costs the greedy profile (of `duration`,
    s) more than _RADIAL_JERK_COST of its time."""
    fwd = lim_fwd.copy()
    env = lim_env.copy()
    fwd[2] *= _LIFT
    env[2] *= _LIFT
    st, _, knot_t, _, _, _ = _one_pass(s, kappa, dkappa, fwd, env, v_max, np.ones(s.shape[0]),
                                       v_start, a_start, v_end, a_end)
    if st != pass_status.OK:
        return True
    return duration > float(knot_t[-1]) * (1.0 + _RADIAL_JERK_COST)


def _polished(s, kappa, dkappa, lim, knots, v_end, a_end, lim_true, counts: Counts):
    """The verified profile, or the optimisation stage's if that is clean
    under the same exact check and faster."""
    counts.polish_ran = True
    better, counts.polish_iterations = polish_stage.polish_knots(s, kappa, dkappa, knots, lim,
                                                         v_end, a_end)
    if better is None or not better[0][-1] < knots[0][-1]:
        return knots
    n = s.shape[0]
    e_v, e_a, e_j = np.empty(n), np.empty(n), np.empty(n)
    knot_t, knot_s, knot_v, knot_a = _tidy(*better, float(s[-1]), v_end, a_end)
    if not _clean(s, kappa, dkappa, knot_t, knot_s, knot_v, knot_a, lim_true, e_v, e_a, e_j,
                  counts, strict=False):
        return knots
    counts.polish_kept = True
    return knot_t, knot_s, knot_v, knot_a


def _clean(s, kappa, dkappa, knot_t, knot_s, knot_v, knot_a, lim_true, e_v, e_a, e_j,
           counts: Counts, strict: bool = True) -> bool:
    """Whether the proof (:mod:`mintraj.profile._bound`) bounds every limit
    of a pass within its tolerance over the whole motion; fills the
    per-sample bound arrays e_v, e_a, e_j, and, if so, the bounds in
    `counts` (every caller keeps a pass found clean).  A non-finite knot is
    an internal error with `strict`, else only not clean."""
    worst, worst_v = _bound.piece_bounds(s, kappa, dkappa, knot_t, knot_s, knot_v, knot_a,
                                         lim_true, e_v, e_a, e_j, 1.0 + _REPAIR_TOL)
    if worst <= 1.0 + _REPAIR_TOL and worst_v <= 1.0 + _REPAIR_SPEED_TOL:
        if not math.isfinite(knot_t[-1] + knot_s[-1] + knot_v.sum() + knot_a.sum() + worst
                             + worst_v):
            if strict:
                raise MintrajError("internal error: the speed profile has a non-finite knot")
            return False
        counts.bounds = (worst_v, math.sqrt(e_a.max()), math.sqrt(e_j.max()))
        return True
    return False


# Passes spent on making the repair dents shallower once a clean pass is
# found: all dents together (bisection of one depth factor), then each dent
# on its own, the costliest first; dents closer than _DENT_GAP are one.
_RELAX_PASSES = 2
_RELAX_DENT_PASSES = 4
_DENT_GAP = 0.1  # m


def _relax_dents(s, kappa, dkappa, lim_fwd, lim_env, v_max, vscale, v_start, a_start,
                 v_end, a_end, lim_true, clean, counts: Counts):
    """Make the repair dents of a clean pass shallower where the pass stays
    clean and gets faster.

    Each dent is sized from one violation, typically deeper than needed, and
    the speed lost at a dent carries over the whole braking and acceleration
    around it; a dent made for one violation may also have become needless
    after the others.  First one depth factor of all dents is bisected
    between none (the pass that broke a limit) and full (the clean pass);
    then each dent in turn is dropped, or else halved.  A trial is kept only
    if its pass is clean (the same exact check) and faster."""
    n = s.shape[0]
    e_v, e_a, e_j = np.empty(n), np.empty(n), np.empty(n)
    best = clean
    best_scale = vscale

    def attempt(trial_scale):
        nonlocal best, best_scale
        st, _, knot_t, knot_s, knot_v, knot_a = _one_pass(
            s, kappa, dkappa, lim_fwd, lim_env, v_max, trial_scale, v_start, a_start, v_end,
            a_end)
        counts.relax_passes += 1
        if (st == pass_status.OK and knot_t[-1] < best[0][-1]
                and _clean(s, kappa, dkappa, knot_t, knot_s, knot_v, knot_a, lim_true, e_v,
                           e_a, e_j, counts, strict=False)):
            best = (knot_t, knot_s, knot_v, knot_a)
            best_scale = trial_scale
            return True
        return False

    depth = 1.0 - vscale
    lo, hi = 0.0, 1.0
    for _ in range(_RELAX_PASSES):
        lam = 0.5 * (lo + hi)
        if attempt(1.0 - lam * depth):
            hi = lam
        else:
            lo = lam
    budget = _RELAX_DENT_PASSES
    for a, b in _dents(s, best_scale):
        for keep in (0.0, 0.5):
            if budget == 0:
                return best
            budget -= 1
            trial_scale = best_scale.copy()
            trial_scale[a:b] = 1.0 - keep * (1.0 - best_scale[a:b])
            if attempt(trial_scale):
                break
    return best


def _dents(s, vscale):
    """Sample ranges [a, b) of the dents of vscale, costliest first (depth
    times length)."""
    idx = np.flatnonzero(vscale < 1.0)
    if idx.size == 0:
        return []
    cuts = np.flatnonzero(np.diff(s[idx]) > _DENT_GAP)
    starts = np.concatenate([[0], cuts + 1])
    stops = np.concatenate([cuts + 1, [idx.size]])
    ds = np.gradient(s)
    ranges = []
    for p, q in zip(starts, stops):
        a, b = idx[p], idx[q - 1] + 1
        ranges.append((float(np.sum((1.0 - vscale[a:b]) * ds[a:b])), a, b))
    ranges.sort(key=lambda r: -r[0])
    return [(a, b) for _, a, b in ranges]


# Half width of a repair dent around a bad sample interval, m; the dent
# covers at least both ends of the interval.  Narrow dents lose less: the
# speed taken away at a dent carries over the braking and acceleration
# around it (5 cm against 1.5 cm: benchmarks/README.md, random chains).
_REPAIR_HALF_WIDTH = 0.015


# Repairs before the dents become flat caps (see _lower).
_REPAIR_SCALED = 12


def _lower(s, vlim, vscale, knot_s, knot_v, bad, over, flat):
    """Lower the limit curve around the bad sample intervals (within
    _REPAIR_HALF_WIDTH), below the speed the pass actually had there.

    First a scaled copy of the pass's own speed (cheap in time); if that
    keeps finding new violations nearby, a flat cap (robust)."""
    v_here = np.interp(s, knot_s, knot_v)
    idx = np.flatnonzero(bad)
    f = 1.0 - np.clip(0.5 * over[idx], 0.002, 0.05)
    target = np.full(s.shape[0], np.inf)
    last = s.shape[0] - 1
    lo = np.searchsorted(s, s[idx] - _REPAIR_HALF_WIDTH)
    hi = np.maximum(np.searchsorted(s, s[idx] + _REPAIR_HALF_WIDTH, side="right"),
                    np.minimum(idx + 2, last + 1))
    for a_, b_, fk, k in zip(lo, hi, f, idx):
        vk = max(v_here[k], v_here[min(k + 1, last)])
        if flat:
            cap = fk * vk
        else:
            cap = fk * np.maximum(v_here[a_:b_], 0.5 * vk)
        np.minimum(target[a_:b_], cap, out=target[a_:b_])
    new = np.minimum(1.0, target / np.maximum(vlim, 1e-300))
    np.minimum(vscale, new, out=vscale)


# Failures of a pass that a locally lower limit curve can cure, and how
# many such retries a profile gets (each widens and deepens the dent).
_RECOVERABLE = (pass_status.ERR_STALL, pass_status.ERR_END_CONE, pass_status.ERR_END,
                pass_status.ERR_STUCK)
_RECOVER_MAX = 12
_RECOVER_LOCAL = 4
_RECOVER_GLOBAL = 0.97
_RECOVER_HALF_WIDTH = 0.15  # m, times the attempt number
_RECOVER_FACTOR = 0.9  # speed factor, to the power of the attempt number


def _lower_around(s, vscale, k, attempt):
    """Lower the limit curve around sample k (the place a pass gave up);
    from the _RECOVER_LOCAL-th attempt on, a little everywhere too (the
    trouble may come from how fast the pass arrives, far upstream)."""
    half = _RECOVER_HALF_WIDTH * attempt
    lo = np.searchsorted(s, s[k] - half)
    hi = np.searchsorted(s, s[k] + half, side="right")
    np.minimum(vscale[lo:hi], _RECOVER_FACTOR ** attempt, out=vscale[lo:hi])
    if attempt > _RECOVER_LOCAL:
        vscale *= _RECOVER_GLOBAL


def _one_pass(s, kappa, dkappa, lim_fwd, lim_env, v_max, vscale, v_start, a_start,
              v_end, a_end):
    """One run of the kernels; returns (status, last sample, t, s, v, a)."""
    L = float(s[-1])
    st, knot_t, knot_s, knot_v, knot_a, last = kernels.profile_knots(
        s, kappa, dkappa, lim_fwd, lim_env, v_max, vscale, v_start, a_start,
        v_end is not None, 0.0 if v_end is None else v_end,
        a_end is not None, 0.0 if a_end is None else a_end,
    )
    if st != pass_status.OK:
        return st, min(int(last), s.shape[0] - 1), knot_t, knot_s, knot_v, knot_a
    knot_t, knot_s, knot_v, knot_a = _tidy(knot_t, knot_s, knot_v, knot_a, L, v_end, a_end)
    return st, last, knot_t, knot_s, knot_v, knot_a


def _tidy(knot_t, knot_s, knot_v, knot_a, L, v_end, a_end):
    """Knots tidied (see _samples.tidy_knots), ending exactly in the end
    state asked for."""
    knot_t, knot_s, knot_v, knot_a = sample_kernels.tidy_knots(knot_t, knot_s, knot_v, knot_a, L)
    if v_end is not None:
        knot_v[-1] = v_end
        if a_end is not None:
            knot_a[-1] = a_end
    return knot_t, knot_s, knot_v, knot_a


def _prepare(path, lim: Limits, ds, v_start, a_start, v_end, a_end, refine: bool = True):
    """Sample the path and check the boundary conditions against the limits
    and the path's ends (shared by every entry point of the fast profile).

    Returns (sampled, s, kappa, dkappa, (v_start, a_start, v_end, a_end)) with
    the boundary values as floats (or None for a free end).
    """
    ends = BoundaryConditions(v_start=v_start, a_start=a_start, v_end=v_end, a_end=a_end)
    sampled, s, kappa, dkappa = sampled_arrays(path, ds, line_ds=_default_line_ds(lim),
                                               refine=refine, curvature_tol=curvature_tolerance(lim))
    ends.check_against(lim, float(kappa[0]), float(dkappa[0]), float(kappa[-1]), float(dkappa[-1]))
    return sampled, s, kappa, dkappa, ends.as_tuple()


def min_time_profile(
    path,
    limits: Limits,
    *,
    v_start: float = 0.0,
    a_start: float = 0.0,
    v_end: float | None = 0.0,
    a_end: float | None = END_DEFAULT,
    ds: float | None = None,
    method: str = "fast",
    polish: bool | None = None,
) -> Trajectory:
    """Minimum-time, speed-, acceleration- and jerk-limited motion along a path.

    Limits (paper eq. 2): ``0 <= v <= v_max``,
    ``(a_R/a_r_max)^2 + (a_T/a_t_max)^2 <= 1`` and
    ``(j_R/j_r_max)^2 + (j_T/j_t_max)^2 <= 1`` with ``a_R = v^2 kappa``,
    ``j_T = d2v/dt2 - v^3 kappa^2``, ``j_R = 3 v a_T kappa + v^3 dkappa/ds``.
    No reversing; speed and acceleration are continuous.

    Parameters
    ----------
    path : Path or SampledPath
        The geometry.  A Path is sampled with step `ds`; a SampledPath (from
        :meth:`~mintraj.geometry.Path.sample`, or built from your own
        arrays) is used as it is, refined only if it came from a Path with a
        looser curvature tolerance than the limits need.
    limits : Limits
        Kinematic limits (SI units).
    v_start, a_start : float, optional
        Speed (m/s) and tangential acceleration (m/s^2) at the start.
    v_end, a_end : float or None, optional
        Speed and acceleration at the end.  ``v_end=None`` leaves the end
        free in both (a number for `a_end` is then an error); ``a_end=None``
        with a given `v_end` lets the final acceleration be anything down to
        the hardest braking the limits allow.  Default: at rest (0, 0), and
        `a_end` 0 with a given `v_end` or free with a free end.
    ds : float, optional
        Sampling step of a Path, m.  Default: ``min(0.005, length/1000)``,
        with longer steps on straight lines (up to 2 cm and a tenth of
        ``v_max a_t_max / j_t_max``, at least 50 steps a line).
    method : {"fast", "nlp"}
        ``"fast"``: the compiled two-step algorithm (about a millisecond per
        thousand samples), then, where it pays, a compiled local
        optimisation (see `polish`).  ``"nlp"``: the CasADi/IPOPT reference
        solver (extra ``mintraj[nlp]``), slow, for checks.
    polish : bool or None, optional
        The fast method's optimisation stage (:mod:`mintraj.profile.polish`):
        an interior-point solve started from the two-step profile, kept only
        if it is verified like it and faster.  None (default): where the
        radial-jerk limit costs the two-step profile more than 0.2 % of its
        time, measured by one more two-step pass with that limit lifted (a
        lower bound of the optimum up to a few hundredths of a per cent;
        where the radial jerk binds the two-step algorithm can be several per
        cent slower than the optimum).
        True: always; False: never (the paper's algorithm alone).  It costs
        tens to hundreds of milliseconds per thousand samples.

    Returns
    -------
    Trajectory
        Exact kinematics between its knots (see :mod:`mintraj.trajectory`);
        ``.info`` says what the solver did (:class:`ProfileInfo`);
        ``.path`` is the Path followed, ``.sampled_path`` the samples timed.
        For the travel time alone (an optimiser's objective) see
        :func:`travel_time`.

    Guarantee
    ---------
    With ``method="fast"``, every returned trajectory keeps, for the exact
    continuous motion (between knots included), ``v <= v_max (1 + 1e-6)``
    and both ellipse values ``sqrt((a_R/a_r_max)^2 + (a_T/a_t_max)^2)`` and
    ``sqrt((j_R/j_r_max)^2 + (j_T/j_t_max)^2)`` within ``1 + 1e-3``, and
    meets the boundary state.  The profile proves it before returning
    (:mod:`mintraj.profile._bound`: upper bounds over every piece, within
    ``1 + 5e-4`` on the piecewise-polynomial curvature of the samples; the
    samples of a Path are refined until that curvature follows the curve
    within :func:`curvature_tolerance` at every interval's midpoint, which
    costs at most another ``3e-4``).  A result that cannot be proven is never returned: an
    InfeasibleProfileError is raised instead.  Samples given without their
    Path are taken as the curvature.

    Raises
    ------
    ArgumentError
        An argument of the wrong type (`path` neither a Path nor a
        SampledPath, `limits` not a Limits, a boundary value not a finite
        number), an unknown `method`, or `a_end` given with ``v_end=None``.
    GeometryError
        Empty or zero-length path, or a curvature jump (named by arc length).
    InfeasibleProfileError
        A boundary condition outside the limits, or one that cannot be met on
        this path (e.g. too short to brake).
    """
    lim = _check_limits(limits)
    if method not in ("fast", "nlp"):
        raise ArgumentError(f"method must be 'fast' or 'nlp', got {method!r}")
    _check_polish(polish)
    if method == "nlp" and polish is not None:
        raise ArgumentError(
            f"polish = {polish!r} belongs to method='fast'; the NLP is solved to its "
            f"optimum (leave polish=None)"
        )
    sampled, s, kappa, dkappa, (v_start, a_start, v_end, a_end) = _prepare(
        path, lim, ds, v_start, a_start, v_end, a_end)
    if method == "nlp":
        from .nlp import solve_nlp_profile

        traj = solve_nlp_profile(sampled, lim, v_start=v_start, a_start=a_start,
                                 v_end=v_end, a_end=a_end)
        traj.info = ProfileInfo("nlp", int(s.shape[0]),
                                int(getattr(sampled, "added_samples", 0)))
        return traj
    counts = Counts()
    t, s_k, v, a = _profile_knots(s, kappa, dkappa, lim, v_start, a_start, v_end, a_end,
                                  polish=polish, counts=counts)
    info = counts.info("fast", int(s.shape[0]), int(getattr(sampled, "added_samples", 0)))
    return Trajectory._from_kernel(sampled, t, s_k, v, a, lim, info)


def _check_polish(polish) -> None:
    if polish is not None and not isinstance(polish, bool):
        raise ArgumentError(f"polish must be True, False or None, got {polish!r}")


def travel_time(
    path,
    limits: Limits,
    *,
    v_start: float = 0.0,
    a_start: float = 0.0,
    v_end: float | None = 0.0,
    a_end: float | None = END_DEFAULT,
    ds: float | None = None,
    polish: bool | None = False,
) -> float:
    """Travel time (s) of the verified jerk-limited profile: what optimisers call.

    The duration of :func:`min_time_profile` (fast method) with the same
    arguments, except that the optimisation stage does not run unless asked
    for (``polish=False``: the two-step profile, proven like every profile;
    it costs a millisecond or a few per thousand samples, where the stage
    costs tens to hundreds).  No Trajectory is built, so samples without
    their Path (a SampledPath with ``path=None``) can be timed too.

    Which call for which use:

    - the motion itself, to report, export or drive:
      :func:`min_time_profile` (it runs the optimisation stage where it pays);
    - the verified travel time of a candidate, as an optimiser's objective or
      to compare paths: this function;
    - a cheaper objective that only ranks candidates during a search, not
      verified: :func:`mintraj.profile.search.search_travel_time` (time the
      result again with one of the above).

    ``travel_time(..., polish=None)`` is the duration of the default
    :func:`min_time_profile`.  Arguments, boundary checks and exceptions are
    those of :func:`min_time_profile`.
    """
    t = profile_knots(path, limits, v_start=v_start, a_start=a_start, v_end=v_end,
                      a_end=a_end, ds=ds, polish=polish)[0]
    return float(t[-1])


def profile_knots(
    path,
    limits: Limits,
    *,
    v_start: float = 0.0,
    a_start: float = 0.0,
    v_end: float | None = 0.0,
    a_end: float | None = END_DEFAULT,
    ds: float | None = None,
    polish: bool | None = False,
    repairs: int | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The fast method's profile as knot arrays, without a Trajectory.

    Arguments, boundary checks and exceptions as :func:`travel_time` (whose
    value is ``profile_knots(...)[0][-1]``), and:

    repairs : int or None
        None (default): the proven profile.  ``k`` (an integer >= 0, for
        search objectives only, :mod:`mintraj.profile.search`): the
        kernels' pass after at most `k` rounds of the verification-repair
        loop, *not* proven, clean or not; the optimisation stage does not
        run; a Path is sampled at uniform steps, without the local
        refinement at near-cusps, unless `k` is the full budget of the
        proven profile (40).

    Returns
    -------
    t, s, v, a_t : numpy.ndarray
        Knots of the piecewise constant-jerk motion: time (s), arc length
        (m), speed (m/s) and tangential acceleration (m/s^2).
    """
    return prepare_profile_knots(path, limits, v_start=v_start, a_start=a_start, v_end=v_end,
                                 a_end=a_end, ds=ds, polish=polish, repairs=repairs)()


def prepare_profile_knots(
    path,
    limits: Limits,
    *,
    v_start: float = 0.0,
    a_start: float = 0.0,
    v_end: float | None = 0.0,
    a_end: float | None = END_DEFAULT,
    ds: float | None = None,
    polish: bool | None = False,
    repairs: int | None = None,
) -> Callable[[], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """:func:`profile_knots` in two parts, for evaluations in parallel.

    The arguments are checked and the path is sampled now, in the calling
    thread (a Path caches its samples without a lock); the function
    returned computes the knots from those samples alone, with the same
    result and exceptions as :func:`profile_knots`, and may run in another
    thread: it touches no shared state, and the compiled kernels release
    the GIL.
    """
    lim = _check_limits(limits)
    _check_polish(polish)
    if repairs is not None:
        as_count(repairs, "repairs", minimum=0)
    proven = repairs is None or repairs >= _REPAIR_MAX
    _, s, kappa, dkappa, (v_start, a_start, v_end, a_end) = _prepare(
        path, lim, ds, v_start, a_start, v_end, a_end, refine=proven)
    return functools.partial(_profile_knots, s, kappa, dkappa, lim, v_start, a_start, v_end,
                             a_end, repairs=None if repairs is None else int(repairs),
                             polish=polish if repairs is None else False)


@dataclass(frozen=True)
class AccelLimitedSpeed:
    """The speed- and acceleration-limited profile of :func:`accel_limited_speed`.

    Attributes
    ----------
    s : numpy.ndarray, shape (N,)
        Arc length of the samples, m.
    v : numpy.ndarray, shape (N,)
        Largest speed at the samples, m/s.
    duration : float
        Travel time (the trapezoid rule over the samples), s.
    """

    s: np.ndarray
    v: np.ndarray
    duration: float


def accel_limited_speed(path, limits: Limits, *, v_start: float = 0.0,
                        v_end: float | None = 0.0, ds: float | None = None) -> AccelLimitedSpeed:
    """Step 1 alone: the speed- and acceleration-limited maximum speed.

    Ignores the jerk limits except through the radial jerk: the speed limit
    curve and the window of the tangential acceleration keep |j_R| <=
    j_r_max reachable (set ``j_r_max`` very large to remove them).

    Parameters
    ----------
    path : Path or SampledPath
    limits : Limits
    v_start : float
        Speed at the start, m/s.
    v_end : float or None
        Speed at the end, m/s; None: free.
    ds : float, optional
        Sampling step of a Path, m (default as :func:`min_time_profile`).

    Returns
    -------
    AccelLimitedSpeed

    Raises
    ------
    ArgumentError
        An argument of the wrong type.
    InfeasibleProfileError
        A speed outside [0, v_max] or above the curvature's limit at its end.
    """
    lim = _check_limits(limits)
    ends = BoundaryConditions(v_start=v_start, v_end=v_end)
    sampled, s, kappa, dkappa = sampled_arrays(path, ds, split_joints=False)
    ends.check_speeds(lim, float(kappa[0]), float(kappa[-1]))
    v_max, a_t, a_r, j_r, j_t = _internal(lim)
    vlim = kernels.limit_curve(kappa, dkappa, v_max, a_r, j_r, a_t, j_t, 0.0)
    vlim[0] = max(vlim[0], ends.v_start)
    w_end = -1.0 if ends.v_end is None else ends.v_end ** 2
    w = kernels.step1(s, kappa, dkappa, vlim, ends.v_start ** 2, w_end, a_t, a_r, j_r, False)
    n = s.shape[0]
    tt, vv, aa = np.empty(n), np.empty(n), np.empty(n)
    duration = kernels.step1_knots(s, w, tt, vv, aa)
    return AccelLimitedSpeed(s=s, v=vv, duration=float(duration))
