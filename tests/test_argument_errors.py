"""One error class for a bad argument of a call, across the scenario modules
(the geometry's and the profile's are in their own test files): a wrong type,
a value that is not finite or a setting out of its range raises an
ArgumentError naming it, before any work is done."""

from __future__ import annotations

import re

import pytest

from mintraj import ArgumentError, Limits, MintrajError, TrackError
from mintraj.optimize.gates import Gate
from mintraj.optimize.shape_search import shape_search
from mintraj.scenarios.racetrack.study import run_continued, run_racetrack
from mintraj.scenarios.racetrack.track import default_track, winding_track
from mintraj.scenarios.warehouse import (
    MatrixOptions, compute_matrix, default_floor, default_layout, optimize_turn, run_study,
)
from mintraj.scenarios.warehouse.corner import optimize_corner
from mintraj.scenarios.warehouse.lanegraph import TurnGeometry

LIMITS = Limits(v_max=1.0, a_r_max=1.0, a_t_max=1.0, j_r_max=1.0, j_t_max=1.0)
GEOMETRY = TurnGeometry(room=2.0, margin=0.1, obstacles=())


def _layout():
    return default_layout()


CASES = [
    (lambda: run_racetrack("aut", LIMITS), "track must be a racetrack Track, got str"),
    (lambda: run_racetrack(default_track(), {"v_max": 1}), "limits must be a mintraj.Limits, got dict"),
    (lambda: run_racetrack(default_track(), LIMITS, n_seg=0), "n_seg must be an integer >= 1, got 0"),
    (lambda: run_racetrack(default_track(), LIMITS, n_seg=2.0), "n_seg must be an integer >= 1, got 2.0"),
    (lambda: run_racetrack(default_track(), LIMITS, n_free=3), "n_free must be 2 or 5, got 3"),
    (lambda: run_racetrack(default_track(), LIMITS, margin=float("nan")), "margin must be finite, got nan"),
    (lambda: run_racetrack(default_track(), LIMITS, margin=-0.1), "margin must be >= 0, got -0.1 m"),
    (lambda: run_racetrack(default_track(), LIMITS, start="rolling"),
     "start must be 'flying' or 'standing', got 'rolling'"),
    (lambda: run_continued(default_track(), LIMITS, n_seg="3"), "n_seg must be an integer >= 1, got '3'"),
    (lambda: optimize_turn("layout", LIMITS, "a", "b"), "layout must be a warehouse Layout, got str"),
    (lambda: optimize_turn(_layout(), None, "a", "b"), "limits must be a mintraj.Limits, got NoneType"),
    (lambda: optimize_turn(_layout(), LIMITS, "a", "b", grid=0), "grid must be an integer >= 1, got 0"),
    (lambda: run_study(None), "layout must be a warehouse Layout, got NoneType"),
    (lambda: optimize_corner(GEOMETRY, LIMITS, max_evaluations=-1),
     "max_evaluations must be an integer >= 0, got -1"),
    (lambda: optimize_corner((2.0, 0.1, ()), LIMITS), "geometry must be a TurnGeometry, got tuple"),
    (lambda: MatrixOptions(k=0), "k (routes timed per leg) must be an integer >= 1, got 0"),
    (lambda: MatrixOptions(check_dt="5 ms"), "check_dt must be a number, got '5 ms'"),
    (lambda: compute_matrix("floor.toml"), "floor must be a warehouse FloorPlan, got str"),
    (lambda: compute_matrix(default_floor(), ("full",)), "loads must be a non-empty selection of loaded, unloaded"),
    (lambda: compute_matrix(default_floor(), workers=0), "workers must be an integer >= 1, got 0"),
    (lambda: shape_search(None, [], max_evaluations=1.5), "max_evaluations must be an integer >= 0, got 1.5"),
    (lambda: Gate(point=(0.0, "x"), heading=0.0, w_right=1.0, w_left=1.0),
     "gate point must be a point [x, y], got (0.0, 'x')"),
    (lambda: Gate(point=(0.0, 0.0), heading=None, w_right=1.0, w_left=1.0), "gate heading must be a number, got None"),
]


@pytest.mark.parametrize("call, message", CASES, ids=[m[:40] for _, m in CASES])
def test_bad_arguments_raise_argument_error(call, message):
    with pytest.raises(ArgumentError, match=re.escape(message)) as info:
        call()
    assert isinstance(info.value, MintrajError)


def test_a_flying_start_on_an_open_track_is_a_track_error():
    # a valid setting that this track cannot take: the track's error, not the argument's
    with pytest.raises(TrackError, match="is open: a flying lap needs a closed track"):
        run_racetrack(winding_track(), LIMITS, start="flying")


def test_time_steps_of_the_checker_and_the_trajectory():
    from mintraj import Line, Path, check_trajectory, min_time_profile

    traj = min_time_profile(Path([Line((0.0, 0.0), (1.0, 0.0))]), LIMITS)
    with pytest.raises(ArgumentError, match=re.escape("check time step dt must be > 0, got 0.0")):
        check_trajectory(traj, LIMITS, dt=0)
    with pytest.raises(ArgumentError, match=re.escape("time step dt must be a number, got '1 ms'")):
        traj.sample("1 ms")
    with pytest.raises(ArgumentError, match=re.escape("time step dt must be finite, got inf")):
        traj.sample(float("inf"))
