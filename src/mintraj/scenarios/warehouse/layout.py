"""Warehouse floor plan: storage racks, aisles, stations and the AGV margin.

The model follows the paper's section 6.2 (figure 12).  Aisles are straight,
parallel to the x axis, and the AGV drives only on an aisle's centre line
inside it.  That line protrudes ``line_extension`` beyond both aisle ends (the
filled dots of figure 13); between two aisles the AGV turns around the end of
the rack rows that separate them (see :mod:`.turns`).

A layout is read from a TOML file (:func:`load_layout`) or taken from the
embedded default (:func:`default_layout`), which resembles figure 12: three
rows of racks, two aisles, the pick-up point ``A`` in the upper aisle and the
drop-off points ``A'`` (mirror image of ``A``), ``B`` and ``C`` in the lower
one.  Every problem of a layout is a :class:`~mintraj.errors.LayoutError`
whose message names the offending value.

File format (all lengths in metres)::

    name = "my warehouse"
    margin = 0.6               # AGV half-width + clearance to racks and walls
    line_extension = 0.5       # aisle lines protrude beyond the aisle ends
    floor = [-4, 0, 14.8, 10.6]  # optional walls [x_min, y_min, x_max, y_max]

    [[rack]]                   # one table per rack rectangle
    name = "row 1"
    rect = [0.0, 9.5, 10.8, 10.6]   # [x_min, y_min, x_max, y_max]

    [[aisle]]                  # centre line y, straight part from x[0] to x[1]
    name = "aisle 1"
    y = 8.0
    x = [0.0, 10.8]

    [[station]]                # must lie on an aisle's centre line
    name = "A"
    x = 5.4
    y = 8.0

    [study]                    # optional: what `mintraj warehouse` computes
    pup = "A"
    symmetric_dop = "A'"       # the pair on which the turns are optimised
    dops = ["A'", "B", "C"]

    [limits.loaded]            # optional, any subset of the five limits
    v_max = 1.0
    [limits.unloaded]
    v_max = 2.25
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from os import PathLike
from typing import Any, Mapping, Sequence

import numpy as np

from ...errors import LayoutError
from ...geometry.angle import wrap_angle
from ...limits import Limits
from .racks import Rack, Rect, check_racks, check_unique_names, obstacle_clearance
from .tomlfields import (check_keys, document_name, limits_tables, number,
                         read_file, read_packaged, rect_bounds, station_name,
                         table_list)

__all__ = [
    "LOADED_LIMITS",
    "UNLOADED_LIMITS",
    "Rect",
    "Rack",
    "Aisle",
    "Station",
    "StudySpec",
    "LegPlan",
    "Layout",
    "default_layout",
    "load_layout",
    "layout_from_mapping",
]

#: Table 2 of the paper, fully loaded AGV.
LOADED_LIMITS = Limits(v_max=1.0, a_r_max=2.0, a_t_max=1.0, j_r_max=4.0, j_t_max=4.0)
#: Table 2 of the paper, unloaded AGV.
UNLOADED_LIMITS = Limits(v_max=2.25, a_r_max=4.0, a_t_max=2.0, j_r_max=16.0, j_t_max=16.0)

# A station counts as "on" a centre line within this distance (m): layout
# files are typed by hand, and 1 um is far below any floor tolerance.
_ON_LINE_TOL = 1e-6
# Clearance checks accept this shortfall (m) so that a path touching the
# inflated rack exactly is not rejected through rounding.
CLEARANCE_TOL = 1e-9


@dataclass(frozen=True)
class Aisle:
    """A straight aisle parallel to x.

    Attributes
    ----------
    name : str
    y : float
        Ordinate of the centre line, m.
    x_start, x_end : float
        Abscissae where the aisle's straight part begins and ends (usually the
        ends of the racks beside it), m; ``x_start < x_end``.
    """

    name: str
    y: float
    x_start: float
    x_end: float


@dataclass(frozen=True)
class Station:
    """A pick-up or drop-off point on an aisle centre line (coordinates in m)."""

    name: str
    x: float
    y: float
    aisle: str

    @property
    def point(self) -> np.ndarray:
        return np.array([self.x, self.y])


@dataclass(frozen=True)
class StudySpec:
    """Which stations the Table-3 study uses."""

    pup: str
    symmetric_dop: str
    dops: tuple[str, ...]


@dataclass(frozen=True)
class LegPlan:
    """Topology of one leg between two stations (clockwise route).

    Attributes
    ----------
    start, end : Station
    line_in_end : ndarray (2,)
        Where the first straight line (in the start aisle) ends and the turn
        begins (a filled dot of figure 13), m.
    line_out_start : ndarray (2,)
        Where the turn ends and the second straight line begins, m.
    heading_in : float
        Heading on the first line, rad (0 = +x, pi = -x).
    side : str
        ``"east"`` or ``"west"``: the end of the rack rows the turn goes round.
    turn_right : bool
        True for a clockwise (right, negative-curvature) turn.
    """

    start: Station
    end: Station
    line_in_end: np.ndarray
    line_out_start: np.ndarray
    heading_in: float
    side: str
    turn_right: bool

    @property
    def heading_out(self) -> float:
        """Heading on the second line, rad, in [-pi, pi)."""
        return wrap_angle(self.heading_in + math.pi)




@dataclass(frozen=True)
class Layout:
    """A validated warehouse floor plan.

    Construct it with :func:`load_layout`, :func:`layout_from_mapping` or
    :func:`default_layout`; the constructor validates too.

    Attributes
    ----------
    name : str
    racks : tuple of Rack
    aisles : tuple of Aisle
    stations : tuple of Station
    margin : float
        Smallest allowed distance of the AGV's reference point to a rack or a
        wall (the AGV's half-width plus clearance), m.
    line_extension : float
        How far the straight aisle lines protrude beyond the aisle ends, m.
    floor : Rect or None
        The walls, if any.
    loaded, unloaded : Limits
        Limits of the loaded and the empty AGV (defaults: Table 2).
    study : StudySpec or None
    """

    name: str
    racks: tuple[Rack, ...]
    aisles: tuple[Aisle, ...]
    stations: tuple[Station, ...]
    margin: float
    line_extension: float
    floor: Rect | None = None
    loaded: Limits = LOADED_LIMITS
    unloaded: Limits = UNLOADED_LIMITS
    study: StudySpec | None = None
    _rack_array: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        arr = np.array([r.rect.as_list() for r in self.racks], dtype=float).reshape(-1, 4)
        object.__setattr__(self, "_rack_array", arr)
        _validate(self)

    # --- look-ups -----------------------------------------------------------
    def station(self, name: str) -> Station:
        """The station called `name` (LayoutError if there is none)."""
        for s in self.stations:
            if s.name == name:
                return s
        known = ", ".join(repr(s.name) for s in self.stations)
        raise LayoutError(f"no station named {name!r} (stations: {known})")

    def aisle(self, name: str) -> Aisle:
        """The aisle called `name` (LayoutError if there is none)."""
        for a in self.aisles:
            if a.name == name:
                return a
        raise LayoutError(f"no aisle named {name!r}")

    def aisle_line(self, aisle: Aisle | str) -> tuple[np.ndarray, np.ndarray]:
        """End points (west, east) of an aisle's straight line incl. extensions, m."""
        a = self.aisle(aisle) if isinstance(aisle, str) else aisle
        e = self.line_extension
        return np.array([a.x_start - e, a.y]), np.array([a.x_end + e, a.y])

    # --- geometry checks ----------------------------------------------------
    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point (N, 2) to the nearest rack or wall, m.

        Racks count with their Euclidean distance (0 inside a rack), walls with
        the distance to the nearest wall (negative outside the floor).  A path
        is collision-free when every value is >= ``margin``.
        """
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        d = obstacle_clearance(self._rack_array, p)
        if self.floor is not None:
            f = self.floor
            wall = np.minimum.reduce(
                [p[:, 0] - f.x_min, f.x_max - p[:, 0], p[:, 1] - f.y_min, f.y_max - p[:, 1]]
            )
            d = np.minimum(d, wall)
        return d

    # --- route topology -----------------------------------------------------
    def leg(self, start: str | Station, end: str | Station) -> LegPlan:
        """Topology of the leg `start` -> `end` on the clockwise route.

        On a clockwise loop (y up) the AGV drives east in the upper of the two
        aisles and west in the lower one, so a leg leaves the upper aisle at
        its east end and the lower aisle at its west end.

        Raises
        ------
        LayoutError
            If both stations lie in the same aisle, or the leg would pass a
            station's own aisle end behind it.
        """
        s = self.station(start) if isinstance(start, str) else start
        t = self.station(end) if isinstance(end, str) else end
        if s.aisle == t.aisle:
            raise LayoutError(
                f"stations {s.name!r} and {t.name!r} are both in aisle {s.aisle!r}; "
                "a route needs a pick-up and a drop-off point in two different aisles"
            )
        a_s, a_t = self.aisle(s.aisle), self.aisle(t.aisle)
        if a_s.y > a_t.y:  # upper -> lower: east, round the east end
            side, heading = "east", 0.0
            p_in = self.aisle_line(a_s)[1]
            p_out = self.aisle_line(a_t)[1]
        else:  # lower -> upper: west, round the west end
            side, heading = "west", math.pi
            p_in = self.aisle_line(a_s)[0]
            p_out = self.aisle_line(a_t)[0]
        return LegPlan(
            start=s,
            end=t,
            line_in_end=p_in,
            line_out_start=p_out,
            heading_in=heading,
            side=side,
            turn_right=True,
        )

    def to_json_dict(self) -> dict[str, Any]:
        """The layout as plain data (what ``layout.json`` holds)."""
        return {
            "name": self.name,
            "units": "m",
            "margin": self.margin,
            "line_extension": self.line_extension,
            "floor": None if self.floor is None else self.floor.as_list(),
            "racks": [r.rect.as_list() for r in self.racks],
            "rack_names": [r.name for r in self.racks],
            "aisles": {
                a.name: {"y": a.y, "x": [a.x_start, a.x_end]} for a in self.aisles
            },
            "stations": {s.name: [s.x, s.y] for s in self.stations},
            "limits": {"loaded": self.loaded.as_dict(), "unloaded": self.unloaded.as_dict()},
        }


# --------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------


def _rect(value: Any, what: str) -> Rect:
    return Rect(*rect_bounds(value, what))


def _validate(lay: Layout) -> None:
    if not (math.isfinite(lay.margin) and lay.margin > 0):
        raise LayoutError(f"margin must be finite and > 0, got {lay.margin!r}")
    if not (math.isfinite(lay.line_extension) and lay.line_extension >= 0):
        raise LayoutError(f"line_extension must be finite and >= 0, got {lay.line_extension!r}")
    if len(lay.aisles) < 2:
        raise LayoutError(f"a layout needs at least two aisles, got {len(lay.aisles)}")
    for kind, items in (("rack", lay.racks), ("aisle", lay.aisles), ("station", lay.stations)):
        check_unique_names(kind, items)
    check_racks(lay.racks, lay.floor)
    for a in lay.aisles:
        if not (a.x_end > a.x_start):
            raise LayoutError(f"aisle {a.name!r}: x = [{a.x_start}, {a.x_end}] needs x[0] < x[1]")
    ys = sorted(lay.aisles, key=lambda a: a.y)
    for lo, hi in zip(ys, ys[1:]):
        if hi.y - lo.y <= 2 * lay.margin:
            raise LayoutError(
                f"aisles {lo.name!r} (y={lo.y}) and {hi.name!r} (y={hi.y}) are closer than "
                f"twice the margin {lay.margin}: no rack row fits between them"
            )
    for a in lay.aisles:
        west, east = lay.aisle_line(a)
        n = max(2, int(math.ceil((east[0] - west[0]) / 0.01)) + 1)
        pts = np.column_stack([np.linspace(west[0], east[0], n), np.full(n, a.y)])
        c = lay.clearance(pts)
        k = int(np.argmin(c))
        if c[k] < lay.margin - CLEARANCE_TOL:
            raise LayoutError(
                f"aisle {a.name!r}: its centre line (y={a.y}, incl. line_extension "
                f"{lay.line_extension}) comes {c[k]:.3f} m close to a rack or wall at "
                f"x={pts[k, 0]:.3f}, less than the margin {lay.margin}"
            )
    for s in lay.stations:
        a = lay.aisle(s.aisle)
        west, east = lay.aisle_line(a)
        if abs(s.y - a.y) > _ON_LINE_TOL or not (west[0] - _ON_LINE_TOL <= s.x <= east[0] + _ON_LINE_TOL):
            raise LayoutError(f"station {s.name!r} at ({s.x}, {s.y}) is not on the line of aisle {a.name!r}")
    # A rack that sticks out beyond the line ends between two aisles would be
    # hit by every turn: say so now rather than after a failed optimisation.
    for lo, hi in zip(ys, ys[1:]):
        for side in ("east", "west"):
            if side == "east":
                x_line = max(lay.aisle_line(lo)[1][0], lay.aisle_line(hi)[1][0])
            else:
                x_line = min(lay.aisle_line(lo)[0][0], lay.aisle_line(hi)[0][0])
            for r in lay.racks:
                between = r.rect.y_max > lo.y and r.rect.y_min < hi.y
                beyond = r.rect.x_max > x_line if side == "east" else r.rect.x_min < x_line
                if between and beyond:
                    raise LayoutError(
                        f"rack {r.name!r} {r.rect.as_list()} reaches beyond the {side} ends of aisles "
                        f"{lo.name!r} and {hi.name!r} (x={x_line}): no turn between them can fit"
                    )
            between_racks = [r for r in lay.racks if r.rect.y_max > lo.y and r.rect.y_min < hi.y]
            if lay.floor is not None and between_racks:
                if side == "east":
                    rack = max(between_racks, key=lambda r: r.rect.x_max)
                    room = lay.floor.x_max - rack.rect.x_max
                else:
                    rack = min(between_racks, key=lambda r: r.rect.x_min)
                    room = rack.rect.x_min - lay.floor.x_min
                if room <= 2 * lay.margin:
                    raise LayoutError(
                        f"the {side} wall (floor {lay.floor.as_list()}) is {room:.3f} m from rack "
                        f"{rack.name!r}, not more than twice the margin {lay.margin}: no turn "
                        f"between aisles {lo.name!r} and {hi.name!r} can fit"
                    )
    if lay.study is not None:
        st = lay.study
        pup = lay.station(st.pup)
        sym = lay.station(st.symmetric_dop)
        if not st.dops:
            raise LayoutError("study.dops is empty")
        for d in st.dops:
            dop = lay.station(d)
            if dop.aisle == pup.aisle:
                raise LayoutError(
                    f"study: drop-off {d!r} is in the pick-up point's aisle {pup.aisle!r}"
                )
        if sym.aisle == pup.aisle:
            raise LayoutError(f"study: symmetric_dop {sym.name!r} is in the pick-up point's aisle")


# --------------------------------------------------------------------------
# parsing
# --------------------------------------------------------------------------

_TOP_KEYS = {"name", "margin", "line_extension", "floor", "rack", "aisle", "station", "study", "limits"}


def layout_from_mapping(doc: Mapping[str, Any]) -> Layout:
    """Build and validate a layout from parsed TOML (see the module docstring).

    Raises
    ------
    LayoutError
        On any malformed, missing or inconsistent value.
    """
    check_keys(doc, _TOP_KEYS, {"margin", "rack", "aisle", "station"}, "layout")
    name = document_name(doc)
    margin = number(doc["margin"], "margin")
    ext = number(doc.get("line_extension", margin), "line_extension")
    floor = _rect(doc["floor"], "floor") if "floor" in doc else None

    racks = []
    for i, t in enumerate(table_list(doc, "rack")):
        what = f"rack #{i + 1}"
        check_keys(t, {"name", "rect"}, {"rect"}, what)
        rname = str(t.get("name", f"rack {i + 1}"))
        racks.append(Rack(rname, _rect(t["rect"], f"rack {rname!r} rect")))

    aisles = []
    for i, t in enumerate(table_list(doc, "aisle")):
        what = f"aisle #{i + 1}"
        check_keys(t, {"name", "y", "x"}, {"y", "x"}, what)
        aname = str(t.get("name", f"aisle {i + 1}"))
        xs = t["x"]
        if not isinstance(xs, list) or len(xs) != 2:
            raise LayoutError(f"aisle {aname!r}: x must be [x_start, x_end], got {xs!r}")
        aisles.append(
            Aisle(
                aname,
                number(t["y"], f"aisle {aname!r} y"),
                number(xs[0], f"aisle {aname!r} x[0]"),
                number(xs[1], f"aisle {aname!r} x[1]"),
            )
        )

    stations = []
    for i, t in enumerate(table_list(doc, "station")):
        what = f"station #{i + 1}"
        check_keys(t, {"name", "x", "y"}, {"name", "x", "y"}, what)
        sname = station_name(t, what)
        x = number(t["x"], f"station {sname!r} x")
        y = number(t["y"], f"station {sname!r} y")
        stations.append(Station(sname, x, y, _aisle_of(sname, x, y, aisles, ext)))

    study = None
    if "study" in doc:
        st = doc["study"]
        if not isinstance(st, dict):
            raise LayoutError("[study] must be a table")
        check_keys(st, {"pup", "symmetric_dop", "dops"}, {"pup", "symmetric_dop", "dops"}, "[study]")
        dops = st["dops"]
        if not isinstance(dops, list) or not all(isinstance(d, str) for d in dops):
            raise LayoutError(f"study.dops must be a list of station names, got {dops!r}")
        study = StudySpec(str(st["pup"]), str(st["symmetric_dop"]), tuple(dops))

    loaded, unloaded = limits_tables(doc, LOADED_LIMITS, UNLOADED_LIMITS)
    return Layout(
        name=name,
        racks=tuple(racks),
        aisles=tuple(aisles),
        stations=tuple(stations),
        margin=margin,
        line_extension=ext,
        floor=floor,
        loaded=loaded,
        unloaded=unloaded,
        study=study,
    )


def _aisle_of(name: str, x: float, y: float, aisles: Sequence[Aisle], ext: float) -> str:
    for a in aisles:
        if abs(y - a.y) <= _ON_LINE_TOL and a.x_start - ext - _ON_LINE_TOL <= x <= a.x_end + ext + _ON_LINE_TOL:
            return a.name
    lines = "; ".join(f"{a.name!r}: y={a.y}, x in [{a.x_start - ext}, {a.x_end + ext}]" for a in aisles)
    raise LayoutError(
        f"station {name!r} at ({x}, {y}) is outside every aisle: stations must lie on an "
        f"aisle centre line ({lines})"
    )


def load_layout(file: str | PathLike[str]) -> Layout:
    """Read and validate a layout TOML file.

    Raises
    ------
    LayoutError
        If the file cannot be read, is not TOML, or describes a bad layout.
    """
    return read_file(file, layout_from_mapping)


def default_layout() -> Layout:
    """The embedded layout resembling the paper's figure 12."""
    return read_packaged("warehouse_default.toml", layout_from_mapping)
