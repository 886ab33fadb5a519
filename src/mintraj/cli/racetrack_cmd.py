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
@click.option("--quiet", is_flag=True, help="No progress display.")
def racetrack(track_file, n_seg, n_free, limits_file, margin, out_dir, table, continuation,
              quiet):
    """Optimise a minimum-time path through a racetrack corridor (paper section 6.1)."""
    from ..limits import Limits
    from ..scenarios.racetrack.study import (
        PAPER_LIMITS, run_continued, run_racetrack, run_table, write_run, write_table,
        table_rows,
    )
    from ..io import make_output_dir
    from ..scenarios.racetrack.track import load_track

    track = load_track(track_file)
    limits = Limits.from_toml(limits_file) if limits_file else PAPER_LIMITS
    make_output_dir(out_dir)  # before the run: a bad --out must not cost the run
    progress = _Progress(quiet)
    if table:
        results = run_table(track, limits, margin=margin, progress=progress)
        progress.done()
        write_table(results, out_dir)
        header, rows = table_rows(results)
        click.echo(" ".join(f"{h:>8}" for h in header))
        for r in rows:
            click.echo(" ".join(f"{v:>8}" for v in r))
        click.echo(f"wrote {out_dir}/table1.csv, table1.md and one folder per run")
        return
    if continuation:
        res = run_continued(track, limits, n_seg=n_seg, n_free=int(n_free), margin=margin,
                            progress=progress)
    else:
        res = run_racetrack(
            track, limits, n_seg=n_seg, n_free=int(n_free), margin=margin,
            progress=lambda done, total, best: progress(
                f"segment {done}/{total}, window time {best:.3f} s"),
        )
    progress.done()
    write_run(res, out_dir)
    times = ", ".join(f"{t:.2f}" for t in res.segment_times_s)
    click.echo(f"track {track.name}: {len(res.segment_times_s)} segments, N_seg={n_seg}, N_free={n_free}")
    click.echo(f"segment times [s]: {times}")
    click.echo(f"total time {res.total_time_s:.3f} s, min clearance {res.min_clearance:.3f} m, "
               f"runtime {res.runtime_s:.1f} s")
    click.echo(f"wrote {out_dir}/")
