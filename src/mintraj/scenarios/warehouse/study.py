"""The warehouse study of the paper's section 6.2: optimal turns and Table 3.

1. Path F: the turn shape (:class:`~.turns.TurnShape`) that minimises the
   travel time of the loaded AGV on the leg PUP -> symmetric DOP (A -> A'),
   starting and stopping at rest.  Path N: the same for the empty AGV on the
   way back, DOP -> PUP (A' -> A).  Because the AGV stops at every station,
   each optimisation needs only one leg (half the circular route: four
   segments instead of eight).
2. Table 3: for each pair (PUP, DOP) the circular route PUP -> DOP (loaded)
   -> PUP (empty), clockwise, with v = 0 and a = 0 at both stations, in three
   cases: N loaded + N empty, F loaded + F empty, F loaded + N empty; ``mu``
   is the increase in percent over the last case.

The optimiser is :func:`mintraj.optimize.shape_search.shape_search` (the
one the travel-time matrix uses for its junction turns): a coarse grid over
the free parameters (the joint offset by its logarithm, the others mapped
into the convex region by sigmoids, :class:`_ShapeMap`) followed by
Nelder-Mead; a turn that comes closer than the margin to a rack or wall is
penalised in proportion to the shortfall, and the final shape is checked
without tolerance.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ...errors import GeometryError, LayoutError
from ...geometry import QuinticBezier
from ...limits import Limits
from ...optimize.shape_search import logit, shape_search, sigmoid
from ...optimize.travel_time import TravelTimeProblem
from ...validation import as_count, require_instance
from .layout import Layout, LegPlan
from .turns import TurnShape, check_leg_clear, leg_path

__all__ = [
    "TurnOptimum",
    "Table3Row",
    "StudyResult",
    "CASES",
    "leg_trajectory",
    "optimize_turn",
    "run_study",
    "table3_markdown",
    "table3_csv_rows",
    "leg_file_name",
]

#: The three route cases of Table 3: (turn on PUP -> DOP, turn on DOP -> PUP).
CASES: tuple[tuple[str, str], ...] = (("N", "N"), ("F", "F"), ("F", "N"))

Progress = Callable[[str], None]


def _min_time_profile(path, limits: Limits, ds: float, polish: bool | None = None):
    # One indirection so that the study has a single call site of the profile.
    from ...profile import min_time_profile

    return min_time_profile(path, limits, v_start=0.0, a_start=0.0, v_end=0.0, a_end=0.0, ds=ds,
                            polish=polish)


def leg_trajectory(layout: Layout, plan: LegPlan, shape: TurnShape, limits: Limits, ds: float = 0.02,
                   polish: bool | None = None):
    """Minimum-time trajectory of one leg, at rest at both stations.

    Parameters
    ----------
    layout : Layout
    plan : LegPlan
        From :meth:`Layout.leg`.
    shape : TurnShape
    limits : Limits
    ds : float
        Arc-length step of the speed profile's grid, m.
    polish : bool or None
        The speed profile's optimisation stage (see
        :func:`mintraj.min_time_profile`); the turn optimisation evaluates
        legs without it.

    Returns
    -------
    Trajectory
    """
    return _min_time_profile(leg_path(layout, plan, shape), limits, ds, polish)


@dataclass(frozen=True)
class TurnOptimum:
    """Result of :func:`optimize_turn`.

    Attributes
    ----------
    name : str
        "F" or "N".
    shape : TurnShape
    leg : tuple of str
        The (start, end) stations of the leg it was optimised on.
    leg_time : float
        Travel time of that leg, s.
    clearance : float
        Smallest distance of the turn to a rack or wall, m.
    free_joint_curvature : bool
    n_evaluations : int
        Speed profiles computed.
    n_failures : int
        Candidate shapes whose construction or speed profile failed (skipped).
    seconds : float
        Wall time of the optimisation, s.
    """

    name: str
    shape: TurnShape
    leg: tuple[str, str]
    leg_time: float
    clearance: float
    free_joint_curvature: bool
    n_evaluations: int
    seconds: float
    n_failures: int = 0


class _ShapeMap:
    """Unconstrained optimiser variables <-> a sane TurnShape.

    With zero curvature and zero curvature derivative at the aisle line, the
    construction puts P0, P1, P2 and P3 of each curve on that line, so the
    control polygon is convex only if P3 lies beyond P2 and P4 lies between
    the two aisle lines.  Outside that region the curve folds back (cusps,
    curvature sign changes), never a candidate for a fast turn, so the
    optimiser works inside it: ``z = (log e, logit u5, logit u1[, logit uk])``
    with ``e`` the joint offset, ``d5 = u5 * d5_max``, ``kappa_j = uk * 0.8 e /
    d5**2`` (free curvature) and ``d1 = u1 * (e - 1.25 d5**2 kappa_j) / 1.5``.
    """

    def __init__(self, half_gap: float, free_k: bool) -> None:
        self.h = half_gap
        self.free_k = free_k

    def shape(self, z: np.ndarray) -> TurnShape:
        h = self.h
        e = math.exp(max(-8.0, min(5.0, float(z[0]))))
        if self.free_k:
            d5 = sigmoid(z[1]) * h
            k = sigmoid(z[3]) * 0.8 * e / (d5 * d5)
        else:
            k = 2.0 * e / (e * e + h * h)
            d5 = sigmoid(z[1]) * min(h, math.sqrt(0.8 * e / k))
        d1 = sigmoid(z[2]) * (e - 1.25 * d5 * d5 * k) / 1.5
        return TurnShape(d1, d5, e, k if self.free_k else None)

    def z(self, shape: TurnShape) -> np.ndarray:
        h, e = self.h, shape.joint_offset
        k = shape.joint_curvature if shape.joint_curvature is not None else 2.0 * e / (e * e + h * h)
        d5_max = h if self.free_k else min(h, math.sqrt(0.8 * e / k))
        u5 = shape.d5 / d5_max
        d5 = min(u5, 0.999) * d5_max
        u1 = 1.5 * shape.d1 / max(e - 1.25 * d5 * d5 * k, 1e-9)
        z = [math.log(e), logit(u5), logit(u1)]
        if self.free_k:
            z.append(logit(k * d5 * d5 / (0.8 * e)))
        return np.array(z)


def optimize_turn(
    layout: Layout,
    limits: Limits,
    start: str,
    end: str,
    *,
    name: str = "F",
    free_joint_curvature: bool = False,
    max_evaluations: int = 400,
    grid: int = 4,
    ds: float = 0.02,
    seeds: tuple[TurnShape, ...] = (),
) -> TurnOptimum:
    """Find the turn shape of least travel time on the leg `start` -> `end`.

    Parameters
    ----------
    layout : Layout
    limits : Limits
        The AGV's limits on this leg (loaded or not).
    start, end : str
        Station names; the leg starts and ends at rest.
    name : str
        Label of the result ("F" or "N").
    free_joint_curvature : bool
        If False (default, as in the paper: three parameters d1, d5 and the
        joint position), the joint curvature follows the arc rule of
        :mod:`.turns`; if True it is a fourth free parameter.
    max_evaluations : int
        Budget of speed profiles for the Nelder-Mead stage (the grid stage
        adds ``grid**3`` or ``grid**4``).
    grid : int
        Points per parameter of the initial coarse grid (>= 1).
    ds : float
        Arc-length step of the speed profile's grid, m.
    seeds : tuple of TurnShape
        Extra starting points besides the grid (e.g. the other load's optimum).

    Raises
    ------
    ArgumentError
        If `layout` is not a Layout, `limits` not a Limits, `grid` not an
        integer >= 1 or `max_evaluations` not one >= 0.
    LayoutError
        If no turn of this kind keeps the margin to every rack and wall.
    """
    require_instance(layout, "layout", Layout, "a warehouse Layout")
    require_instance(limits, "limits", Limits, "a mintraj.Limits")
    as_count(grid, "grid")
    as_count(max_evaluations, "max_evaluations", minimum=0)
    t0 = time.perf_counter()
    plan = layout.leg(start, end)
    gap = abs(float((plan.line_out_start - plan.line_in_end) @ np.array([-math.sin(plan.heading_in), math.cos(plan.heading_in)])))
    h = 0.5 * gap
    smap = _ShapeMap(h, free_joint_curvature)
    lam = np.linspace(0.0, 1.0, 400)

    def build(z: np.ndarray):
        return leg_path(layout, plan, smap.shape(z))

    def slack(path, z: np.ndarray) -> np.ndarray:
        # The turn's two curves, at 400 points each in the curve parameter:
        # cheap enough for every evaluation (the final path is checked by arc
        # length); 0.1 mm of safety covers what they can miss (~3e-5 m).
        c1, c2 = [seg for seg in path.segments if isinstance(seg, QuinticBezier)]
        pts = np.vstack([c1.curve(lam), c2.curve(lam)])
        return np.array([float(layout.clearance(pts).min()) - (layout.margin + 1e-4)])

    # Coarse grid: the joint offset relative to the half-gap h, which sets
    # the scale of the turn; the other variables across their sane ranges.
    def lin(a, b):
        return np.linspace(a, b, grid) if grid > 1 else np.array([0.5 * (a + b)])

    axes = [np.log(lin(0.3, 1.1) * h), [logit(u) for u in lin(0.25, 0.85)], [logit(u) for u in lin(0.25, 0.85)]]
    if free_joint_curvature:
        axes.append([logit(u) for u in lin(0.25, 0.85)])
    # the two-step profile for hundreds of evaluations (the final legs of the
    # study get the optimisation stage); a turn that enters a rack costs 100 s
    # per metre of intrusion: large against the ~1 % differences of interest,
    # yet graded so that the simplex walks back to the feasible side
    problem = TravelTimeProblem(build=build, limits=limits, slacks=slack, n_slacks=1,
                                v_end=0.0, a_end=0.0, ds=ds)
    found = shape_search(problem, axes, seeds=[smap.z(seed) for seed in seeds],
                         max_evaluations=max_evaluations, simplex_step=0.3)
    if not found.found:
        raise LayoutError(
            f"no turn could be built on leg {start!r} -> {end!r} ({found.n_failures} speed profiles failed)"
        )
    best_z, n_eval, n_fail = found.x, found.n_evaluations, found.n_failures
    shape = smap.shape(best_z)
    try:
        path = leg_path(layout, plan, shape)
        clearance = check_leg_clear(layout, path, f"the best turn found on leg {start!r} -> {end!r}")
    except GeometryError as exc:
        raise LayoutError(f"no turn fits on leg {start!r} -> {end!r}: {exc}") from None
    t = float(leg_trajectory(layout, plan, shape, limits, ds).duration)
    return TurnOptimum(
        name=name,
        shape=shape,
        leg=(start, end),
        leg_time=t,
        clearance=clearance,
        free_joint_curvature=free_joint_curvature,
        n_evaluations=n_eval + 1,
        n_failures=n_fail,
        seconds=time.perf_counter() - t0,
    )


@dataclass(frozen=True)
class Table3Row:
    """One row of Table 3.

    Attributes
    ----------
    pup, dop : str
        Station names.
    pup_to_dop_path, dop_to_pup_path : str
        "F" or "N": the turn shape on each leg (the AGV is loaded on the
        first leg and empty on the second).
    travel_time_s : float
        Time of the whole circular route, s.
    mu_percent : float
        Increase over the F + N case of the same pair, percent.
    leg_times_s : tuple of float
        The two legs' times, s.
    """

    pup: str
    dop: str
    pup_to_dop_path: str
    dop_to_pup_path: str
    travel_time_s: float
    mu_percent: float
    leg_times_s: tuple[float, float]


@dataclass
class StudyResult:
    """Everything :func:`run_study` computed.

    Attributes
    ----------
    layout : Layout
    turns : dict
        "F" and "N" -> TurnOptimum.
    rows : list of Table3Row
        In the paper's order: case N+N for every pair, then F+F, then F+N.
    legs : dict
        ``(from, to, turn, load)`` -> Trajectory, for every leg in the table
        (load is "loaded" or "unloaded").
    seconds : float
        Wall time of the whole study, s.
    """

    layout: Layout
    turns: dict[str, TurnOptimum]
    rows: list[Table3Row]
    legs: dict[tuple[str, str, str, str], object] = field(default_factory=dict)
    seconds: float = 0.0

    def fastest_case(self, dop: str) -> Table3Row:
        """The row of least travel time for the pair (PUP, `dop`)."""
        rows = [r for r in self.rows if r.dop == dop]
        return min(rows, key=lambda r: r.travel_time_s)


def run_study(
    layout: Layout,
    *,
    ds: float = 0.02,
    leg_ds: float = 0.005,
    max_evaluations: int = 400,
    grid: int = 4,
    free_joint_curvature: bool = False,
    progress: Progress | None = None,
) -> StudyResult:
    """Optimise paths F and N and compute Table 3 for the layout's study.

    Parameters
    ----------
    layout : Layout
        Must have a ``[study]`` table (the default layout has one).
    ds : float
        Arc-length step of the speed profiles inside the optimisations, m.
    leg_ds : float
        Arc-length step of the final legs (Table 3, the CSV files), m: finer,
        since these are the reported and verified trajectories.
    max_evaluations, grid, free_joint_curvature
        Passed to :func:`optimize_turn` for both turns.
    progress : callable, optional
        Called with a one-line message at each stage.

    Raises
    ------
    ArgumentError
        If `layout` is not a Layout (or an option of :func:`optimize_turn`
        is invalid).
    LayoutError
        If the layout has no study, or a turn does not fit on some leg.
    """
    say = progress or (lambda msg: None)
    require_instance(layout, "layout", Layout, "a warehouse Layout")
    if layout.study is None:
        raise LayoutError(f"layout {layout.name!r} has no [study] table (pup, symmetric_dop, dops)")
    t0 = time.perf_counter()
    st = layout.study
    turns: dict[str, TurnOptimum] = {}
    for name, limits, leg in (
        ("F", layout.loaded, (st.pup, st.symmetric_dop)),
        ("N", layout.unloaded, (st.symmetric_dop, st.pup)),
    ):
        say(f"optimising path {name} on {leg[0]} -> {leg[1]} ({'loaded' if name == 'F' else 'unloaded'})")
        opt = optimize_turn(
            layout, limits, *leg, name=name, free_joint_curvature=free_joint_curvature,
            max_evaluations=max_evaluations, grid=grid, ds=ds,
        )
        turns[name] = opt
        say(
            f"  path {name}: d1={opt.shape.d1:.4f} m, d5={opt.shape.d5:.4f} m, "
            f"joint offset={opt.shape.joint_offset:.4f} m, leg time {opt.leg_time:.4f} s "
            f"({opt.n_evaluations} profiles, {opt.n_failures} failed, {opt.seconds:.1f} s)"
        )

    # Multi-start across loads: if the other load's turn is faster on this
    # leg than the turn optimised for it, the optimiser was caught in a local
    # minimum; restart it from there.
    for name, other in (("F", "N"), ("N", "F")):
        opt = turns[name]
        plan = layout.leg(*opt.leg)
        limits = layout.loaded if name == "F" else layout.unloaded
        t_other = float(leg_trajectory(layout, plan, turns[other].shape, limits, ds).duration)
        if t_other < opt.leg_time:
            say(f"  path {other} is faster than {name} on {opt.leg[0]} -> {opt.leg[1]}: re-optimising {name} from it")
            opt = optimize_turn(
                layout, limits, *opt.leg, name=name, free_joint_curvature=free_joint_curvature,
                max_evaluations=max_evaluations, grid=1, ds=ds, seeds=(turns[other].shape,),
            )
            if opt.leg_time < turns[name].leg_time:
                turns[name] = opt

    legs: dict[tuple[str, str, str, str], object] = {}

    def leg(a: str, b: str, turn: str, load: str):
        key = (a, b, turn, load)
        if key not in legs:
            plan = layout.leg(a, b)
            path = leg_path(layout, plan, turns[turn].shape)
            check_leg_clear(layout, path, f"path {turn} on leg {a!r} -> {b!r}")
            limits = layout.loaded if load == "loaded" else layout.unloaded
            say(f"timing the {load} leg {a} -> {b} on path {turn}")
            legs[key] = _min_time_profile(path, limits, leg_ds)
        return legs[key]

    say(f"computing {len(CASES) * len(st.dops)} route times")
    times: dict[tuple[str, tuple[str, str]], tuple[float, float]] = {}
    for dop in st.dops:
        for case in CASES:
            t1 = float(leg(st.pup, dop, case[0], "loaded").duration)
            t2 = float(leg(dop, st.pup, case[1], "unloaded").duration)
            times[(dop, case)] = (t1, t2)
    rows = []
    for case in CASES:
        for dop in st.dops:
            t1, t2 = times[(dop, case)]
            ref = sum(times[(dop, CASES[-1])])
            total = t1 + t2
            rows.append(
                Table3Row(
                    pup=st.pup, dop=dop, pup_to_dop_path=case[0], dop_to_pup_path=case[1],
                    travel_time_s=total, mu_percent=100.0 * (total - ref) / ref, leg_times_s=(t1, t2),
                )
            )
    elapsed = time.perf_counter() - t0
    say(f"study done in {elapsed:.1f} s")
    return StudyResult(layout=layout, turns=turns, rows=rows, legs=legs, seconds=elapsed)


#: What the route cases of Table 3 mean (printed under the table).
TABLE3_NOTE = (
    "Path F is the turn optimised for the loaded AGV (F = full), path N the one optimised "
    "for the unloaded AGV (N = none); the subscript is the load a leg is driven with, so "
    "N_F is path N driven loaded (PUP -> DOP) and F_N path F driven unloaded (DOP -> PUP). "
    "μ: the route's travel time above the fastest case of the same pair, %."
)


def table3_markdown(result: StudyResult) -> str:
    """Table 3 as a Markdown table in the paper's layout.

    ``F_N`` reads "path F driven by the unloaded AGV" (the paper's
    subscripts give the load: F full, N none).
    """
    lines = [
        "| Circular route case | | Pick-up point (PUP) | Drop-off point (DOP) | Travel time [s] | μ [%] |",
        "| :---: | :---: | :---: | :---: | :---: | :---: |",
        "| PUP → DOP | DOP → PUP | | | | |",
    ]
    last = None
    for r in result.rows:
        case = (r.pup_to_dop_path, r.dop_to_pup_path)
        first = case != last
        last = case
        c1 = f"{case[0]}_F" if first else ""
        c2 = f"{case[1]}_N" if first else ""
        lines.append(f"| {c1} | {c2} | {r.pup} | {r.dop} | {r.travel_time_s:.2f} | {r.mu_percent:.2f} |")
    lines += ["", TABLE3_NOTE]
    return "\n".join(lines) + "\n"


def table3_csv_rows(result: StudyResult) -> list[list[str]]:
    """Table 3 as CSV rows (header first)."""
    out = [["pup", "dop", "pup_to_dop_path", "dop_to_pup_path", "travel_time_s", "mu_percent"]]
    for r in result.rows:
        out.append(
            [r.pup, r.dop, r.pup_to_dop_path, r.dop_to_pup_path, f"{r.travel_time_s:.6f}", f"{r.mu_percent:.6f}"]
        )
    return out


def leg_file_name(start: str, end: str, turn: str, load: str) -> str:
    """File name of a leg's trajectory: ``<from>-<to>_<F|N>_<loaded|unloaded>.csv``.

    A prime in a station name becomes "prime" (``A'`` -> ``Aprime``) and any
    other character outside ``[A-Za-z0-9._]`` becomes "_", so that names are
    safe in every shell.
    """

    def clean(name: str) -> str:
        name = name.replace("'", "prime")
        return "".join(ch if (ch.isascii() and (ch.isalnum() or ch in "._")) else "_" for ch in name)

    return f"{clean(start)}-{clean(end)}_{turn}_{load}.csv"
