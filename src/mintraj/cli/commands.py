"""Imports every subcommand module so that each registers itself on `main`."""

from __future__ import annotations
from . import warehouse_cmd  # noqa: F401
