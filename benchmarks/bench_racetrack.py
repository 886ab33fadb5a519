"""Speed of the racetrack study (issue 4), run by hand, not in CI.

    PYTHONPATH=src python benchmarks/bench_racetrack.py [--aut] [--gbr] [--circuit] [--table]
        [--continued] [--refine] [--no-breakdown] [--dump DIR]

Targets on a 2-core machine: the six runs of Table 1 on the default track
<= 60 s together; a flying lap of aut with N_seg=3, N_free=5 (one run from
the heuristic, as before) <= 15 s, of gbr <= 30 s, and of the Monza-sized
synthetic circuit (``circuit_track(seed=1)``: 5.8 km, 12 m wide, car-like
limits v 80 m/s, a_r 15, a_t 8 m/s^2, j_r 60, j_t 40 m/s^3, margin 1 m)
<= 120 s.  ``--continued`` times the laps as ``mintraj racetrack`` runs them
(N_seg = 1, 2, 3 in turn, each from the previous chain: ``run_continued``)
instead of one run from the heuristic.  ``--refine`` also times
``refine_racetrack`` on each lap.  Numba compilation is warmed up first and
not counted; the process's CPU time is printed beside the wall time (the
machine is shared: wall time grows with the other users' load).

For each run it prints the wall time and where it went: the search
objective's speed profiles (the timers of
mintraj.profile.search.prepare_search_travel_time, calls and time summed
over the threads that run them; the sampling before them is not in it), the
verified profiles (each window's chosen points, the entry states and the
final 5 mm profile), the corridor/curvature slacks (calls and time), and
the rest of the wall time (building the Beziers and paths, sampling them,
SLSQP itself, the independent limit check, and the search profiles the
threads did not overlap).  The breakdown wraps four library functions with
timers (a few microseconds per call).  Its figures are not comparable with
those in RESULTS_racetrack.md before the search timed its gradients in
parallel (2026-12-24, night).
"""

from __future__ import annotations

import argparse
import threading
import time

import mintraj.profile as _profile
import mintraj.profile.polish as _polish
import mintraj.profile.search as _search
from mintraj.scenarios.racetrack import corridor as _corridor
from mintraj.scenarios.racetrack.segmentation import Segmentation, segment_track
from mintraj.scenarios.racetrack.report import table_rows
from mintraj.scenarios.racetrack.study import run_continued, run_racetrack, run_table
from mintraj.scenarios.racetrack.track import default_track, packaged_track


class _Timer:
    def __init__(self):
        self.calls = 0
        self.seconds = 0.0
        self.lock = threading.Lock()

    def wrap(self, fn):
        def inner(*a, **k):
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                dt = time.perf_counter() - t0
                with self.lock:  # the search's timers run in several threads
                    self.seconds += dt
                    self.calls += 1
        return inner

    def reset(self):
        self.calls, self.seconds = 0, 0.0


PROFILE, SEARCH, SLACKS, POLISH = _Timer(), _Timer(), _Timer(), _Timer()


def _instrument() -> None:
    _profile.min_time_profile = PROFILE.wrap(_profile.min_time_profile)
    # the searches time their candidates with prepare_search_travel_time's
    # timers, in parallel threads: SEARCH sums the threads' time
    prepare = _search.prepare_search_travel_time
    _search.prepare_search_travel_time = lambda *a, **k: SEARCH.wrap(prepare(*a, **k))
    _corridor.CorridorSlacks.__call__ = SLACKS.wrap(_corridor.CorridorSlacks.__call__)
    _polish.polish_knots = POLISH.wrap(_polish.polish_knots)


def _reset() -> None:
    for t in (PROFILE, SEARCH, SLACKS, POLISH):
        t.reset()


def _breakdown(wall: float) -> str:
    rest = wall - PROFILE.seconds - SLACKS.seconds

    def per(t):
        return 1e3 * t.seconds / max(t.calls, 1)

    return (f"search profiles {SEARCH.calls} calls {SEARCH.seconds:.1f} s summed over threads "
            f"({per(SEARCH):.2f} ms each), verified profiles {PROFILE.calls} calls {PROFILE.seconds:.1f} s "
            f"({per(PROFILE):.2f} ms each; of it the optimisation stage {POLISH.calls} calls "
            f"{POLISH.seconds:.1f} s), slacks {SLACKS.calls} calls {SLACKS.seconds:.1f} s, "
            f"the rest of the wall time (search profiles overlap it) {rest:.1f} s")


def _load() -> str:
    import os

    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _warm_up() -> None:
    tr = default_track()
    seg = segment_track(tr)
    small = Segmentation(track=tr, centerline=seg.centerline, gates=seg.gates[:3], closed=False)
    run_racetrack(tr, n_seg=2, n_free=5, segmentation=small, max_iter=2)


