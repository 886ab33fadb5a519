"""Warehouse layout model, TOML loader, validation, route topology and turns."""

from __future__ import annotations

import math
import tomllib
from importlib import resources

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mintraj.errors import ArgumentError, ContinuityError, GeometryError, LayoutError, MintrajError
from mintraj.geometry import Path
from mintraj.scenarios.warehouse import (
    LOADED_LIMITS,
    UNLOADED_LIMITS,
    TurnShape,
    default_layout,
    layout_from_mapping,
    leg_path,
    load_layout,
    turn_curves,
)
from mintraj.scenarios.warehouse.turns import arc_rule_curvature


def _doc() -> dict:
    text = resources.files("mintraj").joinpath("data", "warehouse_default.toml").read_text("utf-8")
    return tomllib.loads(text)


def _write(tmp_path, text: str):
    p = tmp_path / "layout.toml"
    p.write_text(text)
    return p


# ------------------------------------------------------------------ default


def test_default_layout_is_like_figure_12():
    lay = default_layout()
    assert len(lay.racks) == 3 and len(lay.aisles) == 2
    a, a2, b, c = (lay.station(n) for n in ("A", "A'", "B", "C"))
    assert a.aisle != a2.aisle and a2.aisle == b.aisle == c.aisle
    # A' is the mirror image of A about the centre line of the middle row.
    middle = lay.racks[1].rect
    y_mid = 0.5 * (middle.y_min + middle.y_max)
    assert a2.x == pytest.approx(a.x) and a2.y == pytest.approx(2 * y_mid - a.y)
    # B and C on either side of A' along the drop-off aisle.
    assert c.x < a2.x < b.x
    assert lay.loaded == LOADED_LIMITS and lay.unloaded == UNLOADED_LIMITS
    assert lay.study.pup == "A" and lay.study.dops == ("A'", "B", "C")


def test_table2_limits():
    assert LOADED_LIMITS.as_dict() == dict(v_max=1.0, a_r_max=2.0, a_t_max=1.0, j_r_max=4.0, j_t_max=4.0)
    assert UNLOADED_LIMITS.as_dict() == dict(v_max=2.25, a_r_max=4.0, a_t_max=2.0, j_r_max=16.0, j_t_max=16.0)


def test_loading_the_default_file_from_disk_gives_the_same_layout(tmp_path):
    text = resources.files("mintraj").joinpath("data", "warehouse_default.toml").read_text("utf-8")
    assert load_layout(_write(tmp_path, text)) == default_layout()


def test_limits_can_be_overridden_partially(tmp_path):
    doc = _doc()
    doc["limits"] = {"loaded": {"v_max": 0.8}}
    lay = layout_from_mapping(doc)
    assert lay.loaded == LOADED_LIMITS.replace(v_max=0.8)
    assert lay.unloaded == UNLOADED_LIMITS


def test_layout_json_has_racks_stations_margin():
    d = default_layout().to_json_dict()
    assert d["racks"][0] == [0.0, 9.5, 10.8, 10.6]
    assert d["stations"]["A'"] == [5.4, 2.6]
    assert d["margin"] == 0.6


# ------------------------------------------------------------------ bad files


def _bad(mutate, match):
    doc = _doc()
    mutate(doc)
    with pytest.raises(LayoutError, match=match) as info:
        layout_from_mapping(doc)
    assert isinstance(info.value, MintrajError) and isinstance(info.value, ValueError)


def test_overlapping_racks_are_named():
    def m(doc):
        doc["rack"][1]["rect"] = [5.0, 9.0, 12.0, 10.0]
    _bad(m, r"racks 'row 1' .* and 'row 2' .* overlap")


def test_station_outside_every_aisle_is_named():
    def m(doc):
        doc["station"][2]["y"] = 3.0
    _bad(m, r"station 'B' at \(8\.1, 3\.0\) is outside every aisle")


def test_station_beyond_the_line_end_is_rejected():
    def m(doc):
        doc["station"][0]["x"] = 12.0
    _bad(m, r"station 'A' at \(12\.0, 8\.0\) is outside every aisle")


