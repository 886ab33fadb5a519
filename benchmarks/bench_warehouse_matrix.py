"""Throughput of the warehouse travel-time matrix on Dask (issue 15).

Target: 100 stations, both loads (19,800 legs) in <= 10 minutes on the
project's 2-core machine, with every leg verified; the speed-up from 1 to 2
workers >= 1.7.  Run by hand:

    PYTHONPATH=src python benchmarks/bench_warehouse_matrix.py [--stations 100] [--workers 1,2]

The floor is the embedded six-row floor stretched to 12 bays a row, with a
station at each of the 24 pallet positions of every aisle and the four
charging / parking places of the cross aisles (100 stations); --stations N
keeps the first N of them (every aisle in turn).  Each worker count runs the
whole matrix on its own LocalCluster (the turn optimisations included) and
the matrices of all runs must be the same to the bit.  The first run also
warms the numba cache of the worker processes.
"""

from __future__ import annotations

import argparse
import os
import time

from mintraj.scenarios.warehouse.floor import floor_from_mapping
from mintraj.scenarios.warehouse.matrix import LOADS, MatrixOptions, compute_matrix


def benchmark_floor(n_stations: int = 100):
    bays, bay = 12, 2.7
    length = bays * bay
    west, east = -2.0, length + 2.0
    aisles = [2.6, 7.8, 13.0, 18.2]
    doc = {
        "name": f"fleet benchmark ({n_stations} stations)",
        "floor": [-4.0, 0.0, length + 4.0, 19.7],
        "agv": {"half_width": 0.5, "clearance": 0.1},
        "rack_block": [
            {"name": "row1", "origin": [0.0, 0.0], "size": [bay, 1.1], "count": [bays, 1]},
            {"name": "row2", "origin": [0.0, 4.1], "size": [bay, 1.1], "count": [bays, 2]},
            {"name": "row4", "origin": [0.0, 9.3], "size": [bay, 1.1], "count": [bays, 2]},
            {"name": "row6", "origin": [0.0, 14.5], "size": [bay, 1.1], "count": [bays, 1]},
        ],
        "lane": [
            {"name": "aisle 1", "from": [west, 2.6], "to": [east, 2.6], "direction": "one-way"},
            {"name": "aisle 2", "from": [west, 7.8], "to": [east, 7.8]},
            {"name": "aisle 3", "from": [west, 13.0], "to": [east, 13.0]},
            {"name": "aisle 4", "from": [east, 18.2], "to": [west, 18.2], "direction": "one-way"},
            {"name": "west cross aisle", "from": [west, 2.6], "to": [west, 18.2]},
            {"name": "east cross aisle", "from": [east, 2.6], "to": [east, 18.2]},
        ],
    }
    stations = []
    positions = [0.5 * bay * (i + 0.5) for i in range(2 * bays)]       # 24 pallet positions
    for i, x in enumerate(positions):
        for a, y in enumerate(aisles):
            stations.append({"name": f"{'ABCD'[a]}{i + 1:02d}", "at": [round(x, 6), y],
                             "kind": "pick-up" if a in (0, 3) else "drop-off"})
    stations += [
        {"name": "charge W", "at": [west, 5.2], "kind": "charging"},
        {"name": "charge E", "at": [east, 15.6], "kind": "charging"},
        {"name": "park W", "at": [west, 15.6], "kind": "parking"},
        {"name": "park E", "at": [east, 5.2], "kind": "parking"},
    ]
    doc["station"] = stations[:n_stations]
    return floor_from_mapping(doc)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--stations", type=int, default=100)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--loads", default="loaded,unloaded")
    ap.add_argument("--polish", choices=["auto", "off"], default="off")
    args = ap.parse_args()
    floor = benchmark_floor(args.stations)
    loads = tuple(args.loads.split(","))
    assert all(ld in LOADS for ld in loads)
    options = MatrixOptions(polish=None if args.polish == "auto" else False)
    runs = {}
    for w in (int(v) for v in args.workers.split(",")):
        load_before = os.getloadavg()
        t0 = time.perf_counter()
        res = compute_matrix(floor, loads, options=options, workers=w)
        wall = time.perf_counter() - t0
        s = res.summary()
        runs[w] = (res, wall)
        n = s["legs"]
        print(f"workers {w}: {n} legs in {wall:.1f} s (turns {s['run_time_s']['turns']:.1f} s, "
              f"matrix {s['run_time_s']['matrix']:.1f} s): {s['legs_per_second_per_worker']:.2f} legs/s per "
              f"worker; {s['distinct_turn_geometries']} turn geometries, {s['turn_optimizations']} turns, "
              f"{s['turn_searches']} searched; {s['routes']['routes_timed']} routes timed, a longer route won "
              f"{s['routes']['legs_won_by_a_longer_route']} legs (at most {s['routes']['largest_gain_s']:.3f} s)")
        work = s["work_s"]
        print(f"  {s['profiles_computed']} profiles computed ({s['profile_ms_per_profile']:.1f} ms and "
              f"{s['samples_per_profile']:.0f} samples each); per leg: routing {1e3 * work['routing'] / n:.1f} ms, "
              f"checks {1e3 * work['check'] / n:.1f} ms, all {1e3 * work['task'] / n:.1f} ms "
              f"({1e3 * work['cpu'] / n:.1f} ms CPU: the workers got {100 * s['worker_cpu_share']:.0f} % of "
              f"a core each); scheduling and idle {100 * s['overhead_share']:.1f} % of the workers' time")
        print("  load average before / after: " + " ".join(f"{v:.2f}" for v in load_before) + " / "
              + " ".join(f"{v:.2f}" for v in os.getloadavg()))
        print("  " + res.check_line())
    ws = sorted(runs)
    ref = runs[ws[0]][0].legs
    for w in ws[1:]:
        assert runs[w][0].legs == ref, f"the matrix with {w} workers differs from the one with {ws[0]}"
    if len(ws) > 1:
        m = {w: runs[w][0].seconds["matrix"] for w in ws}
        print(f"matrices identical to the bit for workers {ws}; speed-up of the matrix stage "
              f"{ws[0]} -> {ws[-1]} workers: {m[ws[0]] / m[ws[-1]]:.2f}x; whole run "
              f"{runs[ws[0]][1] / runs[ws[-1]][1]:.2f}x")


if __name__ == "__main__":
    main()
