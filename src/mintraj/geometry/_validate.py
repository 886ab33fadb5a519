"""Converters that turn user input into checked floats and points."""

from __future__ import annotations

import math

import numpy as np


def as_finite_scalar(value, name: str, error: type[Exception], positive: bool = False) -> float:
    """`value` as a float, or `error` naming `name` if it is not finite (or not > 0)."""
    if isinstance(value, bool):
        raise error(f"{name} must be a number, got {value!r}")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise error(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(out):
        raise error(f"{name} must be finite, got {out!r}")
    if positive and out <= 0.0:
        raise error(f"{name} must be > 0, got {out!r}")
    return out


def as_point(value, name: str, error: type[Exception]) -> np.ndarray:
    """`value` as a finite float array of shape (2,), or `error` naming `name`."""
    if type(value) is np.ndarray and value.shape == (2,) and value.dtype == np.float64:
        # the common case, without the general conversion's cost
        if math.isfinite(value[0]) and math.isfinite(value[1]):
            return value.copy()
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{name} must be a point [x, y], got {value!r}") from None
    if arr.shape != (2,):
        raise error(f"{name} must be a point [x, y] of shape (2,), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise error(f"{name} must have finite coordinates, got {arr.tolist()}")
    return arr
