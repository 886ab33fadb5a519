"""The timed result of a speed profile: a motion along a path.

A :class:`Trajectory` is built from knots (t, s, v, a_t).  Between two knots
the arc length s(t) is the quintic Hermite polynomial that matches s, v and
a_t at both ends, so speed and acceleration are continuous everywhere.

The profiles of :func:`mintraj.min_time_profile` have a constant
``u = d2v/dt2`` between knots, i.e. s(t) is cubic there.  Such a trajectory
evaluates every piece as that cubic from its left knot (``u = (a_1 - a_0) /
h``): the exact motion the profile was planned and proved for, and well
conditioned however short a piece is (a quintic Hermite divides rounding of
s by h^3, so pieces of microseconds, which huge jerk limits produce, could
not be represented).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from os import PathLike
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import ArgumentError, MintrajError
from .geometry.path import Path, SampledPath
from .io import atomic_write
from .limits import Limits
from .validation import as_finite, as_positive

__all__ = ["Trajectory", "TrajectoryState"]

CSV_HEADER = "t,s,x,y,heading,curvature,v,a_t,a_r,j_t,j_r"

# A limit is "active" at a knot where its ellipse value is at least this.
ACTIVE_LEVEL = 0.99


@dataclass(frozen=True)
class TrajectoryState:
    """The motion at given times (floats, or arrays of the shape of the times).

    Units: t s; s, x, y m; heading rad; curvature 1/m; v m/s; a_t, a_r m/s^2;
    j_t, j_r m/s^3.
    """

    t: Any
    s: Any
    x: Any
    y: Any
    heading: Any
    curvature: Any
    v: Any
    a_t: Any
    a_r: Any
    j_t: Any
    j_r: Any


def _split_path(path) -> tuple[Path, SampledPath | None]:
    """The geometry a trajectory evaluates, and the samples it was timed on."""
    sampled = None
    if isinstance(path, SampledPath):
        sampled, path = path, path.path
        if path is None:
            raise ArgumentError(
                "a SampledPath without its Path (path=None) has no geometry to build a "
                "Trajectory on; time such samples with mintraj.travel_time"
            )
    if not (isinstance(path, Path) or (hasattr(path, "evaluate") and hasattr(path, "length"))):
        raise ArgumentError(
            f"path must be a mintraj Path or SampledPath (or a geometry with length and "
            f"evaluate(s)), got {type(path).__name__}"
        )
    return path, sampled


class Trajectory:
    """A motion along a path: arc length as a function of time.

    Parameters
    ----------
    path : Path or SampledPath
        The geometry.  A SampledPath stands for the Path it was sampled from
        (``.path``, then :attr:`path`) and is kept as :attr:`sampled_path`.
    t : array_like, shape (N,)
        Knot times, s; ``t[0] == 0``, strictly increasing, N >= 2.
    s : array_like, shape (N,)
        Arc length at the knots, m; non-decreasing.
    v : array_like, shape (N,)
        Speed at the knots, m/s (>= 0).
    a_t : array_like, shape (N,)
        Tangential acceleration at the knots, m/s^2.
    limits : Limits, optional
        The limits the motion was planned for; used for ``accel_active``,
        ``jerk_active`` and plots.

    Notes
    -----
    Construction only validates and stores the arrays (O(N), no geometry is
    evaluated), so optimisers can build many; ``duration`` is then free.
    Geometry-dependent arrays are computed on first access.

    Attributes
    ----------
    path : Path
        The path the motion follows (for a profile: the one given to
        :func:`mintraj.min_time_profile`, or the Path of a SampledPath given).
    sampled_path : SampledPath or None
        The samples the speed profile was computed on (None for a Trajectory
        built on a Path from knots directly).
    t, s, v, a_t : numpy.ndarray
        The knots.
    x, y, heading, curvature : numpy.ndarray
        Geometry at the knots (m, m, rad, 1/m).
    a_r : numpy.ndarray
        Radial acceleration v^2 kappa, m/s^2.
    j_t, j_r : numpy.ndarray
        Tangential and radial jerk, m/s^3: j_t = d2v/dt2 - v^3 kappa^2,
        j_r = 3 v a_t kappa + v^3 dkappa/ds, evaluated just after each knot
        (just before the last one).
    info : mintraj.profile.diagnostics.ProfileInfo or None
        What :func:`mintraj.min_time_profile` did (samples, passes, repairs,
        optimisation stage, the proof's bounds); None for a Trajectory built
        from knots directly.
    """

    def __init__(
        self,
        path,
        t: ArrayLike,
        s: ArrayLike,
        v: ArrayLike,
        a_t: ArrayLike,
        limits: Limits | None = None,
        *,
        _source: "Trajectory | None" = None,
    ) -> None:
        if limits is not None and not isinstance(limits, Limits):
            raise ArgumentError(f"limits must be a mintraj.Limits or None, got "
                                f"{type(limits).__name__}")
        arrays = []
        for name, arr in (("t", t), ("s", s), ("v", v), ("a_t", a_t)):
            try:
                a = np.array(arr, dtype=float)
            except (TypeError, ValueError):
                raise ArgumentError(f"trajectory array {name} must hold numbers, got "
                                    f"{arr!r:.60}") from None
            if a.ndim != 1:
                raise MintrajError(f"trajectory array {name} must be 1-D, got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                raise MintrajError(f"trajectory array {name} has a non-finite value")
            a.setflags(write=False)
            arrays.append(a)
        t_, s_, v_, a_ = arrays
        n = t_.shape[0]
        if n < 2 or any(x.shape[0] != n for x in arrays):
            raise MintrajError(
                f"trajectory needs at least 2 knots and arrays of equal length, got "
                f"{[x.shape[0] for x in arrays]}"
            )
        if t_[0] != 0.0:
            raise MintrajError(f"trajectory must start at t = 0, got t[0] = {t_[0]!r}")
        dt = np.diff(t_)
        if np.any(dt <= 0.0):
            k = int(np.argmax(dt <= 0.0))
            raise MintrajError(f"knot times must increase strictly; t[{k + 1}] = {t_[k + 1]!r} s")
        if np.any(np.diff(s_) < 0.0):
            k = int(np.argmax(np.diff(s_) < 0.0))
            raise MintrajError(f"arc length must not decrease; s[{k + 1}] = {s_[k + 1]!r} m")
        if np.any(v_ < 0.0):
            k = int(np.argmax(v_ < 0.0))
            raise MintrajError(f"speed must be >= 0; v[{k}] = {v_[k]!r} m/s")
        self._path, self._sampled = _split_path(path)
        self._t, self._s, self._v, self._a = t_, s_, v_, a_
        self.limits = limits
        self._source = _source
        self._cubic = False
        self.info = None
        self._cache: dict[str, np.ndarray] = {}

    @classmethod
    def _from_kernel(cls, sampled: SampledPath, t, s, v, a_t, limits,
                     info=None) -> "Trajectory":
        """A Trajectory from the profile kernels' knots (float64 arrays that
        the kernels and the verification already hold to every invariant the
        constructor checks): skips the checks, which cost as much as a
        quarter of a thousand-sample profile."""
        self = cls.__new__(cls)
        for a in (t, s, v, a_t):
            a.setflags(write=False)
        self._path, self._sampled = _split_path(sampled)
        self._t, self._s, self._v, self._a = t, s, v, a_t
        self.limits = limits
        self._source = None
        self._cubic = True
        self.info = info
        self._cache = {}
        return self

    # ----------------------------------------------------------- basics
    @property
    def path(self) -> Path:
        """The path the motion follows (a Path, however the profile was given it)."""
        return self._path

    @property
    def sampled_path(self) -> SampledPath | None:
        """The samples the speed profile was computed on, or None."""
        return self._sampled

    @property
    def duration(self) -> float:
        """Travel time, s."""
        return float(self._t[-1])

    @property
    def length(self) -> float:
        """Arc length travelled, m."""
        return float(self._s[-1] - self._s[0])

    def __len__(self) -> int:
        return int(self._t.shape[0])

    def __repr__(self) -> str:
        return f"Trajectory(duration={self.duration:.6g} s, knots={len(self)})"

    t = property(lambda self: self._t, doc="Knot times, s.")
    s = property(lambda self: self._s, doc="Arc length at the knots, m.")
    v = property(lambda self: self._v, doc="Speed at the knots, m/s.")
    a_t = property(lambda self: self._a, doc="Tangential acceleration at the knots, m/s^2.")

    # --------------------------------------------------- interpolation
    def _coefficients(self):
        c = self._cache.get("coef")
        if c is None:
            t, s, v, a = self._t, self._s, self._v, self._a
            h = np.diff(t)
            d = s[1:] - s[:-1] - v[:-1] * h - 0.5 * a[:-1] * h * h
            dv = (v[1:] - v[:-1] - a[:-1] * h) * h
            da = (a[1:] - a[:-1]) * h * h
            c3 = 10.0 * d - 4.0 * dv + 0.5 * da
            c4 = -15.0 * d + 7.0 * dv - da
            c5 = 6.0 * d - 3.0 * dv + 0.5 * da
            c = (h, c3, c4, c5)
            self._cache["coef"] = c
        return c

    def _kinematics(self, tq: np.ndarray, right: bool = True):
        """s, v, a, d2v/dt2 at times tq (clipped to [0, duration])."""
        t, s, v, a = self._t, self._s, self._v, self._a
        tq = np.clip(tq, 0.0, self.duration)
        side = "right" if right else "left"
        k = np.clip(np.searchsorted(t, tq, side=side) - 1, 0, len(t) - 2)
        if self._cubic:
            tau = tq - t[k]
            u = (a[k + 1] - a[k]) / (t[k + 1] - t[k])
            # the constant-jerk piece of profile._kernels._advance, over arrays
            sq = s[k] + tau * (v[k] + tau * (0.5 * a[k] + tau * u / 6.0))
            vq = v[k] + tau * (a[k] + 0.5 * u * tau)
            aq = a[k] + u * tau
            return sq, np.maximum(vq, 0.0), aq, u
        h, c3, c4, c5 = self._coefficients()
        hk = h[k]
        x = (tq - t[k]) / hk
        C3, C4, C5 = c3[k], c4[k], c5[k]
        sq = s[k] + (v[k] * hk + 0.5 * a[k] * hk * hk * x) * x + ((C5 * x + C4) * x + C3) * x**3
        vq = v[k] + a[k] * hk * x + ((5.0 * C5 * x + 4.0 * C4) * x + 3.0 * C3) * x * x / hk
        aq = a[k] + ((20.0 * C5 * x + 12.0 * C4) * x + 6.0 * C3) * x / (hk * hk)
        uq = ((60.0 * C5 * x + 24.0 * C4) * x + 6.0 * C3) / (hk**3)
        return sq, np.maximum(vq, 0.0), aq, uq

    def time_at_arc_length(self, s: float) -> float:
        """The time at which the motion reaches arc length `s` (m, as in
        :attr:`s`), s: bisection between the knots, to 1e-13 x max(1, t) s.

        Raises
        ------
        ArgumentError
            If `s` is not finite or lies outside [s[0], s[-1]].
        """
        length = as_finite(s, "s")
        s_k, t_k = self._s, self._t
        if not (s_k[0] <= length <= s_k[-1]):
            raise ArgumentError(f"s must lie in [{s_k[0]!r}, {s_k[-1]!r}] m, got {length!r}")
        k = int(np.searchsorted(s_k, length))
        lo, hi = float(t_k[max(k - 1, 0)]), float(t_k[min(k, len(t_k) - 1)])
        while hi - lo > 1e-13 * max(1.0, hi):
            mid = 0.5 * (lo + hi)
            if float(np.asarray(self.at_time(mid).s)) < length:
                lo = mid
            else:
                hi = mid
        return hi

    def at_time(self, t: ArrayLike, *, extrapolate: str = "raise") -> TrajectoryState:
        """The motion at time(s) `t`, s.

        Parameters
        ----------
        t : float or array_like
            Times, s, in [0, duration].  Times past an end by less than
            1e-9 x max(1, duration) s (rounding of a time grid) count as the end.
        extrapolate : {"raise", "clamp"}
            What a time outside [0, duration] means: an error (default), or
            the state at the nearer end ("clamp": the start state before 0,
            the final state after `duration`, with the same speed and
            acceleration; it is not a motion that continues).

        Returns
        -------
        TrajectoryState
            Floats for a scalar `t`, arrays otherwise.

        Raises
        ------
        MintrajError
            If a time is not finite, or outside [0, duration] with
            ``extrapolate="raise"``.
        """
        if extrapolate not in ("raise", "clamp"):
            raise ArgumentError(f"extrapolate must be 'raise' or 'clamp', got {extrapolate!r}")
        try:
            tq = np.asarray(t, dtype=float)
        except (TypeError, ValueError):
            raise ArgumentError(f"at_time: times must be numbers, got {t!r:.60}") from None
        scalar = tq.ndim == 0
        tq1 = np.atleast_1d(tq)
        if not np.all(np.isfinite(tq1)):
            raise MintrajError("at_time: times must be finite")
        if extrapolate == "raise" and tq1.size:
            tol = 1e-9 * max(1.0, self.duration)
            lo, hi = float(tq1.min()), float(tq1.max())
            if lo < -tol or hi > self.duration + tol:
                bad = lo if lo < -tol else hi
                raise MintrajError(
                    f"at_time: t = {bad!r} s is outside the trajectory [0, {self.duration!r}] s "
                    f"(pass extrapolate='clamp' for the end states)"
                )
        if self._source is not None:
            return self._source.at_time(t, extrapolate="clamp")
        sq, vq, aq, uq = self._kinematics(tq1)
        x, y, hd, k, dk = self._path.evaluate(np.clip(sq, 0.0, None))
        st = _state(np.clip(tq1, 0.0, self.duration), sq, x, y, hd, k, dk, vq, aq, uq)
        if scalar:
            return TrajectoryState(*(float(getattr(st, f)[0]) for f in st.__dataclass_fields__))
        return st

    def sample(self, dt: float) -> "Trajectory":
        """The same motion with knots on a uniform time grid.

        Parameters
        ----------
        dt : float
            Time step, s (> 0).  The final knot is at `duration` (the last
            step may be shorter).

        Returns
        -------
        Trajectory
            Its arrays are on the grid; evaluating it between grid points
            still gives the original (exact) motion.
        """
        dt = as_positive(dt, "time step dt")
        T = self.duration
        n = int(math.floor(T / dt + 1e-9))
        if n > 50_000_000:
            raise MintrajError(f"time step dt = {dt!r} s gives more than 50 million samples")
        tg = np.arange(n + 1) * dt
        if T - tg[-1] > 1e-9 * max(1.0, T):
            tg = np.append(tg, T)
        else:
            tg[-1] = T
        src = self._source if self._source is not None else self
        sq, vq, aq, _ = src._kinematics(tg)
        sq = np.maximum.accumulate(sq)
        out = Trajectory(self._path, tg, sq, vq, aq, self.limits, _source=src)
        out._sampled = self._sampled
        out.info = self.info
        return out

    # ------------------------------------------------------ knot arrays
    def _state_at_knots(self) -> TrajectoryState:
        st = self._cache.get("state")
        if st is None:
            src = self._source if self._source is not None else self
            t = self._t
            if src is self:
                _, _, _, u = self._kinematics(t, right=True)
                if len(t) > 1:
                    _, _, _, ul = self._kinematics(t[-1:], right=False)
                    u = u.copy()
                    u[-1] = ul[0]
            else:
                _, _, _, u = src._kinematics(t, right=True)
            x, y, hd, k, dk = self._path.evaluate(np.clip(self._s, 0.0, None))
            st = _state(t, self._s, x, y, hd, k, dk, self._v, self._a, u)
            self._cache["state"] = st
        return st

    x = property(lambda self: self._state_at_knots().x, doc="x at the knots, m.")
    y = property(lambda self: self._state_at_knots().y, doc="y at the knots, m.")
    heading = property(lambda self: self._state_at_knots().heading, doc="Heading, rad.")
    curvature = property(lambda self: self._state_at_knots().curvature, doc="Curvature, 1/m.")
    a_r = property(lambda self: self._state_at_knots().a_r, doc="Radial acceleration, m/s^2.")
    j_t = property(lambda self: self._state_at_knots().j_t, doc="Tangential jerk, m/s^3.")
    j_r = property(lambda self: self._state_at_knots().j_r, doc="Radial jerk, m/s^3.")

    def _require_limits(self, limits):
        lim = limits if limits is not None else self.limits
        if lim is None:
            raise ArgumentError("this trajectory has no limits; pass limits=")
        if not isinstance(lim, Limits):
            raise ArgumentError(f"limits must be a mintraj.Limits, got {type(lim).__name__}")
        return lim

    def accel_ellipse(self, limits=None) -> np.ndarray:
        """sqrt((a_R/a_Rmax)^2 + (a_T/a_Tmax)^2) at the knots (1 = at the limit)."""
        lim = self._require_limits(limits)
        return np.hypot(self.a_r / lim.a_r_max, self._a / lim.a_t_max)

    def jerk_ellipse(self, limits=None) -> np.ndarray:
        """sqrt((j_R/j_Rmax)^2 + (j_T/j_Tmax)^2) at the knots (1 = at the limit)."""
        lim = self._require_limits(limits)
        return np.hypot(self.j_r / lim.j_r_max, self.j_t / lim.j_t_max)

    @property
    def accel_active(self) -> np.ndarray:
        """True at knots where the acceleration ellipse value is within 1 % of 1."""
        return self.accel_ellipse() >= ACTIVE_LEVEL

    @property
    def jerk_active(self) -> np.ndarray:
        """True at knots where the jerk ellipse value is within 1 % of 1."""
        return self.jerk_ellipse() >= ACTIVE_LEVEL

    # ------------------------------------------------------------ export
    def to_csv(self, file: str | PathLike[str], dt: float | None = None) -> None:
        """Write the motion as CSV, atomically.

        Parameters
        ----------
        file : path-like
            Output file.  Header ``t,s,x,y,heading,curvature,v,a_t,a_r,j_t,j_r``
            (SI units: s, m, m, m, rad, 1/m, m/s, m/s^2, m/s^2, m/s^3, m/s^3),
            every value written with full precision (``repr``).
        dt : float, optional
            Resample on a uniform time grid first (s); default: the knots.
        """
        traj = self.sample(dt) if dt is not None else self
        st = traj._state_at_knots()
        cols = [st.t, st.s, st.x, st.y, st.heading, st.curvature, st.v, st.a_t, st.a_r,
                st.j_t, st.j_r]
        with atomic_write(file, "w", encoding="utf-8", newline="") as fh:
            fh.write(CSV_HEADER + "\n")
            for row in zip(*(c.tolist() for c in cols)):
                fh.write(",".join(map(repr, row)) + "\n")


def _state(t, s, x, y, hd, k, dk, v, a, u) -> TrajectoryState:
    v3 = v * v * v
    return TrajectoryState(
        t=t, s=s, x=x, y=y, heading=hd, curvature=k, v=v, a_t=a,
        a_r=v * v * k, j_t=u - v3 * k * k, j_r=3.0 * v * a * k + v3 * dk,
    )
