"""Writing the warehouse study's outputs into a directory.

Every file is written atomically (complete or not at all):

* ``table3.csv`` (pup, dop, pup_to_dop_path, dop_to_pup_path, travel_time_s,
  mu_percent) and ``table3.md`` (the paper's layout);
* ``layout.json``: racks as [x_min, y_min, x_max, y_max], stations by name,
  margin, aisles, limits, and the optimised turn shapes F and N;
* ``legs/<from>-<to>_<F|N>_<loaded|unloaded>.csv``: each leg's trajectory on a
  uniform time grid;
* ``floorplan.png`` (figure 13) and ``profiles.png`` (figure 14).
"""

from __future__ import annotations

import csv
import json
import os
from os import PathLike

from ...io import atomic_write, make_output_dir
from .layout import Layout
from .study import StudyResult, leg_file_name, table3_csv_rows, table3_markdown
from .turns import leg_path, turn_curves

__all__ = ["write_study_outputs", "layout_json"]


def layout_json(layout: Layout, result: StudyResult | None = None) -> dict:
    """The content of ``layout.json``."""
    doc = layout.to_json_dict()
    if result is not None:
        doc["turns"] = {
            name: {
                **opt.shape.as_dict(),
                # The curvature the arc rule gave when joint_curvature is None.
                "joint_curvature_used": abs(turn_curves(layout.leg(*opt.leg), opt.shape)[2]),
                "optimized_on": list(opt.leg),
                "leg_time_s": opt.leg_time,
                "clearance_m": opt.clearance,
                "free_joint_curvature": opt.free_joint_curvature,
            }
            for name, opt in result.turns.items()
        }
    return doc


def write_study_outputs(
    result: StudyResult,
    out_dir: str | PathLike[str],
    *,
    dt: float = 0.01,
    figures: bool = True,
) -> list[str]:
    """Write every output of the study into `out_dir` (created if needed).

    Parameters
    ----------
    result : StudyResult
    out_dir : path-like
    dt : float
        Time step of the leg CSV files, s.
    figures : bool
        Also draw floorplan.png and profiles.png.

    Returns
    -------
    list of str
        The files written.
    """
    out = os.fspath(out_dir)
    legs_dir = os.path.join(out, "legs")
    make_output_dir(legs_dir)
    written: list[str] = []

    def target(name: str) -> str:
        p = os.path.join(out, name)
        written.append(p)
        return p

    with atomic_write(target("table3.csv"), "w", newline="") as fh:
        csv.writer(fh).writerows(table3_csv_rows(result))
    with atomic_write(target("table3.md"), "w", encoding="utf-8") as fh:
        fh.write(table3_markdown(result))
    with atomic_write(target("layout.json"), "w", encoding="utf-8") as fh:
        json.dump(layout_json(result.layout, result), fh, indent=2, ensure_ascii=False)
        fh.write("\n")
    for (a, b, turn, load), traj in sorted(result.legs.items()):
        traj.to_csv(target(os.path.join("legs", leg_file_name(a, b, turn, load))), dt=dt)  # atomic
    if figures:
        written += _write_figures(result, out)
    return written


def _write_figures(result: StudyResult, out: str) -> list[str]:
    from matplotlib.figure import Figure

    from ...plotting.warehouse import plot_floorplan, plot_route_profiles

    layout = result.layout
    st = layout.study
    paths = {}
    for name in ("F", "N"):
        shape = result.turns[name].shape
        paths[name] = [
            leg_path(layout, layout.leg(st.pup, st.symmetric_dop), shape),
            leg_path(layout, layout.leg(st.symmetric_dop, st.pup), shape),
        ]
    files = []
    fig = Figure(figsize=(10, 7), layout="constrained")
    plot_floorplan(layout, paths, ax=fig.subplots())
    p = os.path.join(out, "floorplan.png")
    with atomic_write(p, "wb") as fh:
        fig.savefig(fh, format="png", dpi=130)
    files.append(p)
    fig = Figure(figsize=(11, 2.8 * len(st.dops)))
    plot_route_profiles(result, fig=fig)
    p = os.path.join(out, "profiles.png")
    with atomic_write(p, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)
    files.append(p)
    return files
