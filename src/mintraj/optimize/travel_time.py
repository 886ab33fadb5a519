"""Minimise the travel time of a path over the parameters that build it.

The objective is the duration of the minimum-time, jerk-limited speed profile
(:func:`mintraj.min_time_profile`) along the path built from a parameter
vector; constraints are inequality slacks (>= 0 when feasible) computed from
the same path, e.g. the clearance to a corridor's edges.  A gradient-based
scipy optimiser (SLSQP, forward finite differences) searches in a box.

Evaluations whose path cannot be built or timed (GeometryError,
InfeasibleProfileError) return a large travel time and negative slacks rather
than stopping the search; the best *feasible* point ever evaluated is
returned, so the result is never worse than a feasible start.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np
from scipy.optimize import minimize

from ..errors import GeometryError, InfeasibleProfileError, MintrajError
from ..limits import Limits

__all__ = ["TravelTimeProblem", "TravelTimeResult", "minimize_travel_time"]

DEBUG_DUMP = None


@dataclass
class TravelTimeProblem:
    """What to minimise.

    Parameters
    ----------
    build : callable
        ``build(x) -> path`` (a :class:`mintraj.geometry.Path`) from the
        parameter vector `x`; may raise a MintrajError for bad parameters.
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
        default the trajectory's duration.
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


@dataclass
class TravelTimeResult:
    """Outcome of :func:`minimize_travel_time`.

    Attributes
    ----------
    x : (n,) array
        Best feasible parameters found (the start when none was feasible:
        then `feasible` is False and `x` is the least infeasible point).
    time : float
        Travel time at `x`, s.
    feasible : bool
        Whether every slack at `x` is >= 0.
    n_eval : int
        Number of distinct path evaluations.
    time_start : float
        Travel time at the start point, s (inf when it could not be timed).
    message : str
        The scipy optimiser's message.
    runtime_s : float
        Wall time, s.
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

    def __call__(self, x: np.ndarray) -> tuple[float, np.ndarray]:
        key = np.asarray(x, dtype=np.float64).tobytes()
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        self.n_eval += 1
        p = self.p
        from ..profile import min_time_profile

        m = p.n_slacks
        try:
            path = p.build(np.asarray(x, dtype=np.float64))
            sl = np.asarray(p.slacks(path, x), dtype=np.float64) if p.slacks else np.zeros(0)
            traj = min_time_profile(
                path,
                p.limits,
                v_start=p.v_start,
                a_start=p.a_start,
                v_end=p.v_end,
                a_end=p.a_end,
                ds=p.ds,
            )
            t = float(p.time_of(traj, path)) if p.time_of else float(traj.duration)
            if not math.isfinite(t):
                raise InfeasibleProfileError("travel time is not finite")
        except (GeometryError, InfeasibleProfileError, MintrajError, FloatingPointError,
                ZeroDivisionError, np.linalg.LinAlgError) as exc:
            self.failures[type(exc).__name__] = self.failures.get(type(exc).__name__, 0) + 1
            if DEBUG_DUMP is not None and "internal" in str(exc):
                DEBUG_DUMP.append((path, p.v_start, p.a_start))
            t = self.penalty_time
            sl = np.full(m, -1.0)
        worst = float(sl.min()) if sl.size else 0.0
        if t < self.penalty_time and worst >= 0.0 and t < self.best_t:
            self.best_t = t
            self.best_x = np.array(x, dtype=np.float64)
        if t < self.penalty_time and worst > self.least_bad:
            self.least_bad = worst
            self.least_bad_x = np.array(x, dtype=np.float64)
        out = (t, sl)
        self.cache[key] = out
        return out


def minimize_travel_time(
    problem: TravelTimeProblem,
    x0: Sequence[float],
    bounds: Sequence[tuple[float, float]],
    *,
    max_iter: int = 40,
    ftol: float = 1e-5,
    eps: float = 2e-3,
    penalty_time: float | None = None,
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

    Returns
    -------
    TravelTimeResult
    """
    t0 = time.perf_counter()
    lo = np.array([b[0] for b in bounds], dtype=np.float64)
    hi = np.array([b[1] for b in bounds], dtype=np.float64)
    if np.any(~(lo <= hi)):
        raise MintrajError(f"bounds must have low <= high, got {list(bounds)!r}")
    x0 = np.clip(np.asarray(x0, dtype=np.float64), lo, hi)
    ev = _Evaluator(problem, penalty_time=math.inf)
    t_start, _ = ev(x0)
    if penalty_time is None:
        penalty_time = 10.0 * t_start + 100.0 if math.isfinite(t_start) else 1e4
    ev.penalty_time = penalty_time
    # Re-key the start with the finite penalty so that SLSQP sees consistent values.
    if not math.isfinite(t_start):
        ev.cache[x0.tobytes()] = (penalty_time, np.full(problem.n_slacks, -1.0))
    scale = max(t_start if math.isfinite(t_start) else 1.0, 1e-3)

    def fun(x):
        return ev(x)[0] / scale

    cons = []
    if problem.n_slacks:
        cons.append({"type": "ineq", "fun": lambda x: ev(x)[1]})
    message = ""
    try:
        res = minimize(
            fun,
            x0,
            method="SLSQP",
            bounds=list(zip(lo, hi)),
            constraints=cons,
            options={"maxiter": max_iter, "ftol": ftol / scale, "eps": eps},
        )
        message = str(res.message)
        ev(np.clip(res.x, lo, hi))
    except (ValueError, FloatingPointError) as exc:  # pragma: no cover - scipy internals
        message = f"optimiser stopped: {exc}"
    if ev.best_x is not None:
        x, feasible = ev.best_x, True
    else:
        x = ev.least_bad_x if ev.least_bad_x is not None else x0
        feasible = False
    t, sl = ev(x)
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
    )
