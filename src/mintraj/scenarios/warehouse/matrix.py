"""The travel-time matrix of a floor: every ordered pair of stations, per load, on Dask.

1. The lane graph (:mod:`.lanegraph`) and its distinct turn geometries; each
   geometry is optimised once per load (:func:`~.corner.optimise_corner`),
   one Dask task each.
2. The turn cache (the optimised curves of every turn site) and the routing
   graphs are put on the workers once (``Client.scatter(..., broadcast=True)``).
3. The legs (from, to, load) are timed in chunks, one task a chunk.  A leg
   starts and ends at rest at its stations and does not stop at junctions,
   so its time is not a sum over edges: the routes are enumerated by driven
   length (Yen's k shortest simple paths, networkx) and each is timed with
   :func:`mintraj.min_time_profile` on its whole G2 path; the enumeration
   stops after `k` routes, or as soon as the next route is so long that even
   a straight line of its length, rest to rest under v_max, a_t_max and
   j_t_max alone, takes longer than the best time found (a lower bound of
   every path of that length: the elliptic limits only slow it further).
4. Every winning leg is verified, and a leg that fails is an error
   (:class:`LegVerificationError`), never a quiet result: its profile's own
   values at the knots (speed, acceleration and jerk ellipses), the
   finite-difference check :func:`mintraj.check_trajectory` at 1 ms, and the
   clearance to every rack and wall sampled every 5 mm of arc length.

Every leg depends on its inputs only, so the matrix is the same to the bit
whatever the number of workers, the chunking or the scheduler.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import time
from dataclasses import asdict, dataclass, field
from typing import Callable, Sequence

import numpy as np

from ...errors import MintrajError
from ...limits import Limits
from .corner import CornerTurn, optimise_corner
from .floor import CLEARANCE_TOL, FloorPlan, obstacle_clearance
from .lanegraph import LaneGraph, build_lane_graph

__all__ = [
    "LOADS",
    "MatrixOptions",
    "LegResult",
    "MatrixResult",
    "LegVerificationError",
    "ScaleDependencyError",
    "straight_line_time",
    "compute_matrix",
]

LOADS = ("loaded", "unloaded")
#: Clearances are measured up to this distance, m (a leg farther from every
#: rack reports this value).
CLEARANCE_WINDOW = 2.0
INSTALL_HINT = "pip install 'mintraj[scale]'"


class LegVerificationError(RuntimeError):
    """A computed leg breaks a limit or comes too close to a rack: a bug, not bad input."""


class ScaleDependencyError(MintrajError):
    """Dask, pyarrow or networkx is missing."""


def require_scale() -> None:
    """Raise ScaleDependencyError (with the install hint) unless the scale extra is installed."""
    missing = []
    for mod in ("dask", "distributed", "networkx", "pyarrow"):
        try:
            __import__(mod)
        except ImportError:
            missing.append(mod)
    if missing:
        raise ScaleDependencyError(
            f"the warehouse matrix needs {', '.join(missing)}: install them with {INSTALL_HINT}"
        )


@dataclass(frozen=True)
class MatrixOptions:
    """How the matrix is computed.

    Attributes
    ----------
    k : int
        At most this many routes by length are timed per leg (>= 1).
    polish : bool or None
        Passed to :func:`mintraj.min_time_profile` for every route (None:
        its optimisation stage where the radial jerk binds; False: the
        paper's two-step profile alone, about 30 times cheaper per leg).
    check_dt : float
        Time step of the finite-difference check, s.
    clearance_ds : float
        Arc-length step of the clearance check on curves, m (the distance
        of a straight line to a rack is exact).
    grid, max_evaluations, turn_ds
        The turn optimisation (:func:`~.corner.optimise_corner`).
    chunk : int or None
        Legs per task (None: about eight tasks per worker, at most 50 legs).
    """

    k: int = 4
    polish: bool | None = False
    check_dt: float = 1e-3
    clearance_ds: float = 0.005
    grid: int = 2
    max_evaluations: int = 100
    turn_ds: float = 0.02
    chunk: int | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.k, int) and self.k >= 1):
            raise MintrajError(f"k (routes timed per leg) must be an integer >= 1, got {self.k!r}")
        if self.chunk is not None and not (isinstance(self.chunk, int) and self.chunk >= 1):
            raise MintrajError(f"chunk must be an integer >= 1, got {self.chunk!r}")
        for name in ("check_dt", "clearance_ds", "turn_ds"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise MintrajError(f"{name} must be finite and > 0, got {v!r}")


@dataclass(frozen=True)
class LegResult:
    """One entry of the matrix.

    Attributes
    ----------
    origin, destination : str
        Station names.
    load : str
    time_s : float
        Minimum travel time over the routes timed, at rest at both stations, s.
    length_m : float
        Driven length of that route, m.
    route : tuple of str
        The junctions it passes, in order.
    turns : int
    route_rank : int
        Rank of the winning route by length (1 = the shortest).
    routes_timed : int
    shortest_route_time_s : float
        Time of the shortest route by length, s.
    own_speed, own_accel, own_jerk : float
        Largest normalised values of the profile at its knots.
    fd_speed, fd_accel, fd_jerk : float
        Largest normalised values of the finite-difference check.
    clearance_m : float
        Least distance of the path to a rack or wall (every 5 mm), m.
    """

    origin: str
    destination: str
    load: str
    time_s: float
    length_m: float
    route: tuple[str, ...]
    turns: int
    route_rank: int
    routes_timed: int
    shortest_route_time_s: float
    own_speed: float
    own_accel: float
    own_jerk: float
    fd_speed: float
    fd_accel: float
    fd_jerk: float
    clearance_m: float

    @property
    def gain_s(self) -> float:
        """How much faster the winner is than the shortest route, s."""
        return self.shortest_route_time_s - self.time_s


@dataclass
class _Plan:
    """What every worker needs; scattered once."""

    graph: LaneGraph
    limits: dict[str, Limits]
    routing: dict
    curves: dict
    options: MatrixOptions


@dataclass
class MatrixResult:
    """Everything :func:`compute_matrix` computed."""

    floor: FloorPlan
    graph: LaneGraph
    turns: dict[tuple[int, str], CornerTurn]
    legs: list[LegResult]
    loads: tuple[str, ...]
    options: MatrixOptions
    workers: int
    scheduler: str
    seconds: dict[str, float] = field(default_factory=dict)
    work: dict[str, float] = field(default_factory=dict)

    def summary(self) -> dict:
        """Counts, mean and worst times, the checks' worst values, run time and workers."""
        legs = self.legs
        by_load = {}
        for load in self.loads:
            ls = [r for r in legs if r.load == load]
            worst = max(ls, key=lambda r: r.time_s)
            by_load[load] = {
                "legs": len(ls), "mean_time_s": float(np.mean([r.time_s for r in ls])),
                "worst_time_s": worst.time_s, "worst_leg": [worst.origin, worst.destination],
                "min_time_s": min(r.time_s for r in ls),
            }
        won = [r for r in legs if r.route_rank > 1]
        best_gain = legs[max(range(len(legs)), key=lambda i: (legs[i].gain_s, -i))]
        n_workers = max(self.workers, 1)
        matrix_s = self.seconds.get("matrix", float("nan"))
        return {
            "layout": self.floor.name,
            "stations": len(self.floor.stations),
            "junctions": len(self.graph.junctions),
            "loads": list(self.loads),
            "legs": len(legs),
            "turn_sites": len(self.graph.turns),
            "distinct_turn_geometries": len(self.graph.geometries),
            "turn_optimisations": len(self.turns),
            "times": by_load,
            "routes": {
                "k": self.options.k,
                "routes_timed": int(sum(r.routes_timed for r in legs)),
                "legs_won_by_a_longer_route": len(won),
                "largest_gain_s": best_gain.gain_s,
                "largest_gain_percent": 100.0 * best_gain.gain_s / best_gain.shortest_route_time_s,
                "largest_gain_leg": [best_gain.origin, best_gain.destination, best_gain.load],
            },
            "check": {
                "legs_checked": len(legs),
                "worst_own_speed": max(r.own_speed for r in legs),
                "worst_own_accel_ellipse": max(r.own_accel for r in legs),
                "worst_own_jerk_ellipse": max(r.own_jerk for r in legs),
                "worst_fd_speed": max(r.fd_speed for r in legs),
                "worst_fd_accel_ellipse": max(r.fd_accel for r in legs),
                "worst_fd_jerk_ellipse": max(r.fd_jerk for r in legs),
                "least_clearance_m": min(r.clearance_m for r in legs),
                "margin_m": self.floor.margin,
                "check_dt_s": self.options.check_dt,
                "clearance_ds_m": self.options.clearance_ds,
            },
            "run_time_s": dict(self.seconds),
            "work_s": dict(self.work),
            "workers": self.workers,
            "scheduler": self.scheduler,
            "legs_per_second_per_worker": len(legs) / (matrix_s * n_workers) if matrix_s > 0 else None,
            # the share of the workers' time of the matrix stage spent outside the legs' own
            # work: scheduling, transfers, idle workers at the end
            "overhead_share": (1.0 - sum(self.work.get(k, 0.0) for k in ("routing", "profile", "check"))
                               / (matrix_s * n_workers)) if matrix_s > 0 else None,
            "profile_ms_per_route": 1e3 * self.work.get("profile", 0.0) / max(1, self.work.get("routes", 0)),
            "options": asdict(self.options),
        }

    def check_line(self) -> str:
        """One line: the legs checked and the worst values."""
        c = self.summary()["check"]
        return (
            f"checked {c['legs_checked']} legs: speed <= {c['worst_fd_speed']:.4f}, acceleration "
            f"ellipse <= {c['worst_fd_accel_ellipse']:.4f}, jerk ellipse <= {c['worst_fd_jerk_ellipse']:.4f} "
            f"of the limits (finite differences at {1e3 * c['check_dt_s']:g} ms; the profiles' own "
            f"{c['worst_own_speed']:.4f} / {c['worst_own_accel_ellipse']:.4f} / "
            f"{c['worst_own_jerk_ellipse']:.4f}); clearance >= {c['least_clearance_m']:.4f} m "
            f"(margin {c['margin_m']} m, every {1e3 * c['clearance_ds_m']:g} mm)"
        )


def straight_line_time(length: float, limits: Limits) -> float:
    """Least time to drive `length` m rest to rest under v_max, a_t_max and j_t_max, s.

    The time-optimal jerk-limited motion on a line (S-curve: jerk +-j to the
    peak acceleration, a cruise at the peak speed, then the mirror image).
    Every path of that length takes at least this long under the limits,
    because its tangential motion obeys the same three.
    """
    L = float(length)
    v, a, j = limits.v_max, limits.a_t_max, limits.j_t_max

    def half(vp: float) -> tuple[float, float]:
        # time and distance from rest to speed vp (and the same to stop)
        if vp * j >= a * a:
            t = vp / a + a / j
        else:
            t = 2.0 * math.sqrt(vp / j)
        return t, 0.5 * vp * t

    t_acc, d_acc = half(v)
    if L >= 2.0 * d_acc:
        return 2.0 * t_acc + (L - 2.0 * d_acc) / v
    # peak speed below v_max: distance L = 2 d(vp)
    v_tri = a * a / j
    if L >= 2.0 * half(v_tri)[1]:
        # vp^2 / a + vp a / j = L
        vp = 0.5 * a * (-a / j + math.sqrt((a / j) ** 2 + 4.0 * L / a))
    else:
        vp = (0.5 * L * math.sqrt(j)) ** (2.0 / 3.0)
    return 2.0 * half(vp)[0]


# --------------------------------------------------------------------------
# the tasks (run on the workers)
# --------------------------------------------------------------------------


def _turn_task(geometry, limits: Limits, index: int, load: str, options: MatrixOptions) -> CornerTurn:
    return optimise_corner(geometry, limits, index=index, load=load, grid=options.grid,
                           max_evaluations=options.max_evaluations, ds=options.turn_ds)


def _make_plan(graph: LaneGraph, turns: dict[tuple[int, str], CornerTurn], loads: Sequence[str],
               options: MatrixOptions) -> _Plan:
    routing, curves = {}, {}
    for load in loads:
        lengths, cur = {}, {}
        for key, site in graph.turns.items():
            t = turns[(site.geometry, load)]
            lengths[key] = (t.length, t.e)
            cur[key] = (t.e, t.control_points)
        routing[load] = graph.routing_graph(lengths)
        curves[load] = cur
    return _Plan(graph=graph, limits={ld: graph.plan.limits(ld) for ld in loads},
                 routing=routing, curves=curves, options=options)


def _piece_values(traj, path, lim: Limits) -> tuple[float, float, float]:
    """Largest v/v_max, acceleration- and jerk-ellipse values of a profile's own pieces.

    Between knots the profile has a constant input u = d2v/dt2, so s, v and
    a_t are exact polynomials there; they are evaluated just inside both
    ends and in the middle of every piece (inside, so that a piece ending at
    a curve joint sees its own side of the jump of dkappa/ds), with the
    path's exact curvature.  (The knots' jerk of :class:`Trajectory`, from
    its quintic interpolation, loses its digits on pieces of microseconds.)
    """
    t, s0, v0, a0 = traj.t, traj.s, traj.v, traj.a_t
    h = np.diff(t)
    u = np.diff(a0) / h
    taus = np.array([0.01, 0.5, 0.99])[:, None] * h[None, :]
    v = v0[:-1] + taus * (a0[:-1] + 0.5 * u * taus)
    a = a0[:-1] + u * taus
    s = s0[:-1] + taus * (v0[:-1] + taus * (0.5 * a0[:-1] + taus * u / 6.0))
    _, _, _, k, dk = path.evaluate(np.clip(s.ravel(), 0.0, path.length))
    k, dk = k.reshape(s.shape), dk.reshape(s.shape)
    jt = u - v**3 * k * k
    jr = 3.0 * v * a * k + v**3 * dk
    speed = max(float(np.max(v)), float(np.max(v0))) / lim.v_max
    acc = float(np.max(np.hypot(v * v * k / lim.a_r_max, a / lim.a_t_max)))
    jerk = float(np.max(np.hypot(jt / lim.j_t_max, jr / lim.j_r_max)))
    return speed, acc, jerk


def _clearance(floor: FloorPlan, path, ds: float) -> tuple[float, np.ndarray]:
    """Least distance of the path to a rack or wall, m, and where.

    Curves are sampled every `ds` m of arc length; a straight line's
    distance to a rectangle is computed exactly (it is that of its nearest
    point).  Each segment is measured against the obstacles within
    CLEARANCE_WINDOW of its bounding box, so the value is capped there.
    """
    from ...geometry import Line

    obs = floor.obstacles
    best, where = CLEARANCE_WINDOW, np.asarray(path.evaluate(np.array([0.0]))[:2]).ravel()
    for seg in path.segments:
        if isinstance(seg, Line):
            pts = np.array([seg.start_point, seg.end_point], dtype=float)
        else:
            n = max(2, int(math.ceil(seg.length / ds)) + 1)
            pts = np.column_stack(seg.evaluate(np.linspace(0.0, seg.length, n))[:2])
        lo, hi = pts.min(axis=0) - CLEARANCE_WINDOW, pts.max(axis=0) + CLEARANCE_WINDOW
        near = obs[(obs[:, 2] >= lo[0]) & (obs[:, 0] <= hi[0]) & (obs[:, 3] >= lo[1]) & (obs[:, 1] <= hi[1])]
        if not len(near):
            continue
        if isinstance(seg, Line):
            d = np.array([_segment_rect_distance(pts, r) for r in near])
            k = int(np.argmin(d))
            if d[k] < best:
                best, where = float(d[k]), _nearest_on_segment(pts, near[k])
        else:
            d = obstacle_clearance(near, pts)
            k = int(np.argmin(d))
            if d[k] < best:
                best, where = float(d[k]), pts[k]
    return best, where


def _segment_rect_distance(ends: np.ndarray, r: np.ndarray) -> float:
    """Exact distance between a straight segment and an axis-aligned rectangle, m."""
    p, q = ends
    if _segment_hits_rect(p, q, r):
        return 0.0
    # otherwise the nearest pair has an end of the segment or a rectangle corner in it
    d = float(obstacle_clearance(r[None, :], ends).min())
    corners = np.array([[r[0], r[1]], [r[2], r[1]], [r[0], r[3]], [r[2], r[3]]])
    u = q - p
    L2 = float(u @ u)
    t = np.clip(((corners - p) @ u) / L2, 0.0, 1.0) if L2 > 0 else np.zeros(4)
    foot = p + t[:, None] * u
    return min(d, float(np.min(np.hypot(*(corners - foot).T))))


def _segment_hits_rect(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> bool:
    # Liang-Barsky clipping of the segment against the rectangle
    t0, t1 = 0.0, 1.0
    d = q - p
    for dp, lo, hi, p0 in ((d[0], r[0], r[2], p[0]), (d[1], r[1], r[3], p[1])):
        if dp == 0.0:
            if p0 < lo or p0 > hi:
                return False
            continue
        a, b = (lo - p0) / dp, (hi - p0) / dp
        a, b = min(a, b), max(a, b)
        t0, t1 = max(t0, a), min(t1, b)
        if t0 > t1:
            return False
    return True


def _nearest_on_segment(ends: np.ndarray, r: np.ndarray) -> np.ndarray:
    n = 2001
    pts = ends[0] + np.linspace(0.0, 1.0, n)[:, None] * (ends[1] - ends[0])
    return pts[int(np.argmin(obstacle_clearance(r[None, :], pts)))]


def _verify(plan: _Plan, origin: str, dest: str, load: str, path, traj) -> tuple[float, ...]:
    from ...verify import ELLIPSE_TOL, SPEED_TOL, check_trajectory

    lim = plan.limits[load]
    opt = plan.options
    own = _piece_values(traj, path, lim)
    rep = check_trajectory(traj, lim, dt=opt.check_dt)
    clearance, where = _clearance(plan.graph.plan, path, opt.clearance_ds)
    floor = plan.graph.plan
    problems = []
    if own[0] > 1.0 + SPEED_TOL or own[1] > 1.0 + ELLIPSE_TOL or own[2] > 1.0 + ELLIPSE_TOL:
        problems.append(f"its profile reaches speed {own[0]:.4f}, acceleration ellipse {own[1]:.4f}, "
                        f"jerk ellipse {own[2]:.4f} of the limits")
    if not rep.ok():
        problems.append(f"the finite-difference check finds speed {rep.speed:.4f}, acceleration ellipse "
                        f"{rep.accel:.4f}, jerk ellipse {rep.jerk:.4f} of the limits")
    if clearance < floor.margin - CLEARANCE_TOL:
        problems.append(f"it comes {clearance:.4f} m close to a rack or wall at "
                        f"({where[0]:.3f}, {where[1]:.3f}), less than the margin {floor.margin} m")
    if problems:
        raise LegVerificationError(f"leg {origin!r} -> {dest!r} ({load}) fails its check: " + "; ".join(problems))
    return own + (rep.speed, rep.accel, rep.jerk, clearance)


def _time_leg(plan: _Plan, origin: str, dest: str, load: str, work: dict) -> LegResult:
    import networkx as nx

    from ...profile import min_time_profile

    lim = plan.limits[load]
    opt = plan.options
    g = plan.routing[load]
    t0 = time.perf_counter()
    routes = nx.shortest_simple_paths(g, ("src", origin), ("dst", dest), weight="w")
    best = None
    first_time = math.nan
    timed = 0
    for rank, states in enumerate(routes, 1):
        path, passed, n_turns = plan.graph.route_path(origin, states, plan.curves[load])
        work["routing"] += time.perf_counter() - t0
        if best is not None and straight_line_time(path.length, lim) >= best[0]:
            break
        t1 = time.perf_counter()
        traj = min_time_profile(path, lim, polish=opt.polish)
        work["profile"] += time.perf_counter() - t1
        work["routes"] += 1
        timed += 1
        if rank == 1:
            first_time = traj.duration
        if best is None or traj.duration < best[0]:
            best = (traj.duration, rank, path, passed, n_turns, traj)
        if rank >= opt.k:
            break
        t0 = time.perf_counter()
    duration, rank, path, passed, n_turns, traj = best
    t1 = time.perf_counter()
    checks = _verify(plan, origin, dest, load, path, traj)
    work["check"] += time.perf_counter() - t1
    return LegResult(origin, dest, load, float(duration), float(path.length), tuple(passed), n_turns,
                     rank, timed, float(first_time), *checks)


def _time_chunk(plan: _Plan, legs: Sequence[tuple[str, str, str]]) -> tuple[list[LegResult], dict]:
    work = {"routing": 0.0, "profile": 0.0, "check": 0.0, "routes": 0}
    out = [_time_leg(plan, a, b, load, work) for a, b, load in legs]
    return out, work


# --------------------------------------------------------------------------
# the driver
# --------------------------------------------------------------------------


class _Runner:
    """Runs lists of tasks on a dask.distributed Client or a local dask scheduler."""

    def __init__(self, scheduler: str, workers: int | None, address: str | None, progress: bool):
        self.progress = progress
        self.client = self.cluster = None
        self.local = None
        if scheduler in ("threads", "sync"):
            self.local = scheduler
            self.workers = 1 if scheduler == "sync" else (workers or os.cpu_count() or 1)
            self.name = f"dask {scheduler}"
            return
        if scheduler != "distributed":
            raise MintrajError(f"scheduler must be 'distributed', 'threads' or 'sync', got {scheduler!r}")
        import logging

        from dask.distributed import Client, LocalCluster

        if address is not None:
            try:
                self.client = Client(address, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise MintrajError(f"cannot connect to the Dask scheduler at {address!r}: {exc}") from None
            self.workers = len(self.client.scheduler_info().get("workers", {}))
            self.name = f"dask.distributed scheduler {address}"
        else:
            n = workers or os.cpu_count() or 1
            self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                        dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
            self.workers = n
            self.name = f"dask.distributed LocalCluster ({n} worker processes)"

    def share(self, obj):
        """Put `obj` on every worker once; returns what to pass to the tasks."""
        if self.client is not None:
            return self.client.scatter(obj, broadcast=True, hash=False)
        import dask

        return dask.delayed(obj, pure=False)

    def run(self, fn: Callable, arglists: list[tuple]) -> list:
        if self.client is not None:
            from dask.distributed import progress

            futs = [self.client.submit(fn, *args, pure=False) for args in arglists]
            if self.progress:
                with contextlib.redirect_stdout(sys.stderr):
                    progress(futs)
                    sys.stderr.write("\n")
            return self.client.gather(futs)
        import dask
        from dask.diagnostics import ProgressBar

        tasks = [dask.delayed(fn, pure=False)(*args) for args in arglists]
        ctx = ProgressBar(out=sys.stderr) if self.progress else contextlib.nullcontext()
        with ctx:
            return list(dask.compute(*tasks, scheduler=self.local, num_workers=self.workers))

    def close(self) -> None:
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def _warm_up(floor: FloorPlan, options: MatrixOptions) -> None:
    """Compile (or load from numba's cache) every kernel a leg uses, once, here.

    Worker processes that start together on a cold cache would each compile
    the same kernels side by side; compiled here first, they load them from
    the cache beside the package instead.
    """
    from ...geometry import Line, Path
    from ...profile import min_time_profile
    from ...verify import check_trajectory
    from .corner import corner_curves

    c1, c2, _ = corner_curves(1.0, 0.4, 0.2, 0.2)
    path = Path([Line((-2.0, 0.0), (-1.0, 0.0)), c1, c2, Line((0.0, 1.0), (0.0, 2.0))])
    lim = floor.loaded
    traj = min_time_profile(path, lim, polish=options.polish)
    min_time_profile(path, lim, ds=options.turn_ds, polish=False)
    check_trajectory(traj, lim, dt=options.check_dt)
    _piece_values(traj, path, lim)


def _chunks(items: list, size: int) -> list[list]:
    return [items[i : i + size] for i in range(0, len(items), size)]


def compute_matrix(
    floor: FloorPlan,
    loads: Sequence[str] = LOADS,
    *,
    options: MatrixOptions = MatrixOptions(),
    scheduler: str = "distributed",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = False,
    say: Callable[[str], None] | None = None,
) -> MatrixResult:
    """Minimum travel time between every ordered pair of stations, for each load.

    Parameters
    ----------
    floor : FloorPlan
    loads : sequence of str
        "loaded" and/or "unloaded".
    options : MatrixOptions
    scheduler : str
        "distributed" (a dask.distributed LocalCluster of `workers` processes,
        or the cluster at `address`), "threads" or "sync" (dask's local
        schedulers).
    workers : int or None
        Worker processes of the local cluster (threads for "threads");
        default: the machine's cores.
    address : str or None
        Address of a running dask.distributed scheduler ("tcp://host:8786").
    progress : bool
        Dask's progress bars on stderr.
    say : callable, optional
        Called with one-line messages at each stage.

    Raises
    ------
    LayoutError
        If the floor's graph or one of its turns is impossible.
    LegVerificationError
        If a computed leg fails its verification.
    ScaleDependencyError
        If dask or networkx is missing.
    """
    require_scale()
    say = say or (lambda msg: None)
    loads = tuple(loads)
    if not loads or any(ld not in LOADS for ld in loads) or len(set(loads)) != len(loads):
        raise MintrajError(f"loads must be a non-empty selection of {', '.join(LOADS)}, got {list(loads)!r}")
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise MintrajError(f"workers must be an integer >= 1, got {workers!r}")
    t_start = time.perf_counter()
    graph = build_lane_graph(floor)
    jobs = [(geo, floor.limits(load), i, load, options)
            for load in loads for i, geo in enumerate(graph.geometries)]
    legs = [(a, b, load) for load in loads for a, b in graph.station_pairs()]
    say(f"{floor.name}: {len(floor.stations)} stations, {len(graph.junctions)} junctions, "
        f"{len(graph.turns)} turn sites of {len(graph.geometries)} distinct geometries, "
        f"{len(legs)} legs")
    if address is None and scheduler == "distributed":
        _warm_up(floor, options)
    runner = _Runner(scheduler, workers, address, progress)
    try:
        seconds = {"setup": time.perf_counter() - t_start}
        t0 = time.perf_counter()
        say(f"optimising {len(jobs)} turns (each geometry once per load) on {runner.name}")
        turns = {(t.geometry, t.load): t for t in runner.run(_turn_task, jobs)}
        seconds["turns"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        shared = runner.share(_make_plan(graph, turns, loads, options))
        size = options.chunk or max(1, min(50, math.ceil(len(legs) / (8 * max(runner.workers, 1)))))
        chunks = _chunks(legs, size)
        say(f"timing {len(legs)} legs in {len(chunks)} tasks of up to {size} legs")
        parts = runner.run(_time_chunk, [(shared, c) for c in chunks])
        seconds["matrix"] = time.perf_counter() - t0
    finally:
        runner.close()
    results = [r for part, _ in parts for r in part]
    work = {key: float(sum(w[key] for _, w in parts)) for key in ("routing", "profile", "check", "routes")}
    seconds["total"] = time.perf_counter() - t_start
    return MatrixResult(floor=floor, graph=graph, turns=turns, legs=results, loads=loads, options=options,
                        workers=runner.workers, scheduler=runner.name, seconds=seconds, work=work)
