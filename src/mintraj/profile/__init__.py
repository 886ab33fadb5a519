"""The minimum-time speed profile: the paper's two-step algorithm compiled,
proven within the limits over the whole motion (``_bound``), an optimisation
stage after it where it pays (``polish``), and a reference NLP (``nlp``)."""

from __future__ import annotations

from .boundary import BoundaryConditions
from .core import (
    AccelLimitedSpeed, accel_limited_speed, curvature_tolerance, min_time_profile, travel_time,
)
from .diagnostics import ProfileInfo

__all__ = ["AccelLimitedSpeed", "BoundaryConditions", "ProfileInfo", "accel_limited_speed",
           "curvature_tolerance", "min_time_profile", "travel_time"]
