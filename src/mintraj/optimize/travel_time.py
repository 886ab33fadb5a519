"""Minimise the travel time of a path over the parameters that build it.

The objective is the duration of the minimum-time, jerk-limited speed profile
(:func:`mintraj.min_time_profile`) along the path built from a parameter
vector; constraints are inequality slacks (>= 0 when feasible) computed from
the same path, e.g. the clearance to a corridor's edges.  A gradient-based
scipy optimiser (SLSQP, forward finite differences) searches in a box.

Evaluations whose path cannot be built or timed (GeometryError,
InfeasibleProfileError) return a large travel time and negative slacks rather
than stopping the search; the best *feasible* point ever evaluated is
returned, so the result is never worse than a feasible start.  A build that
refuses its parameters with :class:`OutsideBuildableRegion` says how far
outside they are: the evaluation reports the path's own slacks where it
could be built (the build's slacks show the refusal) or else that distance
as every slack, so a search started there has a constraint gradient to
leave by (a constant penalty has none).

By default the search times candidates with the cheap, unverified
:func:`mintraj.profile.search.search_travel_time` (the kernels' first pass);
the returned point is then timed again with the verified
:func:`mintraj.min_time_profile`, and its verified time is the one reported.

Gradients are forward differences over the parameters that the box leaves
free, with the steps scipy's SLSQP would take itself; with the search
objective their points are timed in parallel threads
(:mod:`mintraj.optimize.parallel`), the same result as one by one.
"""

from __future__ import annotations

import contextlib
import math
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np
from scipy.optimize import minimize

from ..errors import ArgumentError, GeometryError, InfeasibleProfileError, MintrajError
from ..limits import Limits
from .parallel import worker_count

__all__ = ["OutsideBuildableRegion", "TravelTimeProblem", "TravelTimeResult",
           "minimize_travel_time"]


class OutsideBuildableRegion(GeometryError):
    """The parameters build a path the search must not time, and by how much.

    Parameters
    ----------
    message : str
        What was refused, for the failure counts.
    shortfall : float
        How far the parameters are outside the region the build accepts,
        > 0, in the units of the problem's slacks (m for a corridor).
    path : optional
        The path the parameters build, when it can be built: the
        evaluation then reports its slacks, which should show the refusal
        (one of them at most ``-shortfall``; where none does, each is
        capped there).  Without a path every slack is ``-shortfall``.
    """

    def __init__(self, message: str, shortfall: float, path: Any = None) -> None:
        super().__init__(message)
        self.shortfall = float(shortfall)
        self.path = path


@dataclass
class TravelTimeProblem:
    """What to minimise.

    Parameters
    ----------
    build : callable
        ``build(x) -> path`` (a :class:`mintraj.geometry.Path`) from the
        parameter vector `x`; may raise a MintrajError for bad parameters
        (an :class:`OutsideBuildableRegion` where it can say how far
        outside the parameters are).
    limits : Limits
        Kinematic limits of the speed profile.
    slacks : callable, optional
        ``slacks(path, x) -> (m,) array``, each >= 0 when the path is
        acceptable (e.g. clearance minus margin, m).  Its length must not
        depend on `x`.
    n_slacks : int
        Length of the slack vector (0 without constraints).
    v_start, a_start : float
        Speed (m/s) and tangential acceleration (m/s^2) at the path start.
    v_end, a_end : float or None
        End state; None leaves it free (a receding-horizon window).
    ds : float
        Arc-length step of the speed profile during the search, m.
    time_of : callable, optional
        ``time_of(trajectory, path) -> float``: the quantity minimised, s;
        default the trajectory's duration.  Needs the verified profile (so
        `search_repairs` is ignored when it is given).
    search_repairs : int or None
        Objective of the search: None times every candidate with the
        verified :func:`mintraj.min_time_profile`; an integer k >= 0 uses
        :func:`mintraj.profile.search.search_travel_time` with at most k
        repairs (0: the first pass, several times cheaper on awkward paths).
        The result is timed with the verified profile either way.
    polish : bool or None
        The speed profile's optimisation stage for the result's verified
        time (as :func:`mintraj.min_time_profile`; the objective never runs
        it).  A receding-horizon window, whose profile is not the final
        one, passes False.
    """

    build: Callable[[np.ndarray], Any]
    limits: Limits
    slacks: Callable[[Any, np.ndarray], np.ndarray] | None = None
    n_slacks: int = 0
    v_start: float = 0.0
    a_start: float = 0.0
    v_end: float | None = None
    a_end: float | None = None
    ds: float = 0.03
    time_of: Callable[[Any, Any], float] | None = None
    search_repairs: int | None = 0
    polish: bool | None = None

    def __post_init__(self) -> None:
        # Bad boundary values would otherwise fail every evaluation, each
        # counted as an infeasible candidate: refuse them here, once.
        from ..profile.boundary import BoundaryConditions

        ends = BoundaryConditions(v_start=self.v_start, a_start=self.a_start,
                                  v_end=self.v_end, a_end=self.a_end)
        self.v_start, self.a_start, self.v_end, self.a_end = ends.as_tuple()


