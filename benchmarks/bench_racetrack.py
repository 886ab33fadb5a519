"""Speed of the racetrack study (issue 4), run by hand, not in CI.

    PYTHONPATH=src python benchmarks/bench_racetrack.py [--aut] [--table]

Targets on a 2-core machine: the six runs of Table 1 on the default track
<= 60 s together; a full lap of aut_centerline.csv with N_seg=3, N_free=5
<= 120 s.  Numba compilation is warmed up first and not counted.
"""

from __future__ import annotations

import argparse
import time

from mintraj.scenarios.racetrack.segmentation import Segmentation, segment_track
from mintraj.scenarios.racetrack.study import run_racetrack, run_table, table_rows
from mintraj.scenarios.racetrack.track import default_track, packaged_track


def _warm_up() -> None:
    tr = default_track()
    seg = segment_track(tr)
    small = Segmentation(track=tr, centerline=seg.centerline, gates=seg.gates[:2], closed=False)
    run_racetrack(tr, n_seg=1, n_free=5, segmentation=small, max_iter=2)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--table", action="store_true")
    ap.add_argument("--aut", action="store_true")
    args = ap.parse_args()
    if not (args.table or args.aut):
        args.table = args.aut = True
    _warm_up()
    if args.table:
        t0 = time.perf_counter()
        results = run_table(default_track())
        wall = time.perf_counter() - t0
        header, rows = table_rows(results)
        print(" ".join(f"{h:>8}" for h in header))
        for r, res in zip(rows, results):
            print(" ".join(f"{v:>8}" for v in r), f"  ({res.runtime_s:.1f} s, "
                  f"clearance {res.min_clearance:.3f} m)")
        print(f"table: {wall:.1f} s for six runs (target <= 60 s)")
    if args.aut:
        t0 = time.perf_counter()
        res = run_racetrack(packaged_track("aut"), n_seg=3, n_free=5)
        wall = time.perf_counter() - t0
        print(f"aut lap: {len(res.segment_times_s)} segments, total {res.total_time_s:.2f} s, "
              f"clearance {res.min_clearance:.3f} m, {wall:.1f} s (target <= 120 s)")


if __name__ == "__main__":
    main()
