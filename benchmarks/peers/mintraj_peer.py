"""mintraj itself: the full jerk-limited profile and the speed-and-acceleration profile (step 1).

Both take the case's mintraj SampledPath as it is (no resampling), from rest to rest.
"""

from __future__ import annotations

import numpy as np

from .base import Outcome, Prepared
from .case import BenchLimits, Case


def version() -> str:
    import mintraj

    return mintraj.__version__


def limits(lim: BenchLimits):
    import mintraj

    return mintraj.Limits(v_max=lim.v_max, a_r_max=lim.a_r_max, a_t_max=lim.a_t_max,
                          j_r_max=lim.j_r_max, j_t_max=lim.j_t_max)


def missing_full(case: Case) -> str | None:
    """Why the full profile cannot run on this case, or None."""
    try:
        import mintraj
    except ImportError as exc:  # pragma: no cover - src/ not on the path
        return f"mintraj not importable ({exc})"
    if not hasattr(mintraj, "min_time_profile"):
        return "mintraj.min_time_profile does not exist yet"
    if case.sampled is None:
        return "case has no mintraj SampledPath (mintraj.geometry missing)"
    return None


def step1_function():
    """The public speed-and-acceleration-only profile function, or None."""
    try:
        import mintraj.profile as mp
    except ImportError:
        return None
    for name in ("speed_accel_profile", "step1_profile", "accel_limited_profile"):
        fn = getattr(mp, name, None)
        if callable(fn):
            return fn
    return None


def missing_step1(case: Case) -> str | None:
    reason = missing_full(case)
    if reason:
        return reason
    if step1_function() is None:
        return "no public step-1 (speed and acceleration only) function in mintraj.profile yet"
    return None


def _verify_note(traj, mlim) -> str:
    try:
        from mintraj.verify import check_trajectory
    except ImportError:
        return ""
    try:
        rep = check_trajectory(traj, mlim)
    except Exception as exc:  # a failing check is itself a finding worth printing
        return f"mintraj.verify failed: {exc}"
    fields = []
    for attr in ("max_speed", "max_accel", "max_jerk", "speed", "accel", "jerk"):
        if hasattr(rep, attr):
            fields.append(f"{attr}={float(getattr(rep, attr)):.4f}")
    return "mintraj.verify: " + (", ".join(fields) if fields else repr(rep))


def prepare_full(case: Case, lim: BenchLimits, verify: bool = True) -> Prepared:
    import mintraj

    mlim = limits(lim)
    path = case.sampled

    def run() -> Outcome:
        traj = mintraj.min_time_profile(path, mlim)
        ts = np.asarray(traj.s)
        v = np.interp(case.s, ts, np.asarray(traj.v))
        a_t = np.interp(case.s, ts, np.asarray(traj.a_t))
        return Outcome(float(traj.duration), v, jerk_limited=True, note="", a_t=a_t)

    def run_with_note() -> Outcome:
        out = run()
        if verify:
            traj = mintraj.min_time_profile(path, mlim)
            out.note = _verify_note(traj, mlim)
        return out

    return Prepared(run, f"mintraj {version()} min_time_profile",
                    "exact limits: v_max, acceleration ellipse, jerk ellipse (paper eq. 2)",
                    quality=run_with_note)


def prepare_step1(case: Case, lim: BenchLimits) -> Prepared:
    fn = step1_function()
    mlim = limits(lim)
    path = case.sampled

    def run() -> Outcome:
        res = fn(path, mlim)
        # A Trajectory (duration, s, v) or arrays; accept both shapes of the API.
        if hasattr(res, "duration"):
            v = np.interp(case.s, np.asarray(res.s), np.asarray(res.v))
            return Outcome(float(res.duration), v, jerk_limited=False)
        v = np.asarray(res, dtype=np.float64)
        from .base import trapezoid_time

        return Outcome(trapezoid_time(case.s, v), v, jerk_limited=False)

    return Prepared(run, f"mintraj {version()} {fn.__name__} (step 1)",
                    "exact limits: v_max, acceleration ellipse; no jerk limit")
