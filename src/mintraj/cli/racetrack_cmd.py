"""``mintraj racetrack``: the paper's racetrack study (section 6.1, Table 1)."""

from __future__ import annotations

import math

import click

from ..errors import MintrajError
from . import main


@main.command("racetrack")
@click.option("--track", "track_file", type=str, default=None, metavar="FILE|NAME",
              help="Track CSV (TUM format: x, y, w_tr_right, w_tr_left in m), or the name of a "
                   "shipped track (default, aut, gbr). Default: the embedded track.")
@click.option("--n-seg", type=click.IntRange(1, 3), default=3, show_default=True,
              help="Segments optimised together in each receding-horizon window.")
@click.option("--n-free", type=click.Choice(["2", "5"]), default="5", show_default=True,
              help="Free parameters per segment: 2 (d1, d5) or 5 (d1, d5, p5, phi5, kappa5).")
@click.option("--limits", "limits_file", type=click.Path(dir_okay=False), default=None,
              help="TOML file with v_max, a_r_max, a_t_max, j_r_max, j_t_max. Default: the paper's.")
@click.option("--margin", type=float, default=0.0, show_default=True,
              help="Clearance kept from both edges, m (the robot's half-width).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="racetrack-out",
              show_default=True, help="Output directory (created when the results are written).")
@click.option("--table", is_flag=True, help="Run all six (n_seg, n_free) combinations of Table 1.")
@click.option("--continuation/--no-continuation", default=True, show_default=True,
              help="Run N_seg = 1 .. n-seg in turn, each started from the previous result "
                   "(as --table does), instead of one run from the heuristic guess.")
@click.option("--start", type=click.Choice(["flying", "standing"]), default=None,
              help="flying: the path is C2 across the start line and the lap is timed with "
                   "the same free state at both ends (closed tracks; their default); "
                   "standing: from rest (open tracks' default).")
@click.option("--refine", is_flag=True,
              help="After the paper's receding horizon, cut every segment in two and "
                   "optimise all segments together for the lap time (summary.json's "
                   "total_time_s is the refined lap; refine.paper_total_time_s the paper's).")
@click.option("--keep-infeasible", is_flag=True,
              help="Write the outputs even if a run leaves the corridor or breaks a limit "
                   "(marked by INFEASIBLE.txt; exit status 1 all the same).")
@click.option("--quiet", is_flag=True, help="No progress display.")
def racetrack(track_file, n_seg, n_free, limits_file, margin, out_dir, table, continuation,
              start, refine, keep_infeasible, quiet):
    """Optimise a minimum-time path through a racetrack corridor (paper section 6.1).

    A run whose path leaves the corridor (or comes closer to an edge than
    --margin) or whose profile breaks a limit is an error: the command says
    what and where and exits with status 1, writing nothing unless
    --keep-infeasible is given.
    """
    from .progress import CompileNotice

    with CompileNotice(quiet):
        _racetrack(track_file, n_seg, int(n_free), limits_file, margin, out_dir, table,
                   continuation, start, refine, keep_infeasible, quiet)


def _racetrack(track_file, n_seg, n_free, limits_file, margin, out_dir, table, continuation,
               start, refine, keep_infeasible, quiet):
    from ..feasibility import racetrack_violation, require, write_infeasible_marker
    from ..io import check_output_dir, make_output_dir
    from ..limits import Limits
    from ..scenarios.racetrack.segmentation import segment_track
    from ..scenarios.racetrack.report import table_rows, write_run, write_table
    from ..scenarios.racetrack.study import (
        PAPER_LIMITS, TABLE_RUNS, default_bounds, run_continued, run_racetrack, run_table,
    )
    from ..scenarios.racetrack.track import load_track
    from .progress import Progress

    # every input first: a bad value must neither cost the run nor leave a folder
    if not (math.isfinite(margin) and margin >= 0.0):
        raise MintrajError(f"--margin must be finite and >= 0, got {margin!r} m")
    if table and refine:
        raise MintrajError("--refine applies to a single run, not to --table")
    check_output_dir(out_dir)
    limits = Limits.from_toml(limits_file) if limits_file else PAPER_LIMITS
    track = load_track(track_file)
    segmentation = segment_track(track)
    default_bounds(segmentation, margin)  # raises if the track is too narrow for the margin
    n_segments = len(segmentation.gates) - 1

    if table:
        runs = TABLE_RUNS
    elif continuation:
        runs = tuple((k, n_free) for k in range(1, n_seg + 1))
    else:
        runs = ((n_seg, n_free),)
    with Progress(quiet, total=n_segments * len(runs), unit="segment",
                  desc=f"racetrack {track.name}") as bar:
        if table:
            results = run_table(track, limits, margin=margin, segmentation=segmentation,
                                progress=bar.step, start=start)
        elif continuation:
            results = [run_continued(track, limits, n_seg=n_seg, n_free=n_free, margin=margin,
                                     segmentation=segmentation, progress=bar.step,
                                     start=start)]
        else:
            results = [run_racetrack(
                track, limits, n_seg=n_seg, n_free=n_free, margin=margin,
                segmentation=segmentation, start=start,
                progress=lambda done, total, best: bar.step(
                    f"N_seg={n_seg} N_free={n_free}: segment {done}/{total}"),
            )]
    paper = results[0]
    if refine:
        from ..scenarios.racetrack.refined import refine_racetrack

        # the refinement starts from a valid lap only
        problem = racetrack_violation(paper)
        if problem is not None:
            require(problem + "; the paper-mode lap the refinement would start from is invalid")
        with Progress(quiet, total=None, unit="iteration",
                      desc=f"refine {track.name}") as refine_bar:
            results = [refine_racetrack(paper, progress=refine_bar.step)]

    problems = [p for p in map(racetrack_violation, results) if p is not None]
    problem = None
    if problems:
        problem = problems[0] + (f" (and {len(problems) - 1} more runs)" if len(problems) > 1
                                 else "")
        if not keep_infeasible:
            require(problem + "; nothing written (--keep-infeasible writes it anyway)")

    make_output_dir(out_dir)
    if table:
        write_table(results, out_dir)
        header, rows = table_rows(results)
        click.echo(" ".join(f"{h:>8}" for h in header))
        for r in rows:
            click.echo(" ".join(f"{v:>8}" for v in r))
        click.echo(f"wrote {out_dir}/table1.csv, table1.md and one folder per run")
    else:
        res = results[0]
        write_run(res, out_dir)
        times = ", ".join(f"{t:.2f}" for t in res.segment_times_s)
        click.echo(f"track {track.name}: {len(res.segment_times_s)} segments, N_seg={n_seg}, "
                   f"N_free={n_free}")
        click.echo(f"segment times [s]: {times}")
        fp = res.extra["final_profile"]
        line = f", {fp['line_speed_m_s']:.3f} m/s at the line" if fp["start"] == "flying" else ""
        click.echo(f"{fp['start']} lap{line}")
        if refine:
            click.echo(f"paper mode {paper.total_time_s:.3f} s ({paper.runtime_s:.1f} s), "
                       f"refined {res.total_time_s:.3f} s ({len(res.path.segments)} segments, "
                       f"{res.extra['refine']['refine_runtime_s']:.1f} s)")
        click.echo(f"total time {res.total_time_s:.3f} s, min clearance "
                   f"{res.min_clearance:.3f} m, runtime {res.runtime_s:.1f} s")
        click.echo(f"wrote {out_dir}/")
    if problem is not None:
        marker = write_infeasible_marker(out_dir, problem)
        require(problem + f" (outputs kept on request, marked by {marker})")
