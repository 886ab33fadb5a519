"""The profile's public entry points agree on what they accept and return.

Boundary conditions go through one validator
(:class:`mintraj.profile.BoundaryConditions`), wrong argument types are
ArgumentErrors naming the value, and a Trajectory's ``path`` is the Path it
follows whichever method made it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mintraj import (
    ArgumentError, InfeasibleProfileError, Limits, Line, Path, SampledPath, min_time_profile,
    travel_time,
)
from mintraj.optimize.travel_time import TravelTimeProblem
from mintraj.profile import AccelLimitedSpeed, BoundaryConditions, accel_limited_speed
from mintraj.profile.nlp import solve_nlp_knots
from mintraj.profile.search import search_travel_time

from _profile_paths import quarter_turn

PAPER = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)
LINE = Path([Line((0.0, 0.0), (0.5, 0.0))])  # too short to reach v_max from rest


# ------------------------------------------------------- boundary conditions
def test_free_end_frees_speed_and_acceleration():
    assert BoundaryConditions(v_end=None).as_tuple() == (0.0, 0.0, None, None)
    assert BoundaryConditions(v_end=None).free_end
    assert BoundaryConditions(v_end=1.0).as_tuple() == (0.0, 0.0, 1.0, 0.0)
    assert BoundaryConditions(v_end=1.0, a_end=None).as_tuple() == (0.0, 0.0, 1.0, None)
    with pytest.raises(ArgumentError, match="a_end = 0.5 m/s.2 needs a v_end"):
        BoundaryConditions(v_end=None, a_end=0.5)


def test_a_free_end_ends_still_accelerating():
    """On a line too short to reach v_max, the fastest motion with a free end
    accelerates until the end: both speed and acceleration are free there."""
    traj = min_time_profile(LINE, PAPER, v_end=None)
    assert traj.a_t[-1] > 0.5 * PAPER.a_t_max
    assert 0.0 < traj.v[-1] < PAPER.v_max
    assert travel_time(LINE, PAPER, v_end=None) == traj.duration


@pytest.mark.parametrize("name, value, message", [
    ("v_start", "1.0", "v_start must be a number, got '1.0'"),
    ("a_start", None, "a_start must be a number, got None"),
    ("v_end", [0.0], r"v_end must be a number or None, got \[0.0\]"),
    ("a_end", True, "a_end must be a number or None, got True"),
    ("v_start", math.nan, "v_start must be finite, got nan"),
])
def test_every_entry_point_rejects_a_bad_boundary_value_alike(name, value, message):
    path = quarter_turn()
    kw = {name: value}
    calls = [
        lambda: BoundaryConditions(**kw),
        lambda: min_time_profile(path, PAPER, **kw),
        lambda: travel_time(path, PAPER, **kw),
        lambda: search_travel_time(path, PAPER, **kw),
        lambda: solve_nlp_knots(path.sample(0.01), PAPER, **kw),
        lambda: TravelTimeProblem(build=lambda x: path, limits=PAPER, **kw),
    ]
    if name in ("v_start", "v_end"):
        calls.append(lambda: accel_limited_speed(path, PAPER, **kw))
    for call in calls:
        with pytest.raises(ArgumentError, match=message):
            call()


def test_boundary_values_beyond_the_limits_are_infeasible_everywhere():
    path = quarter_turn()
    for call in (min_time_profile, travel_time, search_travel_time, accel_limited_speed):
        with pytest.raises(InfeasibleProfileError, match="v_start = 2.0 m/s is above v_max"):
            call(path, PAPER, v_start=2.0)
        with pytest.raises(InfeasibleProfileError, match="negative"):
            call(path, PAPER, v_end=-0.1)


def test_the_optimizers_problem_holds_the_validated_values():
    prob = TravelTimeProblem(build=lambda x: LINE, limits=PAPER, v_start=np.float64(0.5),
                             v_end=1, a_end=None)
    assert (prob.v_start, prob.a_start, prob.v_end, prob.a_end) == (0.5, 0.0, 1.0, None)
    assert type(prob.v_start) is float and type(prob.v_end) is float


# ------------------------------------------------------------ argument types
@pytest.mark.parametrize("bad", [object(), "path.json", np.zeros((10, 2)), Line((0, 0), (1, 0))])
def test_a_path_of_another_type_is_an_argument_error_saying_what_is_accepted(bad):
    for call in (min_time_profile, travel_time, search_travel_time, accel_limited_speed):
        with pytest.raises(ArgumentError, match=rf"Path .*or a SampledPath.*got {type(bad).__name__}"):
            call(bad, PAPER)


def test_limits_of_another_type_are_an_argument_error():
    for call in (min_time_profile, travel_time, search_travel_time, accel_limited_speed):
        with pytest.raises(ArgumentError, match="limits must be a mintraj.Limits, got dict"):
            call(LINE, PAPER.as_dict())


def test_options_of_another_type_are_argument_errors():
    with pytest.raises(ArgumentError, match="method must be 'fast' or 'nlp', got 'exact'"):
        min_time_profile(LINE, PAPER, method="exact")
    with pytest.raises(ArgumentError, match="polish must be True, False or None, got 1"):
        min_time_profile(LINE, PAPER, polish=1)
    for polish in (True, False):  # the NLP has no optimisation stage to switch
        with pytest.raises(ArgumentError, match="belongs to method='fast'"):
            min_time_profile(LINE, PAPER, method="nlp", polish=polish)
    with pytest.raises(ArgumentError, match="ds cannot be given"):
        min_time_profile(LINE.sample(0.01), PAPER, ds=0.01)
    with pytest.raises(ArgumentError, match="n_intervals"):
        solve_nlp_knots(LINE.sample(0.01), PAPER, n_intervals=2.5)


# ----------------------------------------------------------- what comes back
def test_trajectory_path_is_the_users_path_and_sampled_path_the_samples():
    path = quarter_turn()
    traj = min_time_profile(path, PAPER)
    assert traj.path is path
    assert isinstance(traj.sampled_path, SampledPath) and traj.sampled_path.path is path
    assert traj.sampled_path.s[-1] == pytest.approx(path.length, abs=1e-9)
    # given samples, the trajectory follows the Path they were taken from
    samples = path.sample(0.01)
    again = min_time_profile(samples, PAPER)
    assert again.path is path and again.sampled_path is samples
    assert again.sample(0.01).path is path and again.sample(0.01).sampled_path is samples


def test_nlp_trajectory_path_is_the_users_path_too():
    pytest.importorskip("casadi")
    path = quarter_turn()
    traj = min_time_profile(path, PAPER, method="nlp")
    assert traj.path is path
    assert isinstance(traj.sampled_path, SampledPath) and traj.sampled_path.path is path


def test_samples_without_their_path_are_timed_but_make_no_trajectory():
    own = LINE.sample(0.005)
    bare = SampledPath(s=own.s, x=own.x, y=own.y, heading=own.heading, curvature=own.curvature,
                       dcurvature=own.dcurvature, joint_indices=own.joint_indices, path=None)
    assert travel_time(bare, PAPER) == travel_time(own, PAPER)
    with pytest.raises(ArgumentError, match="without its Path"):
        min_time_profile(bare, PAPER)


def test_accel_limited_speed_is_a_lower_bound_with_its_own_result_type():
    """Step 1 drops the jerk limits: on a line its time is the trapezoid's,
    L / v_max + v_max / a_t_max, below the jerk-limited profile's."""
    path = Path([Line((0.0, 0.0), (5.0, 0.0))])
    res = accel_limited_speed(path, PAPER)
    assert isinstance(res, AccelLimitedSpeed)
    assert res.s.shape == res.v.shape and res.s[-1] == pytest.approx(5.0)
    assert res.v.max() == pytest.approx(PAPER.v_max)
    trapezoid = 5.0 / PAPER.v_max + PAPER.v_max / PAPER.a_t_max
    assert res.duration == pytest.approx(trapezoid, rel=1e-3)
    assert res.duration < travel_time(path, PAPER)
