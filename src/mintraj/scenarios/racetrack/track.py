"""The racetrack model: a centerline with a right and a left width.

A :class:`Track` is read from (and written to) the TUM racetrack-database CSV
format: four columns ``x, y, w_tr_right, w_tr_left`` in metres, one point a
row, with or without a ``#`` header line, closed implicitly (the first point
is not repeated) or open.  The corridor is the region between the right edge
``c + w_right * n_right`` and the left edge ``c - w_left * n_right``, where
``n_right`` is the unit normal pointing to the right of the direction of
travel at each centerline vertex.
"""

from __future__ import annotations

import io as _io
import math
import os
from dataclasses import dataclass, field
from importlib import resources
from os import PathLike
from typing import IO

import numpy as np
from numba import njit

from ...errors import ArgumentError, TrackError
from ...geometry.polyline import (first_mutual_crossing, first_self_crossing, points_in_polygon,
                                  polyline_distance, proper_cross)
from ...io import atomic_write, read_text

__all__ = [
    "Track",
    "default_track",
    "load_track",
]

#: Header line written by :meth:`Track.to_csv` (the TUM racetrack-database header).
TUM_HEADER = "# x_m,y_m,w_tr_right_m,w_tr_left_m"

_MIN_POINTS = 4


# --------------------------------------------------------------------------
# numba kernels of the track's own validation (the polyline geometry they
# use is mintraj.geometry.polyline)
# --------------------------------------------------------------------------


@njit(cache=True)
def _remove_local_loops(pts, s, reach):
    """Cut the small loops an edge forms where the width exceeds the turn radius.

    Returns the cleaned vertices and, for each, the index of the centerline
    vertex it came from.  Only crossings between edges less than `reach`
    apart along the centerline (arc length `s`) are treated as local folds.
    """
    n = pts.shape[0]
    out = np.empty((n, 2))
    src = np.empty(n, dtype=np.int64)
    m = 0
    i = 0
    while i < n - 1:
        out[m] = pts[i]
        src[m] = i
        m += 1
        jbest = -1
        j = i + 2
        while j < n - 1 and s[j] - s[i + 1] <= reach:
            if proper_cross(pts[i], pts[i + 1], pts[j], pts[j + 1]):
                jbest = j
            j += 1
        if jbest >= 0:
            # intersection point of edges i and jbest replaces the loop
            ax = pts[i, 0]
            ay = pts[i, 1]
            rx = pts[i + 1, 0] - ax
            ry = pts[i + 1, 1] - ay
            bx = pts[jbest, 0]
            by = pts[jbest, 1]
            qx = pts[jbest + 1, 0] - bx
            qy = pts[jbest + 1, 1] - by
            den = rx * qy - ry * qx
            t = ((bx - ax) * qy - (by - ay) * qx) / den
            out[m, 0] = ax + t * rx
            out[m, 1] = ay + t * ry
            src[m] = i
            m += 1
            i = jbest + 1
        else:
            i += 1
    out[m] = pts[n - 1]
    src[m] = n - 1
    m += 1
    return out[:m].copy(), src[:m].copy()


@njit(cache=True)
def _first_overlap(c, reach_w, s, length, closed, wmax):
    """First pair of centerline vertices far apart along the track but closer
    than their widths allow (the corridor overlaps itself), or (-1, -1)."""
    n = c.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            sep = s[j] - s[i]
            if closed:
                sep = min(sep, length - sep)
            if sep <= 2.0 * math.pi * (reach_w[i] + reach_w[j]):
                continue
            dx = c[i, 0] - c[j, 0]
            dy = c[i, 1] - c[j, 1]
            if dx * dx + dy * dy < (reach_w[i] + reach_w[j]) ** 2:
                return i, j
    return -1, -1


# --------------------------------------------------------------------------
# The track
# --------------------------------------------------------------------------


