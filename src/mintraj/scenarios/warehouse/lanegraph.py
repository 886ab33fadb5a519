"""The lane graph of a floor: nodes where lanes meet or stations stand, and
the turns an AGV can make at each junction.

Nodes are the lanes' ends, their crossings and the stations; an *arm* leaves
a node along one of the four axis headings (0 east, 1 north, 2 west, 3
south) to the next node on the same lane, and is drivable in that heading if
the lane is two-way or points that way.  A *junction* is a node with arms in
both axes; there, and only there, the AGV turns by 90 degrees (never by 180:
it does not reverse).  It never stops at a junction, only at stations, so the
time of a route is not a sum over its edges (see :mod:`.matrix`).

Each turn (junction, heading in, heading out) has room ``e_max``: how far
before and after the junction the curves may begin and end, the smaller of
its two arms, each cut at half its length if it leads to another junction
(whose turns need the other half).  The turn's *geometry* is that room and
the racks and walls around the junction seen in the turn's own frame (the
junction at the origin, arriving along +x, turning left; a right turn is
mirrored), rounded to 1 um: turns with equal geometry are optimised once
(:mod:`.corner`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ...errors import LayoutError
from ...geometry import Line, Path, QuinticBezier
from .floor import ON_LANE_TOL, FloorPlan

__all__ = ["HEADINGS", "Node", "Arm", "TurnSite", "TurnGeometry", "LaneGraph", "build_lane_graph",
           "pieces_path"]

#: Unit vectors of the four headings 0 east, 1 north, 2 west, 3 south.
HEADINGS = ((1, 0), (0, 1), (-1, 0), (0, -1))
# The racks and walls that can matter to a turn lie within the margin and this
# pad (m) of the quarter its curves occupy: a left turn of constant curvature
# sign stays left of the incoming lane and short of the outgoing one, in the
# square [-e_max, 0] x [0, e_max] of its own frame.  (A curve that left it
# would still be caught by the clearance check of every leg against every rack.)
_WINDOW_PAD = 0.1
# Least room for a turn, m: below this a station or junction stands so close
# to another junction that no curve of the paper's construction fits.
MIN_TURN_ROOM = 0.05


@dataclass(frozen=True)
class Node:
    """A node of the lane graph.

    Attributes
    ----------
    index : int
    x, y : float
        Position, m.
    kind : str
        "junction", "station", "end" (a lane's dead end) or "joint" (two
        collinear lanes meet).
    name : str
        ``J<n>`` for junctions, the station's name, ``N<index>`` otherwise.
    """

    index: int
    x: float
    y: float
    kind: str
    name: str


@dataclass(frozen=True)
class Arm:
    """The lane piece from a node to its neighbour in one heading."""

    to: int
    length: float
    drivable: bool


@dataclass(frozen=True)
class TurnGeometry:
    """What a turn's optimum depends on, in the turn's own frame.

    Attributes
    ----------
    room : float
        e_max: the curves begin and end at most this far from the junction, m.
    margin : float
        Least distance to an obstacle, m.
    obstacles : tuple of tuple
        Racks and walls near the junction as ``(x_min, y_min, x_max, y_max)``
        in the frame where the AGV arrives along +x at the origin and turns
        left (to +y), clipped to the window, m.
    """

    room: float
    margin: float
    obstacles: tuple[tuple[float, float, float, float], ...]


@dataclass(frozen=True)
class TurnSite:
    """One possible turn: at `junction`, from heading `h_in` to `h_out`.

    ``geometry`` indexes :attr:`LaneGraph.geometries`.
    """

    junction: int
    h_in: int
    h_out: int
    geometry: int

    @property
    def left(self) -> bool:
        return (self.h_out - self.h_in) % 4 == 1

    def frame(self) -> np.ndarray:
        """The 2x2 map from the turn's frame to the floor (rotation, mirror for a right turn)."""
        c, s = HEADINGS[self.h_in]
        m = 1 if self.left else -1
        return np.array([[c, -s * m], [s, c * m]], dtype=float)


