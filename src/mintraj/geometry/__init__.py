"""Geometry: quintic Bézier curves (the paper's construction), lines, paths."""

from __future__ import annotations

from .bezier import QuinticBezier, dkappa0_for_zero_radial_jerk
from .demo import demo_path
from .line import Line
from .path import Path, SampledPath

__all__ = ["Line", "Path", "QuinticBezier", "SampledPath", "demo_path", "dkappa0_for_zero_radial_jerk"]
