"""Derivative-free search of a few shape parameters for the least travel time.

The warehouse's turns (the Tables 2-3 study and every junction of the
travel-time matrix) have three or four shape parameters and a travel time
that is only piecewise smooth in them (the limit that binds changes from
one shape to the next), so the gradient search of
:mod:`~mintraj.optimize.travel_time` does not suit them.  This module gives
them one search of their own, on the same problem description
(:class:`~mintraj.optimize.travel_time.TravelTimeProblem`):

1. a coarse grid over the parameters (the product of the given axes) and
   any extra starting points; the best point seeds
2. Nelder-Mead (scipy) with an initial simplex of one step along each axis.

The parameters are unconstrained (a problem maps them into its feasible
shapes itself, e.g. by sigmoids).  The objective is the verified travel
time of the two-step speed profile (:func:`mintraj.travel_time` with
``polish=False``), plus `penalty` seconds per unit
of the worst negative slack, so that a shape that comes too close to an
obstacle is graded and the simplex walks back.  A shape that cannot be
built or timed (a MintrajError) scores FAILED and is counted.  Values are
cached by the parameters rounded to 1e-12.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from scipy.optimize import minimize

from ..errors import ArgumentError, MintrajError
from ..validation import as_count
from .travel_time import TravelTimeProblem

__all__ = ["FAILED", "ShapeSearchResult", "shape_search", "sigmoid", "logit"]

#: The objective of a shape that cannot be built or timed, s.
FAILED = 1e6


def sigmoid(x: float) -> float:
    """1 / (1 + exp(-x)), with x clipped to +-40 (no overflow)."""
    return 1.0 / (1.0 + math.exp(-max(-40.0, min(40.0, x))))


def logit(u: float) -> float:
    """The inverse of :func:`sigmoid`, with u clipped to [0.001, 0.999]."""
    u = min(max(u, 1e-3), 1.0 - 1e-3)
    return math.log(u / (1.0 - u))


@dataclass(frozen=True)
class ShapeSearchResult:
    """Outcome of :func:`shape_search`.

    Attributes
    ----------
    x : (n,) array
        The best parameters found.
    value : float
        The objective there: travel time plus penalty, s (FAILED if no
        shape could be built and timed).
    n_evaluations : int
        Speed profiles computed.
    n_failures : int
        Parameter vectors whose shape or profile raised a MintrajError.
    message : str
        Nelder-Mead's message ("" without that stage).
    """

    x: np.ndarray
    value: float
    n_evaluations: int
    n_failures: int
    message: str = field(default="")

    @property
    def found(self) -> bool:
        """Whether some shape could be built and timed."""
        return self.value < FAILED


def shape_search(
    problem: TravelTimeProblem,
    axes: Sequence[Sequence[float]],
    *,
    seeds: Sequence[Sequence[float]] = (),
    max_evaluations: int = 150,
    simplex_step: float = 0.3,
    penalty: float = 100.0,
    xatol: float = 1e-3,
    fatol: float = 1e-4,
) -> ShapeSearchResult:
    """Minimise a path's travel time over a few unconstrained shape parameters.

    Parameters
    ----------
    problem : TravelTimeProblem
        ``build(x)`` makes the path; ``slacks(path, x)`` (>= 0 when
        acceptable, e.g. clearance minus margin, m) is penalised; the
        boundary state and `ds` are the profile's.  `search_repairs`,
        `time_of` and `polish` are not used: every candidate is timed with
        the verified two-step profile.
    axes : sequence of sequences
        Grid values of each parameter; the grid is their product.
    seeds : sequence of parameter vectors
        Further starting points, evaluated after the grid.
    max_evaluations : int
        Nelder-Mead's budget of objective evaluations (0: the grid alone).
    simplex_step : float
        Side of Nelder-Mead's initial simplex along each parameter.
    penalty : float
        Seconds added per unit of the worst negative slack.
    xatol, fatol : float
        Nelder-Mead's tolerances on the parameters and on the objective, s.

    Returns
    -------
    ShapeSearchResult
        The best point of the grid, the seeds and Nelder-Mead.

    Raises
    ------
    ArgumentError
        If `max_evaluations` is not an integer >= 0 or there is no starting point.
    """
    from ..profile import travel_time

    as_count(max_evaluations, "max_evaluations", minimum=0)
    cache: dict[tuple, float] = {}
    n_eval = n_fail = 0

    def objective(x: np.ndarray) -> float:
        nonlocal n_eval, n_fail
        key = tuple(np.round(x, 12))
        if key in cache:
            return cache[key]
        try:
            path = problem.build(x)
            slack = np.asarray(problem.slacks(path, x), dtype=float) if problem.slacks else np.zeros(0)
            t = travel_time(path, problem.limits, v_start=problem.v_start, a_start=problem.a_start,
                            v_end=problem.v_end, a_end=problem.a_end, ds=problem.ds, polish=False)
            n_eval += 1
        except MintrajError:
            # a shape the construction or the profile refuses is skipped and counted
            val = FAILED
            n_fail += 1
        else:
            short = -float(slack.min()) if slack.size else 0.0
            val = float(t) + (penalty * short if short > 0 else 0.0)
        cache[key] = val
        return val

    starts = [np.array(x, dtype=float) for x in itertools.product(*axes)]
    starts += [np.array(x, dtype=float) for x in seeds]
    if not starts:
        raise ArgumentError("shape_search needs a grid or a seed to start from")
    best_x, best_f = None, math.inf
    for x in starts:
        f = objective(x)
        if f < best_f:
            best_x, best_f = x, f
    message = ""
    if max_evaluations > 0:
        simplex = np.tile(best_x, (best_x.size + 1, 1))
        simplex[1:] += simplex_step * np.eye(best_x.size)
        res = minimize(objective, best_x, method="Nelder-Mead",
                       options={"maxfev": max_evaluations, "xatol": xatol, "fatol": fatol,
                                "initial_simplex": simplex})
        message = str(res.message)
        if res.fun < best_f:
            best_x, best_f = res.x, float(res.fun)
    return ShapeSearchResult(x=np.asarray(best_x, dtype=float), value=float(best_f),
                             n_evaluations=n_eval, n_failures=n_fail, message=message)
