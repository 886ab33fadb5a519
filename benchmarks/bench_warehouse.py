"""Wall time of the whole warehouse study (both turn optimisations and the
nine route times of Table 3) on the embedded default layout.

Target (issue 5): <= 30 s on the project's 2-core machine.  Run by hand:

    PYTHONPATH=src python benchmarks/bench_warehouse.py [--free-joint-curvature]

The first run includes numba compilation (cached afterwards); the script
warms up on a tiny budget first and reports the second, full run.
"""

from __future__ import annotations

import argparse
import time

from mintraj.scenarios.warehouse import default_layout, run_study, table3_markdown


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--max-evaluations", type=int, default=400)
    ap.add_argument("--grid", type=int, default=4)
    ap.add_argument("--free-joint-curvature", action="store_true")
    args = ap.parse_args()
    layout = default_layout()
    t0 = time.perf_counter()
    run_study(layout, max_evaluations=2, grid=1)
    warm = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = run_study(layout, max_evaluations=args.max_evaluations, grid=args.grid,
                    free_joint_curvature=args.free_joint_curvature)
    wall = time.perf_counter() - t0
    print(table3_markdown(res))
    for name, opt in res.turns.items():
        print(f"path {name}: {opt.shape} leg time {opt.leg_time:.4f} s, "
              f"{opt.n_evaluations} profiles, {opt.seconds:.2f} s, clearance {opt.clearance:.4f} m")
    print(f"warm-up (incl. JIT) {warm:.2f} s; full study {wall:.2f} s (target <= 30 s)")


if __name__ == "__main__":
    main()
