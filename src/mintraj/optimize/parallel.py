"""How the optimisers use this machine's cores.

A search's cost is in timing candidate paths: the finite-difference points
of a gradient are timed in parallel threads (:func:`worker_count` of them;
the speed-profile kernels release the GIL), while the paths are built and
their slacks computed in the calling thread, in order, so the result is the
same for any number of threads.

SLSQP's own small linear algebra runs on the BLAS library's threads as
numpy configured them.  Their number changes the summation order, and with
it the search's path: on this 2-core machine one BLAS thread instead of two
moved Table 1's (3, 5) lap from 10.30 to 10.34 s and made a one-run gbr lap
end outside its corridor (a window search that ends infeasible, reported
as an error; see benchmarks/RESULTS_racetrack.md).  So results are
reproducible on one machine, not across machines with other core counts.
"""

from __future__ import annotations

import os

from ..validation import as_count

__all__ = ["worker_count"]


def worker_count(workers: int | None) -> int:
    """Threads for a gradient's points: `workers` (an integer >= 1), or by
    default the CPUs this process may use."""
    if workers is None:
        try:
            return max(1, len(os.sched_getaffinity(0)))
        except AttributeError:  # pragma: no cover - not on Linux
            return max(1, os.cpu_count() or 1)
    return as_count(workers, "workers")
