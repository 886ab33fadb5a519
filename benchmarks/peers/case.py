"""The benchmark inputs: one sampled path and one set of limits, shared by every solver.

Every peer receives the *same* arrays (arc length s, curvature kappa, dkappa/ds,
and x, y where a peer wants them), so that differences in time and in travel
time come from the solvers and not from their inputs.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np


@dataclasses.dataclass(frozen=True)
class BenchLimits:
    """Limits in SI units (m/s, m/s^2, m/s^3), named as in mintraj.Limits."""

    v_max: float
    a_r_max: float
    a_t_max: float
    j_r_max: float
    j_t_max: float

    def replace(self, **changes: float) -> "BenchLimits":
        return dataclasses.replace(self, **changes)

    def describe(self) -> str:
        return (
            f"v_max={self.v_max:g} m/s, a_Rmax={self.a_r_max:g}, a_Tmax={self.a_t_max:g} m/s^2, "
            f"j_Rmax={self.j_r_max:g}, j_Tmax={self.j_t_max:g} m/s^3"
        )


# The paper's racetrack limits (paper section 7, figures 6-11).
PAPER_LIMITS = BenchLimits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)


@dataclasses.dataclass(frozen=True)
class Case:
    """A sampled path: arrays of shape (N,), SI units, curvature positive to the left.

    ``sampled`` is the mintraj SampledPath the arrays came from (None for the
    analytic fallback path, which mintraj cannot take until mintraj.geometry exists).
    """

    name: str
    description: str
    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    kappa: np.ndarray
    dkappa: np.ndarray
    sampled: object = None

    @property
    def n(self) -> int:
        return int(self.s.size)

    @property
    def length(self) -> float:
        return float(self.s[-1] - self.s[0])

    @property
    def is_line(self) -> bool:
        return bool(np.all(self.kappa == 0.0))


def _check_arrays(s, x, y, kappa, dkappa) -> None:
    for name, arr in (("s", s), ("x", x), ("y", y), ("kappa", kappa), ("dkappa", dkappa)):
        if arr.shape != s.shape or not np.all(np.isfinite(arr)):
            raise ValueError(f"benchmark path array {name} is malformed (shape {arr.shape})")
    if np.any(np.diff(s) <= 0.0):
        raise ValueError("benchmark path arc lengths s are not strictly increasing")


class AnalyticSCurve:
    """Planar curve with kappa(s) = k sin(w s), heading(s) = k/w (1 - cos(w s)), from (0, 0).

    evaluate(s) follows mintraj's Path.evaluate contract, with positions integrated
    by 8-point Gauss-Legendre on a fine grid (error ~1e-15 m), so mintraj's
    Trajectory and its finite-difference verification can use it.
    """

    _GL_X, _GL_W = np.polynomial.legendre.leggauss(8)

    def __init__(self, length: float, period: float, kappa_max: float) -> None:
        self.length = float(length)
        self.k = float(kappa_max)
        self.w = 2.0 * math.pi / float(period)
        self._grid = np.linspace(0.0, self.length, 4097)
        gx, gy = self._integrate(self._grid[:-1], self._grid[1:])
        self._X = np.concatenate(([0.0], np.cumsum(gx)))
        self._Y = np.concatenate(([0.0], np.cumsum(gy)))
        self.segments = [self]

    def heading(self, s):
        return self.k / self.w * (1.0 - np.cos(self.w * s))

    def _integrate(self, a, b):
        half = 0.5 * (b - a)
        mid = 0.5 * (b + a)
        nodes = mid[:, None] + half[:, None] * self._GL_X[None, :]
        h = self.heading(nodes)
        return ((np.cos(h) * self._GL_W).sum(axis=1) * half,
                (np.sin(h) * self._GL_W).sum(axis=1) * half)

    def evaluate(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=np.float64))
        k = np.clip(np.searchsorted(self._grid, s, side="right") - 1, 0, self._grid.size - 2)
        dx, dy = self._integrate(self._grid[k], s)
        x = self._X[k] + dx
        y = self._Y[k] + dy
        h = self.heading(s)
        heading = np.arctan2(np.sin(h), np.cos(h))
        kappa = self.k * np.sin(self.w * s)
        dkappa = self.k * self.w * np.cos(self.w * s)
        return x, y, heading, kappa, dkappa


def analytic_s_curve(n: int = 1000, length: float = 10.0, period: float = 5.0,
                     kappa_max: float = 1.0) -> Case:
    """S-curve with kappa(s) = kappa_max sin(2 pi s / period): smooth (C-infinity) curvature.

    Radius down to 1 m, so the radial acceleration limit is active
    (v = sqrt(1.6) = 1.26 m/s < v_max), and |dkappa/ds| up to
    2 pi / period = 1.26 1/m^2. When mintraj.geometry exists the case carries a
    mintraj SampledPath built on AnalyticSCurve, so mintraj runs on it too.
    """
    geo = AnalyticSCurve(length, period, kappa_max)
    s = np.linspace(0.0, length, n)
    x, y, heading, kappa, dkappa = geo.evaluate(s)
    _check_arrays(s, x, y, kappa, dkappa)
    sampled = None
    try:
        from mintraj.geometry import SampledPath

        sampled = SampledPath(s=s, x=x, y=y, heading=heading, curvature=kappa,
                              dcurvature=dkappa, joint_indices=np.array([0, n - 1]), path=geo)
    except ImportError:
        pass
    return Case("analytic S-curve", f"analytic S-curve, kappa = {kappa_max:g} sin(2 pi s/{period:g}), "
                f"L = {length:g} m, {n} uniform samples", s, x, y, kappa, dkappa, sampled)


def sample_to_n(path, n: int):
    """Sample a mintraj Path with the largest ds giving at least n samples (joints kept)."""
    length = float(path.length)
    nseg = len(path.segments)

    def count(ds: float) -> int:
        return int(path.sample(ds).s.size)

    lo = length / (n * 2.0)              # surely >= n samples
    hi = length / max(n - 1 - nseg, 1)   # surely <= n samples
    if count(hi) >= n:
        lo = hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if count(mid) >= n:
            lo = mid
        else:
            hi = mid
    return path.sample(lo)


def case_from_path(path, name: str, description: str, n: int = 1000) -> Case:
    sp = sample_to_n(path, n)
    s = np.asarray(sp.s, dtype=np.float64)
    arrays = [np.ascontiguousarray(a, dtype=np.float64)
              for a in (s, sp.x, sp.y, sp.curvature, sp.dcurvature)]
    _check_arrays(*arrays)
    return Case(name, f"{description}, L = {float(path.length):.4g} m, {s.size} samples",
                *arrays, sp)


def demo_case(n: int = 1000) -> Case:
    from mintraj.geometry import demo_path

    return case_from_path(demo_path(), "demo path", "mintraj.geometry.demo_path() "
                          "(lines + quintic Beziers)", n)


def json_case(file: str, n: int = 1000) -> Case:
    from mintraj.geometry import Path

    return case_from_path(Path.from_json(file), file, f"path file {file}", n)


def line_case(length: float, n: int = 1000) -> Case:
    """Straight line along +x; through mintraj.geometry when it exists."""
    try:
        from mintraj.geometry import Line, Path
    except ImportError:
        s = np.linspace(0.0, length, n)
        z = np.zeros(n)
        return Case(f"line {length:g} m", f"straight line, L = {length:g} m, {n} samples",
                    s, s.copy(), z, z.copy(), z.copy(), None)
    path = Path([Line(np.array([0.0, 0.0]), np.array([length, 0.0]))])
    return case_from_path(path, f"line {length:g} m", "straight line", n)


def geometry_available() -> bool:
    try:
        import mintraj.geometry as g

        return hasattr(g, "Path") and hasattr(g, "demo_path")
    except ImportError:
        return False


def curved_case(kind: str = "auto", n: int = 1000) -> Case:
    """kind: 'auto' (demo path if mintraj.geometry exists, else analytic), 'demo',
    'analytic', or a path JSON file name."""
    if kind == "analytic":
        return analytic_s_curve(n)
    if kind == "demo":
        return demo_case(n)
    if kind == "auto":
        return demo_case(n) if geometry_available() else analytic_s_curve(n)
    return json_case(kind, n)
