"""trajectory-planning-helpers (TUM FTM): calc_vel_profile, forward/backward on a ggv diagram.

Mapping: a constant ggv diagram [v, ax_max, ay_max] = [*, a_Tmax, a_Rmax] over
0..v_max+1 m/s, ax_max_machines = a_Tmax, dyn_model_exp = 2.0, drag 0, mass 1 kg:
TPH then uses a_x,avail = a_Tmax sqrt(1 - (a_y/a_Rmax)^2), which is exactly the
elliptic acceleration limit (no polygon), and v <= v_max. Unclosed path from rest
to rest. TPH integrates with the acceleration available at the start of each
element (an explicit step), so its profile can exceed the ellipse slightly at
element ends; the common grid check shows by how much. No jerk limit exists in TPH.
"""

from __future__ import annotations

import numpy as np

from .base import Outcome, Prepared, trapezoid_time
from .case import BenchLimits, Case


def version() -> str:
    from importlib.metadata import version as v

    return v("trajectory-planning-helpers")


def prepare(case: Case, lim: BenchLimits) -> Prepared:
    from trajectory_planning_helpers.calc_vel_profile import calc_vel_profile

    s = case.s
    kappa = case.kappa
    el_lengths = np.diff(s)
    v_top = lim.v_max + 1.0
    ggv = np.array([[0.0, lim.a_t_max, lim.a_r_max], [v_top, lim.a_t_max, lim.a_r_max]])
    ax_machines = np.array([[0.0, lim.a_t_max], [v_top, lim.a_t_max]])

    def run() -> Outcome:
        v = calc_vel_profile(ax_max_machines=ax_machines, kappa=kappa, el_lengths=el_lengths,
                             closed=False, drag_coeff=0.0, m_veh=1.0, ggv=ggv,
                             v_max=lim.v_max, dyn_model_exp=2.0, v_start=0.0, v_end=0.0)
        return Outcome(trapezoid_time(s, v), v, jerk_limited=False)

    return Prepared(run, f"TPH {version()} calc_vel_profile",
                    "ggv [a_Tmax, a_Rmax] constant, dyn_model_exp=2 (exact ellipse), "
                    "drag 0; v <= v_max; no jerk limit")
