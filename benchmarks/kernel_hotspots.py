"""Where the speed profile's compiled kernels spend their time, by function.

Python profilers (cProfile, py-spy) see one call of ``profile_knots`` and
nothing inside it.  This script samples the process with Linux ``perf``
(software clock, so it also works where hardware counters are not
available) and maps every sampled address to the numba function it lies
in, including numba's runtime (``NRT_incref`` / ``NRT_decref``: the atomic
reference counting of array arguments).

Run by hand from the repository root (needs ``perf`` on the PATH; about a
minute, most of it compiling the kernels into a fresh numba cache so that
their code and symbols are in memory):

    PYTHONPATH=src python benchmarks/kernel_hotspots.py [--seconds 8] [--paths 60]
        [--population paper|decades] [--stage two-step|polish] [--only 3,17]

The workload is the two-step profile (``polish=False``) of the first
`--paths` chains of a population of bench_random_profiles.py (seed 1, drawn
as its main draws them, so path k is its path k; decades path 177 is
``--population decades --paths 178 --only 177``), or with ``--stage
polish`` the default profile with the
optimisation stage forced on those of them where the default runs it, run
over and over while perf samples.  Shares are of all samples
of the process; functions that LLVM inlined count as their caller.
"""

from __future__ import annotations

import argparse
import bisect
import collections
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path as FsPath

# the kernels must be compiled in this process (a cached kernel is loaded as
# object code without the symbol table this script reads), so numba gets an
# empty cache directory before mintraj is imported
_CACHE = tempfile.mkdtemp(prefix="mintraj-hotspots-")
os.environ["NUMBA_CACHE_DIR"] = _CACHE

ROOT = FsPath(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from numba.core.runtime import nrt  # noqa: E402

from bench_random_profiles import POPULATIONS, drawn, sampled  # noqa: E402
from mintraj import min_time_profile  # noqa: E402
from mintraj.profile import _kernels, _polish  # noqa: E402


def function_addresses() -> dict[int, str]:
    """Start address -> readable name of every function compiled into
    ``profile_knots`` and the optimisation stage's ``polish`` (each links
    every kernel it calls)."""
    starts: dict[int, str] = {}
    for cres in [*_kernels.profile_knots.overloads.values(), *_polish.polish.overloads.values()]:
        library = cres.library
        for fn in library._final_module.functions:
            if fn.is_declaration:
                continue
            try:
                address = library.get_pointer_to_function(fn.name)
            except Exception:  # a symbol the engine does not export
                continue
            if address:
                match = re.match(r"_ZN7mintraj7profile\d+_?\w+?\d+(\w+?)B\d", fn.name)
                starts[address] = match.group(1) if match else fn.name[:60]
    return starts


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=8.0, help="sampling time (s)")
    ap.add_argument("--paths", type=int, default=60, help="chains in the workload")
    ap.add_argument("--stage", choices=("two-step", "polish"), default="two-step",
                    help="time the two-step profile, or the optimisation stage on the "
                         "chains where the default runs it")
    ap.add_argument("--population", choices=sorted(POPULATIONS), default="paper",
                    help="which population of bench_random_profiles.py (seed 1, 200 paths "
                         "each) the chains are the first of")
    ap.add_argument("--only", default=None,
                    help="comma-separated indices of the chains to time (e.g. the slow "
                         "tail that bench_random_profiles.py reports), default all")
    args = ap.parse_args(argv)
    if shutil.which("perf") is None:
        sys.exit("kernel_hotspots: needs Linux perf on the PATH")

    cases = [(sampled(path, lim), lim) for path, lim in drawn(args.population, args.paths)]
    if args.only:
        try:
            picked = [int(k) for k in args.only.split(",")]
        except ValueError:
            ap.error(f"--only takes comma-separated chain indices, got {args.only!r}")
        bad = [k for k in picked if not 0 <= k < len(cases)]
        if bad:
            ap.error(f"--only: chain indices {bad} are outside 0..{len(cases) - 1} "
                     f"(--paths {args.paths})")
        cases = [cases[k] for k in picked]
    print(f"compiling the kernels into {_CACHE} ...", flush=True)
    polish = args.stage == "polish"
    if polish:
        cases = [(sp, lim) for sp, lim in cases if min_time_profile(sp, lim).info.polish_ran]
    for sp, lim in cases:
        min_time_profile(sp, lim, polish=polish)
    starts = function_addresses()
    # the reference counting lives in numba's runtime library (initialised
    # by the first kernel call above)
    for name in ("NRT_incref", "NRT_decref"):
        address = nrt.rtsys.library.get_pointer_to_function(name)
        if address:
            starts[address] = name
    keys = sorted(starts)

    stop = threading.Event()

    def workload():
        while not stop.is_set():
            for sp, lim in cases:
                min_time_profile(sp, lim, polish=polish)

    worker = threading.Thread(target=workload, daemon=True)
    worker.start()
    time.sleep(1.0)
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "perf.data")
        subprocess.run(["perf", "record", "-q", "-e", "cpu-clock", "-F", "2000",
                        "-p", str(os.getpid()), "-o", data, "--", "sleep", str(args.seconds)],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        stop.set()
        worker.join()
        ips = subprocess.run(["perf", "script", "-i", data, "-F", "ip"], check=True,
                             capture_output=True, text=True).stdout.split()
    shutil.rmtree(_CACHE, ignore_errors=True)

    counts: collections.Counter[str] = collections.Counter()
    for text in ips:
        address = int(text, 16)
        k = bisect.bisect_right(keys, address) - 1
        # past the last function of a library by more than any kernel's size: elsewhere
        if k < 0 or address - keys[k] > 200_000:
            counts["(outside the kernels: Python, numpy, libm)"] += 1
        else:
            counts[starts[keys[k]]] += 1
    total = max(sum(counts.values()), 1)
    print(f"{total} samples over {args.seconds:g} s, share of the process's time:")
    for name, n in counts.most_common(25):
        print(f"{100.0 * n / total:6.1f} %  {name}")


if __name__ == "__main__":
    main()
