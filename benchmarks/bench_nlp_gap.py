"""How far the fast speed profile is from the optimum: mintraj's fast method
against its reference NLP (``method="nlp"``, CasADi + IPOPT) on the curved
paths of tests/test_profile_nlp.py (Bézier chains and analytic arcs and
S-curves) and on single construction turns, for the paper's racetrack limits
and the warehouse limits of its Table 2 (unloaded, loaded).

Run by hand (needs casadi, ``pip install '.[nlp]'``), from the repository root:

    PYTHONPATH=src python benchmarks/bench_nlp_gap.py [--no-write]

About five minutes: the NLPs take 1-10 s each. Per case it prints the NLP's
travel time, the fast profile's (verified) travel time and its gap, the gap
of the kernels' first pass (before the verification-repair loop: what the
repairs cost is the difference), the number of passes the verified profile
took and its wall time. Writes benchmarks/RESULTS_nlp_gap.md.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "tests"))

from _profile_paths import NLP_GAP_SAMPLE_DS, nlp_gap_cases  # noqa: E402

from mintraj.errors import InfeasibleProfileError  # noqa: E402
from mintraj.limits import PAPER_RACETRACK_LIMITS  # noqa: E402
from mintraj.profile import min_time_profile, travel_time  # noqa: E402
from mintraj.profile.nlp import solve_nlp_knots  # noqa: E402
from mintraj.profile.search import search_travel_time  # noqa: E402
from mintraj.scenarios.warehouse.layout import LOADED_LIMITS, UNLOADED_LIMITS  # noqa: E402

# The same samples and NLP resolution as tests/test_profile_nlp.py.
SAMPLE_DS = NLP_GAP_SAMPLE_DS
NLP_INTERVALS = 80
NLP_INTERVALS_FALLBACK = 120
LIMITS = {"paper": PAPER_RACETRACK_LIMITS, "unloaded": UNLOADED_LIMITS, "loaded": LOADED_LIMITS}
TARGET = 1.0  # per cent, issue 3


def _fast(sampled, lim):
    """The verified fast profile's duration.  The analytic curves have no
    Path for a Trajectory: the same profile's duration by travel_time."""
    if sampled.path is not None:
        return min_time_profile(sampled, lim).duration
    return travel_time(sampled, lim, polish=None)


def _nlp(sampled, lim):
    """The NLP's travel time; IPOPT does not converge on every case at 80
    intervals (one turn with the unloaded limits): then 120."""
    try:
        return solve_nlp_knots(sampled, lim, n_intervals=NLP_INTERVALS).duration
    except InfeasibleProfileError:
        return solve_nlp_knots(sampled, lim, n_intervals=NLP_INTERVALS_FALLBACK).duration


def measure():
    rows = []
    for name, sampled in nlp_gap_cases():
        for lim_name, lim in LIMITS.items():
            t_nlp = _nlp(sampled, lim)
            _fast(sampled, lim)  # warm (numba, caches)
            t0 = time.perf_counter()
            if sampled.path is not None:
                traj = min_time_profile(sampled, lim)
                fast = traj.duration
                passes = traj.info.passes + traj.info.relax_passes
            else:  # analytic curves: no Path, no Trajectory, no diagnostics
                fast = _fast(sampled, lim)
                passes = -1
            wall = time.perf_counter() - t0
            first = search_travel_time(sampled, lim, repairs=0)
            rows.append((name, lim_name, t_nlp, fast, first, passes, wall))
            print(f"{name:8s} {lim_name:9s} NLP {t_nlp:8.4f} s  fast {fast:8.4f} s "
                  f"({_gap(fast, t_nlp):+.2f} %)  first pass {_gap(first, t_nlp):+.2f} %  "
                  f"{passes} passes, {1e3 * wall:.1f} ms", flush=True)
    return rows


def _gap(t, ref):
    return 100.0 * (t / ref - 1.0)


def _commit():
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def report(rows):
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    within = sum(1 for r in rows if _gap(r[3], r[2]) <= TARGET)
    lines = [
        "# Fast profile against the NLP optimum (issue 3)",
        "",
        f"`PYTHONPATH=src python benchmarks/bench_nlp_gap.py`, {now}, commit {_commit()}, "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, load average "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}.",
        "",
        f"Paths of tests/test_profile_nlp.py and single turns sampled at {SAMPLE_DS * 100:g} cm, rest to rest "
        "(clothoid-arc, sharp-clothoid and s-curve are analytic curves: kappa(s) in closed "
        "form, one dkappa/ds per sample, no Path behind them; the turns are single "
        "construction Béziers, not in the tests); "
        f"the NLP has {NLP_INTERVALS} free intervals (80 and 250 agree within 0.05 %). "
        "\"first pass\" is the kernels' first pass before the verification-repair loop "
        "(`search_travel_time(..., repairs=0)`, not verified).",
        "",
        "| path | limits | NLP, s | fast, s | gap | first pass gap | passes | fast, ms |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, lim_name, t_nlp, fast, first, passes, wall in rows:
        lines.append(f"| {name} | {lim_name} | {t_nlp:.4f} | {fast:.4f} | "
                     f"{_gap(fast, t_nlp):+.2f} % | {_gap(first, t_nlp):+.2f} % | {passes} | "
                     f"{1e3 * wall:.1f} |")
    lines += ["", f"Within {TARGET:g} % of the NLP: {within} of {len(rows)} cases.", ""]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)
    rows = measure()
    text = report(rows)
    print()
    print(text)
    if not args.no_write:
        out = ROOT / "benchmarks" / "RESULTS_nlp_gap.md"
        analysis = ""
        if out.exists():
            old = out.read_text()
            # keep the analysis: everything from the first section heading
            marker = "\n## "
            if marker in old:
                analysis = old[old.index(marker):]
        out.write_text(text + analysis)
        refs = ROOT / "tests" / "data" / "nlp_references.json"
        refs.write_text(json.dumps({
            "about": "NLP optimum (method='nlp', CasADi + IPOPT) of the cases of "
                     "tests/_profile_paths.nlp_gap_cases, rest to rest; written by "
                     "benchmarks/bench_nlp_gap.py",
            "sample_ds_m": SAMPLE_DS, "nlp_intervals": NLP_INTERVALS,
            "cases": [{"path": name, "limits": lim_name, "nlp_s": t_nlp}
                      for name, lim_name, t_nlp, *_ in rows],
        }, indent=1, ensure_ascii=False) + "\n")
        print(f"wrote {out} and {refs}")


if __name__ == "__main__":
    main()
