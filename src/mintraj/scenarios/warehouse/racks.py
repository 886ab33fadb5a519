"""The obstacles of a warehouse floor: racks as axis-aligned rectangles,
their distance to points, and the checks a set of racks must pass (the
paper's layout and a fleet floor alike)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...errors import LayoutError

__all__ = ["Rack", "Rect", "check_racks", "check_unique_names", "obstacle_clearance",
           "segment_rect_distance"]


@dataclass(frozen=True)
class Rect:
    """Axis-aligned rectangle ``[x_min, y_min, x_max, y_max]`` in metres."""

    x_min: float
    y_min: float
    x_max: float
    y_max: float

    def as_list(self) -> list[float]:
        return [self.x_min, self.y_min, self.x_max, self.y_max]

    def overlaps(self, other: "Rect") -> bool:
        """True if the interiors intersect (touching edges do not count)."""
        return (
            min(self.x_max, other.x_max) > max(self.x_min, other.x_min)
            and min(self.y_max, other.y_max) > max(self.y_min, other.y_min)
        )

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Euclidean distance of each point (N, 2) to the rectangle, m (0 inside)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        dx = np.maximum(np.maximum(self.x_min - p[:, 0], p[:, 0] - self.x_max), 0.0)
        dy = np.maximum(np.maximum(self.y_min - p[:, 1], p[:, 1] - self.y_max), 0.0)
        return np.hypot(dx, dy)


@dataclass(frozen=True)
class Rack:
    """A storage rack (an obstacle): a name and its rectangle."""

    name: str
    rect: Rect


def obstacle_clearance(obstacles: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Distance of each point (N, 2) to the nearest rectangle of `obstacles` (M, 4), m.

    0 inside a rectangle; inf if there is none.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    r = np.asarray(obstacles, dtype=float).reshape(-1, 4)
    if len(r) == 0:
        return np.full(len(p), np.inf)
    dx = np.maximum(np.maximum(r[None, :, 0] - p[:, None, 0], p[:, None, 0] - r[None, :, 2]), 0.0)
    dy = np.maximum(np.maximum(r[None, :, 1] - p[:, None, 1], p[:, None, 1] - r[None, :, 3]), 0.0)
    return np.min(np.hypot(dx, dy), axis=1)


def check_unique_names(kind: str, items: Sequence) -> None:
    """No two of `items` (with a ``name``) share a name; `kind` names them."""
    names = [i.name for i in items]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise LayoutError(f"duplicate {kind} name(s): {', '.join(map(repr, dup))}")


def check_racks(racks: Sequence[Rack], floor: Rect | None) -> None:
    """No two racks overlap (interiors; touching is fine), and every rack
    lies on the `floor` (if any)."""
    # one array test per rack: fleet floors hold thousands of racks
    rk = np.array([r.rect.as_list() for r in racks], dtype=float).reshape(-1, 4)
    for i, r in enumerate(racks):
        others = rk[i + 1:]
        hit = np.flatnonzero((np.minimum(others[:, 2], rk[i, 2]) > np.maximum(others[:, 0], rk[i, 0]))
                             & (np.minimum(others[:, 3], rk[i, 3]) > np.maximum(others[:, 1], rk[i, 1])))
        if hit.size:
            q = racks[i + 1 + int(hit[0])]
            raise LayoutError(
                f"racks {r.name!r} {r.rect.as_list()} and {q.name!r} {q.rect.as_list()} overlap")
        f = floor
        if f is not None and (r.rect.x_min < f.x_min or r.rect.y_min < f.y_min
                              or r.rect.x_max > f.x_max or r.rect.y_max > f.y_max):
            raise LayoutError(f"rack {r.name!r} {r.rect.as_list()} lies outside the floor {f.as_list()}")


def segment_rect_distance(ends: np.ndarray, r: np.ndarray) -> float:
    """Exact distance between a straight segment (`ends`, shape (2, 2), m) and
    an axis-aligned rectangle `r` = (x_min, y_min, x_max, y_max), m; 0 where
    they meet."""
    p, q = ends
    if _segment_hits_rect(p, q, r):
        return 0.0
    # otherwise the nearest pair has an end of the segment or a rectangle corner in it
    d = float(obstacle_clearance(r[None, :], ends).min())
    corners = np.array([[r[0], r[1]], [r[2], r[1]], [r[0], r[3]], [r[2], r[3]]])
    u = q - p
    L2 = float(u @ u)
    t = np.clip(((corners - p) @ u) / L2, 0.0, 1.0) if L2 > 0 else np.zeros(4)
    foot = p + t[:, None] * u
    return min(d, float(np.min(np.hypot(*(corners - foot).T))))


def _segment_hits_rect(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> bool:
    # Liang-Barsky clipping of the segment against the rectangle
    t0, t1 = 0.0, 1.0
    d = q - p
    for dp, lo, hi, p0 in ((d[0], r[0], r[2], p[0]), (d[1], r[1], r[3], p[1])):
        if dp == 0.0:
            if p0 < lo or p0 > hi:
                return False
            continue
        a, b = (lo - p0) / dp, (hi - p0) / dp
        a, b = min(a, b), max(a, b)
        t0, t1 = max(t0, a), min(t1, b)
        if t0 > t1:
            return False
    return True