def test_rack_reaching_beyond_the_aisle_ends_blocks_the_turn():
    def m(doc):
        doc["rack"][1]["rect"] = [0.0, 4.1, 13.0, 6.5]
    # The aisle lines still clear it (it is beside them), but no turn can pass.
    _bad(m, r"rack 'row 2' .* reaches beyond the east ends .* no turn between them can fit")


def test_wall_too_close_for_a_turn():
    def m(doc):
        doc["floor"] = [-4.0, 0.0, 12.0, 10.6]  # the aisle lines still keep the margin
    _bad(m, r"the east wall \(floor \[-4\.0, 0\.0, 12\.0, 10\.6\]\) is 1\.200 m from rack 'row 2', "
            r"not more than twice the margin 0\.6: no turn between aisles 'aisle 2' and 'aisle 1' can fit")


def test_wall_too_close_to_the_aisle_line():
    def m(doc):
        doc["floor"] = [-4.0, 0.0, 11.5, 10.6]
    _bad(m, r"aisle 'aisle 1': its centre line .* comes 0\.200 m close to a rack or wall at x=11\.300")


def test_aisle_line_too_close_to_a_rack():
    def m(doc):
        doc["aisle"][0]["y"] = 7.0
        doc["station"][0]["y"] = 7.0
    _bad(m, r"aisle 'aisle 1': its centre line \(y=7\.0.*0\.500 m close .* less than the margin 0\.6")


@pytest.mark.parametrize(
    "key, value, match",
    [
        ("margin", -0.1, r"margin must be finite and > 0, got -0\.1"),
        ("margin", "wide", r"margin must be a number, got 'wide'"),
        ("margin", float("nan"), r"margin must be finite, got nan"),
        ("line_extension", -1.0, r"line_extension must be finite and >= 0, got -1\.0"),
        ("floor", [0, 0, 1], r"floor must be \[x_min, y_min, x_max, y_max\]"),
        ("colour", "red", r"unknown key\(s\) colour"),
    ],
)
def test_bad_top_level_numbers(key, value, match):
    def m(doc):
        doc[key] = value
    _bad(m, match)


def test_empty_rack_rectangle():
    def m(doc):
        doc["rack"][0]["rect"] = [3.0, 9.5, 1.0, 10.6]
    _bad(m, r"rack 'row 1' rect = \[3\.0, 9\.5, 1\.0, 10\.6\] is empty")


def test_bad_limit_override_names_the_value():
    def m(doc):
        doc["limits"]["unloaded"]["j_t_max"] = -16
    _bad(m, r"\[limits\.unloaded\]: limit j_t_max must be > 0, got -16")


def test_unknown_study_station():
    def m(doc):
        doc["study"]["dops"] = ["A'", "Z"]
    _bad(m, r"no station named 'Z'")


def test_file_errors_name_the_file(tmp_path):
    with pytest.raises(LayoutError, match=r"cannot read layout file '.*nope\.toml'"):
        load_layout(tmp_path / "nope.toml")
    with pytest.raises(LayoutError, match=r"layout\.toml' is not valid TOML"):
        load_layout(_write(tmp_path, "margin = = 1"))
    with pytest.raises(LayoutError, match=r"layout\.toml': layout: missing key\(s\) aisle, rack, station"):
        load_layout(_write(tmp_path, "margin = 0.5\n"))


# ------------------------------------------------------------------ clearance


def _brute_distance(rect, p, n=4001):
    """Distance to a rectangle by dense sampling of its boundary (+ inside test)."""
    x0, y0, x1, y1 = rect
    if x0 <= p[0] <= x1 and y0 <= p[1] <= y1:
        return 0.0
    t = np.linspace(0, 1, n)
    edges = np.vstack(
        [
            np.column_stack([x0 + t * (x1 - x0), np.full(n, y0)]),
            np.column_stack([x0 + t * (x1 - x0), np.full(n, y1)]),
            np.column_stack([np.full(n, x0), y0 + t * (y1 - y0)]),
            np.column_stack([np.full(n, x1), y0 + t * (y1 - y0)]),
        ]
    )
    return float(np.min(np.hypot(*(edges - p).T)))


