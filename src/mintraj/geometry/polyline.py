"""Polyline geometry: distances, the inside test and crossings (compiled).

Point arrays are (N, 2), in metres.  The kernels (numba) are called by other
compiled code too: the racetrack's corridor model and its grid index
(:mod:`mintraj.scenarios.racetrack`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "first_mutual_crossing",
    "first_self_crossing",
    "point_segment_distance2",
    "points_in_polygon",
    "polyline_distance",
    "proper_cross",
    "ray_crosses",
]


@njit(cache=True)
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(cache=True)
def proper_cross(p1, p2, q1, q2):
    """Whether the segments p1-p2 and q1-q2 cross at a point inside both
    (compiled; points as (2,) arrays).  Touching at an end point or
    collinear overlap does not count: a strict test, enough to validate
    polylines."""
    d1 = _orient(q1[0], q1[1], q2[0], q2[1], p1[0], p1[1])
    d2 = _orient(q1[0], q1[1], q2[0], q2[1], p2[0], p2[1])
    d3 = _orient(p1[0], p1[1], p2[0], p2[1], q1[0], q1[1])
    d4 = _orient(p1[0], p1[1], p2[0], p2[1], q2[0], q2[1])
    return ((d1 > 0.0 and d2 < 0.0) or (d1 < 0.0 and d2 > 0.0)) and (
        (d3 > 0.0 and d4 < 0.0) or (d3 < 0.0 and d4 > 0.0)
    )


@njit(cache=True)
def first_self_crossing(pts, closed):
    """Return (i, j) of the first pair of non-adjacent crossing edges, or (-1, -1)."""
    n = pts.shape[0]
    m = n if closed else n - 1
    for i in range(m):
        a1 = pts[i]
        a2 = pts[(i + 1) % n]
        for j in range(i + 2, m):
            if closed and i == 0 and j == m - 1:
                continue  # adjacent through the closing edge
            if proper_cross(a1, a2, pts[j], pts[(j + 1) % n]):
                return i, j
    return -1, -1


@njit(cache=True)
def first_mutual_crossing(a, b, closed):
    """Return (i, j) of the first edge of `a` crossing an edge of `b`, or (-1, -1)."""
    n = a.shape[0]
    m = n if closed else n - 1
    for i in range(m):
        for j in range(m):
            if proper_cross(a[i], a[(i + 1) % n], b[j], b[(j + 1) % n]):
                return i, j
    return -1, -1


@njit(cache=True)
def point_segment_distance2(px, py, ax, ay, bx, by):
    """Squared distance (m^2) from the point (px, py) to the segment from
    (ax, ay) to (bx, by) (compiled; the brute-force distance here and the
    racetrack's grid index share it, so that they agree to the bit)."""
    dx = bx - ax
    dy = by - ay
    l2 = dx * dx + dy * dy
    t = 0.0
    if l2 > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / l2
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    ex = ax + t * dx - px
    ey = ay + t * dy - py
    return ex * ex + ey * ey


@njit(cache=True)
def _polyline_distance(points, poly, closed):
    n = poly.shape[0]
    m = n if closed else n - 1
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        px = points[k, 0]
        py = points[k, 1]
        best = np.inf
        for i in range(m):
            ax = poly[i, 0]
            ay = poly[i, 1]
            bx = poly[(i + 1) % n, 0]
            by = poly[(i + 1) % n, 1]
            d = point_segment_distance2(px, py, ax, ay, bx, by)
            if d < best:
                best = d
        out[k] = math.sqrt(best)
    return out


@njit(cache=True)
def ray_crosses(px, py, xi, yi, xj, yj):
    """Whether the ray from (px, py) in +x crosses the piece from (xi, yi)
    to (xj, yj), counted for the even-odd inside test (compiled; a piece
    ending exactly at the ray's height counts on one side only)."""
    if (yi > py) != (yj > py):
        return px < xi + (py - yi) * (xj - xi) / (yj - yi)
    return False


@njit(cache=True)
def _points_in_polygon(points, poly):
    n = poly.shape[0]
    out = np.zeros(points.shape[0], dtype=np.bool_)
    for k in range(points.shape[0]):
        px = points[k, 0]
        py = points[k, 1]
        inside = False
        j = n - 1
        for i in range(n):
            if ray_crosses(px, py, poly[i, 0], poly[i, 1], poly[j, 0], poly[j, 1]):
                inside = not inside
            j = i
        out[k] = inside
    return out


def polyline_distance(points: np.ndarray, polyline: np.ndarray, closed: bool = False) -> np.ndarray:
    """Euclidean distance from each point to a polyline.

    Parameters
    ----------
    points : (N, 2) array
        Query points, m.
    polyline : (M, 2) array
        Polyline vertices, m.
    closed : bool
        Whether an edge joins the last vertex back to the first.

    Returns
    -------
    (N,) array
        Distance of each point to the nearest point of the polyline, m.
    """
    pts = np.ascontiguousarray(np.atleast_2d(points), dtype=np.float64)
    poly = np.ascontiguousarray(polyline, dtype=np.float64)
    return _polyline_distance(pts, poly, bool(closed))


def points_in_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd test of points against a closed polygon, (N,) bool."""
    pts = np.ascontiguousarray(np.atleast_2d(points), dtype=np.float64)
    poly = np.ascontiguousarray(polygon, dtype=np.float64)
    return _points_in_polygon(pts, poly)
