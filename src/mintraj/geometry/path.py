"""Paths: G2-continuous chains of lines and quintic Bézier curves, and their samples."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from os import PathLike
from typing import Sequence, Union

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ArgumentError, ContinuityError, GeometryError, PathFileError
from ..io import atomic_write
from ..validation import as_finite, as_positive, as_samples
from .angle import wrap_angle
from .bezier import QuinticBezier
from .line import Line

__all__ = ["Path", "SampledPath", "Segment"]

Segment = Union[Line, QuinticBezier]

# Default joint tolerances: what the construction reproduces to rounding,
# with room for coordinates written to a file and read back.
POSITION_TOL = 1e-6  # m
HEADING_TOL = 1e-6  # rad
CURVATURE_TOL = 1e-6  # 1/m, relative to max(1, |kappa|)

# A guard against a sampling step that would exhaust memory.
MAX_SAMPLES = 20_000_000


@dataclass(frozen=True, eq=False)
class SampledPath:
    """A path sampled at (nearly) uniform arc-length steps.

    Attributes
    ----------
    s : numpy.ndarray, shape (N,)
        Arc length from the start, m; strictly increasing, ``s[0] = 0``.
    x, y : numpy.ndarray, shape (N,)
        Position, m.
    heading : numpy.ndarray, shape (N,)
        Tangent direction, rad from the +x axis (in (-pi, pi]).
    curvature : numpy.ndarray, shape (N,)
        Signed curvature, 1/m.
    dcurvature : numpy.ndarray, shape (N,)
        dkappa/ds, 1/m^2.  At a joint where it jumps, the side of larger
        magnitude (the one that limits the radial jerk more).
    joint_indices : numpy.ndarray of int, shape (n_segments + 1,)
        Sample index of every segment boundary, first and last included.
    path : Path
        The path that was sampled.
    joint_dcurvature : numpy.ndarray, shape (n_segments + 1, 2), or None
        dkappa/ds on the incoming and the outgoing side of every segment
        boundary, 1/m^2 (at the two ends both columns hold the one value).
    added_samples : int
        Samples added to the uniform steps where the Hermite curvature
        missed the curve (see :meth:`Path.sample`).
    sampling : dict or None
        The arguments of :meth:`Path.sample` that made these samples (``ds``,
        ``line_ds``, ``refine``, ``kappa_tol``, ``dkappa_tol``), so that the
        speed profile can tell whether they follow the curve closely enough
        for its limits, and resample if not.
    """

    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    curvature: np.ndarray
    dcurvature: np.ndarray
    joint_indices: np.ndarray
    path: "Path"
    joint_dcurvature: np.ndarray | None = None
    added_samples: int = 0
    sampling: dict | None = None

    def follows_curve(self, kappa_tol: float, dkappa_tol: float) -> bool:
        """Whether the Hermite curvature of these samples meets the curve's
        at every curve interval's midpoint within `kappa_tol` (1/m) and
        `dkappa_tol` (1/m^2), as :meth:`Path.sample` refines to."""
        for q, seg in enumerate(self.path.segments):
            if isinstance(seg, Line):
                continue
            a, b = int(self.joint_indices[q]), int(self.joint_indices[q + 1])
            local = self.s[a:b + 1] - self.path.joint_s[q]
            k, dk = seg.evaluate(local)[3:5]
            bad, _ = _hermite_misses(seg, local, k, dk, kappa_tol, dkappa_tol)
            if bad.any():
                return False
        return True

    @property
    def points(self) -> np.ndarray:
        """Positions as an (N, 2) array, m."""
        return np.column_stack([self.x, self.y])

    @property
    def length(self) -> float:
        """Arc length of the sampled path, m."""
        return float(self.s[-1])

    def __len__(self) -> int:
        return int(self.s.shape[0])



# Local refinement of the samples of a curve (see Path.sample): the speed
# profile uses the cubic Hermite interpolant of the sampled curvature and
# dkappa/ds between samples, so an interval is halved wherever that
# interpolant, compared with the curve itself at the interval's midpoint,
# misses the curvature by more than kappa_tol or dkappa/ds by more than
# dkappa_tol.  The interpolation error of a smooth function is led by a term
# x^2 (1 - x)^2 (x the position in the interval), largest at the midpoint;
# its slope is largest at x = 0.5 -+ 0.289, where it is _SLOPE_OF_MID = 3.08
# times the midpoint error over the step: the dkappa/ds miss is taken as
# that plus the (odd-order) miss seen at the midpoint itself.
# Default tolerances, relative: _REFINE_REL of the interval's |dkappa/ds|
# plus _REFINE_FLOOR of the curve's largest (smooth curves at the usual
# steps are far below; a near-cusp with curvature 32 1/m at 5 mm steps
# missed dkappa/ds by 21 %).  A curve that still misses after
# _REFINE_LEVELS halvings (steps below a millionth of the first) has a
# cusp or nearly: it is refused.
_REFINE_REL = 0.003
_REFINE_FLOOR = 0.05
_REFINE_LEVELS = 20
_SLOPE_OF_MID = 3.08
_MIN_CURVE_STEPS = 8
_STRAIGHT_FLOOR = 1e-6


def _hermite_misses(seg, local, k, dk, kappa_tol, dkappa_tol):
    """Boolean per interval: where the Hermite curvature misses the curve."""
    h = np.diff(local)
    mid = local[:-1] + 0.5 * h
    _, _, _, k_mid, dk_mid = seg.evaluate(mid)
    herm_k = 0.5 * (k[:-1] + k[1:]) + 0.125 * h * (dk[:-1] - dk[1:])
    herm_dk = 1.5 * (k[1:] - k[:-1]) / h - 0.25 * (dk[:-1] + dk[1:])
    miss_k = np.abs(herm_k - k_mid)
    miss_dk = _SLOPE_OF_MID * miss_k / h + np.abs(herm_dk - dk_mid)
    length = float(local[-1] - local[0])
    # the curve's own slope scale: its largest |dkappa/ds|, and for a nearly
    # straight curve its curvature over its length (else rounding of a
    # vanishing slope would be chased down to nothing)
    floor = (_REFINE_FLOOR * np.abs(dk).max()
             + _STRAIGHT_FLOOR * (np.abs(k).max() + 1.0 / length) / length)
    scale = np.maximum(np.abs(dk[:-1]), np.abs(dk[1:])) + floor
    tol_dk = np.minimum(_REFINE_REL * scale, dkappa_tol)
    bad = ~((miss_k <= kappa_tol) & (miss_dk <= tol_dk))
    return bad, mid


def _refine_where_hermite_misses(seg, local: np.ndarray, values, kappa_tol: float,
                                 dkappa_tol: float, seg_index: int, seg_start: float):
    for _level in range(_REFINE_LEVELS + 1):
        k = values[3]
        dk = values[4]
        if not (np.all(np.isfinite(k)) and np.all(np.isfinite(dk))):
            return local, values
        bad, mid = _hermite_misses(seg, local, k, dk, kappa_tol, dkappa_tol)
        if not bad.any():
            return local, values
        if _level == _REFINE_LEVELS or local.shape[0] + int(bad.sum()) > MAX_SAMPLES:
            where = seg_start + float(mid[np.argmax(bad)])
            raise GeometryError(
                f"segment {seg_index} has a cusp or nearly (its curvature changes too fast "
                f"to follow at arc length {where:.6g} m even at steps of "
                f"{float(np.diff(local).min()):.3g} m)"
            )
        local = np.sort(np.concatenate([local, mid[bad]]))
        values = seg.evaluate(local)
    return local, values


class Path:
    """A chain of :class:`Line` and :class:`QuinticBezier` segments.

    Parameters
    ----------
    segments : sequence of Line or QuinticBezier
        At least one segment, in driving order.
    check : bool, optional
        Check that every joint is continuous in position, tangent direction
        and curvature (G2).  Default True.
    position_tol, heading_tol, curvature_tol : float, optional
        Tolerances of that check: m, rad, and 1/m relative to
        ``max(1, |kappa|)``.

    Raises
    ------
    ArgumentError
        If `segments` is not a sequence of Line and QuinticBezier, or a
        tolerance is not a finite number >= 0.
    GeometryError
        If there is no segment.
    ContinuityError
        If a joint is discontinuous; the message names the joint, both
        values and the tolerance.
    """

    def __init__(
        self,
        segments: Sequence[Segment],
        *,
        check: bool = True,
        position_tol: float = POSITION_TOL,
        heading_tol: float = HEADING_TOL,
        curvature_tol: float = CURVATURE_TOL,
    ) -> None:
        if isinstance(segments, (Line, QuinticBezier)):
            raise ArgumentError(
                f"a path takes a sequence of segments, got one {type(segments).__name__}: "
                f"write Path([segment])"
            )
        try:
            segs = list(segments)
        except TypeError:
            raise ArgumentError(
                f"a path takes a sequence of segments, got {type(segments).__name__}"
            ) from None
        if not segs:
            raise GeometryError("a path needs at least one segment, got none")
        for i, seg in enumerate(segs):
            if not isinstance(seg, (Line, QuinticBezier)):
                raise ArgumentError(
                    f"segment {i} must be a Line or a QuinticBezier, got {type(seg).__name__}"
                )
        for name, tol in (("position_tol", position_tol), ("heading_tol", heading_tol),
                          ("curvature_tol", curvature_tol)):
            if as_finite(tol, name) < 0.0:
                raise ArgumentError(f"{name} must be >= 0, got {tol!r}")
        self._segments = tuple(segs)
        if check:
            for i in range(len(segs) - 1):
                _check_joint(i, segs[i], segs[i + 1], position_tol, heading_tol, curvature_tol)
        lengths = np.array([seg.length for seg in segs])
        self._joint_s = np.concatenate([[0.0], np.cumsum(lengths)])
        self._joint_s.setflags(write=False)

    @property
    def segments(self) -> tuple[Segment, ...]:
        """The segments, in driving order."""
        return self._segments

    @property
    def length(self) -> float:
        """Total arc length, m."""
        return float(self._joint_s[-1])

    @property
    def joint_s(self) -> np.ndarray:
        """Arc length at every segment boundary, first (0) and last included, m."""
        return self._joint_s

    def evaluate(self, s: ArrayLike):
        """Geometry at arc lengths `s`.

        Parameters
        ----------
        s : float or array_like
            Arc lengths from the start, m, in [0, length].

        Returns
        -------
        x, y, heading, curvature, dcurvature : numpy.ndarray
            m, m, rad, 1/m, 1/m^2; each of the shape of ``atleast_1d(s)``.
        """
        s_arr = as_samples(s, "arc length s")
        tol = 1e-9 * max(1.0, self.length)
        if s_arr.min() < -tol or s_arr.max() > self.length + tol:
            bad = float(s_arr[(s_arr < -tol) | (s_arr > self.length + tol)][0])
            raise GeometryError(
                f"arc length {bad!r} m is outside the path [0, {self.length!r}] m"
            )
        s_arr = np.clip(s_arr, 0.0, self.length)
        index = np.searchsorted(self._joint_s, s_arr, side="right") - 1
        index = np.clip(index, 0, len(self._segments) - 1)
        out = [np.empty_like(s_arr) for _ in range(5)]
        for i in np.unique(index):
            mask = index == i
            local = np.clip(s_arr[mask] - self._joint_s[i], 0.0, self._segments[i].length)
            for dst, src in zip(out, self._segments[i].evaluate(local)):
                dst[mask] = src
        return tuple(out)

    def sample(self, ds: float, *, line_ds: float | None = None, refine: bool = True,
               kappa_tol: float = math.inf, dkappa_tol: float = math.inf) -> SampledPath:
        """Sample the path at (nearly) uniform arc-length steps.

        Each segment of length L is split into ``ceil(L / ds)`` equal steps
        (a curve into at least 8), so every joint is a sample and no step
        exceeds `ds`.  A curve gets
        extra samples (halved steps) where the cubic
        Hermite interpolant of its curvature between the samples, which the
        speed profile uses, would miss dkappa/ds by more than about 0.1-0.3 %
        (near-cusps); smooth curves at the usual steps get none.

        Parameters
        ----------
        ds : float
            Largest arc-length step, m (> 0).
        line_ds : float, optional
            Largest step on straight lines, m (>= `ds`; a line is still split
            into at least 50 steps, or ``ceil(L / ds)`` if fewer).  Their
            curvature is zero everywhere, so finer samples add nothing to a
            speed profile but its cost.  Default: `ds`.
        refine : bool
            Halve steps where the Hermite curvature misses (above); False
            keeps the uniform steps (the unverified search objectives of
            :mod:`mintraj.profile.search` do, for speed).
        kappa_tol, dkappa_tol : float
            Largest miss of the Hermite curvature (1/m) and of its slope
            (1/m^2) at the interval midpoints; the speed profile derives them
            from the limits.  Default: only the relative test above.

        Returns
        -------
        SampledPath

        Raises
        ------
        ArgumentError
            A step that is not a finite number > 0 (`line_ds` >= `ds`).
        GeometryError
            Too many samples, or a curve whose curvature still misses after
            20 halvings (a cusp or nearly).
        """

        ds = as_positive(ds, "sampling step ds")
        # a curve gets at least _MIN_CURVE_STEPS steps: the midpoint test of
        # the refinement needs a few intervals to see a curvature peak
        counts = [max(1 if isinstance(seg, Line) else _MIN_CURVE_STEPS,
                      math.ceil(seg.length / ds - 1e-9)) for seg in self._segments]
        if line_ds is not None:
            if as_finite(line_ds, "line_ds") < ds:
                raise ArgumentError(f"line_ds must be a number >= ds = {ds!r} m, got {line_ds!r}")
            counts = [min(c, max(50, math.ceil(seg.length / line_ds - 1e-9)))
                      if isinstance(seg, Line) else c
                      for c, seg in zip(counts, self._segments)]
        # before evaluating the uniform grid, and again after its refinement
        self._check_sample_count(ds, sum(counts) + 1)
        locals_, values_ = [], []
        for seg, n in zip(self._segments, counts):
            if isinstance(seg, Line):
                local = np.linspace(0.0, seg.length, n + 1)
                values = seg.evaluate(local)
            else:
                local, values = seg.uniform_samples(n)
            if refine and not isinstance(seg, Line):
                local, values = _refine_where_hermite_misses(
                    seg, local, values, kappa_tol, dkappa_tol, len(locals_),
                    float(self._joint_s[len(locals_)]))
            locals_.append(local)
            values_.append(values)
        uniform_total = sum(counts) + 1
        counts = [local.shape[0] - 1 for local in locals_]
        total = sum(counts) + 1
        self._check_sample_count(ds, total)
        s = np.empty(total)
        cols = [np.empty(total) for _ in range(5)]
        joints = np.empty(len(self._segments) + 1, dtype=np.int64)
        joint_dk = np.empty((len(self._segments) + 1, 2))
        start = 0
        prev_dk_end = 0.0
        prev_curv_end = 0.0
        for i, (local, values, n) in enumerate(zip(locals_, values_, counts)):
            joints[i] = start
            s[start : start + n + 1] = self._joint_s[i] + local
            for dst, src in zip(cols, values):
                dst[start : start + n + 1] = src
            if i > 0:
                # The joint sample holds the larger |dkappa/ds| of its two sides
                # and the mean curvature (equal to within the joint tolerance).
                dk_start = values[4][0]
                if abs(prev_dk_end) > abs(dk_start):
                    cols[4][start] = prev_dk_end
                cols[3][start] = 0.5 * (prev_curv_end + values[3][0])
            joint_dk[i, 1] = values[4][0]
            joint_dk[i + 1, 0] = values[4][-1]
            prev_dk_end = values[4][-1]
            prev_curv_end = values[3][-1]
            start += n
        joints[-1] = total - 1
        joint_dk[0, 0] = joint_dk[0, 1]
        joint_dk[-1, 1] = joint_dk[-1, 0]
        s[-1] = self.length
        x, y, heading, curvature, dcurvature = cols
        if not (np.all(np.isfinite(curvature)) and np.all(np.isfinite(dcurvature))):
            k = int(np.argmax(~(np.isfinite(curvature) & np.isfinite(dcurvature))))
            raise GeometryError(
                f"the path has a cusp (infinite curvature) at arc length {s[k]:.6g} m"
            )
        for arr in (s, x, y, heading, curvature, dcurvature, joints, joint_dk):
            arr.setflags(write=False)
        sampling = dict(ds=ds, line_ds=line_ds, refine=refine, kappa_tol=kappa_tol,
                        dkappa_tol=dkappa_tol)
        return SampledPath(s, x, y, heading, curvature, dcurvature, joints, self, joint_dk,
                           total - uniform_total, sampling)

    def _check_sample_count(self, ds: float, total: int) -> None:
        if total > MAX_SAMPLES:
            raise GeometryError(
                f"sampling step ds = {ds!r} m gives {total} samples on a {self.length:.6g} m "
                f"path, more than {MAX_SAMPLES}"
            )

    # ------------------------------------------------------------------ files
    def to_dict(self) -> dict:
        """The path-file form: ``{"segments": [...]}``."""
        return {"segments": [seg.to_dict() for seg in self._segments]}

    def to_json(self, file: str | PathLike[str]) -> None:
        """Write the path file (JSON, full float precision), atomically."""
        with atomic_write(file, "w", encoding="utf-8") as fh:
            json.dump(self.to_dict(), fh, indent=1)
            fh.write("\n")

    @classmethod
    def from_dict(cls, doc, *, check: bool = True, **tolerances: float) -> "Path":
        """Build a path from the path-file form; see :meth:`from_json`."""
        from .pathfile import segments_from_document

        return cls(segments_from_document(doc), check=check, **tolerances)

    @classmethod
    def from_json(cls, file: str | PathLike[str], *, check: bool = True,
                  **tolerances: float) -> "Path":
        """Read a path file.

        The format is ``{"segments": [{"type": "line", "start": [x, y],
        "end": [x, y]}, {"type": "bezier", "control_points": [[x, y], ...6]}]}``
        in metres.  `tolerances` (``position_tol``, ``heading_tol``,
        ``curvature_tol``) loosen the joint check as in :class:`Path`, for
        files written with few decimals by other tools.

        Raises
        ------
        PathFileError
            If the file cannot be read or is malformed; the message names
            the segment and field.
        ContinuityError
            If a joint is not G2 (unless ``check=False``).
        """
        from .pathfile import read_document

        doc = read_document(file)
        try:
            return cls.from_dict(doc, check=check, **tolerances)
        except (PathFileError, ContinuityError) as exc:
            # the same class, its message naming the file too
            raise type(exc)(f"path file {str(file)!r}: {exc}") from None

    def __len__(self) -> int:
        return len(self._segments)

    def __repr__(self) -> str:
        return f"Path({len(self._segments)} segments, length={self.length:.6g} m)"


def _check_joint(i, left, right, position_tol, heading_tol, curvature_tol) -> None:
    where = f"joint {i} (between segment {i} and segment {i + 1})"
    p, q = left.end_point, right.start_point
    gap = float(np.hypot(*(q - p)))
    if gap > position_tol:
        raise ContinuityError(
            f"{where} is not continuous in position: segment {i} ends at {p.tolist()} and "
            f"segment {i + 1} starts at {q.tolist()} ({gap:.3g} m apart, tolerance {position_tol:g} m)"
        )
    h0, h1 = left.end_heading, right.start_heading
    dh = abs(wrap_angle(h1 - h0))
    if dh > heading_tol:
        raise ContinuityError(
            f"{where} is not continuous in heading: {h0!r} rad vs {h1!r} rad "
            f"(difference {dh:.3g} rad, tolerance {heading_tol:g} rad)"
        )
    k0, k1 = left.end_curvature, right.start_curvature
    dk = abs(k1 - k0)
    if dk > curvature_tol * max(1.0, abs(k0), abs(k1)):
        raise ContinuityError(
            f"{where} is not continuous in curvature: {k0!r} 1/m vs {k1!r} 1/m "
            f"(difference {dk:.3g} 1/m, tolerance {curvature_tol:g} 1/m)"
        )