@settings(max_examples=60, deadline=None)
@given(st.floats(-6, 18), st.floats(-2, 12))
def test_clearance_matches_brute_force(x, y):
    lay = default_layout()
    d_racks = min(_brute_distance(r.rect.as_list(), np.array([x, y])) for r in lay.racks)
    f = lay.floor
    d_wall = min(x - f.x_min, f.x_max - x, y - f.y_min, f.y_max - y)
    # Boundary sampling step is <= 10.8/4000 m, so the brute force is within 2 mm.
    assert lay.clearance(np.array([[x, y]]))[0] == pytest.approx(min(d_racks, d_wall), abs=2e-3)


# ------------------------------------------------------------------ topology and turns


def _shoelace(points):
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


@pytest.mark.parametrize("dop", ["A'", "B", "C"])
def test_route_is_clockwise_and_closed(dop):
    lay = default_layout()
    shape = TurnShape(1.2, 1.5, 2.0)
    p1 = leg_path(lay, lay.leg("A", dop), shape)
    p2 = leg_path(lay, lay.leg(dop, "A"), shape)
    # Loaded leg turns round the east end, empty leg round the west end.
    assert lay.leg("A", dop).side == "east" and lay.leg(dop, "A").side == "west"
    pts = np.vstack([p1.sample(0.01).points, p2.sample(0.01).points])
    assert np.allclose(pts[0], pts[-1])
    assert _shoelace(pts) < 0  # negative signed area: clockwise
    # Continuing through the drop-off point is G2 as well: one closed path.
    Path(list(p1.segments) + list(p2.segments))


def test_same_aisle_pair_is_rejected():
    lay = default_layout()
    with pytest.raises(LayoutError, match=r"stations \"A'\" and 'B' are both in aisle 'aisle 2'"):
        lay.leg("A'", "B")


@settings(max_examples=40, deadline=None)
@given(st.floats(0.2, 2.5), st.floats(0.2, 2.5), st.floats(0.2, 2.8))
def test_turn_is_g2_with_straight_ends(d1, d5, e):
    lay = default_layout()
    plan = lay.leg("A", "A'")
    shape = TurnShape(d1, d5, e)
    try:
        c1, c2, kj = turn_curves(plan, shape)
        path = leg_path(lay, plan, shape)  # Path checks G2 at every joint
    except ContinuityError:  # pragma: no cover - would be a bug
        raise
    assert c1.start_curvature == pytest.approx(0.0, abs=1e-12)
    assert c2.end_curvature == pytest.approx(0.0, abs=1e-12)
    assert c1.end_curvature == pytest.approx(kj, rel=1e-9)
    assert c2.start_curvature == pytest.approx(kj, rel=1e-9)
    assert kj == pytest.approx(-arc_rule_curvature(e, 2.7), rel=1e-12)
    assert np.allclose(c1.end_point, [11.3 + e, 5.3])
    # Independent look at the joint: heading from finite differences of points.
    s_j = path.joint_s[2]
    x, y, *_ = path.evaluate(np.array([s_j - 1e-4, s_j + 1e-4]))
    assert math.atan2(y[1] - y[0], x[1] - x[0]) == pytest.approx(-math.pi / 2, abs=1e-6)
    # The two curves are mirror images about the line halfway between the aisles.
    q1 = c1.control_points
    q2 = c2.control_points[::-1]
    assert np.allclose(q2[:, 0], q1[:, 0]) and np.allclose(q2[:, 1], 2 * 5.3 - q1[:, 1])


def test_west_turn_is_the_point_reflection_of_the_east_turn():
    lay = default_layout()
    shape = TurnShape(0.9, 1.3, 1.7)
    east = turn_curves(lay.leg("A", "A'"), shape)
    west = turn_curves(lay.leg("A'", "A"), shape)
    centre = np.array([5.4, 5.3])
    for ce, cw in zip(east[:2], west[:2]):
        assert np.allclose(cw.control_points, 2 * centre - ce.control_points)
    assert west[2] == pytest.approx(east[2])


def test_bad_turn_shape():
    with pytest.raises(GeometryError, match=r"turn d5 must be > 0, got -1"):
        TurnShape(1.0, -1, 1.0)
    with pytest.raises(ArgumentError, match=r"turn joint_offset must be a number, got '1'"):
        TurnShape(1.0, 1.0, "1")
    with pytest.raises(ArgumentError, match=r"turn joint_curvature must be finite, got nan"):
        TurnShape(1.0, 1.0, 1.0, float("nan"))
