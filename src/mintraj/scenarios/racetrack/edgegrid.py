"""Exact clearance from a stretch of corridor, indexed by a uniform grid.

The corridor checks ask for the distance from thousands of points to the
edge polylines of a stretch of track, and whether each point is inside the
stretch's polygon.  Testing every point against every edge piece costs
(points x pieces); here the pieces are binned once into the cells of a
uniform grid, and

* the distance of a point is the minimum over the pieces of the cells in
  growing square rings around the point's cell, stopped once no piece
  outside the rings can be nearer (every piece is binned in all cells its
  bounding box touches, so a piece outside the rings is at least as far as
  the rings' border);
* a point is inside when a ray from it in +x crosses the polygon an odd
  number of times, counted over the polygon pieces whose y-range contains
  the point's y, which are all binned in the point's row of cells.

Each piece's distance and crossing are computed with the same arithmetic
as the brute-force loops of :mod:`mintraj.geometry.polyline` (the same
kernels), and
the minimum and the parity are taken over a set of pieces that contains
every piece that matters, so the results are the brute force's exactly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...geometry.polyline import point_segment_distance2, ray_crosses

__all__ = ["EdgeGrid"]

# Relative widening of each piece's bounding box when it is binned, so that
# a piece on a cell border is binned on both sides of it.
_BIN_PAD = 1e-9
# The rings stop when the nearest piece found is nearer than the rings'
# border by this relative margin (far above the rounding of a distance).
_STOP_MARGIN = 1e-9


@njit(cache=True)
def _bin_pieces(ax, ay, bx, by, x0, y0, h, nx, ny):
    """CSR lists of the pieces a -> b in each cell (cells by ix * ny + iy)."""
    m = ax.shape[0]
    counts = np.zeros(nx * ny + 1, dtype=np.int64)
    spans = np.empty((m, 4), dtype=np.int64)
    for e in range(m):
        pad = _BIN_PAD * h
        i0 = int(math.floor((min(ax[e], bx[e]) - pad - x0) / h))
        i1 = int(math.floor((max(ax[e], bx[e]) + pad - x0) / h))
        j0 = int(math.floor((min(ay[e], by[e]) - pad - y0) / h))
        j1 = int(math.floor((max(ay[e], by[e]) + pad - y0) / h))
        i0 = min(max(i0, 0), nx - 1)
        i1 = min(max(i1, 0), nx - 1)
        j0 = min(max(j0, 0), ny - 1)
        j1 = min(max(j1, 0), ny - 1)
        spans[e, 0] = i0
        spans[e, 1] = i1
        spans[e, 2] = j0
        spans[e, 3] = j1
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                counts[i * ny + j + 1] += 1
    start = np.cumsum(counts)
    fill = start[:-1].copy()
    items = np.empty(start[-1], dtype=np.int64)
    for e in range(m):
        for i in range(spans[e, 0], spans[e, 1] + 1):
            for j in range(spans[e, 2], spans[e, 3] + 1):
                c = i * ny + j
                items[fill[c]] = e
                fill[c] += 1
    return start, items


@njit(cache=True)
def _bin_rows(ay, by, y0, h, ny):
    """CSR lists of the pieces whose y-range touches each row of cells."""
    m = ay.shape[0]
    counts = np.zeros(ny + 1, dtype=np.int64)
    spans = np.empty((m, 2), dtype=np.int64)
    for e in range(m):
        pad = _BIN_PAD * h
        j0 = min(max(int(math.floor((min(ay[e], by[e]) - pad - y0) / h)), 0), ny - 1)
        j1 = min(max(int(math.floor((max(ay[e], by[e]) + pad - y0) / h)), 0), ny - 1)
        spans[e, 0] = j0
        spans[e, 1] = j1
        for j in range(j0, j1 + 1):
            counts[j + 1] += 1
    start = np.cumsum(counts)
    fill = start[:-1].copy()
    items = np.empty(start[-1], dtype=np.int64)
    for e in range(m):
        for j in range(spans[e, 0], spans[e, 1] + 1):
            items[fill[j]] = e
            fill[j] += 1
    return start, items


@njit(cache=True)
def _distances(points, ax, ay, bx, by, start, items, x0, y0, h, nx, ny):
    n = points.shape[0]
    out = np.empty(n)
    for k in range(n):
        px = points[k, 0]
        py = points[k, 1]
        ci = min(max(int(math.floor((px - x0) / h)), 0), nx - 1)
        cj = min(max(int(math.floor((py - y0) / h)), 0), ny - 1)
        best = np.inf
        r = 0
        while True:
            for i in range(ci - r, ci + r + 1):
                if i < 0 or i >= nx:
                    continue
                edge_i = i == ci - r or i == ci + r
                for j in range(cj - r, cj + r + 1):
                    if j < 0 or j >= ny:
                        continue
                    if not edge_i and j != cj - r and j != cj + r:
                        continue
                    c = i * ny + j
                    for q in range(start[c], start[c + 1]):
                        e = items[q]
                        d = point_segment_distance2(px, py, ax[e], ay[e], bx[e], by[e])
                        if d < best:
                            best = d
            # distance from the point to the cells not yet searched
            bound = np.inf
            if ci - r > 0:
                bound = min(bound, px - (x0 + (ci - r) * h))
            if ci + r < nx - 1:
                bound = min(bound, x0 + (ci + r + 1) * h - px)
            if cj - r > 0:
                bound = min(bound, py - (y0 + (cj - r) * h))
            if cj + r < ny - 1:
                bound = min(bound, y0 + (cj + r + 1) * h - py)
            if bound == np.inf:
                break  # every cell searched
            if bound > 0.0 and best <= (bound * (1.0 - _STOP_MARGIN)) ** 2:
                break
            r += 1
        out[k] = math.sqrt(best)
    return out


@njit(cache=True)
def _inside(points, poly, pa, pb, rstart, ritems, y0, h, ny):
    n = points.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    for k in range(n):
        px = points[k, 0]
        py = points[k, 1]
        # a piece straddling py is binned in py's row; beyond the rows no
        # piece straddles py, and the crossing test below says so itself
        j = min(max(int(math.floor((py - y0) / h)), 0), ny - 1)
        inside = False
        for q in range(rstart[j], rstart[j + 1]):
            e = ritems[q]
            if ray_crosses(px, py, poly[pa[e], 0], poly[pa[e], 1], poly[pb[e], 0], poly[pb[e], 1]):
                inside = not inside
        out[k] = inside
    return out


def _grid_shape(lo: np.ndarray, hi: np.ndarray, n_pieces: int) -> tuple[float, int, int]:
    """Cell size and counts of the grid over the box [lo, hi]."""
    extent = np.maximum(hi - lo, 1e-9)
    # four cells per piece: on the aut and gbr windows, points in the
    # corridor are found 3x faster than by brute force (one or two cells per
    # piece: 2x; eight or more: slower again, too many empty cells)
    h = max(0.5 * float(np.sqrt(extent[0] * extent[1] / max(n_pieces, 1))),
            float(extent.max()) / 1024.0)
    nx = int(min(1024, max(1, math.ceil(extent[0] / h))))
    ny = int(min(1024, max(1, math.ceil(extent[1] / h))))
    return h, nx, ny


class EdgeGrid:
    """Signed clearance from two edge polylines and inside test of a polygon.

    Parameters
    ----------
    right, left : (n, 2) arrays
        The two edges of the stretch (open polylines), m.
    polygon : (m, 2) array
        The closed polygon of the stretch (its vertices in order), m.
    """

    def __init__(self, right: np.ndarray, left: np.ndarray, polygon: np.ndarray):
        ends = []
        for part in (right, left):
            p = np.ascontiguousarray(part, dtype=np.float64)
            ends.append((p[:-1], p[1:]))
        a = np.vstack([e[0] for e in ends])
        b = np.vstack([e[1] for e in ends])
        poly = np.ascontiguousarray(polygon, dtype=np.float64)
        pts = np.vstack([a, b, poly])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        h, nx, ny = _grid_shape(lo, hi, a.shape[0])
        self._x0, self._y0, self._h, self._nx, self._ny = float(lo[0]), float(lo[1]), h, nx, ny
        self._ax, self._ay = np.ascontiguousarray(a[:, 0]), np.ascontiguousarray(a[:, 1])
        self._bx, self._by = np.ascontiguousarray(b[:, 0]), np.ascontiguousarray(b[:, 1])
        self._start, self._items = _bin_pieces(self._ax, self._ay, self._bx, self._by,
                                               self._x0, self._y0, h, nx, ny)
        m = poly.shape[0]
        # pieces (i, i - 1) in the brute force's order
        self._poly = poly
        self._pa = np.arange(m, dtype=np.int64)
        self._pb = np.roll(self._pa, 1)
        self._rstart, self._ritems = _bin_rows(
            np.ascontiguousarray(poly[self._pa, 1]), np.ascontiguousarray(poly[self._pb, 1]),
            self._y0, h, ny)

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point to the nearer edge, (N,) m."""
        return _distances(np.ascontiguousarray(points, dtype=np.float64), self._ax, self._ay,
                          self._bx, self._by, self._start, self._items, self._x0, self._y0,
                          self._h, self._nx, self._ny)

    def inside(self, points: np.ndarray) -> np.ndarray:
        """Whether each point is inside the polygon, (N,) bool."""
        return _inside(np.ascontiguousarray(points, dtype=np.float64), self._poly, self._pa,
                       self._pb, self._rstart, self._ritems, self._y0, self._h, self._ny)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance to the nearer edge, negative outside the polygon, (N,) m."""
        d = self.distance(points)
        return np.where(self.inside(points), d, -d)
