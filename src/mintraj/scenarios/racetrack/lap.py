"""Timing a lap: a standing start, or a flying lap of a closed track.

A flying lap is the lap a racer times: the car crosses the start/finish line
at speed, and the state there (speed and tangential acceleration) is the same
at both ends of the lap, and free.  The path must be curvature-continuous
across the line (its last joint is its first); the speed profile is built
with the public profile API as follows.

1. Time the lap followed by a lead-out (the lap's first segments again, at
   least ``v_max^2 / a_t_max`` long: twice the distance needed to brake from
   top speed) from a trial line state ``X = (v, a)`` with a free end, and
   read the state at the end of the lap, ``F(X)``.  The lead-out is there so
   that the lap's end knows the braking that the turns after the line need.
2. Repeat with ``X = F(X)``, starting from rest.  Wherever the profile
   reaches a limit within the lap (a turn where the speed is at the
   curvature's limit, or the speed limit), everything after that point, and
   so ``F(X)``, no longer depends on ``X``: the second pass returns the
   first pass's state and the iteration has converged.  It stops when two
   successive states agree to 1e-9 m/s and 1e-6 m/s^2; a lap where the
   profile never reaches a limit (so that no state repeats) is an error
   after :data:`MAX_PASSES` passes, not a result.
3. The last pass's profile, cut at the line, is the lap: it starts in ``X``
   and ends in ``F(X)``, which agree to the tolerances above, and its limits
   are those of the verified profile it is cut from (and are checked again
   like every result).

(Timing the lap alone with the start and end state both fixed to ``X``
would be simpler, but the profile cannot be asked for that: its backward
pass from a fixed end state at speed is refused on these laps.)

A standing start (from rest; the end state as given) is one profile.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InfeasibleProfileError, MintrajError

__all__ = ["LapTiming", "MAX_PASSES", "flying_lap", "lead_out", "time_lap"]

#: Passes of the line-state iteration before a flying lap is given up.
MAX_PASSES = 4
_V_TOL = 1e-9
_A_TOL = 1e-6

START_MODES = ("flying", "standing")


@dataclass(frozen=True)
class LapTiming:
    """How a lap was timed.

    Attributes
    ----------
    start : {"flying", "standing"}
    v_line, a_line : float
        Speed (m/s) and tangential acceleration (m/s^2) at the start line.
    v_end, a_end : float or None
        State at the end (equal to the start's on a flying lap; None: free).
    passes : int
        Profiles of the line-state iteration (0 for a standing start).
    """

    start: str
    v_line: float
    a_line: float
    v_end: float | None
    a_end: float | None
    passes: int = 0

    def as_dict(self) -> dict:
        return {"start": self.start, "line_speed_m_s": round(self.v_line, 9),
                "line_accel_m_s2": round(self.a_line, 9),
                "end_speed_m_s": None if self.v_end is None else round(self.v_end, 9),
                "end_accel_m_s2": None if self.a_end is None else round(self.a_end, 9),
                "line_state_passes": self.passes}


def _state_at(traj, s: float) -> tuple[float, float]:
    t = float(np.interp(s, np.asarray(traj.s), np.asarray(traj.t)))
    st = traj.at_time(t)
    return float(np.asarray(st.v)), float(np.asarray(st.a_t))


def _line_time(traj, length: float) -> float:
    """The time at which `traj` reaches arc length `length` (bisection, to 1e-13 s)."""
    t_k, s_k = np.asarray(traj.t), np.asarray(traj.s)
    k = int(np.searchsorted(s_k, length))
    lo, hi = float(t_k[max(k - 1, 0)]), float(t_k[min(k, len(t_k) - 1)])
    while hi - lo > 1e-13 * max(1.0, hi):
        mid = 0.5 * (lo + hi)
        if float(np.asarray(traj.at_time(mid).s)) < length:
            lo = mid
        else:
            hi = mid
    return hi


def _cut(whole, lap_path, length: float, limits):
    """`whole` up to the line, as a Trajectory on the lap's path.  Its pieces
    are quintics in time fixed by the knots' (s, v, a), so a knot at the
    line, with the state there, leaves the motion before it unchanged."""
    from ...trajectory import Trajectory

    t_line = _line_time(whole, length)
    st = whole.at_time(t_line)
    t_k = np.asarray(whole.t)
    keep = t_k < t_line
    return Trajectory(lap_path, np.append(t_k[keep], t_line),
                      np.append(np.asarray(whole.s)[keep], length),
                      np.append(np.asarray(whole.v)[keep], float(np.asarray(st.v))),
                      np.append(np.asarray(whole.a_t)[keep], float(np.asarray(st.a_t))), limits)


def lead_out(segments, limits) -> list:
    """The lap's first segments, at least ``v_max^2 / a_t_max`` long (or the whole lap)."""
    need = limits.v_max ** 2 / limits.a_t_max
    out, total = [], 0.0
    for sg in segments:
        out.append(sg)
        total += float(sg.length)
        if total >= need:
            break
    return out


def flying_lap(segments, limits, *, ds: float, v0: float = 0.0, a0: float = 0.0,
               polish: bool | None = False):
    """The flying lap of a closed lap (steps 1-3 of the module notes).

    Parameters
    ----------
    segments : sequence of curves
        The lap, C2 across the line (its end state is its start state).
    limits : Limits
    ds : float
        Profile step, m.
    v0, a0 : float
        First trial state, m/s and m/s^2.
    polish : bool or None
        The profile's optimisation stage (see :func:`mintraj.min_time_profile`).

    Returns
    -------
    lap : Trajectory
        The lap's motion (on the lap's own path).
    whole : Trajectory
        The last pass's profile over lap and lead-out.
    passes : int

    Raises
    ------
    InfeasibleProfileError
        When the state does not repeat within :data:`MAX_PASSES` passes.
    """
    from ...geometry import Path
    from ...profile import min_time_profile

    lap = list(segments)
    lap_path = Path(lap, check=False)
    whole_path = Path(lap + lead_out(lap, limits), check=False)
    length = float(lap_path.length)
    v, a = float(v0), float(a0)
    for k in range(1, MAX_PASSES + 1):
        whole = min_time_profile(whole_path, limits, v_start=v, a_start=a, v_end=None,
                                 a_end=None, ds=ds, polish=polish)
        v1, a1 = _state_at(whole, length)
        if abs(v1 - v) <= _V_TOL and abs(a1 - a) <= _A_TOL:
            return _cut(whole, lap_path, length, limits), whole, k
        v, a = v1, a1
    raise InfeasibleProfileError(
        f"the flying lap's line state did not repeat after {MAX_PASSES} passes "
        f"(last change {abs(v1 - v):.3g} m/s): the profile never reaches a limit on this lap")


def time_lap(segments, limits, *, start: str, ds: float, v_end: float | None = 0.0,
             polish: bool | None = None, closed: bool = False):
    """One verified profile over a lap (see the module notes).

    Parameters
    ----------
    segments : sequence of curves
    limits : Limits
    start : {"flying", "standing"}
        "flying" needs a closed lap (`closed`), C2 across the line.
    ds : float
        Profile step, m.
    v_end : float or None
        End speed of a standing start (m/s, at zero acceleration; None: free).
    polish : bool or None
        As :func:`mintraj.min_time_profile`.
    closed : bool
        Whether the lap ends where it starts.

    Returns
    -------
    trajectory, LapTiming
    """
    from ...geometry import Path
    from ...profile import min_time_profile

    if start not in START_MODES:
        raise MintrajError(f"start must be 'flying' or 'standing', got {start!r}")
    path = Path(list(segments), check=True)
    if start == "standing":
        a_end = None if v_end is None else 0.0
        traj = min_time_profile(path, limits, v_start=0.0, a_start=0.0, v_end=v_end,
                                a_end=a_end, ds=ds, polish=polish)
        return traj, LapTiming("standing", 0.0, 0.0, v_end, a_end)
    if not closed:
        raise MintrajError("a flying lap needs a closed track (an open one has no line to cross twice)")
    first, last = path.segments[0], path.segments[-1]
    gap = float(np.hypot(*(np.asarray(first.control_points)[0] - np.asarray(last.control_points)[-1])))
    if gap > 1e-9 or not math.isclose(first.start_curvature, last.end_curvature, abs_tol=1e-9):
        raise MintrajError(
            f"a flying lap's path must be C2 across the line (gap {gap:.3g} m, curvature "
            f"{last.end_curvature:.6g} -> {first.start_curvature:.6g} 1/m)")
    t0, t1 = np.asarray(first.curve(0.0, 1)), np.asarray(last.curve(1.0, 1))
    cross = float(t0[0] * t1[1] - t0[1] * t1[0]) / float(np.hypot(*t0) * np.hypot(*t1))
    if abs(cross) > 1e-9 or float(t0 @ t1) <= 0.0:
        raise MintrajError("a flying lap's path must keep its heading across the line")
    traj, _, passes = flying_lap(path.segments, limits, ds=ds, polish=polish)
    v0, a0 = float(traj.v[0]), float(traj.a_t[0])
    v1, a1 = float(traj.v[-1]), float(traj.a_t[-1])
    return traj, LapTiming("flying", v0, a0, v1, a1, passes)
