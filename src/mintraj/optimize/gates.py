"""Gates: the lines across a corridor on which consecutive Bezier segments join.

A :class:`Gate` is the line ``m_i`` of the paper's section 6.1: it passes
through a reference point ``C_i`` perpendicular to a reference direction (the
corridor's tangent there).  A joint on the gate is described by a
:class:`Joint` state: its position ``p`` in [-1, 1] across the gate (+ towards
the right edge, - towards the left), its heading relative to the reference
tangent, and its curvature.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import GeometryError
from ..validation import as_finite, as_point

__all__ = ["Gate", "Joint"]


@dataclass(frozen=True)
class Gate:
    """A line across a corridor through `point`, perpendicular to `heading`.

    Parameters
    ----------
    point : (2,) array
        Reference point C_i (on the centerline), m.
    heading : float
        Direction of the reference tangent at C_i, rad from +x.
    w_right, w_left : float
        Distance from C_i along the gate to the right and to the left edge, m.
    s : float
        Arc length of C_i along the centerline, m.
    curvature : float
        Curvature of the (smoothed) centerline at C_i, 1/m.
    """

    point: np.ndarray
    heading: float
    w_right: float
    w_left: float
    s: float = 0.0
    curvature: float = 0.0

    def __post_init__(self) -> None:
        pt = as_point(self.point, "gate point")
        as_finite(self.heading, "gate heading")
        if not (as_finite(self.w_right, "gate w_right") >= 0.0
                and as_finite(self.w_left, "gate w_left") >= 0.0):
            raise GeometryError(
                f"gate widths must be >= 0, got right {self.w_right!r}, left {self.w_left!r}"
            )
        object.__setattr__(self, "point", pt)

    @property
    def tangent(self) -> np.ndarray:
        """Unit reference tangent, (2,)."""
        return np.array([math.cos(self.heading), math.sin(self.heading)])

    @property
    def right(self) -> np.ndarray:
        """Unit vector along the gate towards the right edge, (2,)."""
        return np.array([math.sin(self.heading), -math.cos(self.heading)])

    def position(self, p: float) -> np.ndarray:
        """Point of the gate at position `p` (+1 right edge, 0 centre, -1 left edge), m."""
        w = self.w_right if p >= 0.0 else self.w_left
        return self.point + (p * w) * self.right

    def offset_to_p(self, offset: float) -> float:
        """Inverse of :meth:`position`: signed offset to the right (m) -> p."""
        if offset >= 0.0:
            return offset / self.w_right if self.w_right > 0 else 0.0
        return offset / self.w_left if self.w_left > 0 else 0.0

    def intersect(self, origin: np.ndarray, direction: np.ndarray) -> float | None:
        """Signed offset (m, + right) where the line origin + t*direction meets the gate,
        or None when they are (nearly) parallel."""
        d = np.asarray(direction, dtype=np.float64)
        t = self.tangent
        den = float(d @ t)
        if abs(den) < 1e-9 * max(1.0, float(np.hypot(*d))):
            return None
        lam = float((self.point - origin) @ t) / den
        q = origin + lam * d
        return float((q - self.point) @ self.right)


@dataclass(frozen=True)
class Joint:
    """State of a path joint on a gate.

    Parameters
    ----------
    p : float
        Position across the gate, in [-1, 1] (+ right, - left).
    phi : float
        Heading of the path relative to the gate's reference tangent, rad
        (positive counter-clockwise).
    kappa : float
        Path curvature at the joint, 1/m (positive for left turns).
    """

    p: float
    phi: float
    kappa: float

    def point(self, gate: Gate) -> np.ndarray:
        """Position of the joint, m."""
        return gate.position(self.p)

    def heading(self, gate: Gate) -> float:
        """Absolute heading of the path at the joint, rad from +x."""
        return gate.heading + self.phi
