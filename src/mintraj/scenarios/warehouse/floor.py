"""A real warehouse floor for fleet planning: racks, lanes, stations, the AGV.

Where :mod:`.layout` models the paper's figure 12 (parallel aisles, one
U-turn between them), a :class:`FloorPlan` is any warehouse whose AGVs drive
on straight lanes along the centre lines of its aisles and cross aisles, in
both axis directions, one-way or two-way, and turn where lanes meet (the
junctions of :mod:`.lanegraph`).  Stations (pick-up, drop-off, charging,
parking) lie anywhere on a lane.

Two sources: a TOML file (:func:`load_floor`, :func:`floor_from_mapping`, the
embedded :func:`default_floor`) and a MovingAI grid map
(:func:`floor_from_movingai`).  Every problem is a
:class:`~mintraj.errors.LayoutError` in one sentence that names the bad value.

TOML format (lengths in metres, y up the plan)::

    name = "my warehouse"
    floor = [x_min, y_min, x_max, y_max]    # optional walls

    [agv]
    half_width = 0.5        # m
    clearance = 0.1         # m; the margin kept to racks and walls is their sum

    [[rack]]                # one rectangle
    name = "R1"
    rect = [x_min, y_min, x_max, y_max]

    [[rack_block]]          # a grid of equal racks
    name = "B"              # racks B.1.1, B.1.2, ... (B.<row>.<column>)
    origin = [x, y]         # lower-left corner of the first rack
    size = [w, h]           # one rack
    count = [nx, ny]        # racks along x and along y
    gap = [gx, gy]          # free space between neighbouring racks (default 0)

    [[lane]]                # a straight lane, horizontal or vertical
    name = "aisle 1"
    from = [x0, y0]
    to = [x1, y1]
    direction = "two-way"   # or "one-way" (driven from `from` to `to` only)

    [[station]]
    name = "P1"
    at = [x, y]             # on a lane
    kind = "pick-up"        # optional: pick-up, drop-off, charging, parking, other

    [limits.loaded]         # optional, any of the five limits (default: Table 2)
    v_max = 1.0
    [limits.unloaded]
    v_max = 2.25
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from os import PathLike
from typing import Any, Mapping, Sequence

import numpy as np

from ...errors import LayoutError
from ...limits import Limits
from ...io import read_text
from ...validation import as_positive
from .layout import LOADED_LIMITS, UNLOADED_LIMITS
from .racks import (Rack, Rect, check_racks, check_unique_names, obstacle_clearance,
                    segment_rect_distance)
from .tomlfields import (check_keys, document_name, limits_tables, number,
                         pair, read_file, read_packaged, rect_bounds, station_name,
                         table_list)

__all__ = [
    "STATION_KINDS",
    "Lane",
    "FleetStation",
    "FloorPlan",
    "floor_from_mapping",
    "load_floor",
    "default_floor",
    "floor_from_movingai",
    "obstacle_clearance",
]

#: The kinds a station may have (informative only: every station is timed to every other).
STATION_KINDS = ("pick-up", "drop-off", "charging", "parking", "other")

# A point counts as on a lane within this distance (m): files are typed by
# hand, and 1 um is far below any floor tolerance.
ON_LANE_TOL = 1e-6
# Shortfall (m) of a clearance accepted as rounding, not as a collision.
CLEARANCE_TOL = 1e-9
# Walls are modelled as obstacles this thick (m) around the floor.
_WALL = 10.0


@dataclass(frozen=True)
class Lane:
    """A straight lane on an aisle's centre line.

    Attributes
    ----------
    name : str
    start, end : tuple of float
        End points (x, y), m; the lane is horizontal or vertical.
    one_way : bool
        True: driven from `start` to `end` only.
    """

    name: str
    start: tuple[float, float]
    end: tuple[float, float]
    one_way: bool = False

    @property
    def horizontal(self) -> bool:
        return self.start[1] == self.end[1]

    @property
    def length(self) -> float:
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])

    @property
    def span(self) -> tuple[float, float]:
        """The lane's extent along its axis (low, high), m."""
        i = 0 if self.horizontal else 1
        a, b = self.start[i], self.end[i]
        return (min(a, b), max(a, b))

    @property
    def offset(self) -> float:
        """The lane's fixed coordinate (y of a horizontal lane, x of a vertical one), m."""
        return self.start[1] if self.horizontal else self.start[0]

    def distance(self, point: Sequence[float]) -> float:
        """Euclidean distance of a point to the lane segment, m."""
        i, j = (0, 1) if self.horizontal else (1, 0)
        lo, hi = self.span
        along = min(max(point[i], lo), hi)
        return math.hypot(point[i] - along, point[j] - self.offset)

    def describe(self) -> str:
        return f"lane {self.name!r} from {list(self.start)} to {list(self.end)}"


