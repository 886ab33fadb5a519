"""Fleet floors: the TOML format, MovingAI maps, bad layouts, the lane graph and its turns."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mintraj.errors import LayoutError
from mintraj.scenarios.warehouse.corner import corner_curves, optimize_corner
from mintraj.scenarios.warehouse.floor import (
    default_floor, floor_from_mapping, floor_from_movingai, load_floor,
)
from mintraj.scenarios.warehouse.lanegraph import HEADINGS, build_lane_graph

DATA = Path(__file__).parent / "data" / "fleet"
TINY = tomllib.loads((DATA / "tiny.toml").read_text())


def _tiny(**changes):
    doc = copy.deepcopy(TINY)
    doc.update(changes)
    return doc


def test_default_floor_has_the_announced_size():
    f = default_floor()
    assert len(f.stations) == 24
    assert len(f.racks) == 48                     # 6 rows of 8 bays
    assert len({r.rect.y_min for r in f.racks}) == 6
    assert sum(ln.horizontal for ln in f.lanes) == 4 and sum(not ln.horizontal for ln in f.lanes) == 2
    assert {s.kind for s in f.stations} == {"pick-up", "drop-off", "charging", "parking"}
    assert f.margin == pytest.approx(0.6)


def test_rack_block_expands_to_a_grid():
    f = floor_from_mapping(_tiny())
    low = sorted(r.rect.as_list() for r in f.racks if r.name.startswith("low."))
    assert low == [[0.0, 0.0, 5.0, 1.0], [5.0, 0.0, 10.0, 1.0]]


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d["rack"].append({"name": "x", "rect": [9.0, 3.0, 12.0, 4.0]}), "overlap"),
        (lambda d: d["station"].append({"name": "in", "at": [5.0, 4.5]}), "inside rack 'middle'"),
        (lambda d: d["station"].append({"name": "off", "at": [5.0, 3.0]}), "no lane reaches station 'off'"),
        (lambda d: d["lane"][0].update({"from": [-1.5, 1.5], "to": [11.5, 1.5]}), "narrower than the AGV"),
        (lambda d: d["agv"].update({"half_width": 1.2}), "narrower than the AGV"),
        (lambda d: d["lane"].append({"name": "diag", "from": [0, 2.25], "to": [3, 3]}), "neither horizontal"),
        (lambda d: d["station"].append({"name": "J", "at": [-1.5, 2.25]}), "stands on junction"),
        (lambda d: d["station"][0].update({"kind": "depot"}), "kind must be one of"),
        (lambda d: d["lane"].append({"name": "dup", "from": [0.0, 6.75], "to": [5.0, 6.75]}), "overlap on the same line"),
        (lambda d: d["rack"].append({"name": "out", "rect": [12.0, 8.0, 14.0, 9.5]}), "outside the floor"),
        (lambda d: d["station"].append({"name": "close", "at": [-1.5, 2.28]}), "no turn fits at junction J1"),
    ],
)
def test_bad_layouts_get_one_clear_sentence(change, message):
    doc = _tiny()
    change(doc)
    with pytest.raises(LayoutError, match=message) as exc:
        build_lane_graph(floor_from_mapping(doc))
    assert "\n" not in str(exc.value)


def test_a_station_behind_a_one_way_dead_end_is_unreachable():
    doc = _tiny()
    # the east cross aisle one-way south -> north now: nothing leaves the south aisle eastwards
    doc["lane"][3].update({"from": [11.5, 2.25], "to": [11.5, 6.75]})
    doc["lane"][0]["direction"] = "one-way"            # south aisle, west -> east only
    doc["lane"][2].update({"from": [-1.5, 6.75], "to": [-1.5, 2.25], "direction": "one-way"})
    doc["lane"][1].update({"from": [11.5, 6.75], "to": [-1.5, 6.75], "direction": "one-way"})
    doc["lane"][3]["direction"] = "one-way"
    graph = build_lane_graph(floor_from_mapping(doc))  # a clockwise loop: fine
    assert len(graph.turns) == 4
    doc["lane"][3].update({"from": [11.5, 6.75], "to": [11.5, 2.25]})  # now both lead south
    with pytest.raises(LayoutError, match="cannot be reached"):
        build_lane_graph(floor_from_mapping(doc))


def test_lane_graph_of_the_tiny_loop():
    g = build_lane_graph(load_floor(DATA / "tiny.toml"))
    assert [(j.x, j.y) for j in g.junctions] == [(-1.5, 2.25), (11.5, 2.25), (-1.5, 6.75), (11.5, 6.75)]
    # turns offered: west lane two-way (4 turns at its ends), east lane one-way north -> south (2)
    assert len(g.turns) == 6
    for (j, h_in, h_out), site in g.turns.items():
        frame = site.frame()
        # the frame maps +x to the arrival heading and +y to the departure heading
        assert np.array_equal(frame @ [1, 0], HEADINGS[h_in])
        assert np.array_equal(frame @ [0, 1], HEADINGS[h_out])
    # the loop is symmetric: turns of equal surroundings share their geometry
    assert len(g.geometries) < len(g.turns)


def test_lane_clearance_is_exact_at_the_limit():
    doc = _tiny()
    # the aisles leave 1.25 m on each side of their lanes: a margin of 1.25 m fits exactly
    doc["agv"] = {"half_width": 1.0, "clearance": 0.25}
    build_lane_graph(floor_from_mapping(doc))
    doc["agv"] = {"half_width": 1.0, "clearance": 0.2500001}
    with pytest.raises(LayoutError, match="narrower"):
        floor_from_mapping(doc)


def test_movingai_map_finds_aisles_cross_aisles_and_stations():
    f = floor_from_movingai(DATA / "small.map", 1.0, DATA / "small_stations.csv")
    horizontal = sorted(ln.offset for ln in f.lanes if ln.horizontal)
    vertical = sorted(ln.offset for ln in f.lanes if not ln.horizontal)
    assert horizontal == [2.0, 6.0, 9.0] and vertical == [1.0, 15.0]
    assert len(f.racks) == 3
    assert {s.name: (s.x, s.y) for s in f.stations} == {
        "P1": (6.5, 9.0), "P2": (9.5, 6.0), "P3": (4.5, 2.0), "P4": (1.0, 4.5)}
    assert f.station("P4").kind == "charging"
    g = build_lane_graph(f)
    assert len(g.junctions) == 6
    # every rack face that faces an aisle gets a station without a CSV
    faces = floor_from_movingai(DATA / "small.map", 1.0)
    assert len(faces.stations) == 7


@pytest.mark.parametrize(
    "text, message",
    [
        ("type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", "unknown cell 'x'"),
        ("type octile\nheight 3\nwidth 3\nmap\n...\n...\n", "header says height 3, found 2"),
        ("type octile\nwidth 3\nmap\n...\n", "'height' is missing"),
        ("type octile\nheight 1\nwidth 4\nmap\n...\n", "row 0 has 3 cells"),
    ],
)
def test_bad_maps(tmp_path, text, message):
    p = tmp_path / "bad.map"
    p.write_text(text)
    with pytest.raises(LayoutError, match=message):
        floor_from_movingai(p, 1.0)


def test_map_station_errors(tmp_path):
    csv_file = tmp_path / "st.csv"
    csv_file.write_text("name,row,col\nX,2,5\n")
    with pytest.raises(LayoutError, match="inside a rack"):
        floor_from_movingai(DATA / "small.map", 1.0, csv_file)
    csv_file.write_text("name,row,col\nX,20,5\n")
    with pytest.raises(LayoutError, match="outside the 10 x 16 map"):
        floor_from_movingai(DATA / "small.map", 1.0, csv_file)
    with pytest.raises(LayoutError, match="narrower than the AGV"):
        floor_from_movingai(DATA / "small.map", 0.5, DATA / "small_stations.csv")


def test_corner_curves_are_c2_to_both_lanes_and_mirror_images():
    c1, c2, k = corner_curves(2.0, 0.9, 0.4, 0.3)
    p = c1.control_points
    assert np.allclose(p[:4, 1], 0.0)                     # kappa 0 and dkappa 0 at the lane
    assert np.allclose(c2.control_points[-4:, 0], 0.0)
    assert c1.curvature(np.array([0.0]))[0] == pytest.approx(0.0, abs=1e-12)
    assert c1.curvature(np.array([1.0]))[0] == pytest.approx(k)
    assert c2.curvature(np.array([0.0]))[0] == pytest.approx(k)
    assert c2.curvature(np.array([1.0]))[0] == pytest.approx(0.0, abs=1e-12)
    # mirror about the bisector y = -x: (x, y) -> (-y, -x), reversed
    mirrored = -c1.control_points[::-1, ::-1]
    assert np.allclose(mirrored, c2.control_points)
    # the arc rule: with g = (sqrt 2 - 1) e the joint curvature is 1/e
    assert corner_curves(2.0, (math.sqrt(2) - 1) * 2.0, 0.4, 0.3)[2] == pytest.approx(0.5)


def test_optimized_turn_keeps_the_margin_and_beats_its_seed_grid():
    g = build_lane_graph(load_floor(DATA / "tiny.toml"))
    geo = g.geometries[0]
    lim = g.plan.loaded
    coarse = optimize_corner(geo, lim, grid=2, max_evaluations=0)
    fine = optimize_corner(geo, lim, grid=2, max_evaluations=60)
    assert fine.leg_time <= coarse.leg_time
    assert fine.e <= geo.room
    obstacles = np.array(geo.obstacles).reshape(-1, 4)
    c1, c2, _ = corner_curves(fine.e, fine.g, fine.d1, fine.d5)
    lam = np.linspace(0, 1, 4001)
    pts = np.vstack([c1.curve(lam), c2.curve(lam)])
    if len(obstacles):
        dx = np.maximum(np.maximum(obstacles[None, :, 0] - pts[:, None, 0], pts[:, None, 0] - obstacles[None, :, 2]), 0)
        dy = np.maximum(np.maximum(obstacles[None, :, 1] - pts[:, None, 1], pts[:, None, 1] - obstacles[None, :, 3]), 0)
        assert np.hypot(dx, dy).min() >= geo.margin


def _without_seconds(turn):
    return {k: v for k, v in turn.as_dict().items() if k != "seconds"}


def test_a_turn_is_adopted_exactly_where_its_search_would_end_the_same():
    from mintraj.scenarios.warehouse.corner import adopt_corner
    from mintraj.scenarios.warehouse.floor import default_floor
    from mintraj.scenarios.warehouse.lanegraph import TurnGeometry

    graph = build_lane_graph(default_floor())
    lim = graph.plan.loaded
    src, other = graph.geometries[0], graph.geometries[1]
    assert src != other and src.room == other.room
    kw = dict(grid=1, max_evaluations=20)
    turn = optimize_corner(src, lim, index=0, **kw)
    adopted = adopt_corner(turn, src, other, 1)
    # the oracle: the search run in the other geometry
    assert adopted is not None and _without_seconds(adopted) == _without_seconds(optimize_corner(other, lim, index=1, **kw))
    # a rack in the inner corner that some candidate comes too close to: the
    # search would see it, so the turn is not adopted
    c = turn.g / math.sqrt(2.0) + 0.3                 # 0.42 m from the turn's joint
    close = TurnGeometry(room=src.room, margin=src.margin, obstacles=((-10.0, c, -c, 10.0),))
    assert adopt_corner(turn, src, close, 2) is None
    # nor in a geometry of another room
    wider = TurnGeometry(room=src.room + 0.5, margin=src.margin, obstacles=src.obstacles)
    assert adopt_corner(turn, src, wider, 3) is None
