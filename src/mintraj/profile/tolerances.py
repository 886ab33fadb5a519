"""Every margin between the limits the profile plans with, the limits it
proves, and the limits it publishes; one place, with how they add up.

Published (:func:`mintraj.min_time_profile`): for the exact continuous
motion on the true path, v <= v_max (1 + SPEED_PUBLISHED) and both ellipse
values (sqrt of the sum of squares; 1 = at the limit) <= 1 + ELLIPSE_PUBLISHED.

How the margins add up, on the ellipse values:

    proof on the sampled curvature      PROOF_ELLIPSE     = 5e-4
  + sampled against true curvature      3 * GEOMETRY_SHARE = 3e-4
                                        (a_R, or j_T + both terms of j_R)
  = 8e-4 <= ELLIPSE_PUBLISHED = 1e-3

and on the speed: the proof's PROOF_SPEED = 5e-7 <= SPEED_PUBLISHED = 1e-6
(the curvature does not enter the speed).  The proof accepts a pass whose
squared ellipse bounds are within PROOF_ELLIPSE_SQ = (1 + 5e-4)^2 - 1 ~ 1e-3.

The planning margins below are what make a first pass usually provable:
the greedy pass plans a hair inside the limits (PLAN_*), and the envelope
it follows inside that (ENVELOPE_*) so that rounding can always bring the
pass back under it; neither is part of the guarantee, which rests on the
proof alone.
"""

from __future__ import annotations

# Published guarantee.
SPEED_PUBLISHED = 1e-6
ELLIPSE_PUBLISHED = 1e-3

# What the proof accepts (mintraj.profile._bound): squared ellipse values,
# and v / v_max.
PROOF_ELLIPSE_SQ = 1e-3
PROOF_SPEED = 5e-7

# Share of each limit that the sampled curvature may cost against the true
# curve (mintraj.profile.core.curvature_tolerance).
GEOMETRY_SHARE = 1e-4

# Planning: the greedy pass's limits as shares of the user's.
PLAN_ACCEL = 1.0 - 1e-4
PLAN_JERK = 1.0 - 4e-3
# The envelope (step 1 and the cones) as shares of the planning limits, and
# the relative speed by which a pass may run above it (rounding).
ENVELOPE_ACCEL = 1.0 - 2e-4
ENVELOPE_JERK = 1.0 - 1e-3
ENVELOPE_SPEED = 1e-9

# Sampling at a joint where dkappa/ds jumps (mintraj.profile.core): the
# joint sample keeps the incoming dkappa/ds and a sample JOINT_SPLIT further
# holds the outgoing one; a sample interval shorter than JOINT_INTERVAL is
# such an extra interval (the optimisation stage pins a knot to it).  Far
# below any sampling step, far above JOINT_SPLIT.
JOINT_SPLIT = 1e-6  # m
JOINT_INTERVAL = 1e-4  # m
