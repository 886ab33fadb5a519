"""Kinematic limits of a wheeled robot: one frozen, validated dataclass."""

from __future__ import annotations

from dataclasses import dataclass, fields
from os import PathLike
from typing import Any, Mapping

from .errors import LimitsError
from .io import read_toml
from .validation import as_positive

__all__ = ["Limits", "PAPER_RACETRACK_LIMITS"]


@dataclass(frozen=True, kw_only=True)
class Limits:
    """Limits on speed, acceleration and jerk (paper eq. 2).

    Keyword arguments only (``Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8,
    j_r_max=16, j_t_max=12)``): five numbers in a row are too easy to swap.

    Parameters
    ----------
    v_max : float
        Largest speed, m/s.
    a_r_max : float
        Semi-axis of the acceleration ellipse along the normal (radial
        acceleration ``v**2 * kappa``), m/s^2.
    a_t_max : float
        Semi-axis of the acceleration ellipse along the tangent, m/s^2.
    j_r_max : float
        Semi-axis of the jerk ellipse along the normal, m/s^3.
    j_t_max : float
        Semi-axis of the jerk ellipse along the tangent, m/s^3.

    Raises
    ------
    LimitsError
        If a value is not a finite number greater than zero.
    """

    v_max: float
    a_r_max: float
    a_t_max: float
    j_r_max: float
    j_t_max: float

    def __post_init__(self) -> None:
        for f in fields(self):
            value = as_positive(getattr(self, f.name), f"limit {f.name}", LimitsError)
            object.__setattr__(self, f.name, value)

    @classmethod
    def from_mapping(cls, table: Mapping[str, Any]) -> "Limits":
        """Build limits from a mapping with exactly the five field names.

        Raises
        ------
        LimitsError
            If a key is missing or unknown, or a value is invalid.
        """
        names = [f.name for f in fields(cls)]
        unknown = sorted(set(table) - set(names))
        if unknown:
            raise LimitsError(
                f"unknown limit key(s) {', '.join(unknown)}; expected {', '.join(names)}"
            )
        missing = [n for n in names if n not in table]
        if missing:
            raise LimitsError(f"missing limit key(s) {', '.join(missing)}")
        return cls(**{n: table[n] for n in names})

    @classmethod
    def from_toml(
        cls,
        file: str | PathLike[str],
        table: str | None = None,
        overrides: Mapping[str, float] | None = None,
    ) -> "Limits":
        """Load limits from a TOML file, completed and overridden by `overrides`.

        Parameters
        ----------
        file : path-like
            The TOML file.  Its top level holds the five keys, or a table
            ``[limits]`` does, or the table named by `table`.
        table : str, optional
            Name of the table to read (dotted names are not supported).
        overrides : mapping, optional
            Limit name -> value (SI units); these replace the file's values
            and supply the keys the file leaves out (the command line's
            ``--v-max`` and the others).

        Raises
        ------
        LimitsError
            If the file cannot be read or parsed, a key is missing from both
            the file and `overrides`, or a value is invalid.
        """
        doc = read_toml(file, "limits", LimitsError)
        if table is not None:
            if table not in doc or not isinstance(doc[table], dict):
                raise LimitsError(f"limits file {str(file)!r} has no table [{table}]")
            doc = doc[table]
        elif "limits" in doc and isinstance(doc["limits"], dict):
            doc = doc["limits"]
        values = dict(doc)
        values.update(overrides or {})
        try:
            return cls.from_mapping(values)
        except LimitsError as exc:
            raise LimitsError(f"limits file {str(file)!r}: {exc}") from None

    def replace(self, **changes: float) -> "Limits":
        """Return a copy with some values changed (validated again)."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        for key in changes:
            if key not in values:
                raise LimitsError(f"unknown limit {key!r}")
        values.update(changes)
        return Limits(**values)

    def as_dict(self) -> dict[str, float]:
        """The five limits as a plain dict (SI units)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


#: The limits of the paper's racetrack study (section 6.1): v_max 1.75 m/s,
#: a_Rmax 1.6 and a_Tmax 0.8 m/s^2, j_Rmax 16 and j_Tmax 12 m/s^3.
PAPER_RACETRACK_LIMITS = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)
