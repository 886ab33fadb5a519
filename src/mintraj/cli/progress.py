"""What the commands show on stderr while they work: progress bars (tqdm)
and a notice when numba compiles mintraj's kernels (a first run).

Both appear only when stderr is a terminal and ``--quiet`` is not given,
so that logs, pipes and scripts that read stderr see errors alone.
"""

from __future__ import annotations

import sys
import time

__all__ = ["CompileNotice", "Progress"]


class Progress:
    """A tqdm bar on stderr, or nothing (quiet, or stderr not a terminal).

    Parameters
    ----------
    quiet : bool
        No bar at all.
    total : int, optional
        Number of steps (segments, legs ...); None for a count without an end.
    unit : str
        What one step is, for the bar's rate.
    desc : str
        Text before the bar.
    """

    def __init__(self, quiet: bool, total: int | None = None, unit: str = "step",
                 desc: str = "") -> None:
        self.enabled = not quiet and sys.stderr.isatty()
        self._bar = None
        self._stages = 0
        if self.enabled:
            from tqdm import tqdm

            self._bar = tqdm(total=total, unit=unit, desc=desc, file=sys.stderr,
                             dynamic_ncols=True, leave=True)

    @property
    def stages(self) -> int:
        """Stages begun so far (:meth:`stage`)."""
        return self._stages

    @property
    def done(self) -> int:
        """Steps the bar counts as done (0 when there is no bar)."""
        return 0 if self._bar is None else int(self._bar.n)

    def step(self, text: str | None = None, n: int = 1) -> None:
        """Advance by `n` steps; `text` replaces the text after the bar."""
        if self._bar is not None:
            if text is not None:
                self._bar.set_postfix_str(text, refresh=False)
            self._bar.update(n)

    def stage(self, text: str) -> None:
        """A new stage begins: the one before it counts as done, `text` says what runs now."""
        if self._bar is not None:
            if self._stages:
                self._bar.update(1)
            self._stages += 1
            self._bar.set_postfix_str(text)

    def describe(self, text: str) -> None:
        """Replace the text before the bar."""
        if self._bar is not None:
            self._bar.set_description_str(text)

    def note(self, text: str) -> None:
        """A line of its own above the bar."""
        if self._bar is not None:
            self._bar.write(text, file=sys.stderr)

    def close(self) -> None:
        if self._bar is not None:
            if self._stages:
                self._bar.update(1)  # the last stage
            self._bar.close()
            self._bar = None

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class CompileNotice:
    """Says on stderr when numba starts compiling (once), and how long it took.

    numba raises its ``numba:compile`` event only when a kernel is not in
    its cache, so a warm run says nothing.  Install it before the command
    imports modules with kernels; :meth:`finish` prints the total compile
    time, if any.
    """

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.seconds = 0.0
        self.kernels = 0
        self._depth = 0
        self._t0 = 0.0
        self._listener = None
        if quiet or not sys.stderr.isatty():
            return
        from numba.core import event

        notice = self

        class _Listener(event.Listener):
            def on_start(self, ev):
                if notice._depth == 0:
                    notice._t0 = time.perf_counter()
                    if notice.kernels == 0:
                        notice._say("compiling mintraj's numba kernels: first run only, "
                                    "15-40 s on a 2-core machine; later runs load them from "
                                    "the cache")
                    notice.kernels += 1
                notice._depth += 1

            def on_end(self, ev):
                notice._depth -= 1
                if notice._depth == 0:
                    notice.seconds += time.perf_counter() - notice._t0

        self._event = event
        self._listener = _Listener()
        event.register("numba:compile", self._listener)

    @staticmethod
    def _say(text: str) -> None:
        from tqdm import tqdm

        # tqdm.write keeps a bar that is on screen intact
        tqdm.write(f"mintraj: {text}", file=sys.stderr)

    def finish(self) -> None:
        """Print the compile time (if anything was compiled) and stop listening."""
        if self._listener is None:
            return
        self._event.unregister("numba:compile", self._listener)
        self._listener = None
        if self.kernels:
            self._say(f"compiled the kernels in {self.seconds:.0f} s (cached: later runs load "
                      "them)")

    def __enter__(self) -> "CompileNotice":
        return self

    def __exit__(self, *exc) -> None:
        self.finish()


