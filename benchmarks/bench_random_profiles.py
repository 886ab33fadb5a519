"""The speed profile on seeded random inputs: cost percentiles, refusals,
proof and finite-difference check, against step 1, toppra and copp-py in the
same run.

Run by hand from the repository root (a few minutes):

    PYTHONPATH=src python benchmarks/bench_random_profiles.py [--paths 200] [--seed 1]

Three populations of random C2 chains of 1-4 construction Béziers (turns up
to 2 rad each, handles 0.2-0.45 of a curve's chord), rest to rest, sampled
as min_time_profile samples them by default:

- ``paper``: 1-16 m, limits the paper's scaled by 2^U(-1, 1) each;
- ``decades``: 5 cm - 20 m, limits over four decades (v 0.2-5 m/s, a
  0.1-10 m/s^2, j 0.5-1e4 m/s^3, each log-uniform and independent);
- ``no-jerk``: the paper population with both jerk limits at 1e6 m/s^3,
  timed against step 1 (speed and acceleration only) on the same samples.

Each profile's wall time is the least of three runs (the first call of each
kernel is compiled before).  Times are per profile, in ms, as median / 90th
/ 99th percentile / worst.  toppra (TOPP-RA, 64-gon) and copp-py (TOPP2-RA)
solve the speed-and-acceleration problem on the same samples; their ratio
is to mintraj's step 1, which solves the same problem.  Every result goes
through the profile's proof (Trajectory.info) and mintraj.check_trajectory
(finite differences of x(t), y(t)); a refusal is counted, never hidden.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path as FsPath

ROOT = FsPath(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "benchmarks"))

import numpy as np  # noqa: E402

from mintraj import (  # noqa: E402
    InfeasibleProfileError, Limits, Path, QuinticBezier, check_trajectory, min_time_profile,
)
from mintraj.profile import accel_limited_speed, curvature_tolerance  # noqa: E402
from mintraj.profile.core import _default_ds, _default_line_ds  # noqa: E402

PAPER = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)


def random_chain(rng: np.random.Generator, lo: float, hi: float) -> Path:
    """A C2 chain of 1-4 construction Béziers, total length about lo-hi m."""
    n = int(rng.integers(1, 5))
    total = math.exp(rng.uniform(math.log(lo), math.log(hi)))
    point = np.zeros(2)
    heading = float(rng.uniform(-math.pi, math.pi))
    segs = []
    for _ in range(n):
        turn = float(rng.uniform(-2.0, 2.0))
        chord_len = total / n * float(rng.uniform(0.6, 1.4))
        chord = heading + 0.5 * turn
        p5 = point + chord_len * np.array([math.cos(chord), math.sin(chord)])
        d1 = chord_len * float(rng.uniform(0.2, 0.45))
        d5 = chord_len * float(rng.uniform(0.2, 0.45))
        segs.append(QuinticBezier.from_construction(point, heading, d1, 0.0, p5,
                                                    heading + turn, d5, 0.0))
        point, heading = p5, heading + turn
    return Path(segs)


def paper_like(rng) -> Limits:
    f = 2.0 ** rng.uniform(-1.0, 1.0, 5)
    return Limits(v_max=PAPER.v_max * f[0], a_r_max=PAPER.a_r_max * f[1],
                  a_t_max=PAPER.a_t_max * f[2], j_r_max=PAPER.j_r_max * f[3],
                  j_t_max=PAPER.j_t_max * f[4])


def decades(rng) -> Limits:
    def lu(a, b):
        return math.exp(rng.uniform(math.log(a), math.log(b)))

    return Limits(v_max=lu(0.2, 5.0), a_r_max=lu(0.1, 10.0), a_t_max=lu(0.1, 10.0),
                  j_r_max=lu(0.5, 1e4), j_t_max=lu(0.5, 1e4))


# name: (limits generator, shortest and longest total length in m)
POPULATIONS = {"paper": (paper_like, 1.0, 16.0), "decades": (decades, 0.05, 20.0)}


def drawn(name: str, n: int, seed: int = 1, size: int = 200) -> list[tuple[Path, Limits]]:
    """The first `n` chains and limits of population `name` as :func:`main`
    draws them with ``--seed seed --paths size`` (the warm-up chain first,
    then the populations in order), so that an index printed by another
    script is the same problem here."""
    rng = np.random.default_rng(seed)
    random_chain(rng, 1.0, 2.0)
    for other, (make_limits, lo, hi) in POPULATIONS.items():
        drawn_here = [(random_chain(rng, lo, hi), make_limits(rng))
                      for _ in range(n if other == name else size)]
        if other == name:
            return drawn_here
    raise ValueError(f"population must be one of {sorted(POPULATIONS)}, got {name!r}")


def sampled(path: Path, lim: Limits):
    """The samples min_time_profile takes by default, made once (the timed
    calls then get a SampledPath that needs no resampling)."""
    k_tol, dk_tol = curvature_tolerance(lim)
    ds = _default_ds(path.length)
    return path.sample(ds, line_ds=max(ds, _default_line_ds(lim)), kappa_tol=k_tol,
                       dkappa_tol=dk_tol)


def best_of(fn, reps: int = 3) -> tuple[float, object]:
    best, out = math.inf, None
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best * 1e3, out


def pct(x) -> str:
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return "-"
    q = np.percentile(x, [50, 90, 99])
    return f"{q[0]:8.3f} {q[1]:8.3f} {q[2]:8.3f} {x.max():8.3f}"


def peers(sp, lim):
    """toppra and copp-py on the step-1 problem, ms (None where unavailable)."""
    from peers.case import BenchLimits, Case

    case = Case("random", "random chain", np.asarray(sp.s), np.asarray(sp.x), np.asarray(sp.y),
                np.asarray(sp.curvature), np.asarray(sp.dcurvature), sp)
    bl = BenchLimits(lim.v_max, lim.a_r_max, lim.a_t_max, lim.j_r_max, lim.j_t_max)
    out = {}
    for name, module, fn in (("toppra", "peers.toppra_peer", "prepare"),
                             ("copp TOPP2", "peers.copp_peer", "prepare_topp2")):
        try:
            mod = __import__(module, fromlist=[fn])
            run = getattr(mod, fn)(case, bl).run
            run()
            out[name] = best_of(run)[0]
        except Exception:  # a peer that fails or is not installed is reported as such
            out[name] = None
    return out


def population(name: str, make_limits, lo: float, hi: float, n: int, rng, with_peers: bool,
               no_jerk: bool = False):
    two_step, default, step1, ratio_inf = [], [], [], []
    peer_ratio = {"toppra": [], "copp TOPP2": []}
    refused, proof_worst, fd_worst, polished = [], 0.0, 0.0, 0
    left_to_forced = []
    for k in range(n):
        path = random_chain(rng, lo, hi)
        lim = make_limits(rng)
        if no_jerk:
            lim = Limits(v_max=lim.v_max, a_r_max=lim.a_r_max, a_t_max=lim.a_t_max,
                         j_r_max=1e6, j_t_max=1e6)
        sp = sampled(path, lim)
        t1, _ = best_of(lambda: accel_limited_speed(sp, lim))
        step1.append(t1)
        try:
            t2, traj = best_of(lambda: min_time_profile(sp, lim, polish=False))
        except InfeasibleProfileError as exc:
            refused.append((k, str(exc)[:90]))
            continue
        two_step.append(t2)
        if no_jerk:
            ratio_inf.append(t2 / t1)
        td, traj_d = best_of(lambda: min_time_profile(sp, lim), reps=1)
        default.append(td)
        polished += bool(traj_d.info.polish_ran)
        if k % 4 == 0:
            # what the trigger leaves against running the stage everywhere, %
            forced = min_time_profile(sp, lim, polish=True).duration
            left_to_forced.append(100.0 * (traj_d.duration / forced - 1.0))
        for tr in (traj, traj_d):
            info = tr.info
            proof_worst = max(proof_worst, info.bound_accel, info.bound_jerk)
            chk = check_trajectory(tr, lim, dt=min(1e-3, tr.duration / 2000))
            fd_worst = max(fd_worst, chk.accel, chk.jerk)
        if with_peers:
            for peer, ms in peers(sp, lim).items():
                if ms is not None:
                    peer_ratio[peer].append(ms / t1)
    print(f"\n## {name}: {n} paths, {len(refused)} refused, optimisation stage ran on "
          f"{polished}")
    print(f"{'ms per profile':28s} {'median':>8s} {'90th':>8s} {'99th':>8s} {'worst':>8s}")
    print(f"{'two-step (polish=False)':28s} {pct(two_step)}")
    print(f"{'default (stage if needed)':28s} {pct(default)}")
    print(f"{'step 1 alone':28s} {pct(step1)}")
    if no_jerk:
        print(f"{'two-step / step 1':28s} {pct(ratio_inf)}")
    print(f"{'default vs polish=True, %':28s} {pct(left_to_forced)}  (every 4th path)")
    for peer, r in peer_ratio.items():
        if r:
            print(f"{peer + ' / step 1':28s} {pct(r)}")
    print(f"worst proof bound {proof_worst:.6f}, worst finite-difference ellipse {fd_worst:.6f} "
          f"(values, 1 = at the limit)")
    for k, msg in refused:
        print(f"  refused path {k}: {msg}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--paths", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--no-peers", action="store_true")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    # compile every kernel once
    warm = random_chain(rng, 1.0, 2.0)
    min_time_profile(warm, PAPER, polish=True)
    accel_limited_speed(warm, PAPER)
    t0 = time.perf_counter()
    # in the order drawn() reproduces
    for name, (make_limits, lo, hi) in POPULATIONS.items():
        with_peers = name == "paper" and not args.no_peers
        population(name, make_limits, lo, hi, args.paths, rng, with_peers)
    population("no-jerk", paper_like, 1.0, 16.0, max(20, args.paths // 4), rng, False,
               no_jerk=True)
    print(f"\nseed {args.seed}, {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
