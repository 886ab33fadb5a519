"""The fast profile on seeded random tight chains: refusals, total travel
time, repair passes, wall time, and the independent limit check.

Run by hand from the repository root:

    PYTHONPATH=src python benchmarks/bench_random_chains.py [--chains 80] [--seed 7] [--check]
                                                          [--polish auto|on|off]

About a minute for 80 chains. Each chain (lines and construction Bézier
turns, tests/_profile_paths.random_chain) is timed with three limit sets:
the warehouse's unloaded and loaded limits and the paper's racetrack
limits, rest to rest at the default sampling. The total travel time over
all profiles is the number to compare between two versions of the kernels
(lower is better; a refusal is reported, never hidden); "passes" counts the
verification passes (1 = the first pass was clean). With --check every
trajectory also goes through mintraj.verify.check_trajectory (finite
differences of x(t), y(t)), and the worst values are printed.  --polish
chooses the profile's optimisation stage (min_time_profile's polish; default
auto, off gives the paper's two-step algorithm alone).
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "tests"))

import numpy as np  # noqa: E402
from _profile_paths import RandomSource, random_chain  # noqa: E402


from mintraj import check_trajectory, min_time_profile  # noqa: E402
from mintraj.errors import GeometryError, InfeasibleProfileError  # noqa: E402
from mintraj.limits import PAPER_RACETRACK_LIMITS  # noqa: E402
from mintraj.scenarios.warehouse.layout import LOADED_LIMITS, UNLOADED_LIMITS  # noqa: E402

LIMITS = {"unloaded": UNLOADED_LIMITS, "loaded": LOADED_LIMITS, "paper": PAPER_RACETRACK_LIMITS}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--chains", type=int, default=80)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--check", action="store_true", help="also run check_trajectory")
    ap.add_argument("--polish", choices=("auto", "on", "off"), default="auto")
    args = ap.parse_args(argv)
    polish = {"auto": None, "on": True, "off": False}[args.polish]

    src = RandomSource(random.Random(args.seed))
    total = 0.0
    n_ok = 0
    refusals = []
    times = []
    pass_counts = []
    worst = [0.0, 0.0, 0.0]
    # JIT warm-up, the optimisation stage's kernels included
    min_time_profile(random_chain(RandomSource(random.Random(0))), LIMITS["loaded"], polish=True)
    for c in range(args.chains):
        try:
            path = random_chain(src)
        except GeometryError:
            continue  # a draw whose construction fails (as the property test skips it)
        for name, lim in LIMITS.items():
            t0 = time.perf_counter()
            try:
                traj = min_time_profile(path, lim, polish=polish)
            except InfeasibleProfileError as exc:
                refusals.append((c, name, str(exc)))
                continue
            times.append(time.perf_counter() - t0)
            pass_counts.append(traj.info.passes + traj.info.relax_passes)
            total += traj.duration
            n_ok += 1
            if args.check:
                r = check_trajectory(traj, lim)
                worst = [max(w, x) for w, x in zip(worst, (r.speed, r.accel, r.jerk))]
    ms = 1e3 * np.asarray(times)
    pc = np.asarray(pass_counts)
    print(f"seed {args.seed}, {args.chains} chains x {len(LIMITS)} limit sets, polish "
          f"{args.polish}: {n_ok} profiles, {len(refusals)} refused")
    print(f"total travel time {total:.3f} s; passes {pc.sum()} (mean {pc.mean():.2f}, "
          f"max {pc.max()}, first pass clean in {np.mean(pc == 1) * 100:.0f} %)")
    print(f"wall time per profile: median {np.median(ms):.2f} ms, mean {ms.mean():.2f} ms, "
          f"max {ms.max():.1f} ms")
    if args.check:
        print(f"check_trajectory worst: speed {worst[0]:.6f}, acceleration ellipse "
              f"{worst[1]:.5f}, jerk ellipse {worst[2]:.5f} (tests allow 1.005)")
    for c, name, msg in refusals:
        print(f"  refused: chain {c}, {name} limits: {msg}")


if __name__ == "__main__":
    main()
