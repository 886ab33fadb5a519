"""Sampling steps of the racetrack study, from the motion's own length scales.

A fixed 5 mm step suits a robot at 1.75 m/s and turns of 0.3 m radius; on a
5 km circuit at 80 m/s it gives a million samples per profile.  The steps
here scale with the motion instead:

* the jerk-ramp length at top speed, ``v_max a_t_max / j_t_max`` (the
  distance covered while the tangential acceleration ramps from zero to its
  limit): the speed profile's switches live on this scale;
* the same length at the speed of the tightest turn the corridor allows,
  ``sqrt(a_r_max / kappa_max) a_t_max / j_t_max``, where the motion is
  slowest and its features are shortest.

The final profile's step is the robot's validated 5 mm scaled by the first
length (so at the paper's limits it is exactly 5 mm and Table 1 is
unchanged), and never more than a tenth of the second.  The window searches
use six times that step (3 cm at the paper's limits), the corridor slacks
sample the segments every eight steps (4 cm), and the dense corridor check
of every result stays at 4 mm or finer whatever the track's size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...limits import PAPER_RACETRACK_LIMITS, Limits

__all__ = ["Steps", "motion_steps"]

#: Final profile step at the paper's limits, m (the step Table 1 was validated at).
PAPER_STEP = 0.005
#: Search step / final step (3 cm / 5 mm at the paper's limits).
SEARCH_FACTOR = 6.0
#: Corridor slack point spacing / final step (4 cm / 5 mm).
SLACK_FACTOR = 8.0
#: Dense corridor check of every result, m (at most).
CHECK_SPACING = 0.004
#: Samples per jerk-ramp length in the tightest turn (at least).
TURN_SAMPLES = 10.0


def _ramp_length(limits: Limits, speed: float) -> float:
    return speed * limits.a_t_max / limits.j_t_max


@dataclass(frozen=True)
class Steps:
    """Arc-length steps of one racetrack run, m.

    Attributes
    ----------
    final : float
        Step of the verified profile of the result (and of the refinement).
    search : float
        Step of the window searches' profile.
    slack_spacing : float
        Spacing of the corridor slacks' sample points along a segment's chord.
    check : float
        Spacing of the dense corridor check of the result (<= 4 mm).
    """

    final: float
    search: float
    slack_spacing: float
    check: float = CHECK_SPACING


def motion_steps(limits: Limits, kappa_max: float) -> Steps:
    """Steps for a motion under `limits` on paths whose |curvature| stays below
    `kappa_max` (1/m): see the module notes.

    Parameters
    ----------
    limits : Limits
    kappa_max : float
        Largest |curvature| of the joints, 1/m (> 0).

    Returns
    -------
    Steps
    """
    top = _ramp_length(limits, limits.v_max)
    paper_top = _ramp_length(PAPER_RACETRACK_LIMITS, PAPER_RACETRACK_LIMITS.v_max)
    v_turn = min(limits.v_max, math.sqrt(limits.a_r_max / max(kappa_max, 1e-12)))
    final = min(PAPER_STEP * top / paper_top, _ramp_length(limits, v_turn) / TURN_SAMPLES)
    return Steps(final=final, search=SEARCH_FACTOR * final, slack_spacing=SLACK_FACTOR * final,
                 check=min(CHECK_SPACING, final))
