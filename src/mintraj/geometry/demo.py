"""A small embedded demo path: an S-bend built with the paper's construction."""

from __future__ import annotations

import math

from .bezier import QuinticBezier
from .line import Line
from .path import Path

__all__ = ["demo_path"]


def demo_path() -> Path:
    """An S-bend of about 11.9 m: a line, a left quarter turn, a line, a right
    quarter turn and a line, every joint G2 (curvature zero at the lines).

    Returns
    -------
    Path
    """
    left = QuinticBezier.from_construction(
        p0=(2.0, 0.0), phi1=0.0, d1=0.8, kappa0=0.0,
        p5=(4.0, 2.0), phi5=math.pi / 2, d5=0.8, kappa5=0.0,
    )
    right = QuinticBezier.from_construction(
        p0=(4.0, 3.0), phi1=math.pi / 2, d1=0.8, kappa0=0.0,
        p5=(6.0, 5.0), phi5=0.0, d5=0.8, kappa5=0.0,
    )
    return Path([
        Line((0.0, 0.0), (2.0, 0.0)),
        left,
        Line((4.0, 2.0), (4.0, 3.0)),
        right,
        Line((6.0, 5.0), (8.0, 5.0)),
    ])
