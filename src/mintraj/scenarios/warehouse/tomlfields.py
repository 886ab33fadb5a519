"""Reading the fields of a warehouse TOML document (the paper's layout and a
fleet floor alike): one clear LayoutError per bad value."""

from __future__ import annotations

from typing import Any, Mapping

from ...errors import LayoutError
from ...validation import as_finite

__all__ = ["check_keys", "number", "table_list"]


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
