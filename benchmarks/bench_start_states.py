"""Start states taken from proven trajectories (issue 12: no false refusal), run by hand.

    PYTHONPATH=src python benchmarks/bench_start_states.py [--paths 100] [--seed 5] [--default-ds]

For random C2 chains of 2-3 construction Béziers (5 cm to 20 m) and limits
over four decades (v 0.2-5 m/s, a 0.1-10 m/s^2, j 0.5-1e4 m/s^3, radial and
tangential independent), the rest-to-rest profile is computed, its state is
read at the first joint, and the rest of the path is timed from that state
(sampled at 40-400 steps, not as the first profile was; with --default-ds
at the default sampling). The rest of the
first trajectory is a motion within the limits from that state to rest, so
every such problem is feasible: a refusal is a false one. Prints how many
are solved and refused (by the kind of message), and the solved ones' time
against the first trajectory's remainder (median / 90th / 99th percentile /
worst).
"""

from __future__ import annotations

import argparse
import math
import re
import time
from collections import Counter

import numpy as np
from mintraj import InfeasibleProfileError, Limits, Path, QuinticBezier, min_time_profile


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    """A value log-uniform in [lo, hi]."""
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def random_chain(rng: np.random.Generator) -> Path:
    """A C2 chain of 2-3 construction Béziers (straight joints), 5 cm to 20 m."""
    scale = _log_uniform(rng, 0.05, 20.0)
    n = int(rng.integers(2, 4))
    point, heading, segs = np.zeros(2), 0.0, []
    for _ in range(n):
        turn = rng.uniform(-2.0, 2.0)
        length = scale / n * rng.uniform(0.5, 1.5)
        end_heading, chord = heading + turn, heading + 0.5 * turn
        p5 = point + length * np.array([math.cos(chord), math.sin(chord)])
        d = length * rng.uniform(0.2, 0.45)
        segs.append(QuinticBezier.from_construction(p0=point, phi1=heading, d1=d, kappa0=0.0,
                                                    p5=p5, phi5=end_heading, d5=d, kappa5=0.0))
        point, heading = p5, end_heading
    return Path(segs)


def random_limits(rng: np.random.Generator) -> Limits:
    """Limits over four decades: v 0.2-5 m/s, a 0.1-10 m/s^2, j 0.5-1e4 m/s^3."""
    return Limits(v_max=_log_uniform(rng, 0.2, 5.0), a_r_max=_log_uniform(rng, 0.1, 10.0),
                  a_t_max=_log_uniform(rng, 0.1, 10.0), j_r_max=_log_uniform(rng, 0.5, 1e4),
                  j_t_max=_log_uniform(rng, 0.5, 1e4))


def main() -> None:
    """Run the population and print the counts and ratios."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paths", type=int, default=100)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--default-ds", action="store_true",
                    help="time the rest at min_time_profile's default sampling instead")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    refused: Counter = Counter()
    first_refused = 0
    ratios = []
    for _ in range(args.paths):
        path, lim = random_chain(rng), random_limits(rng)
        n_samples = int(rng.integers(40, 401))
        try:
            first = min_time_profile(path, lim)
        except InfeasibleProfileError:
            first_refused += 1
            continue
        t_joint = first.time_at_arc_length(float(path.segments[0].length))
        state = first.at_time(t_joint)
        rest = Path(list(path.segments[1:]))
        try:
            traj = min_time_profile(rest, lim, v_start=float(state.v), a_start=float(state.a_t),
                                    ds=None if args.default_ds else rest.length / n_samples)
        except InfeasibleProfileError as exc:
            refused[re.sub(r"[-+]?\d[\d.e+-]*", "#", " ".join(str(exc).split()[:9]))] += 1
            continue
        ratios.append(traj.duration / (first.duration - t_joint))
    tried = args.paths - first_refused
    print(f"seed {args.seed}: {tried} start states from proven trajectories "
          f"({first_refused} first profiles refused, not counted), {time.perf_counter() - t0:.0f} s")
    print(f"solved {len(ratios)}, refused {sum(refused.values())}")
    for kind, count in refused.most_common():
        print(f"  {count:4d}  {kind} ...")
    if ratios:
        q = np.percentile(ratios, [50, 90, 99])
        print("time against the first trajectory's remainder: median %.4f / 90th %.4f / "
              "99th %.4f / worst %.4f" % (q[0], q[1], q[2], max(ratios)))


if __name__ == "__main__":
    main()
