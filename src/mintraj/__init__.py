"""mintraj: minimum-time, jerk-limited trajectories for wheeled mobile robots.

Data flows one way: geometry (:class:`QuinticBezier`, :class:`Line`,
:class:`Path`) -> sampled path -> speed profile (:func:`min_time_profile`) ->
:class:`Trajectory` -> scenario studies (racetrack, warehouse) -> reports.
"""

from __future__ import annotations

from .errors import (
    ContinuityError,
    GeometryError,
    InfeasibleProfileError,
    LayoutError,
    LimitsError,
    MintrajError,
    OutputError,
    PathFileError,
    TrackError,
)
from .geometry import Line, Path, QuinticBezier, SampledPath, demo_path, dkappa0_for_zero_radial_jerk
from .limits import Limits
from .profile import min_time_profile, travel_time
from .trajectory import Trajectory
from .verify import check_trajectory

__version__ = "0.1.0"

__all__ = [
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
    "MintrajError",
    "OutputError",
    "PathFileError",
    "TrackError",
    "Trajectory",
    "check_trajectory",
    "min_time_profile",
    "travel_time",
    "__version__",
]