@dataclass
class LaneGraph:
    """Nodes, arms, stations and turn sites of a floor (build with :func:`build_lane_graph`)."""

    plan: FloorPlan
    nodes: list[Node]
    arms: dict[tuple[int, int], Arm]
    station_node: dict[str, int]
    turns: dict[tuple[int, int, int], TurnSite]
    geometries: list[TurnGeometry]

    @property
    def junctions(self) -> list[Node]:
        return [n for n in self.nodes if n.kind == "junction"]

    def point(self, node: int) -> np.ndarray:
        n = self.nodes[node]
        return np.array([n.x, n.y])

    def routing_graph(self, turn_lengths: Mapping[tuple[int, int, int], tuple[float, float]]):
        """A networkx DiGraph over (node, heading) states whose path weights are
        the driven lengths, m.

        Parameters
        ----------
        turn_lengths : mapping
            (junction, h_in, h_out) -> (arc length of the turn's curves,
            its setback e), m.  A turn not in the mapping is not offered.

        Notes
        -----
        State ``("n", p, h)`` is "at node p, heading h".  A straight edge
        weighs the arm's length; a turning edge at p weighs the outgoing arm's
        length minus the two straight pieces the curves replace plus the
        curves' length (>= 0, because e is at most the arm's length and the
        curves are longer than their chord, sqrt(2) e).  ``("src", name)`` and
        ``("dst", name)`` are each station's departure and arrival.
        """
        import networkx as nx

        g = nx.DiGraph()
        for (p, h), arm in self.arms.items():
            if not arm.drivable:
                continue
            # arriving at p along h (or starting at p), go straight on
            g.add_edge(("n", p, h), ("n", arm.to, h), w=arm.length)
            for h_in in ((h + 1) % 4, (h + 3) % 4):
                key = (p, h_in, h)
                if key in turn_lengths:
                    length, e = turn_lengths[key]
                    g.add_edge(("n", p, h_in), ("n", arm.to, h), w=arm.length - 2.0 * e + length)
        for name, p in self.station_node.items():
            for h in range(4):
                arm = self.arms.get((p, h))
                if arm is not None and arm.drivable:
                    g.add_edge(("src", name), ("n", arm.to, h), w=arm.length)
                g.add_edge(("n", p, h), ("dst", name), w=0.0)
        return g

    def route_nodes(self, states: Sequence) -> tuple[list[int], list[int]]:
        """Nodes and headings of a route's inner states (src and dst dropped)."""
        inner = [s for s in states if s[0] == "n"]
        return [s[1] for s in inner], [s[2] for s in inner]

    def route_pieces(self, start: str, states: Sequence, setbacks: Mapping[tuple[int, int, int], float]
                     ) -> tuple[list[tuple[np.ndarray, np.ndarray]], list[tuple[int, int, int]], list[str]]:
        """The straight pieces of a route, its turns and the junctions it passes.

        Parameters
        ----------
        start : str
            The departure station.
        states : sequence
            From ``("src", start)`` to ``("dst", end)`` in :meth:`routing_graph`.
        setbacks : mapping
            (junction, h_in, h_out) -> the turn's setback e, m.

        Returns
        -------
        lines : list of (start point, end point)
            The straight pieces in driving order, one more than the turns
            (a piece can have zero length: a station where a turn begins).
        sites : list of (junction, h_in, h_out)
            The turns, the i-th between lines i and i + 1.
        passed : list of str
            The names of the junctions passed.
        """
        nodes, heads = self.route_nodes(states)
        cur = self.point(self.station_node[start])
        lines, sites, passed = [], [], []
        for i in range(len(nodes) - 1):
            q, h, h2 = nodes[i], heads[i], heads[i + 1]
            if self.nodes[q].kind == "junction":
                passed.append(self.nodes[q].name)
            if h2 == h:
                continue
            e = setbacks[(q, h, h2)]
            jq = self.point(q)
            a = jq - e * np.array(HEADINGS[h], dtype=float)
            lines.append((cur, a))
            sites.append((q, h, h2))
            cur = jq + e * np.array(HEADINGS[h2], dtype=float)
        lines.append((cur, self.point(nodes[-1])))
        return lines, sites, passed

    def turn_curves(self, site: tuple[int, int, int], control_points: Sequence) -> tuple[QuinticBezier, QuinticBezier]:
        """The two curves of turn `site` on the floor, from their control points in the turn's frame."""
        frame = self.turns[site].frame()
        jq = self.point(site[0])
        c1, c2 = (QuinticBezier(jq + np.asarray(cp) @ frame.T) for cp in control_points)
        return c1, c2

    def route_path(self, start: str, states: Sequence,
                   curves: Mapping[tuple[int, int, int], tuple]) -> tuple[Path, list[str], int]:
        """The G2 path of a route, the junctions it passes, and its number of turns.

        Parameters
        ----------
        start : str
            The departure station.
        states : sequence
            From ``("src", start)`` to ``("dst", end)`` in :meth:`routing_graph`.
        curves : mapping
            (junction, h_in, h_out) -> (e, (curve 1, curve 2)): the turn's
            setback and its curves on the floor (:meth:`turn_curves`).
        """
        lines, sites, passed = self.route_pieces(start, states, {k: v[0] for k, v in curves.items()})
        return pieces_path(lines, sites, curves), passed, len(sites)

    def station_pairs(self) -> list[tuple[str, str]]:
        names = [s.name for s in self.plan.stations]
        return [(a, b) for a in names for b in names if a != b]


