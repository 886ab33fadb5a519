"""Reading the path-file format, with errors that name the segment and field."""

from __future__ import annotations

import json
from os import PathLike

from ..errors import GeometryError, PathFileError
from ..io import read_text
from ..validation import as_array
from .bezier import QuinticBezier
from .line import Line


def read_document(file: str | PathLike[str]):
    """Parse a path file into a Python object, or raise PathFileError."""
    text = read_text(file, "path", PathFileError)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise PathFileError(f"path file {str(file)!r} is not valid JSON: {exc}") from None
    except RecursionError:
        raise PathFileError(f"path file {str(file)!r} nests its values too deeply") from None


def segments_from_document(doc) -> list:
    """The segments described by a parsed path file."""
    if not isinstance(doc, dict) or "segments" not in doc:
        raise PathFileError('a path file must be a JSON object with a "segments" list')
    items = doc["segments"]
    if not isinstance(items, list) or not items:
        raise PathFileError('"segments" must be a non-empty list')
    segments = []
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            raise PathFileError(f"segment {i} must be an object, got {item!r}")
        kind = item.get("type")
        try:
            if kind == "line":
                for key in ("start", "end"):
                    if key not in item:
                        raise PathFileError(f'segment {i} (line) has no field "{key}"')
                start = as_array(item["start"], f'segment {i} (line) field "start"', (2,), PathFileError)
                end = as_array(item["end"], f'segment {i} (line) field "end"', (2,), PathFileError)
                segments.append(Line(start, end))
            elif kind == "bezier":
                if "control_points" not in item:
                    raise PathFileError(f'segment {i} (bezier) has no field "control_points"')
                pts = as_array(item["control_points"], f'segment {i} (bezier) field "control_points"',
                               (6, 2), PathFileError)
                segments.append(QuinticBezier(pts))
            else:
                raise PathFileError(
                    f'segment {i} field "type" must be "line" or "bezier", got {kind!r}'
                )
        except GeometryError as exc:
            raise PathFileError(f"segment {i}: {exc}") from None
    return segments