def _dump(res, out: str | None, name: str) -> None:
    if out is None or res.summary()["limits_ok"]:
        return
    import os

    os.makedirs(out, exist_ok=True)
    f = os.path.join(out, f"{name}.json")
    res.path.to_json(f)
    print(f"  limits exceeded ({res.check}); path written to {f}")


def _dump_failed_final_profiles(out: str | None) -> None:
    """Let a failing final profile leave its path behind as a reproducer."""
    if out is None:
        return
    import os

    from mintraj.scenarios.racetrack import study

    orig = study._final_profile

    def final(path, *args):
        try:
            return orig(path, *args)
        except Exception:
            os.makedirs(out, exist_ok=True)
            f = os.path.join(out, f"final_profile_failed_{time.strftime('%H%M%S')}.json")
            path.to_json(f)
            print(f"  final profile failed; path written to {f}")
            raise

    study._final_profile = final


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--table", action="store_true")
    ap.add_argument("--aut", action="store_true")
    ap.add_argument("--gbr", action="store_true")
    ap.add_argument("--circuit", action="store_true")
    ap.add_argument("--continued", action="store_true",
                    help="time the laps with continuation, as the command does")
    ap.add_argument("--refine", action="store_true")
    ap.add_argument("--no-breakdown", action="store_true")
    ap.add_argument("--dump", metavar="DIR", default=None,
                    help="write path.json of every run whose final profile fails the limit check")
    args = ap.parse_args()
    if not (args.table or args.aut or args.gbr or args.circuit):
        args.table = args.aut = True
    _warm_up()
    _dump_failed_final_profiles(args.dump)
    if not args.no_breakdown:
        _instrument()
    if args.table:
        _reset()
        t0 = time.perf_counter()
        results = run_table(default_track())
        wall = time.perf_counter() - t0
        header, rows = table_rows(results)
        print(" ".join(f"{h:>8}" for h in header))
        for r, res in zip(rows, results):
            s = res.summary()
            print(" ".join(f"{v:>8}" for v in r), f"  ({res.runtime_s:.1f} s, "
                  f"{s['evaluations']} evaluations, clearance {res.min_clearance:.3f} m, "
                  f"limits_ok {s['limits_ok']})")
        print(f"table: {wall:.1f} s for six runs (target <= 60 s); load average "
              f"{_load()}")
        for res in results:
            _dump(res, args.dump, f"default_nseg{res.n_seg}_nfree{res.n_free}")
        if not args.no_breakdown:
            print("  " + _breakdown(wall))
    from mintraj.limits import Limits
    from mintraj.scenarios.racetrack.refined import refine_racetrack
    from mintraj.scenarios.racetrack.track import circuit_track

    car = Limits(v_max=80.0, a_r_max=15.0, a_t_max=8.0, j_r_max=60.0, j_t_max=40.0)
    laps = [("aut", args.aut, lambda: packaged_track("aut"), {}, 15),
            ("gbr", args.gbr, lambda: packaged_track("gbr"), {}, 30),
            ("circuit-1", args.circuit, lambda: circuit_track(seed=1),
             {"limits": car, "margin": 1.0}, 120)]
    for name, wanted, make, kw, target in laps:
        if not wanted:
            continue
        _reset()
        track = make()
        kw = dict(kw)
        limits = kw.pop("limits", None)
        run = run_continued if args.continued else run_racetrack
        t0, c0 = time.perf_counter(), time.process_time()
        res = run(track, *([limits] if limits else []), n_seg=3, n_free=5, **kw)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        s = res.summary()
        how = "continued" if args.continued else "one run"
        print(f"{name} lap ({s['start']}, {track.length:.0f} m, {how}): "
              f"{len(res.segment_times_s)} segments, total {res.total_time_s:.3f} s, clearance "
              f"{res.min_clearance:.3f} m, {s['evaluations']} evaluations (last run), limits_ok "
              f"{s['limits_ok']}, inside {res.inside}, final step "
              f"{s['final_profile']['ds_m']:.4g} m, {wall:.1f} s wall, {cpu:.1f} s CPU (target "
              f"<= {target} s); load average {_load()}")
        _dump(res, args.dump, f"{name}_nseg3_nfree5")
        if not args.no_breakdown:
            print("  " + _breakdown(wall))
        if args.refine:
            t0 = time.perf_counter()
            ref = refine_racetrack(res)
            wall = time.perf_counter() - t0
            print(f"  refined: {len(ref.path.segments)} segments, total {ref.total_time_s:.3f} s "
                  f"({100 * (ref.total_time_s / res.total_time_s - 1):+.2f} %), clearance "
                  f"{ref.min_clearance:.3f} m, limits_ok {ref.summary()['limits_ok']}, "
                  f"{wall:.1f} s; load average {_load()}")


if __name__ == "__main__":
    main()