@dataclass(frozen=True)
class FleetStation:
    """A station on a lane: its name, position (m) and kind."""

    name: str
    x: float
    y: float
    kind: str = "other"

    @property
    def point(self) -> tuple[float, float]:
        return (self.x, self.y)


@dataclass(frozen=True)
class FloorPlan:
    """A validated warehouse floor (see the module docstring for the file format).

    Attributes
    ----------
    name : str
    racks : tuple of Rack
    lanes : tuple of Lane
    stations : tuple of FleetStation
    half_width : float
        Half the AGV's width, m.
    clearance : float
        Free space kept between the AGV's side and a rack or wall, m.
    floor : Rect or None
        The walls, if any.
    loaded, unloaded : Limits
        Limits of the loaded and of the empty AGV.
    """

    name: str
    racks: tuple[Rack, ...]
    lanes: tuple[Lane, ...]
    stations: tuple[FleetStation, ...]
    half_width: float
    clearance: float
    floor: Rect | None = None
    loaded: Limits = LOADED_LIMITS
    unloaded: Limits = UNLOADED_LIMITS
    _obstacles: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        rects = [r.rect.as_list() for r in self.racks]
        if self.floor is not None:
            f, w = self.floor, _WALL
            rects += [
                [f.x_min - w, f.y_min - w, f.x_min, f.y_max + w],
                [f.x_max, f.y_min - w, f.x_max + w, f.y_max + w],
                [f.x_min - w, f.y_min - w, f.x_max + w, f.y_min],
                [f.x_min - w, f.y_max, f.x_max + w, f.y_max + w],
            ]
        arr = np.array(rects, dtype=float).reshape(-1, 4)
        arr.setflags(write=False)
        object.__setattr__(self, "_obstacles", arr)
        _validate(self)

    @property
    def margin(self) -> float:
        """Least allowed distance of the AGV's reference point to a rack or wall, m."""
        return self.half_width + self.clearance

    @property
    def obstacles(self) -> np.ndarray:
        """Racks and walls as rectangles (M, 4) ``[x_min, y_min, x_max, y_max]``, m."""
        return self._obstacles

    def limits(self, load: str) -> Limits:
        """The limits for `load` ("loaded" or "unloaded")."""
        if load == "loaded":
            return self.loaded
        if load == "unloaded":
            return self.unloaded
        raise LayoutError(f"load must be 'loaded' or 'unloaded', got {load!r}")

    def station(self, name: str) -> FleetStation:
        for s in self.stations:
            if s.name == name:
                return s
        raise LayoutError(f"no station named {name!r}")

    def distance_to_obstacles(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point (N, 2) to the nearest rack or wall, m."""
        return obstacle_clearance(self._obstacles, points)

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "units": "m",
            "agv": {"half_width": self.half_width, "clearance": self.clearance, "margin": self.margin},
            "floor": None if self.floor is None else self.floor.as_list(),
            "racks": {r.name: r.rect.as_list() for r in self.racks},
            "lanes": {
                ln.name: {"from": list(ln.start), "to": list(ln.end),
                          "direction": "one-way" if ln.one_way else "two-way"}
                for ln in self.lanes
            },
            "stations": {s.name: {"at": [s.x, s.y], "kind": s.kind} for s in self.stations},
            "limits": {"loaded": self.loaded.as_dict(), "unloaded": self.unloaded.as_dict()},
        }


# --------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------


def _validate(plan: FloorPlan) -> None:
    for what, v, ok in (("AGV half_width", plan.half_width, plan.half_width > 0),
                        ("AGV clearance", plan.clearance, plan.clearance >= 0)):
        if not (math.isfinite(v) and ok):
            raise LayoutError(f"{what} must be finite and {'> 0' if 'half' in what else '>= 0'}, got {v!r}")
    for kind, items in (("rack", plan.racks), ("lane", plan.lanes), ("station", plan.stations)):
        check_unique_names(kind, items)
    if not plan.lanes:
        raise LayoutError("the floor has no lanes")
    if len(plan.stations) < 2:
        raise LayoutError(f"the floor needs at least two stations, got {len(plan.stations)}")
    check_racks(plan.racks, plan.floor)
    for ln in plan.lanes:
        if ln.start == ln.end:
            raise LayoutError(f"{ln.describe()} has zero length")
        if ln.start[0] != ln.end[0] and ln.start[1] != ln.end[1]:
            raise LayoutError(f"{ln.describe()} is neither horizontal nor vertical")
    for i, a in enumerate(plan.lanes):
        for b in plan.lanes[i + 1 :]:
            if a.horizontal == b.horizontal and a.offset == b.offset:
                lo = max(a.span[0], b.span[0])
                hi = min(a.span[1], b.span[1])
                if hi > lo:
                    raise LayoutError(f"{a.describe()} and {b.describe()} overlap on the same line")
    names = [r.name for r in plan.racks] + ["a wall"] * (len(plan.obstacles) - len(plan.racks))
    for ln in plan.lanes:
        d = [segment_rect_distance(np.array([ln.start, ln.end], dtype=float), r)
             for r in plan.obstacles]
        k = int(np.argmin(d))
        if d[k] < plan.margin - CLEARANCE_TOL:
            who = f"rack {names[k]!r} {plan.obstacles[k].tolist()}" if k < len(plan.racks) else "a wall"
            raise LayoutError(
                f"{ln.describe()} passes {d[k]:.3f} m from {who}: the aisle is narrower than the AGV "
                f"needs (half-width {plan.half_width} m + clearance {plan.clearance} m = "
                f"{plan.margin} m on each side)"
            )
    for s in plan.stations:
        if s.kind not in STATION_KINDS:
            raise LayoutError(f"station {s.name!r}: kind must be one of {', '.join(STATION_KINDS)}, got {s.kind!r}")
        inside = [r for r in plan.racks if r.rect.x_min <= s.x <= r.rect.x_max and r.rect.y_min <= s.y <= r.rect.y_max]
        if inside:
            raise LayoutError(f"station {s.name!r} at ({s.x}, {s.y}) lies inside rack {inside[0].name!r} {inside[0].rect.as_list()}")
        d = [ln.distance(s.point) for ln in plan.lanes]
        k = int(np.argmin(d))
        if d[k] > ON_LANE_TOL:
            raise LayoutError(
                f"no lane reaches station {s.name!r} at ({s.x}, {s.y}): the nearest, "
                f"{plan.lanes[k].describe()}, is {d[k]:.3f} m away"
            )
    for i, s in enumerate(plan.stations):
        for t in plan.stations[i + 1 :]:
            if math.hypot(s.x - t.x, s.y - t.y) <= ON_LANE_TOL:
                raise LayoutError(f"stations {s.name!r} and {t.name!r} are at the same point ({s.x}, {s.y})")


# --------------------------------------------------------------------------
# TOML
# --------------------------------------------------------------------------

_TOP_KEYS = {"name", "floor", "agv", "rack", "rack_block", "lane", "station", "limits"}


def _rect(value: Any, what: str) -> Rect:
    return Rect(*rect_bounds(value, what))


def _rack_block(t: Mapping[str, Any], i: int) -> list[Rack]:
    check_keys(t, {"name", "origin", "size", "count", "gap"}, {"origin", "size", "count"}, f"rack_block #{i + 1}")
    name = str(t.get("name", f"block{i + 1}"))
    ox, oy = pair(t["origin"], f"rack_block {name!r} origin")
    w, h = pair(t["size"], f"rack_block {name!r} size")
    gx, gy = pair(t.get("gap", [0, 0]), f"rack_block {name!r} gap")
    count = t["count"]
    if (not isinstance(count, list) or len(count) != 2
            or not all(isinstance(c, int) and not isinstance(c, bool) and c >= 1 for c in count)):
        raise LayoutError(f"rack_block {name!r} count must be two integers >= 1, got {count!r}")
    if not (w > 0 and h > 0):
        raise LayoutError(f"rack_block {name!r} size must be positive, got {[w, h]!r}")
    if gx < 0 or gy < 0:
        raise LayoutError(f"rack_block {name!r} gap must be >= 0, got {[gx, gy]!r}")
    racks = []
    for row in range(count[1]):
        for col in range(count[0]):
            x0, y0 = ox + col * (w + gx), oy + row * (h + gy)
            racks.append(Rack(f"{name}.{row + 1}.{col + 1}", Rect(x0, y0, x0 + w, y0 + h)))
    return racks


def floor_from_mapping(doc: Mapping[str, Any]) -> FloorPlan:
    """Build and validate a floor from parsed TOML (see the module docstring).

    Raises
    ------
    LayoutError
        On any malformed, missing or inconsistent value.
    """
    check_keys(doc, _TOP_KEYS, {"agv", "lane", "station"}, "floor")
    name = document_name(doc)
    agv = doc["agv"]
    if not isinstance(agv, dict):
        raise LayoutError("[agv] must be a table")
    check_keys(agv, {"half_width", "clearance"}, {"half_width", "clearance"}, "[agv]")
    floor = _rect(doc["floor"], "floor") if "floor" in doc else None
    racks: list[Rack] = []
    for i, t in enumerate(table_list(doc, "rack")):
        check_keys(t, {"name", "rect"}, {"rect"}, f"rack #{i + 1}")
        rname = str(t.get("name", f"rack{i + 1}"))
        racks.append(Rack(rname, _rect(t["rect"], f"rack {rname!r} rect")))
    for i, t in enumerate(table_list(doc, "rack_block")):
        racks += _rack_block(t, i)
    lanes = []
    for i, t in enumerate(table_list(doc, "lane")):
        check_keys(t, {"name", "from", "to", "direction"}, {"from", "to"}, f"lane #{i + 1}")
        lname = str(t.get("name", f"lane{i + 1}"))
        direction = t.get("direction", "two-way")
        if direction not in ("one-way", "two-way"):
            raise LayoutError(f"lane {lname!r}: direction must be 'one-way' or 'two-way', got {direction!r}")
        lanes.append(Lane(lname, pair(t["from"], f"lane {lname!r} from"), pair(t["to"], f"lane {lname!r} to"),
                          direction == "one-way"))
    stations = []
    for i, t in enumerate(table_list(doc, "station")):
        check_keys(t, {"name", "at", "kind"}, {"name", "at"}, f"station #{i + 1}")
        sname = station_name(t, f"station #{i + 1}")
        x, y = pair(t["at"], f"station {sname!r} at")
        stations.append(FleetStation(sname, x, y, str(t.get("kind", "other"))))
    loaded, unloaded = limits_tables(doc, LOADED_LIMITS, UNLOADED_LIMITS)
    return FloorPlan(
        name=name, racks=tuple(racks), lanes=tuple(lanes), stations=tuple(stations),
        half_width=number(agv["half_width"], "agv.half_width"), clearance=number(agv["clearance"], "agv.clearance"),
        floor=floor, loaded=loaded, unloaded=unloaded,
    )


def load_floor(file: str | PathLike[str]) -> FloorPlan:
    """Read and validate a floor TOML file (LayoutError naming the file on any problem)."""
    return read_file(file, floor_from_mapping)


def default_floor() -> FloorPlan:
    """The embedded fleet layout: 6 rack rows, 4 aisles, 2 cross aisles, 24 stations."""
    return read_packaged("warehouse_fleet.toml", floor_from_mapping)


# --------------------------------------------------------------------------
# MovingAI grid maps
# --------------------------------------------------------------------------

_FREE = set(".GS")
_BLOCKED = set("@OTW")


def _read_movingai(file: str | PathLike[str]) -> np.ndarray:
    """The map's grid as a bool array (True = obstacle), row 0 at the top."""
    lines = read_text(file, "map", LayoutError, encoding="ascii").splitlines()
    head: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) != 2:
            raise LayoutError(f"map file {str(file)!r} line {i + 1}: expected 'key value' or 'map', got {lines[i]!r}")
        head[parts[0]] = parts[1]
        i += 1
    if i == len(lines):
        raise LayoutError(f"map file {str(file)!r} has no 'map' line")
    for key in ("type", "height", "width"):
        if key not in head:
            raise LayoutError(f"map file {str(file)!r}: header line {key!r} is missing")
    try:
        h, w = int(head["height"]), int(head["width"])
    except ValueError:
        raise LayoutError(f"map file {str(file)!r}: height and width must be integers, got "
                          f"{head['height']!r}, {head['width']!r}") from None
    rows = [ln for ln in lines[i + 1 :] if ln.strip()]
    if len(rows) != h or h < 1 or w < 1:
        raise LayoutError(f"map file {str(file)!r}: header says height {h}, found {len(rows)} rows")
    grid = np.zeros((h, w), dtype=bool)
    for r, row in enumerate(rows):
        if len(row) != w:
            raise LayoutError(f"map file {str(file)!r}: row {r} has {len(row)} cells, the header says width {w}")
        for c, ch in enumerate(row):
            if ch in _BLOCKED:
                grid[r, c] = True
            elif ch not in _FREE:
                raise LayoutError(f"map file {str(file)!r}: row {r}, column {c}: unknown cell {ch!r}")
    return grid


