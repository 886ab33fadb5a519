"""The travel-time matrix of a floor: every ordered pair of stations, per load, on Dask.

1. The lane graph (:mod:`.lanegraph`) and its distinct turn geometries; each
   geometry is optimised once per load (:func:`~.corner.optimize_corner`),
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
   A route's profile depends only on its *shape* (:func:`route_shape`: the
   lengths of its straight pieces and its turns' geometries), so it is
   computed on the shape's own path (:func:`shape_path`) once per worker and
   shared by every congruent route; the legs are put into tasks in the order
   of their shapes so that congruent legs share a worker.
4. Every route timed is verified, and a leg that fails is an error
   (:class:`LegVerificationError`), never a quiet result: its profile's
   proof (upper bounds of speed and both ellipses over the whole continuous
   motion, ``Trajectory.info``) and the finite-difference check
   :func:`mintraj.check_trajectory` every 5 ms (see :func:`check_profile`);
   the clearance of the winner to every rack and wall, exact on its lines
   and every 5 mm of arc length on its curves (each turn's curves measured
   once).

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

from ...errors import ArgumentError, MintrajError
from ...geometry import Line, Path, QuinticBezier
from ...limits import Limits
from ...validation import as_count, as_positive, require_instance
from .corner import CornerTurn, adopt_corner, optimize_corner
from .floor import CLEARANCE_TOL, FloorPlan, obstacle_clearance
from .racks import segment_rect_distance
from .lanegraph import HEADINGS, LaneGraph, TurnSite, build_lane_graph, pieces_path

__all__ = [
    "LOADS",
    "MatrixOptions",
    "LegResult",
    "MatrixResult",
    "LegVerificationError",
    "ScaleDependencyError",
    "straight_line_time",
    "route_shape",
    "shape_path",
    "line_step",
    "compute_matrix",
    "MatrixPlan",
    "make_plan",
    "time_legs",
    "check_profile",
    "verify_clearance",
]

LOADS = ("loaded", "unloaded")
#: Clearances are measured up to this distance, m (a leg farther from every
#: rack reports this value).
CLEARANCE_WINDOW = 2.0
INSTALL_HINT = "pip install 'mintraj[scale]'"
#: What a profile's proof may bound (v / v_max, both ellipse values): the
#: guarantee of :func:`mintraj.min_time_profile`.
PROOF_SPEED_TOL = 1e-6
PROOF_ELLIPSE_TOL = 1e-3
#: Decimals (of a metre) of the straight lengths of a route shape.
SHAPE_DIGITS = 9
#: The tallies of the workers' time (s) and counts.
WORK_KEYS = ("routing", "profile", "check", "routes", "profiles", "samples", "task", "cpu")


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
        Time step of the finite-difference check, s (the profile's proof
        covers the motion between the samples).
    clearance_ds : float
        Arc-length step of the clearance check on curves, m (the distance
        of a straight line to a rack is exact).
    grid, max_evaluations, turn_ds
        The turn optimisation (:func:`~.corner.optimize_corner`).
    chunk : int or None
        Legs per task (None: about eight tasks per worker, at most 50 legs).
    """

    k: int = 4
    polish: bool | None = False
    check_dt: float = 5e-3
    clearance_ds: float = 0.005
    grid: int = 2
    max_evaluations: int = 100
    turn_ds: float = 0.02
    chunk: int | None = None

    def __post_init__(self) -> None:
        as_count(self.k, "k (routes timed per leg)")
        if self.chunk is not None:
            as_count(self.chunk, "chunk")
        as_count(self.grid, "grid")
        as_count(self.max_evaluations, "max_evaluations", minimum=0)
        for name in ("check_dt", "clearance_ds", "turn_ds"):
            as_positive(getattr(self, name), name)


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
    proof_speed, proof_accel, proof_jerk : float
        The profile's proof: upper bounds over its whole continuous motion
        of v / v_max and of the acceleration- and jerk-ellipse values
        (``sqrt((a_R/a_r_max)^2 + (a_T/a_t_max)^2)``, 1 = at the limit).
    fd_speed, fd_accel, fd_jerk : float
        Largest normalised values of the finite-difference check
        (:func:`mintraj.check_trajectory`, its ellipse values).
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
    proof_speed: float
    proof_accel: float
    proof_jerk: float
    fd_speed: float
    fd_accel: float
    fd_jerk: float
    clearance_m: float

    @property
    def gain_s(self) -> float:
        """How much faster the winner is than the shortest route, s."""
        return self.shortest_route_time_s - self.time_s


