"""Exceptions raised by mintraj.

Every error a user can cause by bad input is a :class:`MintrajError` (a
``ValueError``), whose message names the offending value.  The command line
turns these into one sentence on stderr and exit status 2.  A result that
breaks a limit is a :class:`LimitViolationError` instead (exit status 1).

Which input error a bad value raises:

- :class:`ArgumentError`, for an argument of a call that has the wrong type
  or shape (a string for a number, a list for a Path, a point of three
  coordinates), is not finite, or is a setting of the computation outside
  its documented set or range (a sampling step <= 0, ``n_seg = 0``,
  ``start="rolling"``, ``workers=0``);
- the class of the domain, for a well-formed value of one of its quantities
  that the domain refuses: :class:`GeometryError` (``d1 <= 0``, coinciding
  points, a cusp, an arc length off the path), :class:`LimitsError`,
  :class:`InfeasibleProfileError` (a boundary speed above v_max),
  :class:`TrackError`, :class:`LayoutError`;
- the class of the file (:class:`PathFileError`, :class:`LimitsError`,
  :class:`TrackError`, :class:`LayoutError`), for anything wrong in a file
  read, its types included: the user fixes the file, not a call.

The checks themselves live in :mod:`mintraj.validation`.
"""

from __future__ import annotations


class MintrajError(ValueError):
    """Base class of every input error raised by mintraj."""


class GeometryError(MintrajError):
    """A curve or path cannot be built from the given parameters."""


class ContinuityError(GeometryError):
    """Two path segments do not join with continuous position, heading and curvature."""


class PathFileError(MintrajError):
    """A path file is malformed."""


class LimitsError(MintrajError):
    """A kinematic limit is missing, non-finite or not positive."""


class ArgumentError(MintrajError):
    """An argument has the wrong type, or a value no input may have (NaN)."""


class InfeasibleProfileError(MintrajError):
    """No speed profile satisfies the limits and boundary conditions on this path."""


class NlpUnavailableError(MintrajError, ImportError):
    """CasADi (and with it IPOPT), which ``method="nlp"`` needs, is not installed."""


class TrackError(MintrajError):
    """A racetrack file or corridor is malformed."""


class LayoutError(MintrajError):
    """A warehouse layout is malformed or cannot hold the requested turns."""


class OutputError(MintrajError):
    """An output file cannot be written (missing directory, no permission, full disk)."""


class LimitViolationError(RuntimeError):
    """A computed result breaks a kinematic limit or leaves its corridor.

    Not an input error (not a :class:`MintrajError`): the inputs were valid
    and the method produced something it must not return as an answer.  The
    command line prints the message (what broke, and where) as one sentence
    and exits with status 1.
    """
