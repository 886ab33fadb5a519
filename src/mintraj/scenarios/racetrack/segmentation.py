"""Segmentation of a track at the local extrema of its centerline curvature.

Paper section 6.1: smooth the centerline, find the points C_i where its
curvature has local extrema, and draw the lines m_i (the :class:`Gate` s)
perpendicular to the centerline there.  The first gate is at the start of the
track; the last at its end (for a loop: at the start again, one lap later).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import find_peaks

from ...errors import TrackError
from ...optimize.gates import Gate
from .track import Track

__all__ = ["SmoothCenterline", "Segmentation", "smooth_centerline", "segment_track"]


@dataclass(frozen=True)
class SmoothCenterline:
    """A smoothed centerline, resampled uniformly in arc length.

    Attributes
    ----------
    s : (K,) array
        Arc length, m (from 0 to the track length; for a loop the last sample
        repeats the first one lap later).
    points : (K, 2) array
        Positions, m.
    heading : (K,) array
        Tangent direction, rad (unwrapped).
    curvature : (K,) array
        Curvature, 1/m (positive for left turns), low-pass filtered.
    w_right, w_left : (K,) arrays
        Widths interpolated from the track, m.
    """

    s: np.ndarray
    points: np.ndarray
    heading: np.ndarray
    curvature: np.ndarray
    w_right: np.ndarray
    w_left: np.ndarray


def _smooth(values: np.ndarray, sigma: float, closed: bool) -> np.ndarray:
    """Gaussian filter; open ends are padded by point reflection, which keeps
    straight ends straight (a plain 'nearest' pad would bend them)."""
    if sigma <= 0.0:
        return values.copy()
    if closed:
        return gaussian_filter1d(values, sigma, mode="wrap")
    m = min(int(math.ceil(4.0 * sigma)), len(values) - 1)
    head = 2.0 * values[0] - values[1 : m + 1][::-1]
    tail = 2.0 * values[-1] - values[-m - 1 : -1][::-1]
    padded = np.concatenate([head, values, tail])
    return gaussian_filter1d(padded, sigma, mode="nearest")[m : m + len(values)]


def smooth_centerline(
    track: Track, ds: float = 0.05, position_window: float = 0.1, curvature_window: float = 0.4
) -> SmoothCenterline:
    """Resample the centerline uniformly in arc length and low-pass filter it.

    Parameters
    ----------
    track : Track
    ds : float
        Spacing of the resampled centerline, m.
    position_window : float
        Standard deviation of the Gaussian filter applied to the positions, m.
    curvature_window : float
        Standard deviation of the Gaussian filter applied to the curvature, m
        (suppresses wiggles that are not turns).
    """
    if not (ds > 0.0 and math.isfinite(ds)):
        raise TrackError(f"resampling step ds must be > 0, got {ds!r}")
    c = track.centerline
    wr, wl = track.w_right, track.w_left
    if track.closed:
        c = np.vstack([c, c[:1]])
        wr = np.concatenate([wr, wr[:1]])
        wl = np.concatenate([wl, wl[:1]])
    u = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(c, axis=0).T))])
    length = float(u[-1])
    n = max(int(math.ceil(length / ds)), 8)
    s = np.linspace(0.0, length, n + 1)
    h = s[1] - s[0]
    x = np.interp(s, u, c[:, 0])
    y = np.interp(s, u, c[:, 1])
    if track.closed:
        xs = np.append(_smooth(x[:-1], position_window / h, True), 0.0)
        ys = np.append(_smooth(y[:-1], position_window / h, True), 0.0)
        xs[-1], ys[-1] = xs[0], ys[0]
        dx = np.gradient(np.concatenate([xs[-2:-1], xs, xs[1:2]]), h)[1:-1]
        dy = np.gradient(np.concatenate([ys[-2:-1], ys, ys[1:2]]), h)[1:-1]
    else:
        xs = _smooth(x, position_window / h, False)
        ys = _smooth(y, position_window / h, False)
        dx = np.gradient(xs, h)
        dy = np.gradient(ys, h)
    heading = np.unwrap(np.arctan2(dy, dx))
    kappa = np.gradient(heading, h)
    if track.closed:
        kappa = np.append(_smooth(kappa[:-1], curvature_window / h, True), 0.0)
        kappa[-1] = kappa[0]
    else:
        # Curvature is padded by its end value (not by reflection: it is not odd).
        kappa = gaussian_filter1d(kappa, curvature_window / h, mode="nearest")
    return SmoothCenterline(
        s=s,
        points=np.column_stack([xs, ys]),
        heading=heading,
        curvature=kappa,
        w_right=np.interp(s, u, wr),
        w_left=np.interp(s, u, wl),
    )


def _split_s_bends(cut: list[int], cl: SmoothCenterline, min_turn: float,
                   min_length: float) -> list[int]:
    out = [cut[0]]
    for a, b in zip(cut[:-1], cut[1:]):
        h, k = cl.heading, cl.curvature
        if (a > 0 and b < len(k) - 1 and k[a] * k[b] < 0.0 and abs(h[b] - h[a]) < min_turn
                and b - a > 2):
            mid = a + 1 + int(np.argmax(np.minimum(np.abs(h[a + 1:b] - h[a]),
                                                   np.abs(h[a + 1:b] - h[b]))))
            if cl.s[mid] - cl.s[a] >= 0.5 * min_length and cl.s[b] - cl.s[mid] >= 0.5 * min_length:
                out.append(mid)
        out.append(b)
    return out


@dataclass(frozen=True)
class Segmentation:
    """The gates m_1 .. m_{n+1} of a track cut into n segments.

    Attributes
    ----------
    track : Track
    centerline : SmoothCenterline
    gates : tuple of Gate
        One more gate than segments; ``gates[i]`` and ``gates[i+1]`` bound segment i.
    closed : bool
        True when the last gate is the first one, a lap later.
    """

    track: Track
    centerline: SmoothCenterline
    gates: tuple[Gate, ...]
    closed: bool

    @property
    def n_segments(self) -> int:
        """Number of segments."""
        return len(self.gates) - 1

    def inner_side(self, i: int) -> int:
        """+1 when the inside of the turn at gate i is the right edge, -1 for the left."""
        return 1 if self.gates[i].curvature < 0.0 else -1


def segment_track(
    track: Track,
    *,
    ds: float = 0.05,
    min_length: float | None = None,
    prominence: float | None = None,
    curvature_window: float | None = None,
    min_turn: float = math.radians(20.0),
) -> Segmentation:
    """Cut a track into segments at the local extrema of the centerline curvature.

    Parameters
    ----------
    track : Track
    ds : float
        Spacing of the smoothed centerline, m.
    min_length : float, optional
        Smallest segment length, m; extrema closer than this to a kept one
        (or to the ends) are dropped.  Default: twice the mean track width.
    prominence : float, optional
        Smallest prominence of a curvature extremum, 1/m.  Default: 0.15
        times the largest absolute curvature.
    curvature_window : float, optional
        Gaussian filter width applied to the curvature, m.  Default: half
        the mean track width.
    min_turn : float
        Smallest heading change between consecutive gates, rad.  Between two
        extrema of opposite sign whose headings differ by less (an S-bend
        between two long turns), a gate is added at the inflection, where
        the heading is furthest from both: the paper's construction locates
        P3 on two lines at the ends' headings, which run off to infinity when
        the headings are (nearly) the same.

    Raises
    ------
    TrackError
        If the track is too short to hold one segment.
    """
    width = float(np.mean(track.w_right + track.w_left))
    if min_length is None:
        min_length = 2.0 * width
    if curvature_window is None:
        curvature_window = 0.5 * width
    cl = smooth_centerline(track, ds=ds, curvature_window=curvature_window)
    kappa = cl.curvature
    n = len(kappa)
    step = cl.s[-1] / (n - 1)
    if cl.s[-1] < min_length:
        raise TrackError(
            f"track {track.name!r} is {cl.s[-1]:.3g} m long, shorter than one segment ({min_length:.3g} m)"
        )
    if prominence is None:
        prominence = 0.15 * float(np.max(np.abs(kappa)))
    prominence = max(prominence, 1e-6)
    dist = max(1, int(round(min_length / step)))
    if track.closed:
        # Tile three laps so that extrema near the start are found like any other.
        core = kappa[:-1]
        m = len(core)
        tiled = np.concatenate([core, core, core])
        idx = []
        for sign in (1.0, -1.0):
            pk, _ = find_peaks(sign * tiled, prominence=prominence, distance=dist)
            idx.extend(int(i) - m for i in pk if m <= i < 2 * m)
        idx = sorted(idx)
    else:
        idx = []
        for sign in (1.0, -1.0):
            pk, _ = find_peaks(sign * kappa, prominence=prominence, distance=dist)
            idx.extend(int(i) for i in pk)
        idx = sorted(idx)
    # Keep extrema apart from each other and from the ends, favouring the larger |kappa|.
    end = n - 1
    kept: list[int] = []
    for i in sorted(idx, key=lambda j: -abs(kappa[j])):
        if cl.s[i] < min_length or cl.s[end] - cl.s[i] < min_length:
            continue
        if all(abs(cl.s[i] - cl.s[j]) >= min_length for j in kept):
            kept.append(i)
    cut = [0] + sorted(kept) + [end]
    cut = _split_s_bends(cut, cl, min_turn, min_length)
    gates = tuple(
        Gate(
            point=cl.points[i],
            heading=float(cl.heading[i]),
            w_right=float(cl.w_right[i]),
            w_left=float(cl.w_left[i]),
            s=float(cl.s[i]),
            curvature=float(kappa[i]),
        )
        for i in cut
    )
    if not track.closed:
        # The end gates are the track's own end lines (raw point and tangent),
        # so that joints on them lie exactly on the corridor's ends.
        t = track.tangents
        ends = []
        for g, v in ((gates[0], 0), (gates[-1], -1)):
            ends.append(Gate(point=track.centerline[v], heading=math.atan2(t[v][1], t[v][0]),
                             w_right=float(track.w_right[v]), w_left=float(track.w_left[v]),
                             s=g.s, curvature=g.curvature))
        gates = (ends[0],) + gates[1:-1] + (ends[1],)
    return Segmentation(track=track, centerline=cl, gates=gates, closed=track.closed)
