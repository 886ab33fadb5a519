"""Exceptions raised by mintraj.

Every error a user can cause by bad input is a :class:`MintrajError` (a
``ValueError``), whose message names the offending value.  The command line
turns these into one sentence on stderr and exit status 2.  A result that
breaks a limit is a :class:`LimitViolationError` instead (exit status 1).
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
