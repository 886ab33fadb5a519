"""Converters that turn user input into checked numbers and points.

One home for the checks every entry point makes, so that the same mistake
gets the same message everywhere.  Which error class a failure raises
follows :mod:`mintraj.errors`:

- a value of the wrong type (not a number, not a point of shape (2,)) or
  not finite raises `error`, by default :class:`~mintraj.errors.ArgumentError`;
  a file reader passes its file's class (a layout file's wrong type is a
  :class:`~mintraj.errors.LayoutError`, since the user fixes the file);
- a finite number out of its range (not > 0, below a minimum) raises
  `range_error`, by default the same class as `error`: a module passes its
  domain's class (a curve's ``d1 = 0`` is a
  :class:`~mintraj.errors.GeometryError`).
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from .errors import ArgumentError

__all__ = ["as_array", "as_count", "as_finite", "as_point", "as_positive", "as_samples", "require_instance"]


def _is_real(value: Any) -> bool:
    if isinstance(value, bool):
        return False
    if isinstance(value, numbers.Real):
        return True
    # a 0-d array from numpy arithmetic stands for its number
    return isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iuf"


def as_finite(value: Any, name: str, error: type[Exception] = ArgumentError, *,
              allow_none: bool = False) -> float | None:
    """`value` as a finite float (None stays None if `allow_none`).

    Raises
    ------
    error
        Naming `name` and the value, if it is not a number (a bool is not)
        or not finite.
    """
    if value is None and allow_none:
        return None
    if not _is_real(value):
        kinds = "a number or None" if allow_none else "a number"
        raise error(f"{name} must be {kinds}, got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise error(f"{name} must be finite, got {out!r}")
    return out


def as_positive(value: Any, name: str, error: type[Exception] = ArgumentError, *,
                range_error: type[Exception] | None = None) -> float:
    """`value` as a finite float > 0.

    Raises
    ------
    error
        If it is not a finite number (see :func:`as_finite`).
    range_error
        (default `error`) If it is <= 0.
    """
    out = as_finite(value, name, error)
    if out <= 0.0:
        raise (range_error or error)(f"{name} must be > 0, got {out!r}")
    return out


def as_count(value: Any, name: str, error: type[Exception] = ArgumentError, *,
             minimum: int = 1) -> int:
    """`value` as an int >= `minimum` (a bool, or a float such as 2.0, is not one).

    Raises
    ------
    error
        Naming `name` and the value.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise error(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def as_array(value: Any, name: str, shape: tuple[int, ...],
             error: type[Exception] = ArgumentError) -> np.ndarray:
    """`value` as a new finite float array of the given `shape`.

    Raises
    ------
    error
        Naming `name`, if it is not numbers (strings and bools are not), has
        another shape, or holds a value that is not finite.
    """
    what = "a point [x, y]" if shape == (2,) else f"numbers of shape {shape}"
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise error(f"{name} must be {what}, got {value!r:.200}") from None
    if raw.dtype.kind not in "iuf":
        raise error(f"{name} must be {what}, got {value!r:.200}")
    if raw.shape != shape:
        raise error(f"{name} must be {what}, got an array of shape {raw.shape}")
    arr = np.array(raw, dtype=float)
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise error(f"{name} must be finite, got {float(arr[tuple(bad)])!r} at index "
                    f"{tuple(int(i) for i in bad) if len(bad) > 1 else int(bad[0])}")
    return arr


def as_samples(value: Any, name: str, error: type[Exception] = ArgumentError) -> np.ndarray:
    """A number or a 1-D array of them as a new finite 1-D float array.

    Raises
    ------
    error
        Naming `name`, if it is not numbers, has more dimensions, or holds a
        value that is not finite.
    """
    if type(value) is np.ndarray and value.ndim == 1 and value.dtype == np.float64:
        # the common case (optimisers evaluate curves often), without the
        # general conversion's cost
        if np.isfinite(value).all():
            return value.copy()
    what = "a number or a 1-D array of numbers"
    try:
        raw = np.atleast_1d(np.asarray(value))
    except (TypeError, ValueError):
        raise error(f"{name} must be {what}, got {value!r:.200}") from None
    if raw.dtype.kind not in "iuf":
        raise error(f"{name} must be {what}, got {value!r:.200}")
    if raw.ndim != 1:
        raise error(f"{name} must be {what}, got an array of shape {raw.shape}")
    return as_array(raw, name, raw.shape, error)


def as_point(value: Any, name: str, error: type[Exception] = ArgumentError) -> np.ndarray:
    """`value` as a new finite float array of shape (2,) (see :func:`as_array`)."""
    if type(value) is np.ndarray and value.shape == (2,) and value.dtype == np.float64:
        # the common case, without the general conversion's cost
        if math.isfinite(value[0]) and math.isfinite(value[1]):
            return value.copy()
    return as_array(value, name, (2,), error)


def require_instance(value: Any, name: str, kind: type | tuple[type, ...], what: str) -> None:
    """Raise an :class:`~mintraj.errors.ArgumentError` unless `value` is a `kind`.

    `what` says what was expected, as the message's words ("a
    mintraj.Limits").
    """
    if not isinstance(value, kind):
        raise ArgumentError(f"{name} must be {what}, got {type(value).__name__}")
