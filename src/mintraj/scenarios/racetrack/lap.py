"""Timing a lap: a standing start, or a flying lap of a closed track.

A flying lap is the lap a racer times: the car crosses the start/finish line
at speed, and the state there (speed and tangential acceleration) is the same
at both ends of the lap, and free.  The path must be curvature-continuous
across the line (its last joint is its first); the speed profile is built
with the public profile API as follows.

1. Time a lead-in (a whole lap, after the lap's last segments at least
   ``v_max^2 / a_t_max`` long: twice the distance needed to reach or leave
   top speed), the lap and a lead-out (its first segments again, that long)
   as one path, from rest with a free end, with the two-step profile (its
   passes are local; the optimisation stage is not, see :func:`flying_lap`).
2. Wherever the profile reaches a limit within the lead-in (a turn where
   the speed is at the curvature's limit, or the speed limit), everything
   after that point no longer depends on the rest start.  A minimum-time
   lap meets a limit somewhere, so a whole lap of lead-in, entered at a
   speed the profile can have reached anything from, holds such a point (a
   lead-in of the distance alone missed it on a loop whose last 4 m before
   the line bind nowhere).  The lead-out
   lets the lap's end brake for the turns after the line.  The motion on the
   lap is then periodic: the states at its two ends agree, and this is
   checked (to 1e-5 v_max and 1e-3 a_t_max); a lap where they do not (the
   profile never reached a limit in the lead-in) is an error, not a result.
3. The profile cut at the two crossings of the line, shifted to start at
   t = 0, is the lap.  Its pieces are quintics in time fixed by the knots'
   (s, v, a), so adding knots at the cuts leaves the motion unchanged, and
   its limits are those of the verified profile it is cut from (checked
   again like every result).

Timing the lap alone with its start and end state fixed would need the
line state first, and the profile refuses fixed end states at speed on these
laps ("v_end cannot be reached") and some start states at speed (a braking
start at 52 m/s on a full-size circuit), so the lap is timed from rest.

A standing start (from rest; the end state as given) is one profile.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ArgumentError, GeometryError, InfeasibleProfileError, TrackError

__all__ = ["LapTiming", "flying_lap", "lead_in", "lead_out", "time_lap"]

#: Periodicity tolerances, as fractions of v_max and a_t_max.
_V_TOL = 1e-5
_A_TOL = 1e-3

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
    """

    start: str
    v_line: float
    a_line: float
    v_end: float | None
    a_end: float | None

    def as_dict(self) -> dict:
        return {"start": self.start, "line_speed_m_s": round(self.v_line, 9),
                "line_accel_m_s2": round(self.a_line, 9),
                "end_speed_m_s": None if self.v_end is None else round(self.v_end, 9),
                "end_accel_m_s2": None if self.a_end is None else round(self.a_end, 9)}


def _piece(whole, path, s_a: float, s_b: float, limits):
    """`whole` between arc lengths `s_a` and `s_b`, shifted to start at t = 0
    and s = 0, as a Trajectory on `path`."""
    from ...trajectory import Trajectory

    t_a, t_b = whole.time_at_arc_length(s_a), whole.time_at_arc_length(s_b)
    st_a, st_b = whole.at_time(t_a), whole.at_time(t_b)
    t_k, s_k = np.asarray(whole.t), np.asarray(whole.s)
    keep = (t_k > t_a) & (t_k < t_b)

    def col(arr, a, b):
        return np.concatenate([[a], np.asarray(arr)[keep], [b]])

    t = col(t_k, t_a, t_b) - t_a
    s = np.clip(col(s_k, s_a, s_b) - s_a, 0.0, s_b - s_a)
    v = col(whole.v, float(np.asarray(st_a.v)), float(np.asarray(st_b.v)))
    a = col(whole.a_t, float(np.asarray(st_a.a_t)), float(np.asarray(st_b.a_t)))
    return Trajectory(path, t, s, v, a, limits)


def _reach(segments, limits, reverse: bool) -> list:
    need = limits.v_max ** 2 / limits.a_t_max
    seq = list(segments)[::-1] if reverse else list(segments)
    out, total = [], 0.0
    for sg in seq:
        out.append(sg)
        total += float(sg.length)
        if total >= need:
            break
    return out[::-1] if reverse else out


def lead_out(segments, limits) -> list:
    """The lap's first segments, at least ``v_max^2 / a_t_max`` long (or the whole lap)."""
    return _reach(segments, limits, reverse=False)


