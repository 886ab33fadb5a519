"""How the speed profile's cost grows with the number of samples (issue 12), run by hand.

    PYTHONPATH=src python benchmarks/bench_profile_scaling.py [--paths 20] [--seed 3]
        [--samples 1000,10000,100000,1000000] [--population paper|decades] [--polish off|auto]

For each random C2 chain (``bench_random_profiles.random_chain``, 1-16 m,
limits drawn like that benchmark's populations, seeds fixed) the path is
sampled at n = 1 k ... 1 M samples (``ds = length / n``) and
:func:`mintraj.min_time_profile` is timed on the samples (the sampling itself
is not timed), once per size after a warm-up call.  It prints, per size, the
time per sample (median / 90th percentile / worst over the paths, in µs) and
the peak memory the call allocates (tracemalloc, which numpy reports to, in
bytes per sample), and per path the ratio of its largest to its smallest time
per sample over the sizes (the issue's target: within a factor of 2).  A
path whose next call would take longer than ``--budget`` seconds
(extrapolated from its growth so far) is not timed at the larger sizes (its
ratio is then a lower bound) and is listed at the end.
Results: RESULTS_random_profiles.md.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import tracemalloc

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from bench_random_profiles import decades, paper_like, random_chain  # noqa: E402
from mintraj import InfeasibleProfileError, min_time_profile  # noqa: E402

POPULATIONS = {"paper": paper_like, "decades": decades}


def _percentiles(x) -> str:
    x = np.asarray(x, dtype=float)
    return (f"{np.median(x):.3g} / {np.percentile(x, 90):.3g} / "
            f"{np.percentile(x, 99):.3g} / {x.max():.3g}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paths", type=int, default=20)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--samples", default="1000,10000,100000,1000000")
    ap.add_argument("--population", choices=sorted(POPULATIONS), default="paper")
    ap.add_argument("--polish", choices=("off", "auto"), default="off")
    ap.add_argument("--budget", type=float, default=20.0,
                    help="s: a path whose next call would take longer (extrapolated from "
                         "its growth so far) is not timed at larger sizes")
    args = ap.parse_args()
    sizes = [int(v) for v in args.samples.split(",")]
    polish = False if args.polish == "off" else None
    rng = np.random.default_rng(args.seed)
    per_sample = {n: [] for n in sizes}
    memory = {n: [] for n in sizes}
    ratios, refused, stopped = [], 0, []
    t_start = time.perf_counter()
    for k in range(args.paths):
        path = random_chain(rng, 1.0, 16.0)
        lim = POPULATIONS[args.population](rng)
        try:
            min_time_profile(path, lim, polish=polish)  # warm-up, and a feasibility test
        except InfeasibleProfileError:
            refused += 1
            continue
        row = []
        for n in sizes:
            samples = path.sample(path.length / n)
            tracemalloc.start()
            t0 = time.perf_counter()
            traj = min_time_profile(samples, lim, polish=polish)
            elapsed = time.perf_counter() - t0
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
            m = samples.s.size
            per_sample[n].append(1e6 * elapsed / m)
            memory[n].append(peak / m)
            row.append(1e6 * elapsed / m)
            del traj, samples
            later = [q for q in sizes if q > n]
            if later:
                # the next call's time if the growth so far goes on
                growth = row[-1] / row[-2] if len(row) > 1 else 1.0
                predicted = elapsed * (later[0] / n) * max(growth, 1.0)
                if predicted > args.budget:
                    stopped.append((k, m, elapsed, predicted))
                    break
        ratios.append(max(row) / min(row))
        print(f"path {k}: {path.length:.2f} m, "
              + ", ".join(f"{n}: {v:.2f} us" for n, v in zip(sizes, row))
            + ("" if len(row) == len(sizes) else f" (stopped: over the {args.budget:g} s budget)")
              + f", ratio {ratios[-1]:.2f}", flush=True)
    print(f"\n{args.population} limits, polish {args.polish}, {len(ratios)} paths "
          f"({refused} refused), seed {args.seed}, {time.perf_counter() - t_start:.0f} s\n")
    print("| samples | µs per sample (median / 90th / 99th / worst) | peak bytes per sample (median / worst) |")
    print("|---:|---|---|")
    for n in sizes:
        print(f"| {n:,} | {_percentiles(per_sample[n])} | "
              f"{np.median(memory[n]):.0f} / {np.max(memory[n]):.0f} |")
    print(f"\nlargest / smallest time per sample of a path over the sizes: "
          f"{_percentiles(ratios)} (median / 90th / 99th / worst)")
    for k, m, elapsed, predicted in stopped:
        print(f"path {k}: {elapsed:.2f} s at {m:,} samples; the next size would take about "
              f"{predicted:.0f} s, over the budget: not timed (its ratio is a lower bound)")


if __name__ == "__main__":
    main()
