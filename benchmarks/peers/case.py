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


def analytic_s_curve(n: int = 1000, length: float = 10.0, period: float = 5.0,
                     kappa_max: float = 1.0) -> Case:
    """S-curve with kappa(s) = kappa_max sin(2 pi s / period): smooth (C-infinity) curvature.

    Used before mintraj.geometry exists. Radius down to 1 m, so the radial
    acceleration limit is active (v = sqrt(1.6) = 1.26 m/s < v_max), and
    |dkappa/ds| up to 2 pi / period = 1.26 1/m^2.
    """
    s = np.linspace(0.0, length, n)
    w = 2.0 * math.pi / period
    kappa = kappa_max * np.sin(w * s)
    dkappa = kappa_max * w * np.cos(w * s)
    # heading in closed form; positions by trapezoidal integration on a finer grid
    fine = 16
    sf = np.linspace(0.0, length, (n - 1) * fine + 1)
    hf = kappa_max / w * (1.0 - np.cos(w * sf))
    dsf = np.diff(sf)
    xf = np.concatenate(([0.0], np.cumsum(0.5 * dsf * (np.cos(hf[1:]) + np.cos(hf[:-1])))))
    yf = np.concatenate(([0.0], np.cumsum(0.5 * dsf * (np.sin(hf[1:]) + np.sin(hf[:-1])))))
    x, y = xf[::fine], yf[::fine]
    _check_arrays(s, x, y, kappa, dkappa)
    return Case("analytic S-curve", f"analytic S-curve, kappa = {kappa_max:g} sin(2 pi s/{period:g}), "
                f"L = {length:g} m, {n} uniform samples", s, x, y, kappa, dkappa, None)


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
