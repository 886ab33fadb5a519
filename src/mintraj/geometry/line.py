"""Straight line segments."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ..errors import GeometryError
from ..validation import as_point

__all__ = ["Line"]


class Line:
    """A straight segment from `start` to `end`.

    Parameters
    ----------
    start, end : array_like, shape (2,)
        End points, m.  They must differ.

    Raises
    ------
    ArgumentError
        If an end point is not two finite numbers.
    GeometryError
        If the end points coincide.
    """

    __slots__ = ("_start", "_end", "_length", "_heading")

    def __init__(self, start: ArrayLike, end: ArrayLike) -> None:
        self._start = as_point(start, "line start")
        self._end = as_point(end, "line end")
        d = self._end - self._start
        self._length = float(math.hypot(d[0], d[1]))
        if self._length == 0.0:
            raise GeometryError(
                f"a line needs two distinct end points, got start = end = {self._start.tolist()}"
            )
        self._heading = math.atan2(d[1], d[0])

    @property
    def length(self) -> float:
        """Length, m."""
        return self._length

    @property
    def start_point(self) -> np.ndarray:
        return self._start.copy()

    @property
    def end_point(self) -> np.ndarray:
        return self._end.copy()

    @property
    def start_heading(self) -> float:
        return self._heading

    @property
    def end_heading(self) -> float:
        return self._heading

    @property
    def start_curvature(self) -> float:
        return 0.0

    @property
    def end_curvature(self) -> float:
        return 0.0

    def evaluate(self, s: ArrayLike):
        """x, y, heading, curvature, dkappa/ds at local arc lengths ``s`` (m)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        u = (self._end - self._start) / self._length
        x = self._start[0] + s * u[0]
        y = self._start[1] + s * u[1]
        zeros = np.zeros_like(s)
        return x, y, np.full_like(s, self._heading), zeros, zeros.copy()

    def to_dict(self) -> dict:
        """The path-file form of this segment."""
        return {"type": "line", "start": self._start.tolist(), "end": self._end.tolist()}

    def __repr__(self) -> str:
        return f"Line({self._start.tolist()!r}, {self._end.tolist()!r})"