def lead_in(segments, limits) -> list:
    """The lap's last segments, at least ``v_max^2 / a_t_max`` long (or the whole lap)."""
    return _reach(segments, limits, reverse=True)


def flying_lap(segments, limits, *, ds: float):
    """The flying lap of a closed lap (see the module notes).

    The profile is the two-step profile (``polish=False``).  Its passes are
    local, which the lap's periodicity rests on: once a pass meets a limit
    in the lead-in, nothing after it depends on the rest start.  The
    optimisation stage optimises the whole lead-in, lap and lead-out from
    rest, so it moves the line state of the lap's two ends apart (by about
    3e-5 v_max on a 24 m loop).

    Parameters
    ----------
    segments : sequence of curves
        The lap, C2 across the line (its end state is its start state).
    limits : Limits
    ds : float
        Profile step, m.

    Returns
    -------
    lap : Trajectory
        The lap's motion (on the lap's own path).
    whole : Trajectory
        The profile over lead-in, lap and lead-out.
    s_line : float
        Arc length of the first crossing of the line along `whole`, m.

    Raises
    ------
    InfeasibleProfileError
        When the states at the two crossings of the line do not agree.
    """
    from ...geometry import Path
    from ...profile import min_time_profile

    lap = list(segments)
    lap_path = Path(lap, check=False)
    before = lead_in(lap, limits) + lap
    whole_path = Path(before + lap + lead_out(lap, limits), check=False)
    s_a = float(sum(float(sg.length) for sg in before))
    s_b = s_a + float(lap_path.length)
    whole = min_time_profile(whole_path, limits, v_start=0.0, a_start=0.0, v_end=None,
                             a_end=None, ds=ds, polish=False)
    traj = _piece(whole, lap_path, s_a, s_b, limits)
    dv = abs(float(traj.v[-1]) - float(traj.v[0]))
    da = abs(float(traj.a_t[-1]) - float(traj.a_t[0]))
    if dv > _V_TOL * limits.v_max or da > _A_TOL * limits.a_t_max:
        raise InfeasibleProfileError(
            f"the flying lap's line state is not periodic (speed {float(traj.v[0]):.6g} -> "
            f"{float(traj.v[-1]):.6g} m/s, acceleration {float(traj.a_t[0]):.6g} -> "
            f"{float(traj.a_t[-1]):.6g} m/s^2): the profile never reaches a limit in the "
            f"{s_a:.4g} m before the line")
    return traj, whole, s_a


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
        As :func:`mintraj.min_time_profile`, for a standing start; a flying
        lap is always the two-step profile (see :func:`flying_lap`).
    closed : bool
        Whether the lap ends where it starts.

    Returns
    -------
    trajectory, LapTiming
    """
    from ...geometry import Path
    from ...profile import min_time_profile

    if start not in START_MODES:
        raise ArgumentError(f"start must be 'flying' or 'standing', got {start!r}")
    path = Path(list(segments), check=True)
    if start == "standing":
        a_end = None if v_end is None else 0.0
        traj = min_time_profile(path, limits, v_start=0.0, a_start=0.0, v_end=v_end,
                                a_end=a_end, ds=ds, polish=polish)
        return traj, LapTiming("standing", 0.0, 0.0, v_end, a_end)
    if not closed:
        raise TrackError("a flying lap needs a closed track (an open one has no line to cross twice)")
    first, last = path.segments[0], path.segments[-1]
    gap = float(np.hypot(*(np.asarray(first.control_points)[0] - np.asarray(last.control_points)[-1])))
    if gap > 1e-9 or not math.isclose(first.start_curvature, last.end_curvature, abs_tol=1e-9):
        raise GeometryError(
            f"a flying lap's path must be C2 across the line (gap {gap:.3g} m, curvature "
            f"{last.end_curvature:.6g} -> {first.start_curvature:.6g} 1/m)")
    t0, t1 = np.asarray(first.curve(0.0, 1)), np.asarray(last.curve(1.0, 1))
    cross = float(t0[0] * t1[1] - t0[1] * t1[0]) / float(np.hypot(*t0) * np.hypot(*t1))
    if abs(cross) > 1e-9 or float(t0 @ t1) <= 0.0:
        raise GeometryError("a flying lap's path must keep its heading across the line")
    traj, _, _ = flying_lap(path.segments, limits, ds=ds)
    v0, a0 = float(traj.v[0]), float(traj.a_t[0])
    v1, a1 = float(traj.v[-1]), float(traj.a_t[-1])
    return traj, LapTiming("flying", v0, a0, v1, a1)
