"""Run in a fresh process by bench_profile.py: how long a process takes to its first profile.

Prints one JSON object: import time, time of the first and of the second
min_time_profile call, and the numba cache hits/misses of every compiled
function in mintraj. Run it twice against the same fresh NUMBA_CACHE_DIR: the
first process compiles (misses > 0), the second must only load (misses == 0).
"""

from __future__ import annotations

import json
import os
import sys
import time


def numba_stats() -> dict:
    from numba.core.dispatcher import Dispatcher

    hits = misses = functions = compiled = 0
    seen = set()
    for name, mod in list(sys.modules.items()):
        if not (name == "mintraj" or name.startswith("mintraj.")) or mod is None:
            continue
        for value in vars(mod).values():
            if isinstance(value, Dispatcher) and id(value) not in seen:
                seen.add(id(value))
                functions += 1
                st = value.stats
                hits += sum(st.cache_hits.values())
                misses += sum(st.cache_misses.values())
                compiled += len(value.signatures)
    return {"jit_functions": functions, "signatures": compiled,
            "cache_hits": hits, "cache_misses": misses}


def main() -> None:
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path.insert(0, os.path.dirname(here))  # benchmarks/, for `peers`
    kind = sys.argv[1] if len(sys.argv) > 1 else "auto"
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 1000

    t0 = time.perf_counter()
    import mintraj  # noqa: F401
    import mintraj.geometry  # noqa: F401
    t_import = time.perf_counter() - t0

    from peers import mintraj_peer
    from peers.case import PAPER_LIMITS, curved_case

    tc = time.perf_counter()
    case = curved_case(kind, n)  # sampling the path compiles the geometry kernels
    t_case = time.perf_counter() - tc
    lim = mintraj_peer.limits(PAPER_LIMITS)
    t1 = time.perf_counter()
    traj = mintraj.min_time_profile(case.sampled, lim)
    t_first = time.perf_counter() - t1
    t2 = time.perf_counter()
    mintraj.min_time_profile(case.sampled, lim)
    t_second = time.perf_counter() - t2
    out = {"import_s": t_import, "sample_path_s": t_case, "first_call_s": t_first, "second_call_s": t_second,
           "duration_s": float(traj.duration), "numba_cache_dir": os.environ.get("NUMBA_CACHE_DIR")}
    out.update(numba_stats())
    print(json.dumps(out))


if __name__ == "__main__":
    main()
