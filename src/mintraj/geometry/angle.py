"""Angles: wrapping a difference of headings into one turn."""

from __future__ import annotations

import math

__all__ = ["wrap_angle"]


def wrap_angle(angle: float) -> float:
    """`angle` (rad) wrapped into [-pi, pi), rad."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
