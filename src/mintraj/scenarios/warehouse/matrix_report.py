"""Writing the travel-time matrix into a directory, every file atomically.

* ``matrix.parquet`` (pyarrow) and ``matrix.csv``: one row per leg with
  ``from, to, load, time_s, length_m, route`` (the junctions passed; a list
  in Parquet, space-separated in CSV), then ``turns, route_rank,
  routes_timed, shortest_route_time_s, gain_s`` (which route by length won,
  and by how much over the shortest one) and the leg's check values
  ``fd_speed, fd_accel, fd_jerk, clearance_m``;
* ``turns.json``: every distinct turn geometry, its optimised turn per load
  (shape, control points in the turn's frame, length, objective time,
  clearance) and the junction turns that use it;
* ``summary.json``: :meth:`MatrixResult.summary`;
* ``heatmap.png`` and ``floorplan.png`` (:mod:`mintraj.plotting.fleet`).
"""

from __future__ import annotations

import csv
import json
import os
from os import PathLike

from ...io import atomic_write, make_output_dir
from .matrix import MatrixResult

__all__ = ["MATRIX_COLUMNS", "matrix_rows", "turns_json", "write_matrix_outputs"]

MATRIX_COLUMNS = (
    "from", "to", "load", "time_s", "length_m", "route", "turns", "route_rank", "routes_timed",
    "shortest_route_time_s", "gain_s", "proof_speed", "proof_accel", "proof_jerk", "fd_speed", "fd_accel",
    "fd_jerk", "clearance_m",
)
_HEADING_NAMES = ("east", "north", "west", "south")


def matrix_rows(result: MatrixResult) -> list[dict]:
    """The matrix as one dict per leg, in :data:`MATRIX_COLUMNS` order."""
    return [
        {
            "from": r.origin, "to": r.destination, "load": r.load, "time_s": r.time_s,
            "length_m": r.length_m, "route": list(r.route), "turns": r.turns,
            "route_rank": r.route_rank, "routes_timed": r.routes_timed,
            "shortest_route_time_s": r.shortest_route_time_s, "gain_s": r.gain_s,
            "proof_speed": r.proof_speed, "proof_accel": r.proof_accel, "proof_jerk": r.proof_jerk,
            "fd_speed": r.fd_speed, "fd_accel": r.fd_accel, "fd_jerk": r.fd_jerk,
            "clearance_m": r.clearance_m,
        }
        for r in result.legs
    ]


def turns_json(result: MatrixResult) -> dict:
    """The content of ``turns.json``."""
    graph = result.graph
    sites: dict[int, list] = {}
    for (j, h_in, h_out), site in sorted(graph.turns.items()):
        node = graph.nodes[j]
        sites.setdefault(site.geometry, []).append({
            "junction": node.name, "at": [node.x, node.y],
            "arriving": _HEADING_NAMES[h_in], "leaving": _HEADING_NAMES[h_out],
            "direction": "left" if site.left else "right",
        })
    geometries = []
    for i, geo in enumerate(graph.geometries):
        geometries.append({
            "geometry": i, "room_m": geo.room, "margin_m": geo.margin,
            "obstacles_in_turn_frame_m": [list(o) for o in geo.obstacles],
            "sites": sites.get(i, []),
            "turns": {load: result.turns[(i, load)].as_dict() for load in result.loads},
        })
    return {
        "frame": "each turn's own frame: the junction at the origin, arriving along +x, turning "
                 "left to +y (a right turn is the mirror image)",
        "turn_sites": len(graph.turns),
        "distinct_geometries": len(graph.geometries),
        "optimized_turns": len(result.turns),
        "geometries": geometries,
    }


def write_matrix_outputs(result: MatrixResult, out_dir: str | PathLike[str], *, figures: bool = True) -> list[str]:
    """Write matrix.parquet, matrix.csv, turns.json, summary.json and the figures.

    Returns
    -------
    list of str
        The files written.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = make_output_dir(out_dir)
    rows = matrix_rows(result)
    written = []

    def target(name: str) -> str:
        p = os.path.join(out, name)
        written.append(p)
        return p

    columns = {c: [r[c] for r in rows] for c in MATRIX_COLUMNS}
    table = pa.table({c: (pa.array(v, type=pa.list_(pa.string())) if c == "route" else pa.array(v))
                      for c, v in columns.items()})
    with atomic_write(target("matrix.parquet"), "wb") as fh:
        pq.write_table(table, fh)
    with atomic_write(target("matrix.csv"), "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(MATRIX_COLUMNS)
        for r in rows:
            w.writerow([" ".join(r[c]) if c == "route" else (repr(r[c]) if isinstance(r[c], float) else r[c])
                        for c in MATRIX_COLUMNS])
    for name, doc in (("turns.json", turns_json(result)), ("summary.json", result.summary())):
        with atomic_write(target(name), "w", encoding="utf-8") as fh:
            json.dump(doc, fh, indent=2, ensure_ascii=False)
            fh.write("\n")
    if figures:
        from matplotlib.figure import Figure

        from ...plotting.fleet import plot_fleet_floorplan, plot_time_heatmap

        fig = Figure(figsize=(6.5 * len(result.loads), 6.0))
        plot_time_heatmap(result, fig=fig)
        with atomic_write(target("heatmap.png"), "wb") as fh:
            fig.savefig(fh, format="png", dpi=110)
        fig = Figure(figsize=(11, 8))
        plot_fleet_floorplan(result, ax=fig.subplots())
        fig.tight_layout()
        with atomic_write(target("floorplan.png"), "wb") as fh:
            fig.savefig(fh, format="png", dpi=120)
    return written
