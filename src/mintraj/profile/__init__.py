"""The minimum-time speed profile: the paper's two-step algorithm compiled, an
optimisation stage after it where it pays (``polish``), and a reference NLP
(``nlp``)."""

from __future__ import annotations

from .core import accel_limited_speed, min_time_profile, travel_time

__all__ = ["accel_limited_speed", "min_time_profile", "travel_time"]
