"""Reference laps for the racetrack study: a free-form lap and TUM's minimum-curvature line.

Free-form lap.  A quintic spline through points on the normals of the
smoothed centerline, one every `spacing` metres: ``Q_k = c_k + w_k n_k``
(n_k pointing right; the lateral offsets w_k).  The offsets are optimised
for the lap time with SLSQP, forward finite differences over every offset (no grouping, no
approximation of the gradient), the corridor clearance of the curve (sampled
every 2 cm against the whole corridor) as constraints.  The objective is
mintraj's own speed profile under the same limits and the same start as the
mintraj run it is compared with: a standing start from rest at the centre of
the start line, along it with kappa = 0 (the spline's end conditions), and
a free point on the end line for open tracks; a flying lap
for closed ones (periodic spline, timed as in
:mod:`mintraj.scenarios.racetrack.lap`).  The spline's spans are converted exactly to quintic
Beziers (C4 joints), so the result is a mintraj Path and is timed and
checked exactly as mintraj's laps are.

Minimum-curvature line.  ``trajectory_planning_helpers.opt_min_curv`` (TUM
FTM) on the track's own points and widths (vehicle width twice the margin
plus 2 cm), the raceline points interpolated by a quintic B-spline through
them and timed the same way.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline
from scipy.optimize import minimize

from mintraj.errors import MintrajError
from mintraj.geometry import Path, QuinticBezier
from mintraj.profile import min_time_profile
from mintraj.scenarios.racetrack.lap import flying_lap
from mintraj.scenarios.racetrack.segmentation import smooth_centerline

_TO_BERNSTEIN = np.array([[math.comb(j, k) / math.comb(5, k) if k <= j else 0.0
                           for k in range(6)] for j in range(6)])


def spline_to_path(spl: BSpline, u0: float, u1: float) -> Path:
    """The quintic spline `spl` on [u0, u1] as a Path of quintic Beziers, one per span."""
    knots = np.unique(spl.t[(spl.t >= u0) & (spl.t <= u1)])
    segs = []
    for a, b in zip(knots[:-1], knots[1:]):
        h = b - a
        c = np.array([spl(a, nu=k) * h**k / math.factorial(k) for k in range(6)])
        segs.append(QuinticBezier(_TO_BERNSTEIN @ c))
    return Path(segs, check=True)


class FreeForm:
    """The free-form lap's parametrisation on a track (see the module notes)."""

    def __init__(self, track, margin: float, spacing: float):
        cl = smooth_centerline(track)
        self.track, self.closed, self.margin = track, track.closed, margin
        length = float(cl.s[-1])
        m = max(8, int(round(length / spacing)))
        if self.closed:
            s = np.linspace(0.0, length, m + 1)[:-1]
        else:
            s = np.linspace(0.0, length, m)
        self.c = np.column_stack([np.interp(s, cl.s, cl.points[:, 0]),
                                  np.interp(s, cl.s, cl.points[:, 1])])
        hd = np.interp(s, cl.s, cl.heading)
        self.n = np.column_stack([np.sin(hd), -np.cos(hd)])
        if not self.closed:
            t = track.tangents
            self.c[0], self.c[-1] = track.centerline[0], track.centerline[-1]
            self.n[0] = [t[0, 1], -t[0, 0]]
            self.n[-1] = [t[-1, 1], -t[-1, 0]]
            self.t0 = t[0].copy()
        wr = np.interp(s, cl.s, cl.w_right) - margin
        wl = np.interp(s, cl.s, cl.w_left) - margin
        self.lo, self.hi = -0.98 * wl, 0.98 * wr
        self.free = np.ones(len(s), dtype=bool)
        if not self.closed:
            self.free[0] = False  # the centre of the start line
        self.m = len(s)

    def path(self, w_free: np.ndarray) -> Path:
        """The quintic spline through the points ``c_k + w_k n_k`` (chord-length
        parameter; periodic on a closed track; on an open one it leaves the
        start along the track with kappa = 0 and ends with zero second and
        third derivatives)."""
        w = np.zeros(self.m)
        w[self.free] = w_free
        q = self.c + w[:, None] * self.n
        return interpolate_line(q, self.closed, start_tangent=None if self.closed else self.t0)


def _clearance_slacks(track, path: Path, margin: float, chunks_per_segment: int = 1) -> np.ndarray:
    out = []
    for sg in path.segments:
        pts = sg.curve(np.linspace(0.0, 1.0, max(8, int(math.ceil(sg.length / 0.02)) + 1)))
        out.append(track.clearance(pts).min() - margin - 0.002)
    return np.array(out)


def time_lap(path: Path, limits, *, closed: bool, ds: float) -> float:
    """Lap time of `path`: a flying lap (closed, as mintraj times it) or from rest to rest."""
    if not closed:
        return float(min_time_profile(path, limits, ds=ds, polish=False).duration)
    lap, _, _ = flying_lap(path.segments, limits, ds=ds)
    return float(lap.duration)