def pieces_path(lines: Sequence[tuple[np.ndarray, np.ndarray]], sites: Sequence[tuple[int, int, int]],
                curves: Mapping[tuple[int, int, int], tuple]) -> Path:
    """The path of a route from :meth:`LaneGraph.route_pieces` and the turns' curves
    (``site -> (e, (curve 1, curve 2))``); lines of zero length are left out."""
    segs = []
    for i, (p, q) in enumerate(lines):
        if math.hypot(*(q - p)) > 1e-12:
            segs.append(Line(p, q))
        if i < len(sites):
            segs.extend(curves[sites[i]][1])
    return Path(segs)


def _key(x: float, y: float) -> tuple[float, float]:
    return (round(x, 9), round(y, 9))


def build_lane_graph(plan: FloorPlan) -> LaneGraph:
    """The lane graph of `plan`, with every turn's geometry.

    Raises
    ------
    LayoutError
        If a station stands on a junction, a turn has no room, or some
        station cannot be reached from another.
    """
    points: dict[tuple[float, float], tuple[float, float]] = {}
    on_lane: list[list[tuple[float, float]]] = []
    station_at: dict[tuple[float, float], str] = {}
    for ln in plan.lanes:
        pts = [ln.start, ln.end]
        for other in plan.lanes:
            if other.horizontal == ln.horizontal:
                # collinear lanes that touch end to end share that end point
                if other.offset == ln.offset and other is not ln:
                    for q in (other.start, other.end):
                        if ln.span[0] <= (q[0] if ln.horizontal else q[1]) <= ln.span[1]:
                            pts.append(q)
                continue
            lo, hi = other.span
            if lo <= ln.offset <= hi and ln.span[0] <= other.offset <= ln.span[1]:
                pts.append((other.offset, ln.offset) if ln.horizontal else (ln.offset, other.offset))
        for s in plan.stations:
            if ln.distance(s.point) <= ON_LANE_TOL:
                q = (s.x, ln.offset) if ln.horizontal else (ln.offset, s.y)
                pts.append(q)
                station_at.setdefault(_key(*q), s.name)
        for q in pts:
            points.setdefault(_key(*q), q)
        on_lane.append(pts)
    order = sorted(points, key=lambda k: (k[1], k[0]))
    index = {k: i for i, k in enumerate(order)}
    arms: dict[tuple[int, int], Arm] = {}
    for ln, pts in zip(plan.lanes, on_lane):
        ax = 0 if ln.horizontal else 1
        ids = sorted({index[_key(*q)] for q in pts}, key=lambda i: points[order[i]][ax])
        forward = 0 if ln.horizontal else 1     # heading of increasing coordinate
        lane_dir = forward if (ln.end[ax] > ln.start[ax]) else (forward + 2) % 4
        for a, b in zip(ids, ids[1:]):
            d = abs(points[order[b]][ax] - points[order[a]][ax])
            arms[(a, forward)] = Arm(b, d, (not ln.one_way) or lane_dir == forward)
            arms[(b, forward + 2)] = Arm(a, d, (not ln.one_way) or lane_dir == forward + 2)
    nodes: list[Node] = []
    n_junction = 0
    for i, k in enumerate(order):
        x, y = points[k]
        axes = {h % 2 for h in range(4) if (i, h) in arms}
        if len(axes) == 2:
            n_junction += 1
            kind, name = "junction", f"J{n_junction}"
            if k in station_at:
                raise LayoutError(
                    f"station {station_at[k]!r} at ({x}, {y}) stands on junction {name}: "
                    "stations must be on a straight part of a lane"
                )
        elif k in station_at:
            kind, name = "station", station_at[k]
        else:
            kind = "end" if sum((i, h) in arms for h in range(4)) == 1 else "joint"
            name = f"N{i}"
        nodes.append(Node(i, x, y, kind, name))
    graph = LaneGraph(plan=plan, nodes=nodes, arms=arms,
                      station_node={nodes[index[k]].name: index[k] for k in station_at},
                      turns={}, geometries=[])
    _add_turns(graph)
    _check_reachable(graph)
    return graph


def _room(graph: LaneGraph, node: int, h: int) -> float:
    arm = graph.arms[(node, h)]
    return 0.5 * arm.length if graph.nodes[arm.to].kind == "junction" else arm.length


