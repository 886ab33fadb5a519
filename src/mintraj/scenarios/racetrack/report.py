"""Writing the racetrack study's outputs into a directory.

Every file is written atomically (complete or not at all).  One run
(:func:`write_run`): ``summary.json``, ``trajectory.csv``, ``path.json``,
``track.csv`` and the figures ``path.png`` and ``profile.png``
(:mod:`mintraj.plotting.racetrack`).  Table 1 (:func:`write_table`):
``table1.csv``, ``table1.md`` and one such folder per run.
"""

from __future__ import annotations

import json
import os
from os import PathLike
from typing import Callable

from ...io import atomic_write, make_output_dir
from .study import RacetrackResult

__all__ = ["table_rows", "write_run", "write_table"]


def table_rows(results: list[RacetrackResult]) -> tuple[list[str], list[list[str]]]:
    """Header and rows of Table 1: N_seg, N_free, t_1 .. t_{n-1}, total (s)."""
    n = max(len(r.segment_times_s) for r in results)
    header = ["N_seg", "N_free"] + [f"t_{i}_s" for i in range(1, n)] + ["total_s"]
    rows = []
    for r in results:
        ts = [f"{t:.2f}" for t in r.segment_times_s[:-1]]
        ts += [""] * (n - 1 - len(ts))
        rows.append([str(r.n_seg), str(r.n_free)] + ts + [f"{r.total_time_s:.2f}"])
    return header, rows


def write_run(result: RacetrackResult, out_dir: str | PathLike[str], *, figures: bool = True,
              dt: float = 0.01) -> dict[str, str]:
    """Write one run's files into `out_dir` (created if needed).

    Files: ``summary.json``, ``trajectory.csv`` (uniform time step `dt`, s),
    ``path.json``, ``track.csv`` (the corridor in the TUM format) and, with
    `figures`, ``path.png`` and ``profile.png``.  Each is written atomically.

    Returns
    -------
    dict
        File role -> path written.
    """
    make_output_dir(out_dir)
    files = {}

    def p(name):
        files[name] = os.path.join(os.fspath(out_dir), name)
        return files[name]

    summary = result.summary()
    with atomic_write(p("summary.json"), "w", encoding="utf-8") as fh:
        json.dump(summary, fh, indent=2)
        fh.write("\n")
    _atomic_via_tmp(p("trajectory.csv"), lambda f: result.trajectory.to_csv(f, dt=dt))
    _atomic_via_tmp(p("path.json"), lambda f: result.path.to_json(f))
    result.track.to_csv(p("track.csv"))
    if figures:
        from ...plotting.racetrack import save_run_figures

        save_run_figures(result, p("path.png"), p("profile.png"))
    return files


def _atomic_via_tmp(target: str, writer: Callable[[str], None]) -> None:
    """Let a library writer that takes a file name write completely or not at all."""
    d = os.path.dirname(os.path.abspath(target))
    tmp = os.path.join(d, f".tmp-{os.getpid()}-{os.path.basename(target)}")
    try:
        writer(tmp)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_table(results: list[RacetrackResult], out_dir: str | PathLike[str], *,
                figures: bool = True) -> dict[str, str]:
    """Write ``table1.csv``, ``table1.md`` and one subfolder per run into `out_dir`."""
    make_output_dir(out_dir)
    header, rows = table_rows(results)
    csv_path = os.path.join(os.fspath(out_dir), "table1.csv")
    md_path = os.path.join(os.fspath(out_dir), "table1.md")
    with atomic_write(csv_path, "w", encoding="utf-8", newline="\n") as fh:
        # full precision in the CSV; the markdown and the printed table round
        fh.write(",".join(header) + "\n")
        for res in results:
            ts = [repr(float(t)) for t in res.segment_times_s[:-1]]
            ts += [""] * (len(header) - 3 - len(ts))
            fh.write(",".join([str(res.n_seg), str(res.n_free)] + ts
                              + [repr(res.total_time_s)]) + "\n")
    n = len(header) - 3
    md_head = ["N_seg", "N_free"] + [f"t_{i} [s]" for i in range(1, n + 1)] + [
        f"sum_{{i=1}}^{{{n + 1}}} t_i [s]"]
    with atomic_write(md_path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(f"Travel times at the segment ends on track '{results[0].track.name}' "
                 "(cumulative, s; the last column is the total).\n\n")
        fh.write("| " + " | ".join(md_head) + " |\n")
        fh.write("|" + "|".join([":---:"] * len(md_head)) + "|\n")
        for r in rows:
            fh.write("| " + " | ".join(r) + " |\n")
        fh.write("\n| N_seg | N_free | runtime [s] | min clearance [m] | max accel ellipse | max jerk ellipse |\n")
        fh.write("|:---:|:---:|:---:|:---:|:---:|:---:|\n")
        for res in results:
            s = res.summary()
            fh.write(f"| {res.n_seg} | {res.n_free} | {res.runtime_s:.1f} | {res.min_clearance:.3f} | "
                     f"{s['max_accel_ellipse']} | {s['max_jerk_ellipse']} |\n")
    files = {"table1.csv": csv_path, "table1.md": md_path}
    for res in results:
        sub = os.path.join(os.fspath(out_dir), f"nseg{res.n_seg}_nfree{res.n_free}")
        write_run(res, sub, figures=figures)
        files[os.path.basename(sub)] = sub
    return files
