"""Imports every subcommand module so that each registers itself on `main`."""

from __future__ import annotations

from . import profile_cmd, racetrack_cmd, warehouse_cmd
from . import warehouse_matrix_cmd  # after warehouse_cmd: a subcommand of its group

__all__ = ["profile_cmd", "racetrack_cmd", "warehouse_cmd", "warehouse_matrix_cmd"]
