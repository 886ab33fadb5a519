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


def full_function():
    """mintraj.min_time_profile (or mintraj.profile.min_time_profile before it is exported)."""
    try:
        import mintraj
    except ImportError:
        return None
    fn = getattr(mintraj, "min_time_profile", None)
    if fn is None:
        try:
            from mintraj.profile import min_time_profile as fn
        except ImportError:
            return None
    return fn


def travel_time_function():
    try:
        from mintraj.profile import travel_time
    except ImportError:
        return None
    return travel_time


def missing_full(case: Case) -> str | None:
    """Why the full profile cannot run on this case, or None."""
    import importlib.util

    if importlib.util.find_spec("mintraj") is None:  # pragma: no cover - src/ not on the path
        return "mintraj not importable"
    if full_function() is None:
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
    for name in ("accel_limited_speed", "speed_accel_profile", "step1_profile"):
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
    if hasattr(rep, "as_dict"):
        d = rep.as_dict()
        fields = [f"{k} {v:.4f}" for k, v in d.items() if k.startswith("max_")]
    else:
        fields = [repr(rep)]
    return ("mintraj.verify.check_trajectory (finite differences of x(t), y(t), dt = 1 ms): "
            + ", ".join(fields))


def prepare_full(case: Case, lim: BenchLimits, verify: bool = True) -> Prepared:
    min_time_profile = full_function()
    mlim = limits(lim)
    path = case.sampled

    def run() -> Outcome:
        traj = min_time_profile(path, mlim)
        ts, tv = np.asarray(traj.s), np.asarray(traj.v)
        v = np.interp(case.s, ts, tv)
        return Outcome(float(traj.duration), v, jerk_limited=True, note="",
                       knots=(np.asarray(traj.t), ts, tv, np.asarray(traj.a_t)))

    def run_with_note() -> Outcome:
        out = run()
        if verify:
            traj = min_time_profile(path, mlim)
            out.note = _verify_note(traj, mlim)
        return out

    return Prepared(run, f"mintraj {version()} min_time_profile",
                    "exact limits: v_max, acceleration ellipse, jerk ellipse (paper eq. 2)",
                    quality=run_with_note)


def prepare_travel_time(case: Case, lim: BenchLimits) -> Prepared:
    """mintraj.profile.travel_time with polish=None: the same profile as
    min_time_profile's default, duration only (optimisers call it with its
    own default, polish=False: the two-step profile)."""
    fn = travel_time_function()
    mlim = limits(lim)
    path = case.sampled

    def run() -> Outcome:
        return Outcome(float(fn(path, mlim, polish=None)), None, jerk_limited=True)

    return Prepared(run, f"mintraj {version()} travel_time",
                    "same problem as min_time_profile, returns only the duration")


def prepare_step1(case: Case, lim: BenchLimits) -> Prepared:
    """Step 1 alone. mintraj's step 1 also applies the steady-state jerk speed
    limit, so pass very large jerk limits in `lim` to compare with jerk-free peers."""
    fn = step1_function()
    mlim = limits(lim)
    path = case.sampled

    def run() -> Outcome:
        res = fn(path, mlim)  # an AccelLimitedSpeed: s, v at the samples, duration
        v = np.interp(case.s, np.asarray(res.s), np.asarray(res.v))
        return Outcome(float(res.duration), v, jerk_limited=False)

    return Prepared(run, f"mintraj {version()} {fn.__name__} (step 1)",
                    f"exact limits: v_max, acceleration ellipse; jerk limits set to "
                    f"{lim.j_r_max:g} (step 1 applies only the steady-state jerk speed limit)")
