"""The 90-degree turn at a junction: two construction Béziers, optimised per load.

The paper's turn (:mod:`.turns`) joins two parallel aisle lines round a rack
end with two quintic Béziers of its construction (eqs. 9-17), C2 to the
lines and to each other.  A junction of the lane graph joins two
perpendicular lanes, and the turn there is built the same way, in the turn's
own frame (:class:`~.lanegraph.TurnGeometry`: arriving along +x at the
junction, the origin, and turning left to +y):

* curve 1 leaves the incoming lane at ``(-e, 0)`` with heading 0, curvature
  0 and ``dkappa/dlam = 0``, and ends at the *joint* on the corner's
  bisector, ``g (-1, 1)/sqrt(2)``, with heading 45 deg and curvature
  ``kappa_j``;
* curve 2 is its mirror image about the bisector (built from ``(0, e)``
  backwards and reversed), so it meets the outgoing lane with curvature 0
  and ``dkappa = 0`` and the joint with the same heading and curvature.

Free parameters, as in the paper: ``d1``, ``d5`` and the joint's position
``g``, plus the setback ``e`` <= the turn's room (the paper's turn has fixed
line ends; here the lanes run on to the junction).  ``kappa_j`` follows the
arc rule: the curvature of the circle through both line ends and the joint
(1/e for the circular arc, ``g = (sqrt 2 - 1) e``).  The optimiser works
inside the region where the control polygon is convex (P2 before P3 on the
lane), like :class:`~.study._ShapeMap`.

The objective is the travel time, rest to rest, of the turn between two
straight approaches long enough to reach v_max, with the speed profile's
two-step algorithm (``polish=False``) at 2 cm steps; a turn closer than the
margin to a rack or wall pays 100 s per metre of intrusion.  The search is
the one of the Tables 2-3 study (:func:`mintraj.optimize.shape_search.shape_search`:
a grid, then Nelder-Mead).  The final turn
is checked every 5 mm by arc length without tolerance.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ...errors import LayoutError
from ...geometry import Line, Path, QuinticBezier
from ...limits import Limits
from ...optimize.shape_search import logit, shape_search, sigmoid
from ...optimize.travel_time import TravelTimeProblem
from .floor import obstacle_clearance
from .lanegraph import TurnGeometry
from ...validation import as_count, require_instance

__all__ = ["CornerTurn", "corner_curves", "optimize_corner", "adopt_corner", "acceleration_distance"]

_SQRT2 = math.sqrt(2.0)
# The joint's distance from the junction as a multiple of the circular arc's
# ((sqrt 2 - 1) e): from a tight joint near the corner to nearly the chord.
_G_LO, _G_SPAN = 0.2, 1.45


@dataclass(frozen=True)
class CornerTurn:
    """An optimised turn of one geometry for one load.

    Attributes
    ----------
    geometry : int
        Index into :attr:`LaneGraph.geometries`.
    load : str
        "loaded" or "unloaded".
    e, g, d1, d5, kappa_joint : float
        Setback, joint distance from the junction, |P0P1|, |P4P5| (m) and
        joint curvature (1/m) in the turn's frame.
    control_points : tuple
        The two curves' control points (6 x 2 each) in the turn's frame, m.
    length : float
        Arc length of the two curves, m.
    leg_time : float
        Objective at the optimum: time of the turn between its approaches, s.
    clearance : float
        Least distance of the curves to a rack or wall (every 5 mm), m.
    n_evaluations, n_failures : int
        Speed profiles computed, candidates the construction or profile refused.
    seconds : float
        Wall time of the optimisation, s.
    candidates : tuple
        The curve points of every candidate the search measured against the
        obstacles, with the shortfall it found, m (see :func:`adopt_corner`).
    """

    geometry: int
    load: str
    e: float
    g: float
    d1: float
    d5: float
    kappa_joint: float
    control_points: tuple
    length: float
    leg_time: float
    clearance: float
    n_evaluations: int
    n_failures: int
    seconds: float
    candidates: tuple = field(default=(), repr=False, compare=False)

    def as_dict(self) -> dict:
        return {
            "geometry": self.geometry, "load": self.load, "e_m": self.e, "g_m": self.g,
            "d1_m": self.d1, "d5_m": self.d5, "kappa_joint_per_m": self.kappa_joint,
            "control_points_m": [np.asarray(c).tolist() for c in self.control_points],
            "length_m": self.length, "objective_time_s": self.leg_time,
            "clearance_m": self.clearance, "n_evaluations": self.n_evaluations,
            "n_failures": self.n_failures, "seconds": self.seconds,
        }


def _arc_rule(e: float, g: float) -> float:
    # circle through (-e, 0), (0, e) and the joint g (-1, 1)/sqrt 2: its centre
    # c (-1, 1)/sqrt 2 lies on the bisector, equidistant from the joint and (-e, 0)
    c = (g * g - e * e) / (2.0 * g - _SQRT2 * e)
    return 1.0 / abs(c - g)


def corner_curves(e: float, g: float, d1: float, d5: float) -> tuple[QuinticBezier, QuinticBezier, float]:
    """The two curves of a left turn in the turn's frame, and the joint curvature.

    Raises
    ------
    GeometryError
        If the construction fails for these parameters.
    """
    n = np.array([-1.0, 1.0]) / _SQRT2
    joint = g * n
    k = _arc_rule(e, g)
    c1 = QuinticBezier.from_construction((-e, 0.0), 0.0, d1, 0.0, joint, 0.25 * math.pi, d5, k)
    back = QuinticBezier.from_construction((0.0, e), -0.5 * math.pi, d1, 0.0, joint, 1.25 * math.pi, d5, -k)
    return c1, QuinticBezier(back.control_points[::-1]), k


def _shape(z: np.ndarray, room: float) -> tuple[float, float, float, float]:
    e = room * sigmoid(z[0])
    g = e * (_SQRT2 - 1.0) * (_G_LO + _G_SPAN * sigmoid(z[1]))
    k = _arc_rule(e, g)
    d5 = sigmoid(z[2]) * math.sqrt((e / _SQRT2 - g) / (1.25 * k))
    d1 = sigmoid(z[3]) * (e - _SQRT2 * (g + 1.25 * d5 * d5 * k)) / 1.5
    return e, g, d1, d5


def acceleration_distance(limits: Limits) -> float:
    """Distance to reach v_max from rest with a_t_max and j_t_max (a straight line), m."""
    v, a, j = limits.v_max, limits.a_t_max, limits.j_t_max
    t = v / a + a / j if v * j >= a * a else 2.0 * math.sqrt(v / j)
    return 0.5 * v * t


def _leg(room: float, approach: float, curves) -> Path:
    c1, c2 = curves
    start = c1.control_points[0]
    end = c2.control_points[-1]
    return Path([Line((-room - approach, 0.0), start), c1, c2, Line(end, (0.0, room + approach))])


def optimize_corner(
    geometry: TurnGeometry,
    limits: Limits,
    *,
    index: int = 0,
    load: str = "loaded",
    grid: int = 3,
    max_evaluations: int = 150,
    ds: float = 0.02,
) -> CornerTurn:
    """The turn of least travel time for one geometry and one load's limits.

    Parameters
    ----------
    geometry : TurnGeometry
    limits : Limits
    index, load
        Labels of the result.
    grid : int
        Points per parameter of the coarse grid that seeds Nelder-Mead (>= 1).
    max_evaluations : int
        Nelder-Mead's budget of speed profiles (>= 0).
    ds : float
        Arc-length step of the speed profiles of the search, m.

    Raises
    ------
    ArgumentError
        If `geometry` is not a TurnGeometry, `limits` not a Limits, `grid`
        not an integer >= 1 or `max_evaluations` not one >= 0.
    LayoutError
        If no turn of the construction keeps the margin to the racks and walls.
    """
    from ...profile import min_time_profile

    require_instance(geometry, "geometry", TurnGeometry, "a TurnGeometry")
    require_instance(limits, "limits", Limits, "a mintraj.Limits")
    as_count(grid, "grid")
    as_count(max_evaluations, "max_evaluations", minimum=0)
    t0 = time.perf_counter()
    obstacles = np.array(geometry.obstacles, dtype=float).reshape(-1, 4)
    room, margin = geometry.room, geometry.margin
    approach = acceleration_distance(limits) + 0.5
    lam = np.linspace(0.0, 1.0, 200)
    candidates = []

    def build(z: np.ndarray) -> Path:
        c1, c2, _ = corner_curves(*_shape(z, room))
        return _leg(room, approach, (c1, c2))

    def slack(path: Path, z: np.ndarray) -> np.ndarray:
        c1, c2 = path.segments[1:3]
        pts = np.vstack([c1.curve(lam), c2.curve(lam)])
        # 0.1 mm covers what 200 points a curve can miss between them
        slack = float(obstacle_clearance(obstacles, pts).min()) - (margin + 1e-4)
        candidates.append((pts, slack))
        return np.array([slack])

    def lin(a, b):
        return np.linspace(a, b, grid) if grid > 1 else np.array([0.5 * (a + b)])

    axes = [[logit(u) for u in lin(0.3, 0.9)], [logit(u) for u in lin(0.2, 0.8)],
            [logit(u) for u in lin(0.25, 0.85)], [logit(u) for u in lin(0.25, 0.85)]]
    problem = TravelTimeProblem(build=build, limits=limits, slacks=slack, n_slacks=1,
                                v_end=0.0, a_end=0.0, ds=ds)
    found = shape_search(problem, axes, max_evaluations=max_evaluations, simplex_step=0.4)
    if not found.found:
        raise LayoutError(f"no turn could be built for turn geometry {index} ({found.n_failures} candidates failed)")
    best_z = found.x
    n_eval, n_fail = found.n_evaluations, found.n_failures
    e, g, d1, d5 = _shape(best_z, room)
    c1, c2, k = corner_curves(e, g, d1, d5)
    turn = Path([c1, c2])
    pts = turn.sample(0.005).points
    clearance = float(obstacle_clearance(obstacles, pts).min())
    if clearance < margin:
        raise LayoutError(
            f"no turn fits in turn geometry {index} (room {room} m): the best one comes "
            f"{clearance:.3f} m close to a rack or wall, less than the margin {margin} m"
        )
    t = float(min_time_profile(_leg(room, approach, (c1, c2)), limits, ds=ds, polish=False).duration)
    return CornerTurn(
        geometry=index, load=load, e=e, g=g, d1=d1, d5=d5, kappa_joint=k,
        control_points=(c1.control_points.copy(), c2.control_points.copy()),
        length=float(turn.length), leg_time=t, clearance=clearance,
        n_evaluations=n_eval + 1, n_failures=n_fail, seconds=time.perf_counter() - t0,
        candidates=tuple(candidates),
    )


def _penalized(slack: float) -> float:
    # what the search's objective adds for this slack (shape_search's penalty)
    return -slack if slack < 0.0 else 0.0


def adopt_corner(turn: CornerTurn, source: TurnGeometry, geometry: TurnGeometry, index: int) -> CornerTurn | None:
    """`turn` (optimised for `source`) for `geometry`, if the search would have found it there.

    Both under the same limits.
    The search (:func:`optimize_corner`) sees the obstacles only through the
    penalty of each candidate it measures.  If every candidate of `turn`'s
    search gets the same penalty among `geometry`'s obstacles (typically
    none: racks that never come near the curves), the search in `geometry`
    evaluates the same objective values at the same points and ends at the
    same turn, so that turn is returned with its clearance in `geometry`,
    without a speed profile; otherwise None (the geometry needs its own
    search).

    Raises
    ------
    LayoutError
        If the adopted turn comes closer than the margin to `geometry`'s
        obstacles (it cannot: its candidates' clearances are equal).
    """
    if geometry.room != source.room or geometry.margin != source.margin:
        return None
    t0 = time.perf_counter()
    obstacles = np.array(geometry.obstacles, dtype=float).reshape(-1, 4)
    for pts, slack in turn.candidates:
        mine = float(obstacle_clearance(obstacles, pts).min()) - (geometry.margin + 1e-4)
        if _penalized(mine) != _penalized(slack):
            return None
    c1, c2, _ = corner_curves(turn.e, turn.g, turn.d1, turn.d5)
    clearance = float(obstacle_clearance(obstacles, Path([c1, c2]).sample(0.005).points).min())
    if clearance < geometry.margin:
        raise LayoutError(
            f"no turn fits in turn geometry {index} (room {geometry.room} m): the best one comes "
            f"{clearance:.3f} m close to a rack or wall, less than the margin {geometry.margin} m"
        )
    return replace(turn, geometry=index, clearance=clearance, seconds=time.perf_counter() - t0)
