"""How close the racetrack study's laps come to a free-form lap (issue 16), run by hand.

    PYTHONPATH=src /work/venvs/bench/bin/python benchmarks/bench_racetrack_gap.py \
        [--tracks default,aut,gbr,winding-1,winding-2,winding-3] [--limits paper,loaded] \
        [--no-tph] [--no-freeform] [--no-nlp] [--freeform-iter 40]

For each track and each set of limits it prints the lap time of

* mintraj's paper mode (``run_continued``, N_seg 3, N_free 5: the default of
  ``mintraj racetrack``), and its refined mode (``refine_racetrack``:
  ``mintraj racetrack --refine``), with their run times;
* TUM's minimum-curvature line (trajectory-planning-helpers
  ``opt_min_curv``; needs the bench venv, see README.md), interpolated by a
  quintic spline and timed with mintraj's profile;
* a free-form lap (``peers/freeform_lap.py``: a quintic B-spline of lateral
  offsets, optimised with full finite differences and the same profile),
  started from the refined lap and from the minimum-curvature line, the
  faster kept (``--no-freeform`` skips it: on aut and gbr it is a search of
  most of an hour);
* a collocation lap (``peers/lap_nlp.py``: one CasADi/IPOPT NLP over the
  whole lap, path and motion together, the paper's kinematics and limits),
  its line interpolated by a quintic spline and timed with mintraj's
  profile; the NLP's own lap time in parentheses;

the faster of the two free-form laps is the reference;

all with the same start as mintraj (a flying lap on closed tracks, from rest
at the centre of the start line with kappa = 0 on open ones), the same
margin (0), each lap checked against the limits (``check_trajectory``) and
the corridor (every 5 mm).  Gaps are (mintraj - reference) / reference.

Limits: ``paper`` (1.75, 1.6, 0.8, 16, 12) and ``loaded`` (the warehouse's
loaded AGV: 1.0, 2.0, 1.0, 4, 4).  Generated corridors: ``winding-<seed>``
(:func:`mintraj.scenarios.racetrack.track.random_winding_track`).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from mintraj.errors import MintrajError  # noqa: E402
from mintraj.limits import Limits  # noqa: E402
from mintraj.scenarios.racetrack.lap import time_lap  # noqa: E402
from mintraj.scenarios.racetrack.refined import refine_racetrack  # noqa: E402
from mintraj.scenarios.racetrack.study import PAPER_LIMITS, run_continued  # noqa: E402
from mintraj.scenarios.racetrack.track import (  # noqa: E402
    default_track, packaged_track, random_winding_track)
from mintraj.verify import check_trajectory  # noqa: E402

LIMITS = {"paper": PAPER_LIMITS,
          "loaded": Limits(v_max=1.0, a_r_max=2.0, a_t_max=1.0, j_r_max=4.0, j_t_max=4.0)}


def _track(name: str):
    if name == "default":
        return default_track()
    if name.startswith("winding-"):
        return random_winding_track(int(name.split("-", 1)[1]))
    return packaged_track(name)


def _timed(track, path, limits):
    """Lap time of a path with mintraj's start rules, and whether it is a valid lap."""
    start = "flying" if track.closed else "standing"
    traj, _ = time_lap(path.segments, limits, start=start, ds=0.005, closed=track.closed)
    ok = check_trajectory(traj, limits).ok()
    clear = float(track.clearance(path.sample(0.005).points).min())
    return float(traj.duration), ok, clear


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tracks", default="default,aut,gbr,winding-1,winding-2,winding-3")
    ap.add_argument("--limits", default="paper,loaded")
    ap.add_argument("--no-tph", action="store_true")
    ap.add_argument("--no-freeform", action="store_true",
                    help="skip the B-spline free-form search")
    ap.add_argument("--no-nlp", action="store_true", help="skip the collocation NLP lap")
    ap.add_argument("--freeform-iter", type=int, default=40)
    ap.add_argument("--spacing", type=float, default=None,
                    help="free-form control point spacing, m (default: half the mean width)")
    args = ap.parse_args()
    from peers.freeform_lap import min_curvature_line, offsets_of, optimize_freeform
    from peers.lap_nlp import nlp_reference_lap

    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print("| track | limits | paper mode | refined | min-curvature (TPH) | free-form (B-spline) | "
          "free-form (collocation NLP) | refined vs the faster free-form | refined vs min-curv |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for lim_name in args.limits.split(","):
        limits = LIMITS[lim_name]
        for name in args.tracks.split(","):
            track = _track(name)
            width = float((track.w_right + track.w_left).mean())
            spacing = args.spacing or 0.5 * width
            t0 = time.perf_counter()
            paper = run_continued(track, limits)
            t_paper = time.perf_counter() - t0
            t0 = time.perf_counter()
            try:
                ref = refine_racetrack(paper)
            except MintrajError as exc:  # reported in its row, the other rows still run
                ref, ref_txt = None, f"failed: {exc}"
            t_ref = time.perf_counter() - t0
            print(f"  {name} {lim_name}: paper {paper.total_time_s:.3f} s ({t_paper:.0f} s), refined "
                  + ("failed" if ref is None else f"{ref.total_time_s:.3f} s ({t_ref:.0f} s)"),
                  file=sys.stderr, flush=True)
            mc_txt, t_mc, starts = "n/a", None, []
            if ref is not None:
                ref_txt = (f"{ref.total_time_s:.3f} s ({t_ref:.0f} s)"
                           + ("" if ref.check.ok() and ref.inside else " INVALID"))
                starts.append(("refined", offsets_of(track, 0.0, spacing,
                                                     ref.path.sample(0.02).points)))
            else:
                starts.append(("paper", offsets_of(track, 0.0, spacing,
                                                   paper.path.sample(0.02).points)))
            if not args.no_tph:
                try:
                    mc_path, _ = min_curvature_line(track, 0.0)
                    t_mc, mc_ok, mc_clear = _timed(track, mc_path, limits)
                    mc_txt = f"{t_mc:.3f} s" + ("" if mc_ok and mc_clear >= 0 else
                                                f" (check {mc_ok}, clearance {mc_clear:.3f} m)")
                    starts.append(("min-curv", offsets_of(track, 0.0, spacing,
                                                          mc_path.sample(0.02).points)))
                except Exception as exc:  # a peer's failure is reported, not fatal
                    mc_txt = f"failed: {type(exc).__name__}: {exc}"
            best, ff_failed = None, []
            for label, w0 in ([] if args.no_freeform else starts):
                p, info = optimize_freeform(track, limits, margin=0.0, spacing=spacing,
                                            ds=0.03, w0=w0, max_iter=args.freeform_iter)
                try:
                    t_ff, ok, clear = _timed(track, p, limits)
                except MintrajError as exc:
                    # the free-form search ends on a path the lap timing at
                    # 5 mm refuses (a near-cusp of its spline): that start
                    # gives no reference, said in the row
                    ff_failed.append(f"from {label} failed: {exc}")
                    continue
                if ok and clear >= 0.0 and (best is None or t_ff < best[0]):
                    best = (t_ff, label, info["runtime_s"])
            ff_txt = "n/a" if best is None else f"{best[0]:.3f} s (from {best[1]}, {best[2]:.0f} s)"
            if ff_failed:
                ff_txt += "; " + "; ".join(ff_failed)
            nlp_txt, t_ref_ff = "n/a", None if best is None else best[0]
            if not args.no_nlp:
                nlp = nlp_reference_lap(track, limits, lambda p: _timed(track, p, limits))
                for line in nlp["tried"]:
                    print(f"  {name} {lim_name} NLP {line}", file=sys.stderr, flush=True)
                if nlp["path"] is None:
                    nlp_txt = "no valid lap"
                else:
                    nlp_txt = (f"{nlp['time_s']:.3f} s ({nlp['nlp_time_s']:.3f} s, "
                               f"{nlp['runtime_s']:.0f} s)")
                    t_ref_ff = nlp["time_s"] if t_ref_ff is None else min(t_ref_ff, nlp["time_s"])
            t_lap = None if ref is None else ref.total_time_s
            gap_ff = ("" if t_ref_ff is None or t_lap is None
                      else f"{100 * (t_lap - t_ref_ff) / t_ref_ff:+.2f} %")
            gap_mc = "" if t_mc is None or t_lap is None else f"{100 * (t_lap - t_mc) / t_mc:+.2f} %"
            print(f"| {name} | {lim_name} | {paper.total_time_s:.3f} s ({t_paper:.0f} s) | "
                  f"{ref_txt} | {mc_txt} | {ff_txt} | {nlp_txt} | {gap_ff} | {gap_mc} |",
                  flush=True)


if __name__ == "__main__":
    main()
