"""Counting the verification passes of mintraj's fast profile (benchmarks only).

Each pass of the verification-repair loop is checked once by
``mintraj.profile._check.piece_excess``; wrapping it counts the passes of
the profiles computed inside the ``with`` block.
"""

from __future__ import annotations

import contextlib

from mintraj.profile import core as _core


class PassCounter:
    calls = 0


@contextlib.contextmanager
def counting_passes():
    """Yield a PassCounter whose ``calls`` grows by one per verified pass
    (reset it between profiles)."""
    inner = _core.KC.piece_excess
    counter = PassCounter()

    def counting(*args):
        counter.calls += 1
        return inner(*args)

    _core.KC.piece_excess = counting
    try:
        yield counter
    finally:
        _core.KC.piece_excess = inner
