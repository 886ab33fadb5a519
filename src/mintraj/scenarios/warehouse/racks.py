"""The obstacles of a warehouse floor: racks as axis-aligned rectangles,
their distance to points, and the checks a set of racks must pass (the
paper's layout and a fleet floor alike)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...errors import LayoutError

__all__ = ["Rack", "Rect", "check_racks", "check_unique_names", "obstacle_clearance"]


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
