"""Shared test configuration."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

# Property tests: in CI (the default) a fixed budget and derandomised
# examples, so that a run's time and its verdict are reproducible; "dev"
# (HYPOTHESIS_PROFILE=dev) explores new random examples with a larger budget,
# and whatever it finds becomes an explicit @example.
settings.register_profile(
    "ci", max_examples=60, deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "dev", max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
