"""What the speed profile did to produce a trajectory (``Trajectory.info``)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ProfileInfo"]


@dataclass(frozen=True)
class ProfileInfo:
    """Diagnostics of one :func:`mintraj.min_time_profile` call.

    Attributes
    ----------
    method : str
        ``"fast"`` or ``"nlp"``.
    samples : int
        Arc-length samples the profile was planned on.
    added_samples : int
        Samples the path's sampling added where its Hermite curvature missed
        the curve (a coarse `ds`, a sharp curve); 0 for samples given as a
        SampledPath from elsewhere.
    passes : int
        Greedy passes of the two-step algorithm (1 when the first is proven
        within the limits).
    repairs : int
        Passes that followed a pass whose bound exceeded a limit (the limit
        curve lowered there).
    recoveries : int
        Passes that followed a pass that gave up (stalled, missed the end).
    relax_passes : int
        Passes spent making repair dents shallower.
    polish_ran, polish_kept : bool
        Whether the optimisation stage ran, and whether its result (proven
        like the two-step one, and faster) was kept.
    polish_iterations : int
        Interior-point iterations of the optimisation stage (0 if it did not run).
    bound_speed, bound_accel, bound_jerk : float
        The proof's upper bounds over the whole continuous motion of
        ``v / v_max`` and of the acceleration- and jerk-ellipse values
        (``sqrt((a_R/a_r_max)^2 + (a_T/a_t_max)^2)`` and the same for jerk;
        1 = at the limit).  NaN for the NLP, which is checked by sampling.
    """

    method: str
    samples: int
    added_samples: int = 0
    passes: int = 0
    repairs: int = 0
    recoveries: int = 0
    relax_passes: int = 0
    polish_ran: bool = False
    polish_kept: bool = False
    polish_iterations: int = 0
    bound_speed: float = float("nan")
    bound_accel: float = float("nan")
    bound_jerk: float = float("nan")


class Counts:
    """Mutable tallies of one profile computation (turned into a ProfileInfo)."""

    def __init__(self) -> None:
        self.passes = 0
        self.repairs = 0
        self.recoveries = 0
        self.relax_passes = 0
        self.polish_ran = False
        self.polish_kept = False
        self.polish_iterations = 0
        self.bounds = (float("nan"), float("nan"), float("nan"))

    def info(self, method: str, samples: int, added_samples: int) -> ProfileInfo:
        speed, accel, jerk = self.bounds
        return ProfileInfo(
            method=method, samples=samples, added_samples=added_samples,
            passes=self.passes, repairs=self.repairs, recoveries=self.recoveries,
            relax_passes=self.relax_passes, polish_ran=self.polish_ran,
            polish_kept=self.polish_kept, polish_iterations=self.polish_iterations,
            bound_speed=speed, bound_accel=accel, bound_jerk=jerk,
        )