def _vertex_tangents(c: np.ndarray, closed: bool) -> np.ndarray:
    if closed:
        d = np.roll(c, -1, axis=0) - np.roll(c, 1, axis=0)
    else:
        d = np.empty_like(c)
        d[1:-1] = c[2:] - c[:-2]
        d[0] = c[1] - c[0]
        d[-1] = c[-1] - c[-2]
    norm = np.hypot(d[:, 0], d[:, 1])
    return d / norm[:, None]


@dataclass(frozen=True, eq=False)
class Track:
    """A corridor given by a centerline and the widths to its right and left edges.

    Parameters
    ----------
    centerline : (N, 2) array
        Centerline vertices, m, in the direction of travel.
    w_right, w_left : (N,) arrays
        Distance from each vertex to the right and to the left edge, m (>= 0).
    closed : bool
        True for a loop: an edge joins the last vertex back to the first
        (which is not repeated).
    name : str
        A label used in figures and reports.

    Raises
    ------
    TrackError
        Too few points, non-finite values, negative widths, repeated
        consecutive points, or edges that cross themselves or each other.
    """

    centerline: np.ndarray
    w_right: np.ndarray
    w_left: np.ndarray
    closed: bool = False
    name: str = "track"
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        c = np.array(self.centerline, dtype=np.float64)
        wr = np.array(self.w_right, dtype=np.float64).reshape(-1)
        wl = np.array(self.w_left, dtype=np.float64).reshape(-1)
        if c.ndim != 2 or c.shape[1] != 2:
            raise TrackError(f"track {self.name!r}: centerline must have shape (N, 2), got {c.shape}")
        n = c.shape[0]
        if n < _MIN_POINTS:
            raise TrackError(
                f"track {self.name!r} has {n} point(s); at least {_MIN_POINTS} are needed"
            )
        if wr.shape != (n,) or wl.shape != (n,):
            raise TrackError(
                f"track {self.name!r}: widths must have {n} values each, got "
                f"{wr.shape[0]} right and {wl.shape[0]} left"
            )
        for label, arr in (("x/y", c), ("w_right", wr), ("w_left", wl)):
            bad = np.flatnonzero(~np.isfinite(arr).reshape(arr.shape[0], -1).all(axis=1))
            if bad.size:
                raise TrackError(
                    f"track {self.name!r}: non-finite {label} value at point {int(bad[0])}"
                )
        for label, arr in (("w_right", wr), ("w_left", wl)):
            bad = np.flatnonzero(arr < 0.0)
            if bad.size:
                raise TrackError(
                    f"track {self.name!r}: negative {label} {float(arr[bad[0]])!r} at point {int(bad[0])}"
                )
        if np.all(wr + wl <= 0.0):
            raise TrackError(f"track {self.name!r} has zero width everywhere")
        step = np.hypot(*np.diff(c, axis=0).T)
        if np.any(step <= 0.0):
            i = int(np.flatnonzero(step <= 0.0)[0])
            raise TrackError(f"track {self.name!r}: points {i} and {i + 1} coincide")
        if self.closed and np.hypot(*(c[0] - c[-1])) <= 0.0:
            raise TrackError(
                f"track {self.name!r} is closed but repeats its first point at the end"
            )
        for arr in (c, wr, wl):
            arr.setflags(write=False)
        object.__setattr__(self, "centerline", c)
        object.__setattr__(self, "w_right", wr)
        object.__setattr__(self, "w_left", wl)
        object.__setattr__(self, "closed", bool(self.closed))
        self._check_edges()

    # ---------------------------------------------------------------- edges
    def _check_edges(self) -> None:
        for label, edge in (("right", self.right_boundary), ("left", self.left_boundary)):
            i, j = first_self_crossing(np.ascontiguousarray(edge), self.closed)
            if i >= 0:
                src = self._cache[f"{label}_src"]
                raise TrackError(
                    f"track {self.name!r}: the {label} edge crosses itself near centerline "
                    f"points {int(src[i])} and {int(src[j])} (the centerline loops back "
                    "onto itself, or the width is far larger than the turn radius)"
                )
        wmax = np.maximum(self.w_right, self.w_left)
        i, j = _first_overlap(self.centerline, wmax, self.s, self.length, self.closed, 0.0)
        if i >= 0:
            raise TrackError(
                f"track {self.name!r}: the corridor overlaps itself: points {i} and {j} are "
                f"{float(np.hypot(*(self.centerline[i] - self.centerline[j]))):.3g} m apart, "
                "closer than their widths"
            )
        i, j = first_mutual_crossing(
            np.ascontiguousarray(self.right_edge), np.ascontiguousarray(self.left_edge), self.closed
        )
        if i >= 0:
            raise TrackError(
                f"track {self.name!r}: the right edge (near point {i}) crosses the left "
                f"edge (near point {j})"
            )

    def _clean(self, label: str) -> np.ndarray:
        key = f"{label}_boundary"
        if key not in self._cache:
            edge = self.right_edge if label == "right" else self.left_edge
            s = self.s
            reach = 4.0 * float(max(self.w_right.max(), self.w_left.max()))
            if self.closed:
                pts = np.vstack([edge, edge[:1]])
                s = np.concatenate([s, [self.length]])
            else:
                pts = np.array(edge)
            src = np.arange(len(pts))
            # Folds can overlap; cut until no local crossing is left.
            for _ in range(8):
                new, sub = _remove_local_loops(np.ascontiguousarray(pts), s[src], reach)
                if len(new) == len(pts):
                    break
                pts, src = new, src[sub]
            if self.closed and src[-1] == len(edge):
                pts, src = pts[:-1], src[:-1]
            pts.setflags(write=False)
            self._cache[key] = pts
            self._cache[f"{label}_src"] = src
        return self._cache[key]

    @property
    def right_boundary(self) -> np.ndarray:
        """The right edge as a simple polyline, (M, 2), m: :attr:`right_edge` with the
        small loops cut out that form where the width exceeds the turn radius."""
        return self._clean("right")

    @property
    def left_boundary(self) -> np.ndarray:
        """The left edge as a simple polyline (see :attr:`right_boundary`), (M, 2), m."""
        return self._clean("left")

    def boundary_stretch(self, side: str, s_from: float, s_to: float) -> np.ndarray:
        """The vertices of one boundary that belong to a stretch of the track.

        Parameters
        ----------
        side : {"right", "left"}
            Which boundary (:attr:`right_boundary` or :attr:`left_boundary`).
        s_from, s_to : float
            The stretch, as arc lengths along the centerline, m (``s_from <=
            s_to``).  On a closed track they may lie outside [0, length):
            the stretch wraps around the start, and one of a length or more
            is the whole boundary.

        Returns
        -------
        (K, 2) array
            The boundary's vertices, in order, whose centerline vertex lies
            in the stretch, m.
        """
        if side not in ("right", "left"):
            raise ArgumentError(f"side must be 'right' or 'left', got {side!r}")
        pts = self._clean(side)
        ss = self.s[self._cache[f"{side}_src"]]
        if not self.closed:
            sel = np.flatnonzero((ss >= s_from) & (ss <= s_to))
        elif s_to - s_from >= self.length:
            sel = np.arange(len(pts))
        else:
            a, b = s_from % self.length, s_to % self.length
            if a <= b:
                sel = np.flatnonzero((ss >= a) & (ss <= b))
            else:
                sel = np.concatenate([np.flatnonzero(ss >= a), np.flatnonzero(ss <= b)])
        return np.ascontiguousarray(pts[sel])

    @property
    def n_points(self) -> int:
        """Number of centerline vertices."""
        return int(self.centerline.shape[0])

    @property
    def tangents(self) -> np.ndarray:
        """Unit tangents of the centerline at its vertices, (N, 2)."""
        if "tangents" not in self._cache:
            self._cache["tangents"] = _vertex_tangents(self.centerline, self.closed)
        return self._cache["tangents"]

    @property
    def right_normals(self) -> np.ndarray:
        """Unit normals pointing to the right of the direction of travel, (N, 2)."""
        t = self.tangents
        return np.column_stack([t[:, 1], -t[:, 0]])

    @property
    def right_edge(self) -> np.ndarray:
        """Vertices of the right edge, (N, 2), m."""
        return self.centerline + self.w_right[:, None] * self.right_normals

    @property
    def left_edge(self) -> np.ndarray:
        """Vertices of the left edge, (N, 2), m."""
        return self.centerline - self.w_left[:, None] * self.right_normals

    @property
    def s(self) -> np.ndarray:
        """Cumulative arc length of the centerline at its vertices, (N,), m."""
        step = np.hypot(*np.diff(self.centerline, axis=0).T)
        return np.concatenate([[0.0], np.cumsum(step)])

    @property
    def length(self) -> float:
        """Length of the centerline, m (including the closing edge of a loop)."""
        s = self.s
        if self.closed:
            return float(s[-1] + np.hypot(*(self.centerline[0] - self.centerline[-1])))
        return float(s[-1])

    def polygon(self) -> np.ndarray:
        """The corridor of an open track as one closed polygon (right edge, then left reversed)."""
        if self.closed:
            raise TrackError(f"track {self.name!r} is closed: its corridor is a ring, not a polygon")
        return np.vstack([self.right_boundary, self.left_boundary[::-1]])

    def _pip_polygon(self) -> np.ndarray:
        # The end lines of an open track belong to it: push the caps out by a
        # hair so that a point exactly on them tests inside.
        if "pip" not in self._cache:
            r = np.array(self.right_boundary)
            lft = np.array(self.left_boundary)
            t = self.tangents
            eps = 1e-6 * max(1.0, float(np.max(self.w_right + self.w_left)))
            r[0] -= eps * t[0]
            lft[0] -= eps * t[0]
            r[-1] += eps * t[-1]
            lft[-1] += eps * t[-1]
            self._cache["pip"] = np.vstack([r, lft[::-1]])
        return self._cache["pip"]

    # ---------------------------------------------------------- containment
    def edge_distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point to the nearer of the two boundaries, (N,), m."""
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
        dr = polyline_distance(pts, self.right_boundary, self.closed)
        dl = polyline_distance(pts, self.left_boundary, self.closed)
        return np.minimum(dr, dl)

    def inside(self, points: np.ndarray) -> np.ndarray:
        """Whether each point lies inside the corridor, (N,) bool (edges count as inside)."""
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
        if self.closed:
            # A ring: inside exactly one of the two edge loops.
            a = points_in_polygon(pts, self.right_boundary)
            b = points_in_polygon(pts, self.left_boundary)
            ins = a ^ b
        else:
            ins = points_in_polygon(pts, self._pip_polygon())
        return ins | (self.edge_distance(pts) <= 1e-12)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Signed clearance of each point, (N,), m: distance to the nearer edge,
        positive inside the corridor and negative outside."""
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
        d = self.edge_distance(pts)
        return np.where(self.inside(pts), d, -d)

    def contains(self, points: np.ndarray, margin: float = 0.0) -> bool:
        """True when every point lies inside the corridor at least `margin` from both edges.

        Parameters
        ----------
        points : (N, 2) array
            Points of a densely sampled polyline, m.
        margin : float
            Required clearance from the edges, m (e.g. the robot's half-width).
        """
        return bool(np.all(self.clearance(points) >= margin))

    # ------------------------------------------------------------------- IO
    @classmethod
    def from_csv(
        cls,
        file: str | PathLike[str] | IO[str],
        closed: bool | None = None,
        name: str | None = None,
    ) -> "Track":
        """Read a track in the TUM racetrack-database CSV format.

        Parameters
        ----------
        file : path-like or text file object
            Four comma-separated columns ``x, y, w_tr_right, w_tr_left`` (m);
            lines starting with ``#`` are comments (e.g. the header).
        closed : bool, optional
            Force the track to be a loop (True) or open (False).  By default
            a track is a loop when its last point repeats the first (the
            repeat is dropped) or lies within three median point spacings of it.
        name : str, optional
            Label of the track; defaults to the file name.

        Raises
        ------
        TrackError
            If the file cannot be read, a row does not hold four numbers, or
            the track is invalid (see :class:`Track`).
        """
        if hasattr(file, "read"):
            text = file.read()
            label = name or getattr(file, "name", "track")
            where = label
        else:
            label = name or _stem(file)
            where = str(file)  # errors name the file as given, not the label
            text = read_text(file, "track", TrackError)
        rows = []
        for lineno, raw in enumerate(text.splitlines(), start=1):
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            parts = [p.strip() for p in line.split(",")]
            if len(parts) != 4:
                raise TrackError(
                    f"track file {where!r}, line {lineno}: expected 4 columns "
                    f"(x, y, w_tr_right, w_tr_left), got {len(parts)}: {raw!r}"
                )
            try:
                rows.append([float(p) for p in parts])
            except ValueError:
                raise TrackError(
                    f"track file {where!r}, line {lineno}: not a number in {raw!r}"
                ) from None
        if len(rows) < _MIN_POINTS:
            raise TrackError(
                f"track file {where!r} has {len(rows)} point(s); at least {_MIN_POINTS} are needed"
            )
        data = np.array(rows)
        if not np.all(np.isfinite(data)):
            r = int(np.flatnonzero(~np.isfinite(data).all(axis=1))[0])
            raise TrackError(f"track file {where!r}: non-finite value in data row {r + 1}")
        c = data[:, :2]
        gap = float(np.hypot(*(c[-1] - c[0])))
        if gap <= 1e-9 * max(1.0, float(np.abs(c).max())):
            data = data[:-1]
            c = data[:, :2]
            detected = True
        else:
            spacing = float(np.median(np.hypot(*np.diff(c, axis=0).T)))
            detected = gap <= 3.0 * spacing
        try:
            return cls(
                centerline=c,
                w_right=data[:, 2],
                w_left=data[:, 3],
                closed=detected if closed is None else bool(closed),
                name=label,
            )
        except TrackError as exc:
            raise TrackError(f"track file {where!r}: {exc}") from None

    def to_csv(self, file: str | PathLike[str]) -> None:
        """Write the track in the TUM format (with header), atomically."""
        with atomic_write(file, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(self.to_csv_string())

    def to_csv_string(self) -> str:
        """The track in the TUM format, as text (header line included)."""
        buf = _io.StringIO()
        buf.write(TUM_HEADER + "\n")
        for (x, y), wr, wl in zip(self.centerline, self.w_right, self.w_left):
            buf.write(f"{float(x)!r},{float(y)!r},{float(wr)!r},{float(wl)!r}\n")
        return buf.getvalue()


def _stem(file) -> str:
    import os

    base = os.path.basename(os.fspath(file))
    return base.rsplit(".", 1)[0] or base


def packaged_track_names() -> list[str]:
    """Names of the tracks shipped in ``mintraj/data/tracks/`` (e.g. ``["aut", "gbr"]``)."""
    d = resources.files("mintraj").joinpath("data/tracks")
    suffix = "_centerline.csv"
    return sorted(f.name[: -len(suffix)] for f in d.iterdir() if f.name.endswith(suffix))


def load_track(file: str | PathLike[str] | None = None, closed: bool | None = None) -> Track:
    """Load a track: a CSV file, the name of a shipped track, or the default.

    Parameters
    ----------
    file : str or path-like, optional
        A track CSV in the TUM format; or ``"default"`` or the name of a
        track shipped with the package (:func:`packaged_track_names`, e.g.
        ``"aut"``) when no file of that name exists (a directory of that
        name does not count); None gives the embedded default track.
    closed : bool, optional
        Force the track open or closed (files only).

    Raises
    ------
    TrackError
        When `file` is neither a readable file nor a shipped track's name.
    """
    if file is None:
        return default_track()
    name = os.fspath(file)
    # a directory of that name (an output folder, `--out aut`) does not
    # hide the shipped track: only a file does
    if not os.path.isfile(name):
        if name == "default":
            return default_track()
        if name in packaged_track_names():
            return packaged_track(name)
    if not os.path.exists(name):
        raise TrackError(
            f"track {name!r} is neither a file nor a shipped track "
            f"(shipped: default, {', '.join(packaged_track_names())})"
        )
    if os.path.isdir(name):
        raise TrackError(f"track {name!r} is a directory, not a track CSV file")
    return Track.from_csv(name, closed=closed)


def default_track() -> Track:
    """The embedded default track: a winding open corridor like the paper's figure 3.

    About 15 m long and 1 m wide, with five alternating turns, so that its
    segmentation gives six segments; shipped as ``mintraj/data/default_track.csv``.
    """
    text = resources.files("mintraj").joinpath("data/default_track.csv").read_text("utf-8")
    return Track.from_csv(_io.StringIO(text), closed=False, name="default")


def packaged_track(name: str) -> Track:
    """A track shipped with the package, e.g. ``"aut"`` (``data/tracks/aut_centerline.csv``)."""
    res = resources.files("mintraj").joinpath(f"data/tracks/{name}_centerline.csv")
    if not res.is_file():
        raise TrackError(f"no packaged track named {name!r}")
    return Track.from_csv(_io.StringIO(res.read_text("utf-8")), name=name)


def winding_track(
    turns: tuple[tuple[float, float, float], ...] = (
        (2.0, 100.0, 0.5),
        (4.6, 80.0, 0.45),
        (7.3, -150.0, 0.6),
        (10.0, -60.0, 0.45),
        (12.4, 120.0, 0.55),
    ),
    length: float = 14.6,
    half_width: float = 0.45,
    ds: float = 0.05,
) -> Track:
    """A smooth open corridor of turns (the generator of the default track).

    The centerline's curvature is a sum of Gaussian bumps, one per turn,
    integrated from the origin heading along +x.  Consecutive apexes differ
    in heading by at least 30 degrees, as the paper's construction needs
    (its point P3 runs off to infinity when a segment starts and ends with
    the same heading).

    Parameters
    ----------
    turns : tuple of (s_k, angle_k, sigma_k)
        Arc length of the apex (m), total heading change (degrees, + left)
        and standard deviation of the curvature bump (m) of each turn.
    length : float
        Centerline length, m.
    half_width : float
        Distance from the centerline to either edge, m.
    ds : float
        Point spacing, m.
    """
    n = int(round(length / ds))
    s = np.linspace(0.0, length, n + 1)
    kappa = np.zeros_like(s)
    for sk, ang, sig in turns:
        amp = math.radians(ang) / (sig * math.sqrt(2.0 * math.pi))
        kappa += amp * np.exp(-0.5 * ((s - sk) / sig) ** 2)
    # Trapezoidal integration of heading, then midpoint rule for position.
    heading = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(s))])
    mid = 0.5 * (heading[1:] + heading[:-1])
    x = np.concatenate([[0.0], np.cumsum(np.cos(mid) * np.diff(s))])
    y = np.concatenate([[0.0], np.cumsum(np.sin(mid) * np.diff(s))])
    w = np.full_like(s, half_width)
    return Track(np.column_stack([x, y]), w, w.copy(), closed=False, name="default")


