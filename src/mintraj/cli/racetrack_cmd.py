"""``mintraj racetrack``: the paper's racetrack study (section 6.1, Table 1)."""

from __future__ import annotations

import sys
import time

import click

from . import main


class _Progress:
    """One updating line on stderr: segments done and the current best window time."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.t0 = time.perf_counter()
        self.tty = sys.stderr.isatty()

    def __call__(self, text: str) -> None:
        if self.quiet:
            return
        line = f"[{time.perf_counter() - self.t0:6.1f} s] {text}"
        if self.tty:
            click.echo("\r" + line.ljust(78), err=True, nl=False)
        else:
            click.echo(line, err=True)

    def done(self) -> None:
        if not self.quiet and self.tty:
            click.echo("", err=True)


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
              show_default=True, help="Output directory.")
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
@click.option("--quiet", is_flag=True, help="No progress display.")
def racetrack(track_file, n_seg, n_free, limits_file, margin, out_dir, table, continuation,
              start, refine, quiet):
    """Optimise a minimum-time path through a racetrack corridor (paper section 6.1)."""
    from ..limits import Limits
    from ..scenarios.racetrack.study import (
        PAPER_LIMITS, run_continued, run_racetrack, run_table, write_run, write_table,
        table_rows,
    )
    from ..io import make_output_dir
    from ..scenarios.racetrack.track import load_track

    from ..errors import MintrajError
    from ..scenarios.racetrack.study import result_problems

    if table and refine:
        raise MintrajError("--refine applies to a single run, not to --table")
    track = load_track(track_file)
    limits = Limits.from_toml(limits_file) if limits_file else PAPER_LIMITS
    make_output_dir(out_dir)  # before the run: a bad --out must not cost the run
    progress = _Progress(quiet)
    if table:
        results = run_table(track, limits, margin=margin, progress=progress, start=start)
        progress.done()
        _fail_on_problems([p for r in results for p in result_problems(r)])
        write_table(results, out_dir)
        header, rows = table_rows(results)
        click.echo(" ".join(f"{h:>8}" for h in header))
        for r in rows:
            click.echo(" ".join(f"{v:>8}" for v in r))
        click.echo(f"wrote {out_dir}/table1.csv, table1.md and one folder per run")
        return
    if continuation:
        res = run_continued(track, limits, n_seg=n_seg, n_free=int(n_free), margin=margin,
                            progress=progress, start=start)
    else:
        res = run_racetrack(
            track, limits, n_seg=n_seg, n_free=int(n_free), margin=margin, start=start,
            progress=lambda done, total, best: progress(
                f"segment {done}/{total}, window time {best:.3f} s"),
        )
    paper = res
    if refine:
        from ..scenarios.racetrack.refined import refine_racetrack

        _fail_on_problems(result_problems(paper))
        res = refine_racetrack(paper, progress=progress)
    progress.done()
    _fail_on_problems(result_problems(res))
    write_run(res, out_dir)
    times = ", ".join(f"{t:.2f}" for t in res.segment_times_s)
    click.echo(f"track {track.name}: {len(res.segment_times_s)} segments, N_seg={n_seg}, N_free={n_free}")
    click.echo(f"segment times [s]: {times}")
    fp = res.extra["final_profile"]
    line = f", {fp['line_speed_m_s']:.3f} m/s at the line" if fp["start"] == "flying" else ""
    click.echo(f"{fp['start']} lap{line}")
    if refine:
        click.echo(f"paper mode {paper.total_time_s:.3f} s ({paper.runtime_s:.1f} s), refined "
                   f"{res.total_time_s:.3f} s ({len(res.path.segments)} segments, "
                   f"{res.extra['refine']['refine_runtime_s']:.1f} s)")
    click.echo(f"total time {res.total_time_s:.3f} s, min clearance {res.min_clearance:.3f} m, "
               f"runtime {res.runtime_s:.1f} s")
    click.echo(f"wrote {out_dir}/")


def _fail_on_problems(problems: list[str]) -> None:
    """A lap that breaks a limit or leaves the corridor is an error (exit status 1)."""
    if problems:
        for p in problems:
            click.echo(f"mintraj: error: {p}", err=True)
        raise click.exceptions.Exit(1)
