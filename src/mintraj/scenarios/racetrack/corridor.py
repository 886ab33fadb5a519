"""Fast clearance of candidate path segments inside a window of the corridor.

The optimiser asks, many thousands of times, how far the points of a few
Bezier segments are from the track edges.  Only the part of the corridor
around the window is searched: its two boundaries between the window's gates
(padded), closed into one polygon for the inside test.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .segmentation import Segmentation
from .track import _points_in_polygon, _polyline_distance

__all__ = ["CorridorSlacks", "bernstein_matrix"]


def bernstein_matrix(n: int, degree: int = 5) -> np.ndarray:
    """Bernstein basis at n uniform parameters in [0, 1], (n, degree+1)."""
    lam = np.linspace(0.0, 1.0, n)[:, None]
    k = np.arange(degree + 1)[None, :]
    coef = np.array([math.comb(degree, i) for i in range(degree + 1)])[None, :]
    return coef * lam**k * (1.0 - lam) ** (degree - k)


@njit(cache=True)
def _clearance(points, right, left, polygon):
    dr = _polyline_distance(points, right, False)
    dl = _polyline_distance(points, left, False)
    ins = _points_in_polygon(points, polygon)
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        d = min(dr[k], dl[k])
        out[k] = d if ins[k] else -d
    return out


class CorridorSlacks:
    """``slacks(i0, segments)``: chunked clearance minus margin of window segments.

    Parameters
    ----------
    segmentation : Segmentation
    margin : float
        Required clearance from the edges, m (the robot's half-width), plus
        `safety`.
    chunks : int
        Slacks per segment: each is the smallest clearance over one run of
        consecutive sample points.
    spacing : float
        Largest distance between sample points along a segment's chord, m.
    pad : float
        Corridor kept before and after the window, m.
    """

    def __init__(self, segmentation: Segmentation, margin: float = 0.0, *, chunks: int = 8,
                 spacing: float = 0.04, pad: float = 1.5, safety: float = 0.005):
        self.seg = segmentation
        self.track = segmentation.track
        self.user_margin = float(margin)
        self.margin = float(margin) + float(safety)
        self.chunks = int(chunks)
        self.pad = float(pad)
        gates = segmentation.gates
        self.n_points = []
        for i in range(len(gates) - 1):
            chord = float(np.hypot(*(gates[i + 1].point - gates[i].point)))
            # Curves are longer than their chords: sample for 1.5 chords.
            m = max(2, int(math.ceil(1.5 * chord / spacing / self.chunks))) * self.chunks
            self.n_points.append(m)
        self._basis: dict[int, np.ndarray] = {}
        self._windows: dict[tuple[int, int], tuple] = {}

    @property
    def per_segment(self) -> int:
        """Number of slacks per segment."""
        return self.chunks

    def _basis_for(self, m: int) -> np.ndarray:
        if m not in self._basis:
            self._basis[m] = bernstein_matrix(m)
        return self._basis[m]

    def _local(self, i0: int, h: int):
        key = (i0, h)
        if key not in self._windows:
            tr = self.track
            gates = self.seg.gates
            s0 = gates[i0].s - self.pad
            s1 = gates[min(i0 + h, len(gates) - 1)].s + self.pad
            parts = []
            for label in ("right", "left"):
                pts = tr.right_boundary if label == "right" else tr.left_boundary
                src = tr._cache[f"{label}_src"]
                ss = tr.s[src]
                if tr.closed:
                    L = tr.length
                    if s1 - s0 >= L:
                        sel = np.arange(len(pts))
                    else:
                        a, b = s0 % L, s1 % L
                        if a <= b:
                            sel = np.flatnonzero((ss >= a) & (ss <= b))
                        else:
                            sel = np.concatenate([np.flatnonzero(ss >= a), np.flatnonzero(ss <= b)])
                else:
                    sel = np.flatnonzero((ss >= s0) & (ss <= s1))
                parts.append(np.ascontiguousarray(pts[sel]))
            right, left = parts
            # Points on the end lines of an open track count as inside: push the caps out.
            ext = []
            for part in (right, left):
                q = np.array(part)
                q[0] -= 1e-4 * (q[1] - q[0]) / max(np.hypot(*(q[1] - q[0])), 1e-12)
                q[-1] += 1e-4 * (q[-1] - q[-2]) / max(np.hypot(*(q[-1] - q[-2])), 1e-12)
                ext.append(q)
            poly = np.ascontiguousarray(np.vstack([ext[0], ext[1][::-1]]))
            self._windows[key] = (right, left, poly)
        return self._windows[key]

    def points(self, i0: int, segments) -> list[np.ndarray]:
        """Sample points of each segment, list of (m_i, 2) arrays, m."""
        out = []
        for w, sg in enumerate(segments):
            m = self.n_points[i0 + w]
            out.append(self._basis_for(m) @ sg.control_points)
        return out

    def clearance(self, i0: int, segments) -> np.ndarray:
        """Signed clearance of all sample points of the segments, m."""
        right, left, poly = self._local(i0, len(segments))
        pts = np.ascontiguousarray(np.vstack(self.points(i0, segments)))
        return _clearance(pts, right, left, poly)

    def __call__(self, i0: int, segments, extra: float = 0.0) -> np.ndarray:
        right, left, poly = self._local(i0, len(segments))
        out = []
        for w, sg in enumerate(segments):
            m = self.n_points[i0 + w]
            pts = np.ascontiguousarray(self._basis_for(m) @ sg.control_points)
            c = _clearance(pts, right, left, poly) - (self.margin + extra)
            out.append(c.reshape(self.chunks, -1).min(axis=1))
        return np.concatenate(out)

    def verify(self, i: int, segment, spacing: float = 0.004) -> float:
        """Smallest clearance minus the margin (without the safety) of one segment,
        sampled every `spacing` metres or closer against the whole corridor, m."""
        m = max(50, int(math.ceil(segment.length / spacing)))
        lam = np.linspace(0.0, 1.0, m)
        pts = segment.curve(lam)
        return float(self.track.clearance(pts).min() - self.user_margin)
