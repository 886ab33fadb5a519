"""Speed and quality of mintraj's minimum-time profile against its peers, in one run.

    /work/venvs/bench/bin/python benchmarks/bench_profile.py        (see benchmarks/README.md)

Run by hand, never in CI. Every solver gets the same sampled path (s, x, y,
kappa, dkappa) and the same limits; each is timed after warm-up over many calls
(median and 90th percentile of the wall time per call), and its travel time is
reported beside mintraj's. Prints a plain-text table and writes the same as
markdown to benchmarks/RESULTS.md. Also measures numba's compile time in a
fresh process with an empty cache, and that a second process does not compile.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import gc
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
# This checkout's src/, unless PYTHONPATH already points at a mintraj (another worktree).
import importlib.util  # noqa: E402

if importlib.util.find_spec("mintraj") is None:
    sys.path.insert(1, os.path.join(REPO, "src"))
import mintraj  # noqa: E402

SRC = os.path.dirname(os.path.dirname(os.path.abspath(mintraj.__file__)))

from peers import copp_peer, mintraj_peer, ruckig_peer, toppra_peer, tph_peer  # noqa: E402
from peers.base import Outcome, Prepared, accel_ellipse_on_grid, knot_checks  # noqa: E402
from peers.case import PAPER_LIMITS, BenchLimits, Case, curved_case, line_case  # noqa: E402


# ----------------------------------------------------------------------------- timing

@dataclasses.dataclass
class Timing:
    median_s: float
    p90_s: float
    reps: int
    cpu_median_s: float  # thread CPU time: what the call costs without preemption by other jobs


def measure(fn, budget_s: float, min_reps: int, max_reps: int, warmup: int) -> Timing:
    """Wall time per call of fn() after `warmup` untimed calls.

    Calls until at least min_reps calls and budget_s seconds (or max_reps calls).
    """
    for _ in range(warmup):
        fn()
    gc.collect()
    times, cpu = [], []
    start = time.perf_counter()
    while True:
        c0 = time.thread_time_ns()
        t0 = time.perf_counter_ns()
        fn()
        times.append((time.perf_counter_ns() - t0) * 1e-9)
        cpu.append((time.thread_time_ns() - c0) * 1e-9)
        n = len(times)
        if n >= max_reps or (n >= min_reps and time.perf_counter() - start >= budget_s):
            break
    times.sort()
    p90 = times[min(len(times) - 1, int(round(0.9 * (len(times) - 1))))]
    return Timing(statistics.median(times), p90, len(times), statistics.median(cpu))


# ----------------------------------------------------------------------------- rows

@dataclasses.dataclass
class Row:
    label: str
    mapping: str
    timing: Timing | None = None
    outcome: Outcome | None = None
    grid_check: float | None = None
    grid_jerk: float | None = None
    error: str | None = None
    reference: bool = False


@dataclasses.dataclass
class Section:
    title: str
    case: Case
    limits: BenchLimits
    rows: list[Row]
    comment: str = ""


def run_row(make, case: Case, lim: BenchLimits, cfg, slow: bool = False,
            reference: bool = False, missing: str | None = None, label: str = "") -> Row:
    if missing:
        return Row(label, "", error=missing, reference=reference)
    try:
        prep: Prepared = make()
    except ImportError as exc:
        return Row(label, "", error=f"not installed ({exc.name or exc})", reference=reference)
    except Exception as exc:
        return Row(label, "", error=f"setup failed: {exc}", reference=reference)
    row = Row(prep.label, prep.mapping, reference=reference)
    try:
        outcome = (prep.quality or prep.run)()
        if slow:
            # the outcome call above was the warm-up
            timing = measure(prep.run, budget_s=0.0, min_reps=cfg.slow_reps,
                             max_reps=cfg.slow_reps, warmup=0)
        else:
            timing = measure(prep.run, budget_s=cfg.budget, min_reps=cfg.min_reps,
                             max_reps=cfg.max_reps, warmup=cfg.warmup)
    except Exception as exc:
        row.error = f"failed: {type(exc).__name__}: {exc}"
        if cfg.verbose:
            traceback.print_exc()
        return row
    row.timing, row.outcome = timing, outcome
    if outcome.v is not None:
        if outcome.knots is not None:
            row.grid_check, row.grid_jerk = knot_checks(case, outcome.knots, lim)
        else:
            row.grid_check = accel_ellipse_on_grid(case, outcome.v, lim)
    print(f"  measured {row.label}: median {timing.median_s * 1e3:.4g} ms over {timing.reps} calls, "
          f"travel time {outcome.duration:.5f} s", file=sys.stderr, flush=True)
    return row


def build_sections(cfg) -> list[Section]:
    paper = PAPER_LIMITS
    big = paper.replace(j_r_max=cfg.big_jerk, j_t_max=cfg.big_jerk)
    curved = curved_case(cfg.path, cfg.samples)
    print(f"case: {curved.description}", file=sys.stderr, flush=True)
    sections = []

    full_missing = mintraj_peer.missing_full(curved)
    step1_missing = mintraj_peer.missing_step1(curved)

    rows = [run_row(lambda: mintraj_peer.prepare_full(curved, paper), curved, paper, cfg,
                    reference=True, missing=full_missing, label="mintraj min_time_profile"),
            run_row(lambda: mintraj_peer.prepare_travel_time(curved, paper), curved, paper, cfg,
                    label="mintraj travel_time",
                    missing=full_missing or (None if mintraj_peer.travel_time_function()
                                             else "no mintraj.profile.travel_time"))]
    if not cfg.skip_copp3:
        rows.append(run_row(lambda: copp_peer.prepare_topp3(curved, paper, solver=cfg.copp3_solver),
                            curved, paper, cfg, slow=True, label=f"copp-py {cfg.copp3_solver}"))
    sections.append(Section("A. Curved path, paper limits, jerk-limited (full profile)",
                            curved, paper, rows))

    rows = [
        run_row(lambda: mintraj_peer.prepare_step1(curved, big), curved, big, cfg,
                reference=True, missing=step1_missing, label="mintraj step 1 (speed + acceleration)"),
        run_row(lambda: toppra_peer.prepare(curved, paper), curved, paper, cfg, label="toppra"),
        run_row(lambda: toppra_peer.prepare(curved, paper, interpolation=True), curved, paper, cfg,
                label="toppra (interpolation)"),
        run_row(lambda: tph_peer.prepare(curved, paper), curved, paper, cfg,
                label="trajectory-planning-helpers"),
        run_row(lambda: copp_peer.prepare_topp2(curved, paper), curved, paper, cfg,
                label="copp-py TOPP2-RA"),
    ]
    sections.append(Section("B. Curved path, speed and acceleration limits only (step 1)",
                            curved, paper.replace(j_r_max=float("inf"), j_t_max=float("inf")),
                            rows, comment="jerk unlimited"))

    rows = [
        run_row(lambda: mintraj_peer.prepare_full(curved, big), curved, big, cfg,
                reference=True, missing=full_missing, label="mintraj min_time_profile"),
        run_row(lambda: toppra_peer.prepare(curved, big), curved, big, cfg, label="toppra"),
    ]
    sections.append(Section(f"C. Curved path, very large jerk limits (j_Rmax = j_Tmax = "
                            f"{cfg.big_jerk:g} m/s^3): full profile against toppra",
                            curved, big, rows))

    for length in cfg.lines:
        line = line_case(length, cfg.samples)
        missing = mintraj_peer.missing_full(line)
        rows = [
            run_row(lambda: mintraj_peer.prepare_full(line, paper), line, paper, cfg,
                    reference=True, missing=missing, label="mintraj min_time_profile"),
            run_row(lambda: ruckig_peer.prepare(line, paper), line, paper, cfg, label="Ruckig"),
        ]
        sections.append(Section(f"D. Straight line {length:g} m, paper limits "
                                f"(1-D jerk-limited optimum)", line, paper, rows))
    return sections


# ----------------------------------------------------------------------------- cold start

def coldstart(cfg) -> dict:
    """Two fresh processes sharing one empty NUMBA_CACHE_DIR: the first compiles, the second loads."""
    if mintraj_peer.missing_full(curved_case(cfg.path, cfg.samples)):
        return {"error": mintraj_peer.missing_full(curved_case(cfg.path, cfg.samples))}
    script = os.path.join(HERE, "peers", "coldstart.py")
    result = {}
    with tempfile.TemporaryDirectory(prefix="mintraj-numba-cache-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache,
                   PYTHONPATH=os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")]))
        for key in ("cold", "warm"):
            t0 = time.perf_counter()
            proc = subprocess.run([sys.executable, script, cfg.path, str(cfg.samples)], env=env,
                                  capture_output=True, text=True, timeout=900)
            wall = time.perf_counter() - t0
            if proc.returncode != 0:
                result[key] = {"error": proc.stderr.strip().splitlines()[-1:] or ["failed"]}
                continue
            data = json.loads(proc.stdout.strip().splitlines()[-1])
            data["process_wall_s"] = wall
            result[key] = data
            print(f"  {key} process: first call {data['first_call_s']:.3f} s, "
                  f"misses {data['cache_misses']}", file=sys.stderr, flush=True)
        result["cli"] = cli_twice(cfg, cache_root=None)
    return result


def cli_twice(cfg, cache_root) -> dict:
    """Wall time of two `mintraj profile PATH --json` runs on one fresh cache (if the command exists)."""
    try:
        from mintraj.cli import main as cli_main
        has_profile = "profile" in getattr(cli_main, "commands", {})
    except Exception as exc:
        return {"error": f"mintraj CLI not importable: {exc}"}
    if not has_profile:
        return {"error": "no `mintraj profile` command yet"}
    case = curved_case(cfg.path, cfg.samples)
    if case.sampled is None or not hasattr(case.sampled.path, "to_json"):
        return {"error": "case has no mintraj Path to write as JSON"}
    out = {}
    with tempfile.TemporaryDirectory(prefix="mintraj-cli-") as tmp:
        path_file = os.path.join(tmp, "path.json")
        case.sampled.path.to_json(path_file)
        cache = os.path.join(tmp, "numba-cache")
        os.mkdir(cache)
        env = dict(os.environ, NUMBA_CACHE_DIR=cache,
                   PYTHONPATH=os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")]))
        cmd = [sys.executable, "-c", "import sys; from mintraj.cli import main; sys.exit(main())",
               "profile", path_file, "--json"]
        for key in ("first", "second"):
            t0 = time.perf_counter()
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=900)
            wall = time.perf_counter() - t0
            out[key] = {"wall_s": wall, "returncode": proc.returncode,
                        "cache_files": sum(len(f) for _, _, f in os.walk(cache))}
            if proc.returncode != 0:
                out[key]["stderr"] = proc.stderr.strip()[-300:]
    return out


# ----------------------------------------------------------------------------- output

def fmt_ms(x: float | None) -> str:
    if x is None:
        return "-"
    ms = x * 1e3
    return f"{ms:.3g}" if ms < 100 else f"{ms:.0f}"


def section_table(sec: Section) -> tuple[list[str], list[list[str]], list[str]]:
    headers = ["solver", "median ms", "p90 ms", "cpu ms", "calls", "x mintraj time", "travel time s",
               "vs mintraj", "max grid accel", "max grid jerk", "jerk-limited"]
    ref = next((r for r in sec.rows if r.reference and r.timing), None)
    body, notes = [], []
    for r in sec.rows:
        if r.error:
            body.append([r.label] + ["-"] * (len(headers) - 1))
            notes.append(f"{r.label}: {r.error}")
            continue
        t, o = r.timing, r.outcome
        if r.reference:
            ratio, dtime = "1 (ref)", "ref"
        elif ref:
            x = t.median_s / ref.timing.median_s
            ratio = f"{x:.3g}" if x < 1000 else f"{x:.0f}"
            dtime = f"{100.0 * (o.duration / ref.outcome.duration - 1.0):+.3f} %"
        else:
            ratio, dtime = "n/a", "n/a"
        body.append([r.label, fmt_ms(t.median_s), fmt_ms(t.p90_s), fmt_ms(t.cpu_median_s),
                     str(t.reps), ratio,
                     f"{o.duration:.5f}", dtime,
                     "-" if r.grid_check is None else f"{r.grid_check:.4f}",
                     "-" if r.grid_jerk is None else f"{r.grid_jerk:.4f}",
                     "yes" if o.jerk_limited else "no"])
        notes.append(f"{r.label}: {r.mapping}" + (f"; {o.note}" if o.note else ""))
    return headers, body, notes


def text_table(headers, body) -> str:
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(headers)]
    line = "  ".join(h.ljust(w) for h, w in zip(headers, widths))
    out = [line, "  ".join("-" * w for w in widths)]
    for b in body:
        out.append("  ".join((c.ljust(w) if i == 0 else c.rjust(w))
                             for i, (c, w) in enumerate(zip(b, widths))))
    return "\n".join(out)


def md_table(headers, body) -> str:
    out = ["| " + " | ".join(headers) + " |",
           "|" + "|".join(["---"] + ["---:"] * (len(headers) - 1)) + "|"]
    out += ["| " + " | ".join(b) + " |" for b in body]
    return "\n".join(out)


def coldstart_lines(cs: dict) -> list[str]:
    if "error" in cs:
        return [f"not measured: {cs['error']}"]
    lines = []
    for key, what in (("cold", "1st process, empty NUMBA_CACHE_DIR"),
                      ("warm", "2nd process, same cache")):
        d = cs.get(key, {})
        if "error" in d:
            lines.append(f"{what}: failed: {d['error']}")
            continue
        lines.append(f"{what}: import mintraj {d['import_s']:.2f} s; sample the path to N samples (bisection, ~60 samplings) "
                     f"{d['sample_path_s']:.3f} s; first min_time_profile call "
                     f"{d['first_call_s']:.3f} s, second {d['second_call_s'] * 1e3:.3g} ms; "
                     f"numba cache misses {d['cache_misses']} (compiles), hits {d['cache_hits']}, "
                     f"in {d['jit_functions']} jitted functions; whole process {d['process_wall_s']:.2f} s")
    if "cold" in cs and "warm" in cs and "error" not in cs["cold"] and "error" not in cs["warm"]:
        c, w = cs["cold"], cs["warm"]
        prof = c['first_call_s'] - w['first_call_s']
        both = prof + c['sample_path_s'] - w['sample_path_s']
        lines.append(f"numba compile time of a cold start: profile {prof:.2f} s, profile + geometry "
                     f"{both:.2f} s (cold minus warm process); second process compiled again: "
                     f"{'NO' if w['cache_misses'] == 0 else 'YES (' + str(w['cache_misses']) + ' misses)'}")
    cli = cs.get("cli", {})
    if "error" in cli:
        lines.append(f"CLI: not measured: {cli['error']}")
    elif cli:
        f, s = cli["first"], cli["second"]
        lines.append(f"CLI `mintraj profile PATH --json` on a fresh cache: 1st run {f['wall_s']:.2f} s "
                     f"(exit {f['returncode']}), 2nd run {s['wall_s']:.2f} s (exit {s['returncode']}); "
                     f"cache files after 1st {f['cache_files']}, after 2nd {s['cache_files']}")
        for k in ("first", "second"):
            if "stderr" in cli[k]:
                lines.append(f"CLI {k} run stderr: {cli[k]['stderr']}")
    return lines


def environment_lines(cfg) -> list[str]:
    from importlib.metadata import PackageNotFoundError, version

    def v(name):
        try:
            return version(name)
        except PackageNotFoundError:
            return "not installed"

    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    try:
        head = subprocess.run(["git", "-C", SRC, "describe", "--always", "--dirty"],
                              capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        head = ""
    marker = os.path.join(os.path.dirname(SRC), "COMMIT")  # a `git archive` snapshot's note
    if not head and os.path.exists(marker):
        with open(marker) as fh:
            head = fh.read().strip()
    where = os.path.relpath(SRC, REPO) if SRC.startswith(REPO) else SRC
    return [
        f"mintraj from {where}" + (f" at commit {head}" if head else ""),
        f"date {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC; {cpu}; "
        f"{os.cpu_count()} cores; load average {load} (the machine is shared: other jobs inflate times)",
        f"Python {platform.python_version()}, numpy {v('numpy')}, numba {v('numba')}, "
        f"toppra {v('toppra')}, trajectory-planning-helpers {v('trajectory-planning-helpers')}, "
        f"copp-py {v('copp-py')}, ruckig {v('ruckig')}",
        f"timing: wall time per call after {cfg.warmup} warm-up calls, >= {cfg.min_reps} calls and "
        f">= {cfg.budget:g} s per fast solver (copp TOPP3: {cfg.slow_reps} calls after 1 warm-up); "
        "'x mintraj time' = peer median / mintraj median in the same section "
        "(above 1: the peer is slower); 'cpu ms' = median thread CPU time per call (immune to "
        "preemption: on a loaded machine p90 wall times of ~10 ms are scheduler time slices)",
        "'max grid accel' = one check for every solver: max of (a_R/a_Rmax)^2 + (a_T/a_Tmax)^2 and "
        "(v/v_max)^2 with a_R = kappa v^2; at the solver's own knots for mintraj and copp TOPP3 "
        "(continuous a_T), and for toppra, TPH, copp TOPP2 (a_T constant on each interval, v^2 "
        "linear in s) each interval's a_T at both of its ends; above 1 = a limit exceeded",
        "'max grid jerk' = max of (j_R/j_Rmax)^2 + (j_T/j_Tmax)^2 at the knots of jerk-limited "
        "solvers, dv'/dt from finite differences of a_T in time, j_T = dv'/dt - kappa^2 v^3, "
        "j_R = 3 kappa v a_T + kappa' v^3 (an estimate; mintraj's own check in time is "
        "mintraj.verify, quoted in the notes when present)",
    ]


def target_lines(sections) -> list[str]:
    """The issue's speed targets, checked against this run's medians."""
    out = []
    for sec_prefix, label_part, target in (("A.", "min_time_profile", 1e-3),
                                           ("B.", "(step 1)", 1e-4)):
        sec = next((s for s in sections if s.title.startswith(sec_prefix)), None)
        row = next((r for r in sec.rows if label_part in r.label), None) if sec else None
        name = "full jerk-limited profile" if sec_prefix == "A." else "speed-and-acceleration profile (step 1)"
        if row is None or row.timing is None:
            why = row.error if row is not None else "not run"
            out.append(f"target: {name} <= {target * 1e3:g} ms median: NOT MEASURED ({why})")
            continue
        med = row.timing.median_s
        cpu = row.timing.cpu_median_s
        out.append(f"target: {name} <= {target * 1e3:g} ms median on {sec.case.n} samples: "
                   f"{med * 1e3:.3g} ms wall, {cpu * 1e3:.3g} ms CPU -> "
                   f"{'met' if med <= target else 'NOT met'}")
    return out


def render(sections, cs, cfg) -> tuple[str, str]:
    text, md = [], ["# mintraj speed-profile benchmark", "",
                    f"Generated by `python benchmarks/bench_profile.py` "
                    f"(see benchmarks/README.md). Case: {sections[0].case.description}.", ""]
    for line in environment_lines(cfg):
        text.append(line)
        md.append(f"- {line}")
    text.append("")
    md.append("")
    for line in target_lines(sections):
        text.append(line)
        md.append(f"- **{line}**")
    text.append("")
    md.append("")
    for sec in sections:
        headers, body, notes = section_table(sec)
        title = f"{sec.title}: {sec.case.description}; {sec.limits.describe()}" + (
            f" ({sec.comment})" if sec.comment else "")
        text += [title, text_table(headers, body)] + [f"  * {n}" for n in notes] + [""]
        md += [f"## {sec.title}", "", f"{sec.case.description}; {sec.limits.describe()}"
               + (f" ({sec.comment})" if sec.comment else "") + ".", "",
               md_table(headers, body), ""] + [f"- {n}" for n in notes] + [""]
    text.append("JIT (numba) cold start")
    md += ["## JIT (numba) cold start", ""]
    for line in coldstart_lines(cs):
        text.append(f"  {line}")
        md.append(f"- {line}")
    return "\n".join(text) + "\n", "\n".join(md) + "\n"


# ----------------------------------------------------------------------------- main

def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--path", default="auto",
                   help="auto (mintraj.geometry.demo_path if it exists, else the analytic S-curve), "
                        "demo, analytic, or a mintraj path JSON file")
    p.add_argument("--samples", type=int, default=1000, help="number of path samples (default 1000)")
    p.add_argument("--budget", type=float, default=1.0, help="seconds of timed calls per fast solver")
    p.add_argument("--min-reps", type=int, default=30)
    p.add_argument("--max-reps", type=int, default=20000)
    p.add_argument("--warmup", type=int, default=3)
    p.add_argument("--slow-reps", type=int, default=3, help="timed calls of copp TOPP3 (seconds each)")
    p.add_argument("--big-jerk", type=float, default=1e4, help="jerk limit of section C (m/s^3)")
    p.add_argument("--lines", type=float, nargs="*", default=[10.0, 1.0],
                   help="straight-line lengths for the Ruckig comparison (m)")
    p.add_argument("--skip-copp3", action="store_true", help="skip copp TOPP3 (several s per call)")
    p.add_argument("--copp3-solver", default="topp3_socp", choices=["topp3_socp", "topp3_lp"],
                   help="copp's third-order solver (default topp3_socp)")
    p.add_argument("--no-coldstart", action="store_true", help="skip the numba cold-start processes")
    p.add_argument("--quick", action="store_true",
                   help="smoke run: 0.2 s budgets, 1 copp TOPP3 call, no cold start")
    p.add_argument("--results", default=os.path.join(HERE, "RESULTS.md"),
                   help="markdown output file (default benchmarks/RESULTS.md)")
    p.add_argument("--no-write", action="store_true", help="print only, do not write RESULTS.md")
    p.add_argument("-v", "--verbose", action="store_true", help="tracebacks of failing solvers")
    cfg = p.parse_args(argv)
    if cfg.quick:
        cfg.budget, cfg.min_reps, cfg.slow_reps, cfg.no_coldstart = 0.2, 5, 1, True
    return cfg


def main(argv=None) -> int:
    cfg = parse_args(argv)
    sections = build_sections(cfg)
    cs = {"error": "skipped (--no-coldstart)"} if cfg.no_coldstart else coldstart(cfg)
    text, md = render(sections, cs, cfg)
    sys.stdout.write(text)
    if not cfg.no_write:
        tmp = cfg.results + ".tmp"
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(md)
        os.replace(tmp, cfg.results)  # complete file or none
        print(f"wrote {cfg.results}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