@dataclass
class MatrixPlan:
    """What every worker needs to time legs (:func:`time_legs`); scattered once.

    Built by :func:`make_plan`; the routing graphs, the turn curves per load
    and turn site, and the caches each worker fills.
    """

    graph: LaneGraph
    limits: dict[str, Limits]
    routing: dict
    #: per load: turn site -> (e, (curve 1, curve 2) on the floor)
    curves: dict
    #: per load: turn site -> e, m
    setbacks: dict
    #: per load: turn geometry -> (e, control points in the turn's frame)
    shapes: dict
    #: per load: turn site -> (least clearance of its curves, m, where)
    curve_clearance: dict
    options: MatrixOptions
    #: filled on each worker: (load, route shape) -> _Timed, and a line's clearance
    profiles: dict = field(default_factory=dict)
    line_clearance: dict = field(default_factory=dict)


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
    #: turn searches run (the other turns adopted a search's result)
    turn_searches: int = 0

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
            "turn_optimizations": len(self.turns),
            "turn_searches": self.turn_searches,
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
                "worst_proof_speed": max(r.proof_speed for r in legs),
                "worst_proof_accel_ellipse": max(r.proof_accel for r in legs),
                "worst_proof_jerk_ellipse": max(r.proof_jerk for r in legs),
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
            # a route whose shape a worker had timed before costs no profile
            "profiles_computed": int(self.work.get("profiles", 0)),
            # CPU time of the worker processes over the wall time of their tasks: below 1
            # when other jobs share the cores (with the threaded scheduler, all threads')
            "worker_cpu_share": (self.work["cpu"] / self.work["task"]) if self.work.get("task") else None,
            "profile_ms_per_profile": 1e3 * self.work.get("profile", 0.0) / max(1, self.work.get("profiles", 0)),
            "samples_per_profile": self.work.get("samples", 0) / max(1, self.work.get("profiles", 0)),
            "options": asdict(self.options),
        }

    def check_line(self) -> str:
        """One line: the legs checked and the worst values."""
        c = self.summary()["check"]
        return (
            f"checked {c['legs_checked']} legs: speed <= {c['worst_fd_speed']:.4f}, acceleration "
            f"ellipse <= {c['worst_fd_accel_ellipse']:.4f}, jerk ellipse <= {c['worst_fd_jerk_ellipse']:.4f} "
            f"of the limits (finite differences at {1e3 * c['check_dt_s']:g} ms; the profiles' proofs "
            f"{c['worst_proof_speed']:.4f} / {c['worst_proof_accel_ellipse']:.4f} / "
            f"{c['worst_proof_jerk_ellipse']:.4f}); clearance >= {c['least_clearance_m']:.4f} m "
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
    return optimize_corner(geometry, limits, index=index, load=load, grid=options.grid,
                           max_evaluations=options.max_evaluations, ds=options.turn_ds)


def _optimize_turns(runner: "_Runner", graph: LaneGraph, jobs: list[tuple]) -> tuple[dict, int]:
    """Every turn of `jobs` (one per geometry and load), and how many were searched.

    The first geometry of each room (and load) is searched; the others of
    that room adopt its turn where the search would have ended there too
    (:func:`~.corner.adopt_corner`: no candidate of it sees their
    obstacles differently), and are searched themselves, side by side,
    where not.
    """
    first: dict[tuple, tuple] = {}
    for job in jobs:
        geo, _, _, load, _ = job
        first.setdefault((load, geo.room, geo.margin), job)
    turns = {(t.geometry, t.load): t for t in runner.run(_turn_task, list(first.values()))}
    rest = []
    for job in jobs:
        geo, _, index, load, _ = job
        if (index, load) in turns:
            continue
        src_geo, _, src_index, _, _ = first[(load, geo.room, geo.margin)]
        adopted = adopt_corner(turns[(src_index, load)], src_geo, geo, index)
        if adopted is None:
            rest.append(job)
        else:
            turns[(index, load)] = adopted
    if rest:
        turns.update({(t.geometry, t.load): t for t in runner.run(_turn_task, rest)})
    order = {(index, load): n for n, (_, _, index, load, _) in enumerate(jobs)}
    return dict(sorted(turns.items(), key=lambda kv: order[kv[0]])), len(first) + len(rest)


def make_plan(graph: LaneGraph, turns: dict[tuple[int, str], CornerTurn], loads: Sequence[str],
              options: MatrixOptions) -> MatrixPlan:
    """The plan the workers share: per load, the routing graph and the
    optimised turn curves placed at every turn site.

    Parameters
    ----------
    graph : LaneGraph
        The floor's lane graph.
    turns : dict
        (turn geometry, load) -> its optimised :class:`CornerTurn`.
    loads : sequence of str
        The loads to plan for (of :data:`LOADS`).
    options : MatrixOptions
        The matrix's options.
    """
    routing, curves, shapes, setbacks, clearance = {}, {}, {}, {}, {}
    floor = graph.plan
    for load in loads:
        lengths, cur, clear = {}, {}, {}
        for key, site in graph.turns.items():
            t = turns[(site.geometry, load)]
            lengths[key] = (t.length, t.e)
            cur[key] = (t.e, graph.turn_curves(key, t.control_points))
            clear[key] = _curves_clearance(floor, cur[key][1], options.clearance_ds)
        routing[load] = graph.routing_graph(lengths)
        curves[load] = cur
        setbacks[load] = {key: v[0] for key, v in cur.items()}
        clearance[load] = clear
        shapes[load] = {i: (t.e, t.control_points) for (i, ld), t in turns.items() if ld == load}
    return MatrixPlan(graph=graph, limits={ld: graph.plan.limits(ld) for ld in loads},
                 routing=routing, curves=curves, setbacks=setbacks, shapes=shapes,
                 curve_clearance=clearance, options=options)


def route_shape(lines: Sequence[tuple[np.ndarray, np.ndarray]], sites: Sequence[tuple[int, int, int]],
                graph: LaneGraph) -> tuple[tuple[float, ...], tuple[tuple[int, bool], ...]]:
    """What a route's speed profile depends on: its straight lengths and its turns.

    Returns the lengths of the straight pieces (m, in driving order,
    rounded to 1 nm: the same lane piece between junctions of other
    coordinates comes out a few ulps apart) and, for each turn, its geometry
    and whether it turns left; mirrored as a whole so that the first turn is
    a left one.  Two routes of equal shape are congruent (the same curves,
    rotated, shifted or mirrored, joined by lines of the same lengths), so
    their profiles are the same motion: the limits depend on the curvature
    only through a_R^2 and j_R^2.
    """
    lengths = tuple(round(math.hypot(*(q - p)), SHAPE_DIGITS) for p, q in lines)
    turns = tuple((graph.turns[site].geometry, graph.turns[site].left) for site in sites)
    if turns and not turns[0][1]:
        turns = tuple((g, not left) for g, left in turns)
    return lengths, turns


def shape_path(lengths: Sequence[float], turns: Sequence[tuple[int, bool]],
               shapes: dict[int, tuple[float, tuple]]) -> Path:
    """The path of a route shape (:func:`route_shape`) in the route's own frame.

    It starts at the origin heading east; `shapes` maps each turn geometry
    to its setback e and its curves' control points in the turn's frame.
    The path is a function of the shape alone, so every route of that shape
    gets the same profile to the bit.
    """

    pos, h = np.zeros(2), 0
    segs = []
    for i, length in enumerate(lengths):
        u = np.array(HEADINGS[h], dtype=float)
        end = pos + length * u
        if length > 1e-12:
            segs.append(Line(pos, end))
        pos = end
        if i == len(turns):
            break
        geometry, left = turns[i]
        e, control_points = shapes[geometry]
        h_out = (h + 1) % 4 if left else (h + 3) % 4
        frame = TurnSite(0, h, h_out, geometry).frame()
        junction = pos + e * u
        segs.extend(QuinticBezier(junction + np.asarray(cp) @ frame.T) for cp in control_points)
        pos, h = junction + e * np.array(HEADINGS[h_out], dtype=float), h_out
    return Path(segs)


def line_step(lim: Limits) -> float:
    """Sampling step of the profiles on straight lines, m: 0.4 of the jerk ramp at top speed.

    The ramp ``v_max a_t_max / j_t_max`` is the distance over which the
    tangential acceleration ramps to its limit, the length scale of a
    straight motion's switches.  On lines the curvature is zero, so the
    step only sets where the profile can switch: on the default floor the
    routes' durations differ from those at the profile's default (at most
    2 cm) by at most 4e-7 s (300 random legs, all faster or equal to 2e-12 s).
    """
    return 0.4 * lim.v_max * lim.a_t_max / lim.j_t_max


@dataclass(frozen=True)
class _Timed:
    """A route shape's profile: its duration and its checks."""

    duration: float
    samples: int
    proof: tuple[float, float, float]
    fd: tuple[float, float, float]


def _time_shape(plan: MatrixPlan, load: str, shape: tuple, work: dict) -> _Timed:
    """The verified profile of a route shape (computed once per worker)."""
    key = (load, shape)
    hit = plan.profiles.get(key)
    if hit is not None:
        return hit
    from ...profile import curvature_tolerance, min_time_profile
    from ...profile.core import sampled_arrays

    lim = plan.limits[load]
    t0 = time.perf_counter()
    path = shape_path(*shape, plan.shapes[load])
    sampled = sampled_arrays(path, line_ds=line_step(lim), curvature_tol=curvature_tolerance(lim))[0]
    traj = min_time_profile(sampled, lim, polish=plan.options.polish)
    t1 = time.perf_counter()
    proof, fd = check_profile(traj, lim, plan.options.check_dt)
    work["profile"] += t1 - t0
    work["check"] += time.perf_counter() - t1
    work["profiles"] += 1
    work["samples"] += int(traj.info.samples)
    timed = _Timed(float(traj.duration), int(traj.info.samples), proof, fd)
    plan.profiles[key] = timed
    return timed


def check_profile(traj, lim: Limits, dt: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The two limit checks of a profile: its own proof and finite differences.

    The proof (``traj.info``: upper bounds over the whole continuous motion,
    on the sampled curvature, which the profile's sampling holds to the
    curve within :func:`mintraj.profile.curvature_tolerance`) is the sound
    one; the finite differences of the positions on the path
    (:func:`mintraj.check_trajectory` every `dt` s) are independent of the
    profile's arithmetic and catch a motion that does not follow its path.

    Raises
    ------
    LegVerificationError
        If either finds a limit broken.
    """
    from ...verify import check_trajectory

    info = traj.info
    proof = (float(info.bound_speed), float(info.bound_accel), float(info.bound_jerk))
    rep = check_trajectory(traj, lim, dt=dt)
    problems = []
    if not (proof[0] <= 1.0 + PROOF_SPEED_TOL and proof[1] <= 1.0 + PROOF_ELLIPSE_TOL
            and proof[2] <= 1.0 + PROOF_ELLIPSE_TOL):
        problems.append(f"its profile's proof bounds speed {proof[0]:.6f}, acceleration ellipse "
                        f"{proof[1]:.6f}, jerk ellipse {proof[2]:.6f} of the limits")
    if not rep.ok():
        problems.append(f"the finite-difference check finds speed {rep.speed:.4f}, acceleration ellipse "
                        f"{rep.accel:.4f}, jerk ellipse {rep.jerk:.4f} of the limits")
    if problems:
        raise LegVerificationError("; ".join(problems))
    return proof, (float(rep.speed), float(rep.accel), float(rep.jerk))


def _curves_clearance(floor: FloorPlan, curves, ds: float) -> tuple[float, np.ndarray]:
    """Least distance of a turn's curves to a rack or wall (every `ds` m), and where."""
    return _clearance(floor, Path(list(curves)), ds)


def _route_clearance(plan: MatrixPlan, load: str, lines, sites) -> tuple[float, np.ndarray]:
    """Least distance of a route to a rack or wall, and where: its lines exactly, its
    turns' curves from the plan (sampled every clearance_ds once per turn)."""
    best, where = CLEARANCE_WINDOW, np.asarray(lines[0][0], dtype=float)
    for p, q in lines:
        if math.hypot(*(q - p)) <= 1e-12:
            continue
        key = (float(p[0]), float(p[1]), float(q[0]), float(q[1]))
        got = plan.line_clearance.get(key)
        if got is None:
            got = plan.line_clearance[key] = _clearance(plan.graph.plan, Path([Line(p, q)]), 1.0)
        if got[0] < best:
            best, where = got
    for site in sites:
        c, at = plan.curve_clearance[load][site]
        if c < best:
            best, where = c, at
    return best, where


def _clearance(floor: FloorPlan, path, ds: float) -> tuple[float, np.ndarray]:
    """Least distance of the path to a rack or wall, m, and where.

    Curves are sampled every `ds` m of arc length; a straight line's
    distance to a rectangle is computed exactly (it is that of its nearest
    point).  Each segment is measured against the obstacles within
    CLEARANCE_WINDOW of its bounding box, so the value is capped there.
    """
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
            d = np.array([segment_rect_distance(pts, r) for r in near])
            k = int(np.argmin(d))
            if d[k] < best:
                best, where = float(d[k]), _nearest_on_segment(pts, near[k])
        else:
            d = obstacle_clearance(near, pts)
            k = int(np.argmin(d))
            if d[k] < best:
                best, where = float(d[k]), pts[k]
    return best, where


def _nearest_on_segment(ends: np.ndarray, r: np.ndarray) -> np.ndarray:
    n = 2001
    pts = ends[0] + np.linspace(0.0, 1.0, n)[:, None] * (ends[1] - ends[0])
    return pts[int(np.argmin(obstacle_clearance(r[None, :], pts)))]


def verify_clearance(plan: MatrixPlan, origin: str, dest: str, load: str, lines, sites) -> float:
    """The least clearance (m) of a leg's straight pieces `lines` (pairs of
    end points) and turn curves at `sites` to every rack and wall; raises
    LegVerificationError if it is below the floor's margin."""
    clearance, where = _route_clearance(plan, load, lines, sites)
    margin = plan.graph.plan.margin
    if clearance < margin - CLEARANCE_TOL:
        raise LegVerificationError(
            f"leg {origin!r} -> {dest!r} ({load}) fails its check: it comes {clearance:.4f} m close to "
            f"a rack or wall at ({where[0]:.3f}, {where[1]:.3f}), less than the margin {margin} m")
    return clearance


def _time_leg(plan: MatrixPlan, origin: str, dest: str, load: str, work: dict) -> LegResult:
    import networkx as nx

    lim = plan.limits[load]
    opt = plan.options
    g = plan.routing[load]
    setbacks = plan.setbacks[load]
    t0 = time.perf_counter()
    routes = nx.shortest_simple_paths(g, ("src", origin), ("dst", dest), weight="w")
    best = None
    first_time = math.nan
    timed = 0
    for rank, states in enumerate(routes, 1):
        lines, sites, passed = plan.graph.route_pieces(origin, states, setbacks)
        shape = route_shape(lines, sites, plan.graph)
        work["routing"] += time.perf_counter() - t0
        if best is not None and straight_line_time(nx.path_weight(g, states, "w"), lim) >= best[0].duration:
            break
        try:
            got = _time_shape(plan, load, shape, work)
        except LegVerificationError as exc:
            raise LegVerificationError(f"leg {origin!r} -> {dest!r} ({load}) fails its check: {exc}") from None
        work["routes"] += 1
        timed += 1
        if rank == 1:
            first_time = got.duration
        if best is None or got.duration < best[0].duration:
            best = (got, rank, lines, sites, passed)
        if rank >= opt.k:
            break
        t0 = time.perf_counter()
    got, rank, lines, sites, passed = best
    t1 = time.perf_counter()
    clearance = verify_clearance(plan, origin, dest, load, lines, sites)
    work["check"] += time.perf_counter() - t1
    length = pieces_path(lines, sites, plan.curves[load]).length
    return LegResult(origin, dest, load, got.duration, float(length), tuple(passed), len(sites),
                     rank, timed, float(first_time), *got.proof, *got.fd, clearance)


def time_legs(plan: MatrixPlan, legs: Sequence[tuple[str, str, str]]) -> tuple[list[LegResult], dict]:
    """Route, time and check `legs` ((origin, destination, load) each): one
    worker's task.  Returns the legs' results and the work done (counts and
    seconds, keys :data:`WORK_KEYS`); a leg that fails a check raises
    LegVerificationError."""
    work = dict.fromkeys(WORK_KEYS, 0.0)
    t0, c0 = time.perf_counter(), time.process_time()
    out = [_time_leg(plan, a, b, load, work) for a, b, load in legs]
    work["task"] = time.perf_counter() - t0
    work["cpu"] = time.process_time() - c0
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
            raise ArgumentError(f"scheduler must be 'distributed', 'threads' or 'sync', got {scheduler!r}")
        import logging

        from dask.distributed import Client, LocalCluster

        if address is not None:
            try:
                self.client = Client(address, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise ArgumentError(f"cannot connect to the Dask scheduler at {address!r}: {exc}") from None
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
    from ...profile import min_time_profile
    from ...verify import check_trajectory
    from .corner import corner_curves

    c1, c2, _ = corner_curves(1.0, 0.4, 0.2, 0.2)
    path = Path([Line((-2.0, 0.0), (-1.0, 0.0)), c1, c2, Line((0.0, 1.0), (0.0, 2.0))])
    lim = floor.loaded
    traj = min_time_profile(path, lim, polish=options.polish)
    min_time_profile(path, lim, ds=options.turn_ds, polish=False)
    check_trajectory(traj, lim, dt=options.check_dt)


def _by_shape(plan: MatrixPlan, legs: Sequence[tuple[str, str, str]]) -> list[int]:
    """The legs' indices ordered by the shape of their shortest route.

    Legs of one shape then share a task, and with it the worker that times
    their profile once (:func:`_time_shape`); the order changes nothing in
    the results, only how often a profile is computed.
    """
    import networkx as nx

    paths: dict[tuple[str, str], dict] = {}
    keys = []
    for origin, dest, load in legs:
        tree = paths.get((origin, load))
        if tree is None:
            tree = paths[(origin, load)] = nx.single_source_dijkstra_path(
                plan.routing[load], ("src", origin), weight="w")
        lines, sites, _ = plan.graph.route_pieces(origin, tree[("dst", dest)], plan.setbacks[load])
        keys.append((load, route_shape(lines, sites, plan.graph)))
    return sorted(range(len(legs)), key=keys.__getitem__)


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
    ArgumentError
        If `floor` is not a FloorPlan, `options` not a MatrixOptions, or
        `loads`, `scheduler` or `workers` is invalid.
    LayoutError
        If the floor's graph or one of its turns is impossible.
    LegVerificationError
        If a computed leg fails its verification.
    ScaleDependencyError
        If dask or networkx is missing.
    """
    require_scale()
    say = say or (lambda msg: None)
    require_instance(floor, "floor", FloorPlan, "a warehouse FloorPlan")
    require_instance(options, "options", MatrixOptions, "a MatrixOptions")
    loads = tuple(loads)
    if not loads or any(ld not in LOADS for ld in loads) or len(set(loads)) != len(loads):
        raise ArgumentError(f"loads must be a non-empty selection of {', '.join(LOADS)}, got {list(loads)!r}")
    if workers is not None:
        as_count(workers, "workers")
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
        turns, searched = _optimize_turns(runner, graph, jobs)
        seconds["turns"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        plan = make_plan(graph, turns, loads, options)
        order = _by_shape(plan, legs)
        shared = runner.share(plan)
        size = options.chunk or max(1, min(50, math.ceil(len(legs) / (8 * max(runner.workers, 1)))))
        chunks = _chunks([legs[i] for i in order], size)
        say(f"timing {len(legs)} legs in {len(chunks)} tasks of up to {size} legs")
        parts = runner.run(time_legs, [(shared, c) for c in chunks])
        seconds["matrix"] = time.perf_counter() - t0
    finally:
        runner.close()
    results = [None] * len(legs)
    for i, r in zip(order, (r for part, _ in parts for r in part)):
        results[i] = r
    work = {key: float(sum(w[key] for _, w in parts)) for key in WORK_KEYS}
    seconds["total"] = time.perf_counter() - t_start
    return MatrixResult(floor=floor, graph=graph, turns=turns, legs=results, loads=loads, options=options,
                        workers=runner.workers, scheduler=runner.name, seconds=seconds, work=work,
                        turn_searches=searched)
