"""The boundary conditions of a speed profile, validated once for every entry point.

:class:`BoundaryConditions` holds the start and end state (v_start, a_start,
v_end, a_end) that :func:`mintraj.min_time_profile`, :func:`mintraj.travel_time`,
:func:`mintraj.profile.accel_limited_speed`,
:func:`mintraj.profile.search.search_travel_time`, the reference NLP and the
optimisers' :class:`~mintraj.optimize.travel_time.TravelTimeProblem` take.
Building it checks the types (an :class:`~mintraj.errors.ArgumentError`
names the bad value) and resolves the default of `a_end`;
:meth:`BoundaryConditions.check_against` checks the states against the
limits and the curvature at the path's ends (an
:class:`~mintraj.errors.InfeasibleProfileError`).

A free end (``v_end=None``) frees both the speed and the acceleration
there; ``a_end=None`` with a given `v_end` frees the acceleration alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import ArgumentError, InfeasibleProfileError
from ..limits import Limits
from ..validation import as_finite

__all__ = ["END_DEFAULT", "BoundaryConditions"]


class _EndDefault:
    """The default of `a_end`: 0 with a given end speed, free with a free end."""

    def __repr__(self) -> str:
        return "0.0 (free with v_end=None)"


END_DEFAULT: Any = _EndDefault()

# accel_bounds keeps the radial jerk within this share of the j_r it is
# given (the kernels leave the rest to the tangential jerk); an end state is
# checked against the full j_r_max.
_WINDOW_RADIAL_JERK_SHARE = 0.95


@dataclass(frozen=True)
class BoundaryConditions:
    """Start and end state of a motion along a path (SI units).

    Parameters
    ----------
    v_start, a_start : float
        Speed (m/s) and tangential acceleration (m/s^2) at the start.
    v_end : float or None
        Speed at the end, m/s; None: free end (speed and acceleration).
    a_end : float or None
        Tangential acceleration at the end, m/s^2; None: free.  Default: 0
        with a given `v_end`, free with ``v_end=None``.

    Raises
    ------
    ArgumentError
        A value that is not a finite number (None where allowed), or an
        `a_end` given with a free end.
    """

    v_start: float = 0.0
    a_start: float = 0.0
    v_end: float | None = 0.0
    a_end: float | None = END_DEFAULT

    def __post_init__(self) -> None:
        v_end = as_finite(self.v_end, "v_end", allow_none=True)
        a_end = self.a_end
        if a_end is END_DEFAULT:
            a_end = None if v_end is None else 0.0
        a_end = as_finite(a_end, "a_end", allow_none=True)
        if v_end is None and a_end is not None:
            raise ArgumentError(
                f"a_end = {a_end!r} m/s^2 needs a v_end: with v_end=None the end is free in "
                f"speed and acceleration"
            )
        object.__setattr__(self, "v_start", as_finite(self.v_start, "v_start"))
        object.__setattr__(self, "a_start", as_finite(self.a_start, "a_start"))
        object.__setattr__(self, "v_end", v_end)
        object.__setattr__(self, "a_end", a_end)

    @property
    def free_end(self) -> bool:
        """Whether the end is free (speed and acceleration)."""
        return self.v_end is None

    def as_tuple(self) -> tuple[float, float, float | None, float | None]:
        """(v_start, a_start, v_end, a_end)."""
        return self.v_start, self.a_start, self.v_end, self.a_end

    def check_speeds(self, limits: Limits, kappa_start: float, kappa_end: float) -> None:
        """Both speeds within [0, v_max] and the curvature's speed limit
        sqrt(a_r_max / |kappa|) at their end of the path.

        Raises
        ------
        InfeasibleProfileError
            Naming the speed and the limit it breaks.
        """
        _check_speed("v_start", self.v_start, kappa_start, limits)
        if self.v_end is not None:
            _check_speed("v_end", self.v_end, kappa_end, limits)

    def check_against(self, limits: Limits, kappa_start: float, dkappa_start: float,
                      kappa_end: float, dkappa_end: float) -> None:
        """The states against the limits at the path's ends: the speeds (see
        :meth:`check_speeds`), each given acceleration within the acceleration
        ellipse and the radial-jerk window at its speed and curvature (1/m,
        dkappa/ds 1/m^2), and no reversing at rest.

        Raises
        ------
        InfeasibleProfileError
            Naming the value and the limit it breaks.
        """
        from ._kernels import accel_bounds

        self.check_speeds(limits, kappa_start, kappa_end)
        ends = [("a_start", self.a_start, self.v_start, kappa_start, dkappa_start)]
        if self.v_end is not None and self.a_end is not None:
            ends.append(("a_end", self.a_end, self.v_end, kappa_end, dkappa_end))
        for name, a, v, kappa, dkappa in ends:
            lo, hi = accel_bounds(v, kappa, dkappa, limits.a_t_max * (1 + 1e-9), limits.a_r_max,
                                  limits.j_r_max / _WINDOW_RADIAL_JERK_SHARE)
            if a < lo - 1e-12 or a > hi + 1e-12:
                raise InfeasibleProfileError(
                    f"{name} = {a!r} m/s^2 is outside [{lo:.6g}, {hi:.6g}] m/s^2, the tangential "
                    f"acceleration the limits allow at that speed and curvature"
                )
        if self.v_start == 0.0 and self.a_start < 0.0:
            raise InfeasibleProfileError(
                f"a_start = {self.a_start!r} m/s^2 at rest would mean reversing")
        if self.v_end == 0.0 and self.a_end is not None and self.a_end > 0.0:
            raise InfeasibleProfileError(
                f"a_end = {self.a_end!r} m/s^2 at rest would mean reversing before the end")


def _check_speed(name: str, v: float, kappa: float, lim: Limits) -> None:
    if v < 0.0:
        raise InfeasibleProfileError(f"{name} = {v!r} m/s is negative (no reversing)")
    if v > lim.v_max:
        raise InfeasibleProfileError(f"{name} = {v!r} m/s is above v_max = {lim.v_max!r} m/s")
    if kappa != 0.0:
        vk = math.sqrt(lim.a_r_max / abs(kappa))
        if v > vk * (1.0 + 1e-12):
            raise InfeasibleProfileError(
                f"{name} = {v!r} m/s is above {vk:.6g} m/s, the most the curvature "
                f"{kappa:.6g} 1/m there allows with a_r_max = {lim.a_r_max!r} m/s^2"
            )