def optimize_freeform(track, limits, *, margin: float, spacing: float, ds: float,
                      w0: np.ndarray | None = None, max_iter: int = 25,
                      eps: float = 1e-3) -> tuple[Path, dict]:
    """Optimise the free-form lap (see the module notes); returns its path and a report."""
    ff = FreeForm(track, margin, spacing)
    x = np.zeros(ff.m)[ff.free] if w0 is None else np.clip(w0, ff.lo, ff.hi)[ff.free]
    lo, hi = ff.lo[ff.free], ff.hi[ff.free]
    t_begin = time.perf_counter()
    n_eval = 0
    info = {}
    for _ in range(1):
        cache = {}

        def ev(xv):
            nonlocal n_eval
            key = xv.tobytes()
            if key not in cache:
                n_eval += 1
                try:
                    p = ff.path(xv)
                    cache[key] = (time_lap(p, limits, closed=ff.closed, ds=ds),
                                  _clearance_slacks(track, p, margin))
                except MintrajError:
                    cache[key] = (1e3, -np.ones(len(cache[next(iter(cache))][1]) if cache else 1))
            return cache[key]

        t0 = ev(x)[0]
        res = minimize(lambda xv: ev(xv)[0] / t0, x, method="SLSQP",
                       bounds=list(zip(lo, hi)),
                       constraints=[{"type": "ineq", "fun": lambda xv: ev(xv)[1]}],
                       options={"maxiter": max_iter, "ftol": 1e-6, "eps": eps})
        feas = [(t, k) for k, (t, sl) in cache.items() if sl.min() >= 0.0]
        if feas:
            x = np.frombuffer(min(feas)[1]).copy()
        info = {"message": str(res.message), "iterations": int(res.nit)}
    path = ff.path(x)
    info.update(n_eval=n_eval, runtime_s=time.perf_counter() - t_begin,
                offsets=np.where(ff.free, 0.0, 0.0))
    w = np.zeros(ff.m)
    w[ff.free] = x
    info["offsets"] = w
    return path, info


def offsets_of(track, margin: float, spacing: float, points: np.ndarray) -> np.ndarray:
    """Offsets w_k of the free-form parametrisation nearest to a line through `points`."""
    ff = FreeForm(track, margin, spacing)
    reach = 1.5 * float(np.max(track.w_right + track.w_left))
    w = np.empty(ff.m)
    for k in range(ff.m):
        d = points - ff.c[k]
        along = np.abs(d @ np.array([ff.n[k, 1], -ff.n[k, 0]]))
        along[np.hypot(*d.T) > reach] = np.inf  # other stretches of the track
        j = int(np.argmin(along))
        w[k] = float(d[j] @ ff.n[k])
    w[~ff.free] = 0.0
    return np.clip(w, ff.lo, ff.hi)


def min_curvature_line(track, margin: float) -> tuple[Path, dict]:
    """TUM's minimum-curvature line (trajectory-planning-helpers), as a Path."""
    import trajectory_planning_helpers as tph

    # the reference line resampled every 0.3 track widths (TUM resample theirs
    # to a few metres for cars: the QP's linearisation wants steps of the
    # width's order, not the 5 cm of a robot track's points)
    c = track.centerline
    if track.closed:
        c = np.vstack([c, c[:1]])
    u = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(c, axis=0).T))])
    step = 0.3 * float(np.mean(track.w_right + track.w_left))
    n = max(8, int(round(u[-1] / step)))
    us = np.linspace(0.0, u[-1], n + 1)
    if track.closed:
        us = us[:-1]
    wr = np.interp(us, u, np.append(track.w_right, track.w_right[0]) if track.closed else track.w_right)
    wl = np.interp(us, u, np.append(track.w_left, track.w_left[0]) if track.closed else track.w_left)
    ref = np.column_stack([np.interp(us, u, c[:, 0]), np.interp(us, u, c[:, 1]), wr, wl])
    t_begin = time.perf_counter()
    if track.closed:
        pts = np.vstack([ref[:, :2], ref[:1, :2]])
        _, _, A, normvec = tph.calc_splines.calc_splines(path=pts)
        alpha, _ = tph.opt_min_curv.opt_min_curv(reftrack=ref, normvectors=normvec, A=A,
                                                 kappa_bound=10.0, w_veh=2.0 * margin + 0.02,
                                                 print_debug=False, closed=True)
    else:
        t = track.tangents
        psi_s = math.atan2(t[0, 1], t[0, 0]) - math.pi / 2
        psi_e = math.atan2(t[-1, 1], t[-1, 0]) - math.pi / 2
        _, _, A, normvec = tph.calc_splines.calc_splines(path=ref[:, :2], psi_s=psi_s,
                                                         psi_e=psi_e)
        # one spline (and normal) per interval: the last point gets the track's
        # own normal there, oriented like the others
        last = track.right_normals[-1]
        normvec = np.vstack([normvec, last if last @ normvec[-1] > 0 else -last])
        alpha, _ = tph.opt_min_curv.opt_min_curv(reftrack=ref, normvectors=normvec, A=A,
                                                 kappa_bound=10.0, w_veh=2.0 * margin + 0.02,
                                                 print_debug=False, closed=False,
                                                 psi_s=psi_s, psi_e=psi_e)
    line = ref[:, :2] + normvec * alpha[:, None]
    runtime = time.perf_counter() - t_begin
    return interpolate_line(line, track.closed), {"runtime_s": runtime}


def interpolate_line(points: np.ndarray, closed: bool,
                     start_tangent: np.ndarray | None = None) -> Path:
    """A quintic spline through `points` (chord-length parameter), as a Path:
    periodic when `closed`; on an open line with a `start_tangent` (unit) it
    leaves the first point along it with kappa = 0 and ends straight (zero
    second and third derivatives), as the laps start; else not-a-knot."""
    if closed:
        pts = np.vstack([points, points[:1]])
        bc = "periodic"
    else:
        pts = points
        bc = None if start_tangent is None else (
            [(1, np.asarray(start_tangent)), (2, np.zeros(2))],
            [(2, np.zeros(2)), (3, np.zeros(2))])
    u = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    spl = make_interp_spline(u, pts, k=5, bc_type=bc)
    return spline_to_path(spl, 0.0, float(u[-1]))