@dataclass
class TravelTimeResult:
    """Outcome of :func:`minimize_travel_time`.

    Attributes
    ----------
    x : (n,) array
        Best feasible parameters found (the start when none was feasible:
        then `feasible` is False and `x` is the least infeasible point).
    time : float
        Travel time at `x`, s, of the verified profile (unless `verified`
        is False: then the search objective's).
    feasible : bool
        Whether every slack at `x` is >= 0.
    n_eval : int
        Number of distinct path evaluations.
    time_start : float
        Travel time at the start point by the search objective (the
        verified profile when there is none), s; inf when it could not be
        timed.
    message : str
        The scipy optimiser's message.
    runtime_s : float
        Wall time, s.
    worst_slack : float
        Smallest slack at `x`.
    failures : dict
        Exception name -> number of candidate evaluations that raised it.
    time_search : float
        The search objective at `x`, s (equal to `time` without a search objective).
    verified : bool
        Whether `time` is the verified profile's.
    """

    x: np.ndarray
    time: float
    feasible: bool
    n_eval: int
    time_start: float
    message: str
    runtime_s: float
    worst_slack: float = 0.0
    failures: dict = field(default_factory=dict)
    time_search: float = math.nan
    verified: bool = True


class _Evaluator:
    """Caches path evaluations so that objective and constraints share them."""

    def __init__(self, problem: TravelTimeProblem, penalty_time: float):
        self.p = problem
        self.penalty_time = penalty_time
        self.cache: dict[bytes, tuple[float, np.ndarray]] = {}
        self.best_x: np.ndarray | None = None
        self.best_t = math.inf
        self.least_bad_x: np.ndarray | None = None
        self.least_bad = -math.inf
        self.n_eval = 0
        self.failures: dict[str, int] = {}
        # (search time, x) of every feasible evaluation, for the final verification
        self.feasible: list[tuple[float, np.ndarray]] = []
        self.search = problem.search_repairs is not None and problem.time_of is None

    def __call__(self, x: np.ndarray) -> tuple[float, np.ndarray]:
        key = np.asarray(x, dtype=np.float64).tobytes()
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        return self._record(x, key, self._finish(x, self._begin(x)))

    def prefetch(self, points: Sequence[np.ndarray], executor) -> None:
        """Evaluate the points not yet cached, their profiles in parallel on
        `executor`: paths are built, their slacks computed and the results
        recorded in this thread, in the order given, so the outcome is the
        same as evaluating them one by one."""
        pending = []
        seen = set()
        try:
            for x in points:
                key = np.asarray(x, dtype=np.float64).tobytes()
                if key in self.cache or key in seen:
                    continue
                seen.add(key)
                begun = self._begin(x)
                if not isinstance(begun, Exception):
                    sl, timer = begun
                    begun = (sl, executor.submit(timer).result)
                pending.append((x, key, begun))
        finally:
            # an unexpected exception in a build leaves the points before it
            # recorded, as one by one
            for x, key, begun in pending:
                self._record(x, key, self._finish(x, begun))

    _REFUSALS = (GeometryError, InfeasibleProfileError, MintrajError, FloatingPointError,
                 ZeroDivisionError, np.linalg.LinAlgError)

    def _begin(self, x: np.ndarray):
        """The path of `x` built and its slacks computed (not thread-safe:
        paths cache their samples): (slacks, timer) with `timer()` its
        travel time, callable from any thread for the search objective;
        or the exception that refused `x`."""
        p = self.p
        try:
            path = p.build(np.asarray(x, dtype=np.float64))
            sl = np.asarray(p.slacks(path, x), dtype=np.float64) if p.slacks else np.zeros(0)
            if self.search:
                from ..profile.search import prepare_search_travel_time

                timer = prepare_search_travel_time(
                    path, p.limits, v_start=p.v_start, a_start=p.a_start, v_end=p.v_end,
                    a_end=p.a_end, ds=p.ds, repairs=p.search_repairs)
            else:
                t = self.time(path)
                timer = lambda: t  # noqa: E731 - already timed, in this thread
        except self._REFUSALS as exc:
            return exc
        return sl, timer

    def _finish(self, x: np.ndarray, begun) -> tuple[float, np.ndarray]:
        """(travel time, slacks) of an evaluation begun by :meth:`_begin`
        (its timer, or a future's result when it runs on a pool); a refused
        one gets the penalty time and its refusal's slacks, and is counted
        by exception."""
        try:
            if isinstance(begun, Exception):
                raise begun
            sl, timer = begun
            t = timer()
            if not math.isfinite(t):
                raise InfeasibleProfileError("travel time is not finite")
            return float(t), sl
        except self._REFUSALS as exc:
            self.failures[type(exc).__name__] = self.failures.get(type(exc).__name__, 0) + 1
            return self.penalty_time, self._refused_slacks(exc, x)

    def _record(self, x: np.ndarray, key: bytes, out: tuple[float, np.ndarray]):
        """Remember an evaluation: the cache, the best feasible point, the least infeasible."""
        self.n_eval += 1
        t, sl = out
        worst = float(sl.min()) if sl.size else 0.0
        if t < self.penalty_time and worst >= 0.0:
            self.feasible.append((t, np.array(x, dtype=np.float64)))
            if t < self.best_t:
                self.best_t = t
                self.best_x = self.feasible[-1][1]
        if t < self.penalty_time and worst > self.least_bad:
            self.least_bad = worst
            self.least_bad_x = np.array(x, dtype=np.float64)
        self.cache[key] = out
        return out

    def _refused_slacks(self, exc: Exception, x: np.ndarray) -> np.ndarray:
        """Slacks of an evaluation that failed: -1 each; for an
        OutsideBuildableRegion the path's own slacks when one of them shows
        the refusal (<= -shortfall), else those capped at -shortfall, or
        -shortfall each without a path."""
        m = self.p.n_slacks
        if not isinstance(exc, OutsideBuildableRegion) or not (
                exc.shortfall > 0.0 and math.isfinite(exc.shortfall)):
            return np.full(m, -1.0)
        sl = np.full(m, -exc.shortfall)
        if exc.path is not None and self.p.slacks is not None:
            try:
                own = np.asarray(self.p.slacks(exc.path, x), dtype=np.float64)
            except (MintrajError, FloatingPointError, ZeroDivisionError):
                return sl
            sl = own if own.size and own.min() <= -exc.shortfall else np.minimum(own, sl)
        return sl

    def time(self, path, final: bool = False) -> float:
        """Travel time of `path`, s, by the verified profile (the two-step
        profile of :func:`mintraj.travel_time` as an objective; with `final`,
        the profile as :func:`mintraj.min_time_profile` returns it).  The
        search objective is :meth:`_begin`'s."""
        p = self.p
        kw = dict(v_start=p.v_start, a_start=p.a_start, v_end=p.v_end, a_end=p.a_end, ds=p.ds)
        # as an objective (evaluated hundreds of times), the two-step profile:
        # the optimisation stage of the fast profile is for final profiles
        polish = p.polish if final else False
        if p.time_of is None:
            from ..profile import travel_time

            return travel_time(path, p.limits, polish=polish, **kw)
        from ..profile import min_time_profile

        return float(p.time_of(min_time_profile(path, p.limits, polish=polish, **kw), path))

    def verified_best(self, first: int, n_try: int) -> tuple[np.ndarray, float, float] | None:
        """Of the feasible points ranked `first` .. `first + n_try - 1` by search
        time, the one with the shortest verified travel time: (x, verified
        time, search time), or None when none of them can be timed by the
        verified profile."""
        best = None
        for t_s, x in sorted(self.feasible, key=lambda e: e[0])[first:first + n_try]:
            try:
                t_v = self.time(self.p.build(x), final=True)
            except (MintrajError, FloatingPointError, ZeroDivisionError,
                    np.linalg.LinAlgError) as exc:
                self.failures["verify:" + type(exc).__name__] = (
                    self.failures.get("verify:" + type(exc).__name__, 0) + 1)
                continue
            if math.isfinite(t_v) and (best is None or t_v < best[1]):
                best = (x, t_v, t_s)
        return best


