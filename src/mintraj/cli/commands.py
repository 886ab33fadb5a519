"""Imports every subcommand module so that each registers itself on `main`."""

from __future__ import annotations

from . import racetrack_cmd  # noqa: F401,E402
