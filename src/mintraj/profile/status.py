"""How a greedy pass of the speed profile ends, and the error each failure becomes.

The compiled passes (:mod:`mintraj.profile._kernels`) return one of these
integer codes; :func:`failure` turns a failed one into the sentence the user
reads, with the values involved.  The codes are defined here only, with
those of the braking test the passes run at every switch.
"""

from __future__ import annotations

import numpy as np

from ..errors import InfeasibleProfileError, MintrajError

__all__ = [
    "OK", "ERR_CAPACITY", "ERR_START", "ERR_END", "ERR_STALL", "ERR_STUCK",
    "ERR_V_START", "ERR_V_END", "ERR_END_CONE", "BRAKE_UNDER", "BRAKE_OVER", "BRAKE_ON_CONE",
    "BRAKE_AT_END", "BRAKE_STOPPED", "BRAKE_GOES_ON", "BRAKE_NO_ROOM", "FAILURES", "failure",
]

OK = 0
ERR_CAPACITY = 1  # the knot buffer is full (an internal error, never the user's)
ERR_START = 2  # the start state cannot stay under the envelope
ERR_END = 3  # the end condition was not met
ERR_STALL = 4  # speed fell to zero in the interior
ERR_STUCK = 5  # no progress (numerical trouble)
ERR_V_START = 6  # v_start cannot be braked for the curvature/end ahead (step 1)
ERR_V_END = 7  # v_end cannot be reached (step 1)
ERR_END_CONE = 8  # the end state cannot be reached backwards

# How the greedy's braking test (the braking manoeuvre simulated from a
# state, kernels' _brake) ends.  Only BRAKE_OVER fails the test.
BRAKE_UNDER = 0  # the acceleration reached the threshold under the envelope
BRAKE_OVER = 1  # the manoeuvre crossed the envelope, the end cone or a ceiling
BRAKE_ON_CONE = 2  # it reached the end cone tangentially (the pass splices there)
BRAKE_AT_END = 3  # it reached the end of the path
BRAKE_STOPPED = 4  # the speed reaches zero first (braking far too early)
BRAKE_GOES_ON = 5  # (of one piece of it) the manoeuvre goes on after the piece
BRAKE_NO_ROOM = -1  # a committed manoeuvre filled the knot buffer

# What each failure means to the user; the fields are filled in by failure().
FAILURES = {
    ERR_V_START: "v_start = {v_start!r} m/s cannot be braked down in time for the end "
                 "condition or the curvature ahead on this {L:.6g} m path",
    ERR_V_END: "v_end = {v_end!r} m/s cannot be reached on this {L:.6g} m path from "
               "v_start = {v_start!r} m/s within the limits",
    ERR_END_CONE: "the end condition {end} cannot be met on this {L:.6g} m path within "
                  "the limits",
    ERR_START: "from v_start = {v_start!r} m/s, a_start = {a_start!r} m/s^2 the limits "
               "cannot be kept: the path is too short to brake for the end condition or "
               "the curvature ahead",
    ERR_END: "the end condition {end} cannot be met on this {L:.6g} m path from "
             "v_start = {v_start!r} m/s (too short to brake or to reach it with the jerk "
             "limits)",
    ERR_STALL: "the speed falls to zero at s = {s_last:.6g} m; the limits cannot be kept "
               "beyond it",
    ERR_STUCK: "the speed profile makes no progress near s = {s_last:.6g} m (the limits "
               "leave no room to follow the path there at the sampling used; a finer ds "
               "may help)",
}


def failure(status: int, last: int, s: np.ndarray, v_start: float, a_start: float,
            v_end: float | None, a_end: float | None) -> MintrajError:
    """The error for a pass that ended with `status`.

    Parameters
    ----------
    status : int
        The pass's status code (not :data:`OK`).
    last : int
        The last sample the pass reached.
    s : ndarray, shape (n,)
        The samples' arc lengths, m.
    v_start, a_start : float
        The start state, m/s and m/s^2.
    v_end, a_end : float or None
        The end state asked for (None: free).

    Returns
    -------
    MintrajError
        An :class:`InfeasibleProfileError` naming the values for a failure of
        the problem; a plain :class:`MintrajError` ("internal error") for a
        code that is not a failure of the problem (OK, ERR_CAPACITY or unknown).
    """
    message = FAILURES.get(status)
    if message is None:
        return MintrajError(f"internal error: speed profile status {status}")
    if v_end is None:
        end = "(free end)"
    elif a_end is None:
        end = f"v_end = {v_end!r} m/s (free acceleration)"
    else:
        end = f"v_end = {v_end!r} m/s, a_end = {a_end!r} m/s^2"
    return InfeasibleProfileError(message.format(
        v_start=v_start, a_start=a_start, v_end=v_end, end=end, L=float(s[-1]),
        s_last=float(s[min(last, s.shape[0] - 1)])))