class _ForwardDifferences:
    """Forward-difference derivatives of the evaluator's objective and
    slacks over the free parameters `z` (``full(z)`` the whole vector),
    with scipy's steps for SLSQP (`eps`, taken backwards where it would
    leave the box, shortened where the box is narrower).  A gradient's
    points are evaluated together, their profiles in parallel on `pool`
    when one is given; the slacks' Jacobian at the same point then reads
    the cache."""

    def __init__(self, ev: _Evaluator, full: Callable, lo: np.ndarray, hi: np.ndarray,
                 eps: float, pool) -> None:
        self.ev, self.full, self.lo, self.hi, self.eps, self.pool = ev, full, lo, hi, eps, pool

    def steps(self, z: np.ndarray) -> np.ndarray:
        h = np.full(z.shape, float(self.eps))
        # a step lost to rounding: scipy's relative one instead
        lost = (z + h) - z == 0.0
        h[lost] = (np.sqrt(np.finfo(np.float64).eps) * np.where(z[lost] >= 0.0, 1.0, -1.0)
                   * np.maximum(1.0, np.abs(z[lost])))
        below, above = z - self.lo, self.hi - z
        outside = (z + h < self.lo) | (z + h > self.hi)
        fits = np.abs(h) <= np.maximum(below, above)
        h[outside & fits] *= -1.0
        h = np.where(~fits & (above >= below), above, h)
        return np.where(~fits & (above < below), -below, h)

    def jacobian(self, f: Callable, z: np.ndarray) -> np.ndarray:
        """d f / d z at `z` (clipped into the box): (n,) for a scalar f, else (m, n)."""
        z = np.clip(np.asarray(z, dtype=np.float64), self.lo, self.hi)
        h = self.steps(z)
        points = []
        for i in range(z.size):
            zi = z.copy()
            zi[i] = z[i] + h[i]
            points.append(zi)
        # the point itself first (it may be new: SLSQP can step a few ulps
        # outside the box), so the evaluations are recorded in serial order
        v0 = f(z)
        if self.pool is not None:
            self.ev.prefetch([self.full(zi) for zi in points], self.pool)
        f0 = np.atleast_1d(v0)
        rows = [(np.atleast_1d(f(zi)) - f0) / (zi[i] - z[i]) for i, zi in enumerate(points)]
        out = np.array(rows).T
        return out[0] if np.ndim(v0) == 0 else out


