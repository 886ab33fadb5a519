"""Fast clearance of candidate path segments inside a window of the corridor.

The optimiser asks, many thousands of times, how far the points of a few
Bezier segments are from the track edges.  Only the part of the corridor
around the window is searched: its two boundaries between the window's gates
(padded), closed into one polygon for the inside test, indexed by a grid
(:mod:`mintraj.scenarios.racetrack.edgegrid`).  A finite-difference gradient
changes one or two segments of a window at a time, so each segment's slacks
are remembered by its control points.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from ...geometry.bezier import bernstein_basis
from .edgegrid import EdgeGrid
from .segmentation import Segmentation

#: Segments whose slacks are remembered (least recently used dropped first).
_MEMO_SIZE = 4096

__all__ = ["CorridorSlacks"]


#: A curvature spike beyond this multiple of the curvature bound, at a local
#: minimum of the parametric speed, marks a near-cusp (gbr: 8e5 times the
#: bound, between two samples whose curvature was within it).
NEAR_CUSP = 100.0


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
    kappa_max : float, optional
        Largest |curvature| allowed anywhere on a segment, 1/m.  With it,
        ``kappa_chunks`` more slacks per segment, ``0.1 m * (1 - |kappa| /
        kappa_max)`` at the same sample points (so of the clearances' scale):
        they keep the search away from near-cusps, whose curvature spike the
        profile's coarse search sampling can miss, so that they would look fast
        during the search and be slow when the final path is timed densely.
        A near-cusp's spike can also be narrower than the sample spacing; it
        sits at a local minimum of the parametric speed |dr/dlam|, and where
        the curvature there exceeds NEAR_CUSP times `kappa_max` it enters
        its chunk's slack too (far below zero: such a curve is as unusable as
        one the construction refuses).  Ordinary curves, sharp turns
        included, keep the slacks of their samples.
    kappa_chunks : int
        Curvature slacks per segment (when `kappa_max` is given).
    """

    def __init__(self, segmentation: Segmentation, margin: float = 0.0, *, chunks: int = 8,
                 spacing: float = 0.04, pad: float = 1.5, safety: float = 0.005,
                 kappa_max: float | None = None, kappa_chunks: int = 4):
        self.kappa_max = None if kappa_max is None else float(kappa_max)
        self.kappa_chunks = int(kappa_chunks) if kappa_max is not None else 0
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
            if self.kappa_chunks:
                m = int(math.ceil(m / math.lcm(self.chunks, self.kappa_chunks))) * math.lcm(
                    self.chunks, self.kappa_chunks)
            self.n_points.append(m)
        self._basis: dict[int, np.ndarray] = {}
        self._lam: dict[int, np.ndarray] = {}
        self._windows: dict[tuple[int, int], tuple] = {}
        self._memo: OrderedDict = OrderedDict()

    @property
    def per_segment(self) -> int:
        """Number of slacks per segment."""
        return self.chunks + self.kappa_chunks

    def _basis_for(self, m: int) -> np.ndarray:
        """The Bernstein basis at m uniform curve parameters: positions of a
        segment's samples as one product with its control points."""
        if m not in self._basis:
            self._basis[m] = bernstein_basis(self._lam_for(m))
        return self._basis[m]

    def _lam_for(self, m: int) -> np.ndarray:
        """m uniform curve parameters in [0, 1]."""
        if m not in self._lam:
            self._lam[m] = np.linspace(0.0, 1.0, m)
        return self._lam[m]

    def _kappa_slacks(self, m: int, cp: np.ndarray, segment) -> np.ndarray:
        kap = np.abs(segment.curvature(self._lam_for(m)))
        out = (0.1 * (1.0 - kap / self.kappa_max)).reshape(self.kappa_chunks, -1).min(axis=1)
        # |kappa| <= |r''| / |r'|^2 everywhere, with |r''| at most the largest of
        # its Bezier coefficients 20 (P_{i+2} - 2 P_{i+1} + P_i): most curves
        # are shown to have no spike that large without the roots
        slowest = segment.parametric_speed_lower_bound()
        bend = 20.0 * float(np.hypot(*np.diff(cp, n=2, axis=0).T).max())
        if slowest > 0.0 and bend <= NEAR_CUSP * self.kappa_max * slowest * slowest:
            return out
        lam = segment.speed_critical_parameters()
        spike = np.abs(np.asarray(segment.curvature(lam), dtype=float))
        cusp = spike > NEAR_CUSP * self.kappa_max
        if cusp.any():
            # in the chunk of the sample before the spike
            chunk = np.minimum(np.floor(lam[cusp] * (m - 1)).astype(np.int64)
                               // (m // self.kappa_chunks), self.kappa_chunks - 1)
            np.minimum.at(out, chunk, 0.1 * (1.0 - spike[cusp] / self.kappa_max))
        return out

    def window(self, i0: int, h: int) -> tuple:
        """The corridor of the window of `h` segments from gate `i0`: the
        right and left edge stretches ((n, 2) arrays, m), the polygon they
        bound (end caps pushed out 0.1 mm) and its EdgeGrid; built once."""
        key = (i0, h)
        if key not in self._windows:
            tr = self.track
            gates = self.seg.gates
            s0 = gates[i0].s - self.pad
            s1 = gates[min(i0 + h, len(gates) - 1)].s + self.pad
            right = tr.boundary_stretch("right", s0, s1)
            left = tr.boundary_stretch("left", s0, s1)
            # Points on the end lines of an open track count as inside: push the caps out.
            ext = []
            for part in (right, left):
                q = np.array(part)
                q[0] -= 1e-4 * (q[1] - q[0]) / max(np.hypot(*(q[1] - q[0])), 1e-12)
                q[-1] += 1e-4 * (q[-1] - q[-2]) / max(np.hypot(*(q[-1] - q[-2])), 1e-12)
                ext.append(q)
            poly = np.ascontiguousarray(np.vstack([ext[0], ext[1][::-1]]))
            self._windows[key] = (right, left, poly, EdgeGrid(right, left, poly))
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
        grid = self.window(i0, len(segments))[3]
        pts = np.ascontiguousarray(np.vstack(self.points(i0, segments)))
        return grid.clearance(pts)

    def _segment_slacks(self, i0: int, h: int, w: int, segment) -> tuple[np.ndarray, np.ndarray]:
        """Chunk minima of the clearance (m) and curvature slacks of segment
        i0 + w of the window (i0, h), remembered: the searches' finite
        differences evaluate each segment many times unchanged."""
        cp = np.ascontiguousarray(segment.control_points)
        key = (i0, h, w, cp.tobytes())
        got = self._memo.get(key)
        if got is not None:
            self._memo.move_to_end(key)
            return got
        m = self.n_points[i0 + w]
        grid = self.window(i0, h)[3]
        c = grid.clearance(np.ascontiguousarray(self._basis_for(m) @ cp))
        got = (c.reshape(self.chunks, -1).min(axis=1),
               self._kappa_slacks(m, cp, segment) if self.kappa_chunks else np.zeros(0))
        self._memo[key] = got
        if len(self._memo) > _MEMO_SIZE:
            self._memo.popitem(last=False)
        return got

    def __call__(self, i0: int, segments, extra: float = 0.0) -> np.ndarray:
        out = []
        h = len(segments)
        for w, sg in enumerate(segments):
            chunk_min, kappa = self._segment_slacks(i0, h, w, sg)
            # min(c) - margin is min(c - margin) exactly (rounding is monotonic)
            out.append(chunk_min - (self.margin + extra))
            out.append(kappa)
        return np.concatenate(out)

    def verify(self, i: int, segment, spacing: float = 0.004) -> float:
        """Smallest clearance minus the margin (without the safety) of segment i,
        sampled every `spacing` metres of arc length or closer, m.

        The clearance is taken against the stretch of the corridor around the
        segment (its gates, padded), closed into a polygon at its ends: a
        point beyond that stretch counts as outside, so the check is never
        more lenient than one against the whole corridor (whose parts do not
        overlap, see :class:`Track`), and its cost does not grow with the
        track's length."""
        # |dr/dlam| <= 5 max |P_{k+1} - P_k| (the hodograph's convex hull), so
        # this many uniform parameters are at most `spacing` apart along the curve.
        cp = np.asarray(segment.control_points)
        top = 5.0 * float(np.hypot(*np.diff(cp, axis=0).T).max())
        m = max(50, int(math.ceil(top / spacing)) + 1)
        lam = np.linspace(0.0, 1.0, m)
        pts = np.ascontiguousarray(segment.curve(lam))
        grid = self.window(i, 1)[3]
        return float(grid.clearance(pts).min() - self.user_margin)
