"""The travel-time matrix on Dask: reproducibility, verified legs, outputs, the command line.

The turn optimisations run on a small budget here (the legs are verified the
same way whatever the turns are); the full default floor is a slow test.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import random
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import ruckig
from click.testing import CliRunner
from dask.distributed import LocalCluster

from mintraj import ArgumentError, Line, Path as MPath, min_time_profile
from mintraj.cli import main
from mintraj.limits import Limits
from mintraj.scenarios.warehouse import matrix as warehouse_matrix
from mintraj.scenarios.warehouse.racks import segment_rect_distance
from mintraj.scenarios.warehouse.floor import default_floor, floor_from_movingai, load_floor
from mintraj.scenarios.warehouse.lanegraph import build_lane_graph

DATA = Path(__file__).parent / "data" / "fleet"
OPTS = warehouse_matrix.MatrixOptions(grid=1, max_evaluations=15)


@pytest.fixture(scope="module")
def tiny():
    return load_floor(DATA / "tiny.toml")


@pytest.fixture(scope="module")
def runs(tiny):
    threads = warehouse_matrix.compute_matrix(tiny, options=OPTS, scheduler="threads", workers=2)
    one = warehouse_matrix.compute_matrix(tiny, options=OPTS, scheduler="distributed", workers=1)
    two = warehouse_matrix.compute_matrix(tiny, options=dataclasses.replace(OPTS, chunk=1), scheduler="distributed",
                           workers=2)
    # a cluster the user already runs (--scheduler ADDRESS)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        external = warehouse_matrix.compute_matrix(tiny, options=OPTS, address=cluster.scheduler_address)
    return threads, one, two, external


def _turn_values(result):
    return {k: {n: v for n, v in t.as_dict().items() if n != "seconds"} for k, t in result.turns.items()}


def test_matrix_is_the_same_to_the_bit_on_1_and_2_workers_and_both_schedulers(runs):
    threads, one, two, external = runs
    assert len(threads.legs) == 2 * 4 * 3
    assert threads.legs == one.legs == two.legs == external.legs   # floats compared exactly
    assert _turn_values(threads) == _turn_values(one) == _turn_values(two) == _turn_values(external)
    assert (one.workers, two.workers, external.workers) == (1, 2, 1)
    assert "scheduler tcp://" in external.scheduler


def test_every_leg_is_verified_within_the_limits(runs, tiny):
    res = runs[0]
    for r in res.legs:
        assert r.fd_speed <= 1 + 1e-6 and r.fd_accel <= 1.0025 and r.fd_jerk <= 1.0025, r
        assert r.proof_speed <= 1 + 1e-6 and r.proof_accel <= 1 + 1e-3 and r.proof_jerk <= 1 + 1e-3, r
        assert r.clearance_m >= tiny.margin, r
    s = res.summary()
    assert s["check"]["legs_checked"] == len(res.legs)
    assert s["distinct_turn_geometries"] == len(res.graph.geometries) < s["turn_sites"]
    assert s["turn_optimizations"] == 2 * len(res.graph.geometries)
    assert 2 <= s["turn_searches"] <= s["turn_optimizations"]
    assert "checked 24 legs" in res.check_line()


def _ruckig_time(length: float, lim: Limits) -> float:
    otg = ruckig.Ruckig(1)
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [length], [0.0], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [lim.v_max], [lim.a_t_max], [lim.j_t_max]
    out = ruckig.Trajectory(1)
    otg.calculate(inp, out)
    return out.duration


def test_straight_line_bound_is_ruckigs_time_optimal_motion():
    rng = random.Random(15)
    for _ in range(300):
        lim = Limits(v_max=rng.uniform(0.2, 3), a_r_max=1.0, a_t_max=rng.uniform(0.2, 3),
                     j_r_max=1.0, j_t_max=rng.uniform(0.5, 30))
        length = 10 ** rng.uniform(-2, 2)
        assert warehouse_matrix.straight_line_time(length, lim) == pytest.approx(_ruckig_time(length, lim), rel=1e-9, abs=1e-9)


def test_legs_are_no_faster_than_a_straight_line_and_straight_legs_match_ruckig(runs, tiny):
    for r in runs[0].legs:
        lim = tiny.limits(r.load)
        bound = warehouse_matrix.straight_line_time(r.length_m, lim)
        assert r.time_s >= bound * (1 - 1e-9), r
        assert r.time_s <= r.shortest_route_time_s
        assert 1 <= r.route_rank <= r.routes_timed <= OPTS.k
        if r.turns == 0:                                  # S1 <-> S2 on one lane
            assert r.time_s == pytest.approx(_ruckig_time(r.length_m, lim), rel=2e-3)
    s1s2 = [r for r in runs[0].legs if (r.origin, r.destination) == ("S1", "S2")]
    assert [r.length_m for r in s1s2] == [6.0, 6.0] and all(r.route == () for r in s1s2)


def test_lines_sampled_at_the_line_step_lose_nothing(runs):
    # the matrix samples straight lines at 0.4 of the jerk ramp instead of the
    # profile's default (at most 2 cm): the same durations to 1e-6 s
    from mintraj.profile import curvature_tolerance
    from mintraj.profile.core import sampled_arrays

    res = runs[0]
    plan = warehouse_matrix.make_plan(res.graph, res.turns, res.loads, OPTS)
    warehouse_matrix.time_legs(plan, [(r.origin, r.destination, r.load) for r in res.legs])
    assert len(plan.profiles) >= 10
    for (load, shape), timed in plan.profiles.items():
        lim = plan.limits[load]
        path = warehouse_matrix.shape_path(*shape, plan.shapes[load])
        assert warehouse_matrix.line_step(lim) > 0.02
        coarse = sampled_arrays(path, line_ds=warehouse_matrix.line_step(lim), curvature_tol=curvature_tolerance(lim))[0]
        assert len(coarse) < len(path.sample(0.005, line_ds=0.02))
        assert timed.duration == min_time_profile(coarse, lim, polish=False).duration
        assert timed.duration == pytest.approx(min_time_profile(path, lim, polish=False).duration, abs=1e-6)


def test_routes_follow_the_one_way_lanes(runs, tiny):
    # S2 -> S1 cannot go east (the east lane only leads south back onto the
    # south aisle's end): the route is straight west along the aisle.
    legs = {(r.origin, r.destination, r.load): r for r in runs[0].legs}
    assert legs[("S2", "S1", "loaded")].route == ()
    # N1 -> S2 goes round the west end (J3, J1); east of N1 the AGV could turn
    # south at J4 (the one-way lane) to J2, which is longer for S2? both are
    # timed: the winner is one of them and never slower than the shortest
    r = legs[("N1", "S2", "loaded")]
    assert r.turns == 2 and set(r.route) in ({"J3", "J1"}, {"J4", "J2"})


def _bare_plan(graph, limits):
    return warehouse_matrix.MatrixPlan(graph=graph, limits=limits, routing={}, curves={}, setbacks={}, shapes={},
                   curve_clearance={ld: {} for ld in limits}, options=OPTS)


def test_a_leg_that_enters_a_rack_is_an_error(tiny):
    plan = _bare_plan(build_lane_graph(tiny), {"loaded": tiny.loaded})
    into_rack = [(np.array([2.0, 2.25]), np.array([2.0, 4.0]))]    # into rack 'middle' at y = 3.5
    with pytest.raises(warehouse_matrix.LegVerificationError, match=r"close to a rack or wall .* less than the margin"):
        warehouse_matrix.verify_clearance(plan, "S1", "X", "loaded", into_rack, [])
    along = [(np.array([2.0, 2.25]), np.array([8.0, 2.25]))]
    assert warehouse_matrix.verify_clearance(plan, "S1", "S2", "loaded", along, []) == pytest.approx(1.25)


def test_a_profile_beyond_the_limits_is_an_error(tiny):
    path = MPath([Line((2.0, 2.25), (8.0, 2.25))])
    traj = min_time_profile(path, tiny.loaded)
    proof, fd = warehouse_matrix.check_profile(traj, tiny.loaded, 5e-3)
    assert max(proof) <= 1 + 1e-3 and fd[0] <= 1 + 1e-6
    # checked against slower limits, the finite differences see the overspeed
    with pytest.raises(warehouse_matrix.LegVerificationError, match="finite-difference check finds speed"):
        warehouse_matrix.check_profile(traj, tiny.loaded.replace(v_max=0.5 * tiny.loaded.v_max), 5e-3)
    # a proof that does not reach is an error too
    traj.info = dataclasses.replace(traj.info, bound_jerk=1.01)
    with pytest.raises(warehouse_matrix.LegVerificationError, match="proof bounds"):
        warehouse_matrix.check_profile(traj, tiny.loaded, 5e-3)


def test_route_shapes_are_congruent_to_the_routes(runs, tiny):
    # the profile of a route is computed on its shape's path (in its own frame,
    # first turn to the left): same length, same |curvature| at every arc length
    res = runs[0]
    import networkx as nx

    plan = warehouse_matrix.make_plan(res.graph, res.turns, res.loads, OPTS)
    s_grid = np.linspace(0.0, 1.0, 997)
    mirrored = 0
    for r in res.legs:
        g = plan.routing[r.load]
        states = next(nx.shortest_simple_paths(g, ("src", r.origin), ("dst", r.destination), weight="w"))
        lines, sites, _ = res.graph.route_pieces(r.origin, states, plan.setbacks[r.load])
        world = res.graph.route_path(r.origin, states, plan.curves[r.load])[0]
        shape = warehouse_matrix.route_shape(lines, sites, res.graph)
        own = warehouse_matrix.shape_path(*shape, plan.shapes[r.load])
        assert own.length == pytest.approx(world.length, abs=1e-8)
        k_world = world.evaluate(s_grid * world.length)[3]
        k_own = own.evaluate(s_grid * world.length)[3]
        np.testing.assert_allclose(np.abs(k_own), np.abs(k_world), atol=1e-9)
        if sites:
            flip = not res.graph.turns[sites[0]].left
            mirrored += flip
            np.testing.assert_allclose(k_own, -k_world if flip else k_world, atol=1e-9)
    assert mirrored > 0


def test_legs_of_one_shape_share_their_profile_whatever_the_order(runs, tiny):
    res = runs[0]
    plan = warehouse_matrix.make_plan(res.graph, res.turns, res.loads, OPTS)
    legs = [(r.origin, r.destination, r.load) for r in res.legs]
    backwards, work = warehouse_matrix.time_legs(plan, legs[::-1])
    assert backwards[::-1] == res.legs
    # the tiny floor has congruent routes: fewer profiles than routes
    assert work["profiles"] == len(plan.profiles) < work["routes"]


def test_matrix_on_a_movingai_map():
    floor = floor_from_movingai(DATA / "small.map", 1.0, DATA / "small_stations.csv")
    res = warehouse_matrix.compute_matrix(floor, ("unloaded",), options=OPTS, scheduler="threads", workers=2)
    assert len(res.legs) == 12
    assert all(r.clearance_m >= floor.margin for r in res.legs)


def test_bad_arguments():
    f = load_floor(DATA / "tiny.toml")
    with pytest.raises(ArgumentError, match="loads"):
        warehouse_matrix.compute_matrix(f, ("full",), scheduler="threads")
    with pytest.raises(ArgumentError, match="workers"):
        warehouse_matrix.compute_matrix(f, scheduler="threads", workers=0)
    with pytest.raises(ArgumentError, match="k "):
        warehouse_matrix.MatrixOptions(k=0)


# ----------------------------------------------------------------- CLI


def test_cli_writes_the_matrix(tmp_path):
    out = tmp_path / "m"
    res = CliRunner().invoke(main, ["warehouse", "matrix", "--layout", str(DATA / "tiny.toml"),
                                    "--loads", "loaded", "--workers", "1", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "% Completed" in res.stderr                    # Dask's progress bar, on stderr
    assert "% Completed" not in res.stdout
    for name in ("matrix.parquet", "matrix.csv", "turns.json", "summary.json", "heatmap.png", "floorplan.png"):
        assert (out / name).stat().st_size > 0, name
    table = pq.read_table(out / "matrix.parquet").to_pylist()
    with open(out / "matrix.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0])[:6] == ["from", "to", "load", "time_s", "length_m", "route"]
    assert len(table) == len(rows) == 12
    for a, b in zip(table, rows):
        assert (a["from"], a["to"], a["load"]) == (b["from"], b["to"], b["load"])
        assert a["time_s"] == float(b["time_s"])          # repr round-trips
        assert " ".join(a["route"]) == b["route"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["legs"] == 12 and summary["workers"] == 1
    turns = json.loads((out / "turns.json").read_text())
    assert turns["distinct_geometries"] == summary["distinct_turn_geometries"]
    assert sum(len(g["sites"]) for g in turns["geometries"]) == turns["turn_sites"]
    assert "checked 12 legs" in res.stdout


def test_cli_without_dask_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask", None)
    res = CliRunner().invoke(main, ["warehouse", "matrix", "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert "pip install 'mintraj[scale]'" in res.output
    assert res.output.count("\n") == 1
    assert not (tmp_path / "o").exists()


def test_cli_failed_leg_exits_1(tmp_path, monkeypatch):
    def fail(*args, **kwargs):
        raise warehouse_matrix.LegVerificationError("leg 'S1' -> 'S2' (loaded) fails its check: test")

    monkeypatch.setattr(warehouse_matrix, "compute_matrix", fail)
    res = CliRunner().invoke(main, ["warehouse", "matrix", "--layout", str(DATA / "tiny.toml"),
                                    "--out", str(tmp_path / "o"), "--quiet"])
    assert res.exit_code == 1
    assert "fails its check" in res.output
    assert not (tmp_path / "o" / "matrix.csv").exists()


@pytest.mark.parametrize(
    "args, message",
    [
        (["--loads", "full"], "--loads"),
        (["--map", str(DATA / "small.map")], "--cell"),
        (["--cell", "1.0"], "--map only"),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--workers"),
        (["--layout", str(DATA / "missing.toml")], "cannot read"),
    ],
)
def test_cli_bad_input_exits_2(tmp_path, args, message):
    res = CliRunner().invoke(main, ["warehouse", "matrix", *args, "--out", str(tmp_path / "o")])
    assert res.exit_code == 2, res.output
    assert message in res.output and "Traceback" not in res.output


@pytest.mark.slow
def test_default_floor_full_matrix(tmp_path):
    floor = default_floor()
    res = warehouse_matrix.compute_matrix(floor, workers=2)
    assert len(res.legs) == 2 * 24 * 23
    s = res.summary()
    assert s["check"]["least_clearance_m"] >= floor.margin
    assert s["check"]["worst_fd_jerk_ellipse"] <= 1.0025
    # the loaded AGV is slower on every leg
    t = {(r.origin, r.destination, r.load): r.time_s for r in res.legs}
    assert all(t[(a, b, "loaded")] > t[(a, b, "unloaded")] for (a, b, ld) in t if ld == "loaded")
    assert np.isfinite([r.time_s for r in res.legs]).all()


def test_exact_line_to_rack_distance_against_dense_sampling():
    rng = np.random.default_rng(15)
    for _ in range(400):
        r = np.sort(rng.uniform(-2, 2, (2, 2)), axis=0).T.ravel()[[0, 2, 1, 3]]  # x0 y0 x1 y1
        ends = rng.uniform(-4, 4, (2, 2))
        t = np.linspace(0.0, 1.0, 20001)[:, None]
        pts = ends[0] + t * (ends[1] - ends[0])
        dense = warehouse_matrix.obstacle_clearance(r[None, :], pts).min()
        exact = segment_rect_distance(ends, r)
        assert exact <= dense + 1e-12
        assert exact == pytest.approx(dense, abs=1e-3)
