"""Reading the fields of a warehouse TOML document (the paper's layout and a
fleet floor alike): one clear LayoutError per bad value."""

from __future__ import annotations

import tomllib
from importlib import resources
from os import PathLike
from typing import Any, Callable, Mapping, TypeVar

from ...errors import LayoutError, LimitsError
from ...io import read_toml
from ...limits import Limits
from ...validation import as_finite

__all__ = ["check_keys", "document_name", "limits_tables", "number", "pair", "read_file",
           "read_packaged", "rect_bounds", "station_name", "table_list"]

T = TypeVar("T")


def read_file(file: str | PathLike[str], build: Callable[[dict], T]) -> T:
    """`build` applied to the parsed TOML file; any LayoutError names the file."""
    doc = read_toml(file, "layout", LayoutError)
    try:
        return build(doc)
    except LayoutError as exc:
        raise LayoutError(f"layout file {str(file)!r}: {exc}") from None


def read_packaged(name: str, build: Callable[[dict], T]) -> T:
    """`build` applied to the TOML file `name` shipped in mintraj/data."""
    text = resources.files("mintraj").joinpath("data", name).read_text("utf-8")
    return build(tomllib.loads(text))


def document_name(doc: Mapping[str, Any]) -> str:
    """The document's ``name`` (default "warehouse")."""
    name = doc.get("name", "warehouse")
    if not isinstance(name, str):
        raise LayoutError(f"name must be a string, got {name!r}")
    return name


def pair(value: Any, what: str) -> tuple[float, float]:
    """A point ``[x, y]`` of finite numbers, m."""
    if not isinstance(value, list) or len(value) != 2:
        raise LayoutError(f"{what} must be a pair [x, y], got {value!r}")
    return (number(value[0], f"{what}[0]"), number(value[1], f"{what}[1]"))


def rect_bounds(value: Any, what: str) -> tuple[float, float, float, float]:
    """A non-empty rectangle ``[x_min, y_min, x_max, y_max]``, m."""
    if not isinstance(value, (list, tuple)) or len(value) != 4:
        raise LayoutError(f"{what} must be [x_min, y_min, x_max, y_max], got {value!r}")
    x0, y0, x1, y1 = (number(v, f"{what}[{i}]") for i, v in enumerate(value))
    if not (x1 > x0 and y1 > y0):
        raise LayoutError(f"{what} = {list(value)!r} is empty: need x_min < x_max and y_min < y_max")
    return x0, y0, x1, y1


def station_name(table: Mapping[str, Any], what: str) -> str:
    """The ``name`` of a station table: a non-empty string."""
    name = table["name"]
    if not isinstance(name, str) or not name:
        raise LayoutError(f"{what}: name must be a non-empty string, got {name!r}")
    return name


def limits_tables(doc: Mapping[str, Any], loaded: Limits, unloaded: Limits) -> tuple[Limits, Limits]:
    """The ``[limits.loaded]`` and ``[limits.unloaded]`` tables, each any
    subset of the five limits over its default."""
    lim = doc.get("limits", {})
    if not isinstance(lim, dict):
        raise LayoutError("[limits] must be a table")
    unknown = sorted(set(lim) - {"loaded", "unloaded"})
    if unknown:
        raise LayoutError(f"[limits]: unknown table(s) {', '.join(unknown)}; expected loaded, unloaded")
    out = []
    for which, default in (("loaded", loaded), ("unloaded", unloaded)):
        table = lim.get(which, {})
        if not isinstance(table, dict):
            raise LayoutError(f"[limits.{which}] must be a table")
        try:
            out.append(default.replace(**table))
        except LimitsError as exc:
            raise LayoutError(f"[limits.{which}]: {exc}") from None
    return out[0], out[1]


def number(value: Any, what: str) -> float:
    """`value` as a finite float; `what` names it in the error."""
    return as_finite(value, what, LayoutError)


def table_list(doc: Mapping[str, Any], key: str) -> list[Mapping[str, Any]]:
    """The array of tables ``[[key]]`` of `doc` (empty if absent)."""
    items = doc.get(key, [])
    if not isinstance(items, list) or not all(isinstance(i, dict) for i in items):
        raise LayoutError(f"[[{key}]] must be an array of tables")
    return items


def check_keys(table: Mapping[str, Any], allowed: set[str], required: set[str],
               what: str) -> None:
    """No key outside `allowed`, every key of `required`."""
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise LayoutError(f"{what}: unknown key(s) {', '.join(unknown)}")
    missing = sorted(required - set(table))
    if missing:
        raise LayoutError(f"{what}: missing key(s) {', '.join(missing)}")