def minimize_travel_time(
    problem: TravelTimeProblem,
    x0: Sequence[float],
    bounds: Sequence[tuple[float, float]],
    *,
    max_iter: int = 40,
    ftol: float = 1e-5,
    eps: float = 2e-3,
    penalty_time: float | None = None,
    n_verify: int = 3,
    workers: int | None = None,
) -> TravelTimeResult:
    """Minimise the travel time over a box of parameters, subject to slacks >= 0.

    Parameters
    ----------
    problem : TravelTimeProblem
    x0 : (n,) sequence
        Start point (clipped into `bounds`).  Scale the parameters so that
        they are of order one: `eps` is an absolute finite-difference step.
    bounds : sequence of (low, high)
        Box of each parameter.
    max_iter : int
        SLSQP iteration limit.
    ftol : float
        SLSQP tolerance on the objective, s.
    eps : float
        Forward finite-difference step of the gradients (absolute).
    penalty_time : float, optional
        Travel time reported for evaluations that fail, s; default ten times
        the start's travel time plus 100 s.
    n_verify : int
        With a search objective: how many of the best feasible points (by
        search time) are timed with the verified profile; the fastest of
        them is returned.  If none of them can be verified, the next ten
        are tried (a point the verified profile can time is worth more
        than a slightly better search time: on the default track, stopping
        after three more made the (1, 2) run 0.12 s slower); failing that
        the best point is returned with ``verified=False`` and its search
        time (the verified profile's repairs can fail at a coarse `ds` on a
        path that a finer final profile times well).
    workers : int, optional
        Threads that time the finite-difference points of a gradient in
        parallel (with the search objective; paths are still built and
        their slacks computed in the calling thread); default the CPUs
        this process may use.  The result does not depend on it.

    Returns
    -------
    TravelTimeResult
    """
    t0 = time.perf_counter()
    lo = np.array([b[0] for b in bounds], dtype=np.float64)
    hi = np.array([b[1] for b in bounds], dtype=np.float64)
    if np.any(~(lo <= hi)):
        raise ArgumentError(f"bounds must have low <= high, got {list(bounds)!r}")
    x0 = np.clip(np.asarray(x0, dtype=np.float64), lo, hi)
    ev = _Evaluator(problem, penalty_time=math.inf)
    t_start, sl_start = ev(x0)
    if penalty_time is None:
        penalty_time = 10.0 * t_start + 100.0 if math.isfinite(t_start) else 1e4
    ev.penalty_time = penalty_time
    # Re-key the start with the finite penalty so that SLSQP sees consistent
    # values (its slacks as evaluated: a refusal's shortfall is a gradient).
    if not math.isfinite(t_start):
        ev.cache[x0.tobytes()] = (penalty_time, sl_start)
    scale = max(t_start if math.isfinite(t_start) else 1.0, 1e-3)

    # SLSQP cannot difference a variable fixed by its bounds: search the free
    # ones (as scipy itself does when it differences)
    free = lo < hi
    z_lo, z_hi = lo[free], hi[free]

    def full(z):
        x = lo.copy()
        x[free] = z
        return x

    def fun(z):
        return ev(full(z))[0] / scale

    def slacks(z):
        return ev(full(z))[1]

    n_workers = worker_count(workers)
    if not ev.search:
        # the verified objective samples the path inside its timing: one thread
        n_workers = 1
    message = ""
    with ThreadPoolExecutor(n_workers) if n_workers > 1 else contextlib.nullcontext() as pool:
        diff = _ForwardDifferences(ev, full, z_lo, z_hi, eps, pool)
        cons = []
        if problem.n_slacks:
            cons.append({"type": "ineq", "fun": slacks, "jac": lambda z: diff.jacobian(slacks, z)})
        try:
            if free.any():
                res = minimize(fun, x0[free], jac=lambda z: diff.jacobian(fun, z),
                               method="SLSQP", bounds=list(zip(z_lo, z_hi)), constraints=cons,
                               options={"maxiter": max_iter, "ftol": ftol / scale})
                message = str(res.message)
                ev(full(np.clip(res.x, z_lo, z_hi)))
            else:
                message = "every parameter is fixed by its bounds"
        except (ValueError, FloatingPointError) as exc:  # pragma: no cover - scipy internals
            message = f"optimiser stopped: {exc}"
    if ev.best_x is not None:
        x, feasible = ev.best_x, True
    else:
        x = ev.least_bad_x if ev.least_bad_x is not None else x0
        feasible = False
    t, sl = ev(x)
    t_search, verified = t, not ev.search
    if not ev.search and feasible:
        # the objective was the two-step profile; the result is the final one
        try:
            t = ev.time(problem.build(x), final=True)
        except (MintrajError, FloatingPointError, ZeroDivisionError, np.linalg.LinAlgError):
            pass
    if ev.search and feasible:
        got = ev.verified_best(0, max(1, n_verify))
        if got is None:
            got = ev.verified_best(max(1, n_verify), 10)
        if got is not None:
            x, t, t_search = got
            sl = ev(x)[1]
            verified = True
    return TravelTimeResult(
        x=x,
        time=t,
        feasible=feasible,
        n_eval=ev.n_eval,
        time_start=t_start,
        message=message,
        runtime_s=time.perf_counter() - t0,
        worst_slack=float(sl.min()) if sl.size else 0.0,
        failures=dict(ev.failures),
        time_search=t_search,
        verified=verified,
    )
