"""Whether a computed result may be returned as an answer, and if not, why.

A trajectory that breaks a limit, or a path that leaves its corridor, is not
a slightly worse answer but a wrong one.  The functions here turn the
independent checks (:func:`mintraj.check_trajectory`, the corridor's
clearance) into one sentence that says what broke and where, or None when
the result is good; :func:`require` raises
:class:`~mintraj.errors.LimitViolationError` with that sentence, which the
command line prints before exiting with status 1.
"""

from __future__ import annotations

import os
from os import PathLike

import numpy as np

from .errors import LimitViolationError
from .io import atomic_write

__all__ = [
    "CHECK_DT",
    "INFEASIBLE_MARKER",
    "check_step",
    "limit_violation",
    "racetrack_violation",
    "require",
    "warehouse_violation",
    "write_infeasible_marker",
]

#: Time step of the finite-difference check of a result, s: fine enough to
#: see a limit broken between the profile's knots, whatever step a user
#: exports the trajectory at.
CHECK_DT = 1e-3

#: File written into an output folder whose result is infeasible (kept on request).
INFEASIBLE_MARKER = "INFEASIBLE.txt"

def check_step(duration: float) -> float:
    """The check's time step for a trajectory of `duration` s: `CHECK_DT`, or
    finer on a trajectory so short that 1 ms would give fewer than 16 samples."""
    return min(CHECK_DT, float(duration) / 16.0) if duration > 0 else CHECK_DT


def limit_violation(check, what: str = "the trajectory", traj=None) -> str | None:
    """The sentence saying which limit `check` (a TrajectoryCheck) finds broken, or None.

    Parameters
    ----------
    check : mintraj.verify.TrajectoryCheck
        The largest normalised values and their times.
    what : str
        Names the trajectory in the sentence.
    traj : Trajectory, optional
        The checked trajectory: with it the sentence gives the arc length
        (m) and position of each broken limit besides its time.
    """

    def where(t: float) -> str:
        if traj is None:
            return f"t = {t:.3f} s"
        st = traj.at_time(t, extrapolate="clamp")
        return f"t = {t:.3f} s, s = {st.s:.3f} m, (x, y) = ({st.x:.3f}, {st.y:.3f}) m"

    from .verify import ELLIPSE_TOL, SPEED_TOL

    broken = []
    if not check.speed <= 1.0 + SPEED_TOL:
        broken.append(f"the speed limit (v/v_max = {check.speed:.4f} at {where(check.t_speed)})")
    if not check.accel <= 1.0 + ELLIPSE_TOL:
        broken.append(f"the acceleration limit (ellipse value {check.accel:.4f} "
                      f"at {where(check.t_accel)})")
    if not check.jerk <= 1.0 + ELLIPSE_TOL:
        broken.append(f"the jerk limit (ellipse value {check.jerk:.4f} at {where(check.t_jerk)})")
    if not broken:
        return None
    return (f"{what} breaks " + " and ".join(broken)
            + f" (finite-difference check at {check.dt * 1e3:.3g} ms)")


def racetrack_violation(result) -> str | None:
    """What is wrong with a racetrack run (a RacetrackResult), or None.

    The final path must keep `result.margin` from both edges (the study's
    dense check, ``min_clearance``) and its trajectory must pass the limit
    check.
    """
    what = f"the N_seg={result.n_seg}, N_free={result.n_free} run on track {result.track.name!r}"
    if not result.min_clearance >= result.margin - 1e-9:
        # the study's dense check gives the clearance; the place is where the
        # path, sampled as densely, is closest to an edge
        sp = result.path.sample(0.004)
        k = int(np.argmin(result.track.clearance(sp.points)))
        segment = int(np.searchsorted(np.asarray(result.path.joint_s), sp.s[k], side="right"))
        segment = min(max(segment, 1), len(result.path.segments))
        clearance = float(result.min_clearance)
        gap = result.margin - clearance
        side = "leaves the corridor" if clearance < 0 else "comes too close to the edge"
        return (f"{what} {side}: clearance {clearance:.4f} m against the margin "
                f"{result.margin:g} m ({gap * 1e3:.2f} mm short) at x = {sp.x[k]:.3f} m, "
                f"y = {sp.y[k]:.3f} m (s = {sp.s[k]:.3f} m, segment {segment})")
    return limit_violation(result.check, what, result.trajectory)


def warehouse_violation(result) -> str | None:
    """What is wrong with a warehouse study (a StudyResult), or None: every leg's
    trajectory is checked against its load's limits at `CHECK_DT`."""
    from .verify import check_trajectory

    for (a, b, turn, load), traj in result.legs.items():
        limits = result.layout.loaded if load == "loaded" else result.layout.unloaded
        check = check_trajectory(traj, limits, dt=check_step(traj.duration))
        problem = limit_violation(check, f"the {load} leg {a} -> {b} on path {turn}", traj)
        if problem is not None:
            return problem
    return None


def require(problem: str | None) -> None:
    """Raise :class:`LimitViolationError` with `problem` unless it is None."""
    if problem is not None:
        raise LimitViolationError(problem)


def write_infeasible_marker(out_dir: str | PathLike[str], problem: str) -> str:
    """Write `INFEASIBLE_MARKER` with `problem` into `out_dir`; return its path."""
    path = os.path.join(os.fspath(out_dir), INFEASIBLE_MARKER)
    with atomic_write(path, "w", encoding="utf-8") as fh:
        fh.write("These results are infeasible and were kept on request (--keep-infeasible):\n")
        fh.write(problem + "\n")
    return path