def circuit_track(length: float = 5800.0, half_width: float = 6.0, spacing: float = 5.0,
                  seed: int = 0, n_turns: int = 12, name: str | None = None) -> Track:
    """A closed circuit of a real track's size (synthetic; for tests and benchmarks).

    Straights of random length joined by `n_turns` turns: each a Gaussian
    bump of curvature whose peak is a radius of 15-80 m, turning by 40-130
    degrees (a quarter of them the other way, as in chicanes), the angles
    scaled to add up to one full turn.  The centerline is integrated from
    the curvature, and the small gap this leaves at the start is shared out
    along the lap as a constant shift of the tangent (which keeps the
    curvature continuous and the lap closed and smooth).  The default is the
    size of Monza: 5.8 km, 12 m wide, a point every 5 m.

    Parameters
    ----------
    length : float
        Centerline length, m.
    half_width : float
        Distance from the centerline to either edge, m.
    spacing : float
        Point spacing along the centerline, m (about).
    seed : int
        Seed of the random turns and straights.
    n_turns : int
        Number of turns.
    name : str, optional
        Label; default ``"circuit-<seed>"``.

    Raises
    ------
    TrackError
        If the circuit this seed gives crosses itself (see :class:`Track`).
    """
    rng = np.random.default_rng(seed)
    sign = np.where(rng.uniform(size=n_turns) < 0.25, -1.0, 1.0)
    angle = np.radians(rng.uniform(40.0, 130.0, n_turns)) * sign
    angle[sign > 0] *= (2.0 * math.pi - angle[sign < 0].sum()) / angle[sign > 0].sum()
    radius = rng.uniform(15.0, 80.0, n_turns)
    sigma = np.abs(angle) * radius / math.sqrt(2.0 * math.pi)
    straight = rng.uniform(0.3, 1.0, n_turns)
    turn_len = 6.0 * sigma
    straight *= (length - turn_len.sum()) / straight.sum()
    if np.any(straight <= 0.0):
        raise TrackError(f"circuit of {length!r} m is too short for {n_turns} turns")
    apex = np.cumsum(straight + turn_len) - 3.0 * sigma
    n = int(round(length / spacing))
    s = np.linspace(0.0, length, 8 * n + 1)
    kappa = np.zeros_like(s)
    for sk, ang, sig in zip(apex, angle, sigma):
        for lap in (-length, 0.0, length):
            kappa += ang / (sig * math.sqrt(2.0 * math.pi)) * np.exp(-0.5 * ((s - sk - lap) / sig) ** 2)
    kappa *= 2.0 * math.pi / np.trapezoid(kappa, s)
    heading = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(s))])
    mid = 0.5 * (heading[1:] + heading[:-1])
    step = np.diff(s)[:, None] * np.column_stack([np.cos(mid), np.sin(mid)])
    step -= step.sum(axis=0) * (np.diff(s) / length)[:, None]
    pts = np.vstack([[0.0, 0.0], np.cumsum(step, axis=0)])[:-1:8]
    w = np.full(len(pts), float(half_width))
    return Track(pts, w, w.copy(), closed=True, name=name or f"circuit-{seed}")


def random_winding_track(seed: int, n_turns: int = 5, half_width: float = 0.45,
                         ds: float = 0.05) -> Track:
    """A random open corridor of alternating turns on the paper's scale (see
    :func:`winding_track`): turns of 50-150 degrees, 2.2-3.2 m apart, bumps of
    0.4-0.6 m standard deviation."""
    rng = np.random.default_rng(seed)
    turns = []
    s_k = 2.0
    sign = 1.0 if rng.uniform() < 0.5 else -1.0
    for _ in range(n_turns):
        turns.append((s_k, sign * float(rng.uniform(50.0, 150.0)), float(rng.uniform(0.4, 0.6))))
        s_k += float(rng.uniform(2.2, 3.2))
        sign = -sign
    tr = winding_track(tuple(turns), length=s_k - 0.2, half_width=half_width, ds=ds)
    return Track(tr.centerline, tr.w_right, tr.w_left, closed=False, name=f"winding-{seed}")
