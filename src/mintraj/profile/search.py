"""A cheap travel-time estimate for optimisers (not a verified profile).

:func:`mintraj.travel_time` returns the duration of a profile that is
verified exactly and repaired until it keeps every limit (see
:mod:`mintraj.profile.core`).  On the awkward candidate paths an optimiser
tries, that verification-repair loop runs the kernels up to 40 times; an
optimiser needs only a travel time that ranks candidates correctly.
:func:`search_travel_time` therefore returns the duration of the kernels'
*first* pass (optionally after a few repairs), without the guarantee.

Use it only to *search*.  Anything reported or executed must be timed again
with :func:`mintraj.min_time_profile` (the racetrack study does: one final
verified profile over the whole path).  The first pass plans with the same
internal margins as the verified profile; where its exact motion exceeds a
limit by more than 0.1 % the verified profile is slower there, so the
estimate is optimistic by that much (on the racetrack's candidate windows at
3 cm steps: 0.3 % on average, up to a few per cent on a few of them).  A
Path is sampled at uniform steps here, without the verified profile's local
refinement at near-cusps (:meth:`mintraj.geometry.Path.sample`), unless the
full repair budget is asked for.
"""

from __future__ import annotations

import math
from typing import Callable

from ..errors import ArgumentError, InfeasibleProfileError
from ..limits import Limits
from .boundary import END_DEFAULT
from .core import prepare_profile_knots

__all__ = ["prepare_search_travel_time", "search_travel_time"]


def search_travel_time(
    path,
    limits: Limits,
    *,
    v_start: float = 0.0,
    a_start: float = 0.0,
    v_end: float | None = 0.0,
    a_end: float | None = END_DEFAULT,
    ds: float | None = None,
    repairs: int = 0,
) -> float:
    """Travel time (s) of the unverified jerk-limited profile: a search objective.

    Same arguments, boundary checks and exceptions as
    :func:`mintraj.min_time_profile` (fast method), but the duration of the
    kernels' first pass is returned after at most `repairs` rounds of the
    verification-repair loop, and no limit is guaranteed (a pass that stalls
    is still recovered as in the verified profile).  The optimisation stage
    never runs.  With ``repairs >= 40`` (the verified profile's own budget)
    it is :func:`mintraj.travel_time` (whose default is the two-step
    profile too).

    Parameters
    ----------
    path : Path or SampledPath
    limits : Limits
    v_start, a_start : float
        Start speed (m/s) and tangential acceleration (m/s^2).
    v_end, a_end : float or None
        End speed and acceleration; None leaves them free.
    ds : float, optional
        Sampling step of a Path, m (default as min_time_profile).
    repairs : int
        Verification-repair rounds allowed (>= 0); 0 returns the first pass.

    Returns
    -------
    float
        Travel time, s.  Never smaller than the verified profile's by more
        than the first pass's excess over the limits allows (see the module
        notes); normally within a fraction of a per cent.

    Raises
    ------
    ArgumentError, GeometryError, InfeasibleProfileError
        As :func:`mintraj.min_time_profile` (an ArgumentError also for a
        `repairs` that is not an integer >= 0).  Unlike it, a profile whose
        repairs do not converge is *not* refused.
    """
    return prepare_search_travel_time(path, limits, v_start=v_start, a_start=a_start,
                                      v_end=v_end, a_end=a_end, ds=ds, repairs=repairs)()


def prepare_search_travel_time(
    path,
    limits: Limits,
    *,
    v_start: float = 0.0,
    a_start: float = 0.0,
    v_end: float | None = 0.0,
    a_end: float | None = END_DEFAULT,
    ds: float | None = None,
    repairs: int = 0,
) -> Callable[[], float]:
    """:func:`search_travel_time` in two parts (as
    :func:`mintraj.profile.core.prepare_profile_knots`): the arguments are
    checked and the path sampled now, in the calling thread; the function
    returned computes the travel time (s) and may run in another thread."""
    if repairs is None:
        # None would mean the proven profile to profile_knots
        raise ArgumentError("repairs must be an integer >= 0, got None")
    knots = prepare_profile_knots(path, limits, v_start=v_start, a_start=a_start, v_end=v_end,
                                  a_end=a_end, ds=ds, repairs=repairs)
    return lambda: _duration(knots()[0])


def _duration(knot_t) -> float:
    t = float(knot_t[-1])
    if not math.isfinite(t):
        raise InfeasibleProfileError("the search profile's travel time is not finite")
    return t
