"""mintraj: minimum-time, jerk-limited trajectories for wheeled mobile robots.

Data flows one way: geometry (:class:`QuinticBezier`, :class:`Line`,
:class:`Path`) -> sampled path -> speed profile (:func:`min_time_profile`) ->
:class:`Trajectory` -> scenario studies (racetrack, warehouse) -> reports.

The names below are imported on first use: ``import mintraj`` alone loads
neither numba nor any compiled kernel, so that the command line starts fast
and each command loads (and on a first run compiles) only what it needs.
"""

from __future__ import annotations

import importlib

from .errors import (
    ArgumentError,
    ContinuityError,
    GeometryError,
    InfeasibleProfileError,
    LayoutError,
    LimitsError,
    LimitViolationError,
    MintrajError,
    NlpUnavailableError,
    OutputError,
    PathFileError,
    TrackError,
)

__version__ = "0.1.0"

_LAZY = {
    "Line": ".geometry",
    "Path": ".geometry",
    "QuinticBezier": ".geometry",
    "SampledPath": ".geometry",
    "demo_path": ".geometry",
    "dkappa0_for_zero_radial_jerk": ".geometry",
    "Limits": ".limits",
    "min_time_profile": ".profile",
    "travel_time": ".profile",
    "Trajectory": ".trajectory",
    "check_trajectory": ".verify",
}

__all__ = [
    "ArgumentError",
    "ContinuityError",
    "GeometryError",
    "InfeasibleProfileError",
    "LayoutError",
    "Line",
    "Path",
    "QuinticBezier",
    "SampledPath",
    "demo_path",
    "dkappa0_for_zero_radial_jerk",
    "Limits",
    "LimitsError",
    "LimitViolationError",
    "MintrajError",
    "NlpUnavailableError",
    "OutputError",
    "PathFileError",
    "TrackError",
    "Trajectory",
    "check_trajectory",
    "min_time_profile",
    "travel_time",
    "__version__",
]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'mintraj' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
