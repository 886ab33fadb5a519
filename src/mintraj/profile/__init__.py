"""The minimum-time speed profile: fast compiled core, and a reference NLP (``nlp``)."""

from __future__ import annotations

from .core import accel_limited_speed, min_time_profile, travel_time

__all__ = ["accel_limited_speed", "min_time_profile", "travel_time"]