def _obstacle_rects(grid: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Obstacle cells merged into rectangles (r0, c0, r1, c1), inclusive: runs
    along each row, then identical runs of consecutive rows stacked."""
    open_runs: dict[tuple[int, int], int] = {}
    rects = []
    h, w = grid.shape
    for r in range(h + 1):
        runs = set()
        if r < h:
            c = 0
            while c < w:
                if grid[r, c]:
                    c0 = c
                    while c < w and grid[r, c]:
                        c += 1
                    runs.add((c0, c - 1))
                else:
                    c += 1
        for run in list(open_runs):
            if run not in runs:
                rects.append((open_runs.pop(run), run[0], r - 1, run[1]))
        for run in runs:
            open_runs.setdefault(run, r)
    return sorted(rects)


def _free_bands(free: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Maximal bands of consecutive rows with the same free run: (r0, r1, c0, c1) inclusive."""
    return [(r0, r1, c0, c1) for (r0, c0, r1, c1) in _obstacle_rects(free)]


def floor_from_movingai(
    map_file: str | PathLike[str],
    cell: float,
    stations: str | PathLike[str] | None = None,
    *,
    half_width: float = 0.5,
    clearance: float = 0.1,
    loaded: Limits = LOADED_LIMITS,
    unloaded: Limits = UNLOADED_LIMITS,
) -> FloorPlan:
    """A floor from a MovingAI ``.map`` grid (``type octile``, ``height``, ``width``, ``map``).

    ``.``, ``G`` and ``S`` cells are free; ``@``, ``O``, ``T`` and ``W`` are
    obstacles (racks), merged into rectangles; the map's border is a wall.
    Row 0 is the top of the map, and x, y of a cell's lower-left corner are
    ``column * cell`` and ``(height - 1 - row) * cell``.

    Aisles are found from the grid: a *band* is a maximal set of consecutive
    rows (columns) that share the same run of free cells; a band is an aisle
    unless it lies inside a band of the other direction that is longer (the
    gap between two racks of a row lies inside the cross aisle through it).
    Each aisle gets a lane on its centre line, ending `margin` short of the
    obstacles or walls at its ends.

    Parameters
    ----------
    map_file : path-like
    cell : float
        Edge of a grid cell, m (> 0).
    stations : path-like or None
        CSV with a header ``name,row,col`` (and optionally ``kind``): a station
        on the lane through each cell (on the lane nearest to the cell's
        centre).  None: a station on the lane in front of the middle of every
        rack face that faces an aisle.
    half_width, clearance : float
        The AGV's half-width and its clearance to racks, m.
    loaded, unloaded : Limits

    Raises
    ------
    LayoutError
        If the map or station file is malformed, a station cell is an
        obstacle or on no aisle, or the aisles found are narrower than the AGV.
    """
    cell = as_positive(cell, "cell size")
    try:
        return _floor_from_grid(map_file, cell, stations, half_width=half_width,
                                clearance=clearance, loaded=loaded, unloaded=unloaded)
    except LayoutError as exc:
        files = [str(f) for f in (map_file, stations) if f is not None]
        if any(f in str(exc) for f in files):
            raise
        raise LayoutError(f"{' with '.join(repr(f) for f in files)}: {exc}") from None


def _floor_from_grid(map_file, cell: float, stations, *, half_width: float, clearance: float,
                     loaded: Limits, unloaded: Limits) -> FloorPlan:
    """:func:`floor_from_movingai` for a checked cell size."""
    grid = _read_movingai(map_file)
    h, w = grid.shape
    margin = half_width + clearance

    def y_of(row: float) -> float:
        return (h - row) * cell

    racks = tuple(
        Rack(f"R{i + 1}", Rect(c0 * cell, y_of(r1 + 1), (c1 + 1) * cell, y_of(r0)))
        for i, (r0, c0, r1, c1) in enumerate(_obstacle_rects(grid))
    )
    hb = _free_bands(~grid)            # (r0, r1, c0, c1): rows r0..r1 share the run c0..c1
    vb = [(c0, c1, r0, r1) for (c0, c1, r0, r1) in _free_bands(~grid.T)]  # columns c0..c1, rows r0..r1

    def inside(band, others):
        a0, a1, b0, b1 = band          # cross-axis a0..a1, along-axis b0..b1
        for o0, o1, p0, p1 in others:  # other: its cross axis is our along axis
            if p0 <= a0 and a1 <= p1 and o0 <= b0 and b1 <= o1 and (p1 - p0) > (b1 - b0):
                return True
        return False

    lanes: list[Lane] = []
    bands: list[tuple[str, tuple[int, int, int, int], Lane]] = []
    for k, band in enumerate(hb):
        r0, r1, c0, c1 = band
        if c1 > c0 and not inside(band, vb):
            y = y_of(0.5 * (r0 + r1 + 1))
            x0, x1 = c0 * cell + margin, (c1 + 1) * cell - margin
            if x1 > x0:
                ln = Lane(f"row {r0}-{r1}", (x0, y), (x1, y))
                lanes.append(ln)
                bands.append(("h", band, ln))
    for k, band in enumerate(vb):
        c0, c1, r0, r1 = band
        if r1 > r0 and not inside(band, hb):
            x = 0.5 * (c0 + c1 + 1) * cell
            y0, y1 = y_of(r1 + 1) + margin, y_of(r0) - margin
            if y1 > y0:
                ln = Lane(f"column {c0}-{c1}", (x, y0), (x, y1))
                lanes.append(ln)
                bands.append(("v", band, ln))
    if not lanes:
        raise LayoutError(f"map file {str(map_file)!r}: no aisle found")

    st: list[FleetStation] = []
    if stations is not None:
        for name, row, col, kind in _read_station_cells(stations, h, w):
            if grid[row, col]:
                raise LayoutError(f"station {name!r} at cell (row {row}, col {col}) lies inside a rack")
            cx, cy = (col + 0.5) * cell, y_of(row + 0.5)
            near = []
            for i, (kd, b, ln) in enumerate(bands):
                rows, cols = (b[0:2], b[2:4]) if kd == "h" else (b[2:4], b[0:2])
                if rows[0] <= row <= rows[1] and cols[0] <= col <= cols[1]:
                    near.append((ln.distance((cx, cy)), i, kd, b, ln))
            if not near:
                raise LayoutError(f"no lane reaches station {name!r} at cell (row {row}, col {col}): "
                                  "the cell is on no aisle")
            _, _, kd, _, ln = min(near, key=lambda t: (t[0], t[1]))
            lo, hi = ln.span
            if kd == "h":
                st.append(FleetStation(name, min(max(cx, lo), hi), ln.offset, kind))
            else:
                st.append(FleetStation(name, ln.offset, min(max(cy, lo), hi), kind))
    else:
        st = _face_stations(racks, lanes)
    return FloorPlan(
        name=str(map_file).rsplit("/", 1)[-1], racks=racks, lanes=tuple(lanes), stations=tuple(st),
        half_width=half_width, clearance=clearance, floor=Rect(0.0, 0.0, w * cell, h * cell),
        loaded=loaded, unloaded=unloaded,
    )


def _read_station_cells(file, h: int, w: int) -> list[tuple[str, int, int, str]]:
    text = read_text(file, "station", LayoutError)
    try:
        rows = list(csv.DictReader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise LayoutError(f"station file {str(file)!r} is not valid CSV: {exc}") from None
    header = set(rows[0].keys()) if rows else set()
    if not rows or not {"name", "row", "col"} <= header:
        raise LayoutError(f"station file {str(file)!r} needs a header 'name,row,col' and at least one row")
    out = []
    for i, r in enumerate(rows):
        try:
            row, col = int(r["row"]), int(r["col"])
        except (TypeError, ValueError):
            raise LayoutError(f"station file {str(file)!r} line {i + 2}: row and col must be integers, "
                              f"got {r['row']!r}, {r['col']!r}") from None
        if not (0 <= row < h and 0 <= col < w):
            raise LayoutError(f"station {r['name']!r}: cell (row {row}, col {col}) is outside the "
                              f"{h} x {w} map")
        out.append((r["name"], row, col, (r.get("kind") or "other").strip()))
    return out


def _face_stations(racks: Sequence[Rack], lanes: Sequence[Lane]) -> list[FleetStation]:
    """A station on the nearest parallel lane in front of the middle of each rack face."""
    out: dict[tuple[float, float], str] = {}
    for r in racks:
        q = r.rect
        mx, my = 0.5 * (q.x_min + q.x_max), 0.5 * (q.y_min + q.y_max)
        for face, horizontal, edge, along, sign in (
            ("N", True, q.y_max, mx, 1.0), ("S", True, q.y_min, mx, -1.0),
            ("E", False, q.x_max, my, 1.0), ("W", False, q.x_min, my, -1.0),
        ):
            best = None
            for ln in lanes:
                if ln.horizontal != horizontal:
                    continue
                gap = sign * (ln.offset - edge)
                lo, hi = ln.span
                if gap > 0 and lo <= along <= hi and (best is None or gap < best[0]):
                    best = (gap, ln)
            if best is None:
                continue
            # A face only faces the lane if no other rack stands in between.
            gap, ln = best
            pt = (along, ln.offset) if horizontal else (ln.offset, along)
            blocked = any(
                o is not r and (
                    (o.rect.x_min < along < o.rect.x_max and min(edge, ln.offset) < o.rect.y_min < max(edge, ln.offset))
                    if horizontal else
                    (o.rect.y_min < along < o.rect.y_max and min(edge, ln.offset) < o.rect.x_min < max(edge, ln.offset))
                )
                for o in racks
            )
            if not blocked:
                out[pt] = out.get(pt, "") + ("/" if pt in out else "") + f"{r.name}{face}"
    return [FleetStation(name, x, y, "pick-up") for (x, y), name in sorted(out.items(), key=lambda t: t[1])]
