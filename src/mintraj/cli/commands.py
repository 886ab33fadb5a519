"""Imports every subcommand module so that each registers itself on `main`."""

from __future__ import annotations

from . import profile_cmd  # noqa: E402,F401
from . import racetrack_cmd  # noqa: F401,E402
from . import warehouse_cmd  # noqa: F401
from . import warehouse_matrix_cmd  # noqa: F401,E402  (after warehouse_cmd: a subcommand of its group)
