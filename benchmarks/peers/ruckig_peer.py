"""Ruckig: the exact time-optimal jerk-limited 1-D motion (a straight line, kappa = 0).

Mapping: on a line a_R = j_R = 0, so mintraj's limits reduce to |v| <= v_max,
|a_T| <= a_Tmax, |j_T| <= j_Tmax: Ruckig's max_velocity, max_acceleration,
max_jerk, from rest to rest over the line's length. This is the optimum, not an
approximation: mintraj's line duration can only be longer (or equal).
"""

from __future__ import annotations

from .base import Outcome, Prepared
from .case import BenchLimits, Case


def version() -> str:
    from importlib.metadata import version as v

    return v("ruckig")


def prepare(case: Case, lim: BenchLimits) -> Prepared:
    import ruckig

    if not case.is_line:
        raise ValueError("Ruckig is a 1-D oracle: straight lines only")
    length = case.length

    def run() -> Outcome:
        otg = ruckig.Ruckig(1)
        inp = ruckig.InputParameter(1)
        inp.current_position = [0.0]
        inp.current_velocity = [0.0]
        inp.current_acceleration = [0.0]
        inp.target_position = [length]
        inp.target_velocity = [0.0]
        inp.target_acceleration = [0.0]
        inp.max_velocity = [lim.v_max]
        inp.max_acceleration = [lim.a_t_max]
        inp.max_jerk = [lim.j_t_max]
        traj = ruckig.Trajectory(1)
        result = otg.calculate(inp, traj)
        if result != ruckig.Result.Working and result != ruckig.Result.Finished:
            raise RuntimeError(f"ruckig failed: {result}")
        return Outcome(float(traj.duration), None, jerk_limited=True)

    return Prepared(run, f"Ruckig {version()} (1-D, exact)",
                    "max_velocity = v_max, max_acceleration = a_Tmax, max_jerk = j_Tmax "
                    "(a_R = j_R = 0 on a line)")