def _add_turns(graph: LaneGraph) -> None:
    import networkx as nx

    plan = graph.plan
    rooms: dict[tuple[int, int, int], float] = {}
    for j in graph.junctions:
        for h_in in range(4):
            back = graph.arms.get((j.index, (h_in + 2) % 4))
            if back is None or not graph.arms[(back.to, h_in)].drivable:
                continue
            for h_out in ((h_in + 1) % 4, (h_in + 3) % 4):
                arm = graph.arms.get((j.index, h_out))
                if arm is not None and arm.drivable:
                    rooms[(j.index, h_in, h_out)] = min(_room(graph, j.index, (h_in + 2) % 4),
                                                        _room(graph, j.index, h_out))
    # Only turns on some station-to-station route matter: a turn into a dead
    # end without a station (the AGV never turns round) or out of one is dropped.
    g = graph.routing_graph({k: (1.0, 0.0) for k in rooms})
    names = list(graph.station_node)
    ahead = set().union(*(nx.descendants(g, ("src", n)) for n in names))
    behind = set().union(*(nx.ancestors(g, ("dst", n)) for n in names))
    useful = ahead & behind
    geo_index: dict[tuple, int] = {}
    for (j, h_in, h_out), room in sorted(rooms.items()):
        arm = graph.arms[(j, h_out)]
        if ("n", j, h_in) not in useful or ("n", arm.to, h_out) not in useful:
            continue
        node = graph.nodes[j]
        if room < MIN_TURN_ROOM:
            back = graph.arms[(j, (h_in + 2) % 4)]
            near = graph.nodes[back.to] if back.length <= arm.length else graph.nodes[arm.to]
            raise LayoutError(
                f"no turn fits at junction {node.name} ({node.x}, {node.y}): {near.kind} {near.name!r} "
                f"at ({near.x}, {near.y}) leaves only {room:.3f} m of straight lane before it"
            )
        frame = TurnSite(j, h_in, h_out, -1).frame()
        geo = _geometry(plan, np.array([node.x, node.y]), frame, room)
        key = (geo.room, geo.margin, geo.obstacles)
        gi = geo_index.setdefault(key, len(graph.geometries))
        if gi == len(graph.geometries):
            graph.geometries.append(geo)
        graph.turns[(j, h_in, h_out)] = TurnSite(j, h_in, h_out, gi)


def _geometry(plan: FloorPlan, junction: np.ndarray, frame: np.ndarray, room: float) -> TurnGeometry:
    w = plan.margin + _WINDOW_PAD
    lo_x, hi_x, lo_y, hi_y = -room - w, w, -w, room + w
    obs = []
    # frame is orthogonal with entries 0 and +-1: its transpose maps back exactly
    for r in plan.obstacles:
        corners = np.array([[r[0], r[1]], [r[2], r[3]]]) - junction
        local = corners @ frame          # rows: frame.T @ point
        x0, x1 = sorted(local[:, 0])
        y0, y1 = sorted(local[:, 1])
        x0, y0, x1, y1 = max(x0, lo_x), max(y0, lo_y), min(x1, hi_x), min(y1, hi_y)
        if x1 > x0 and y1 > y0:
            obs.append(tuple(round(float(v), 6) + 0.0 for v in (x0, y0, x1, y1)))
    return TurnGeometry(room=round(room, 6), margin=plan.margin, obstacles=_union_strips(obs))


def _union_strips(rects: list[tuple[float, float, float, float]]) -> tuple[tuple[float, float, float, float], ...]:
    """The union of rectangles in one canonical form: horizontal strips between
    consecutive edge ordinates, each a set of merged x-intervals, with equal
    neighbouring strips joined.  Two racks side by side and one long rack give
    the same form, so their turns share one optimisation."""
    ys = sorted({v for r in rects for v in (r[1], r[3])})
    strips: list[tuple[float, float, tuple]] = []
    for y0, y1 in zip(ys, ys[1:]):
        xs = sorted((r[0], r[2]) for r in rects if r[1] <= y0 and r[3] >= y1)
        merged: list[list[float]] = []
        for a, b in xs:
            if merged and a <= merged[-1][1]:
                merged[-1][1] = max(merged[-1][1], b)
            else:
                merged.append([a, b])
        ivs = tuple((a, b) for a, b in merged)
        if strips and strips[-1][1] == y0 and strips[-1][2] == ivs:
            strips[-1] = (strips[-1][0], y1, ivs)
        elif ivs:
            strips.append((y0, y1, ivs))
    return tuple((a, y0, b, y1) for y0, y1, ivs in strips for a, b in ivs)


def _check_reachable(graph: LaneGraph) -> None:
    import networkx as nx

    # every turn offered, with a placeholder length: reachability is topological
    g = graph.routing_graph({k: (1.0, 0.0) for k in graph.turns})
    names = [s.name for s in graph.plan.stations]
    for a in names:
        seen = nx.descendants(g, ("src", a))
        for b in names:
            if b != a and ("dst", b) not in seen:
                raise LayoutError(
                    f"station {b!r} cannot be reached from station {a!r} on the lanes (check the "
                    "one-way lanes and the dead ends: the AGV never turns round)"
                )
