"""The shape search shared by the warehouse study and the travel-time matrix."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mintraj import Line, Path
from mintraj.errors import GeometryError, MintrajError
from mintraj.limits import Limits
from mintraj.optimize.shape_search import FAILED, logit, shape_search, sigmoid
from mintraj.optimize.travel_time import TravelTimeProblem
from mintraj.scenarios.warehouse.matrix import straight_line_time

LIM = Limits(v_max=1.0, a_r_max=2.0, a_t_max=1.0, j_r_max=4.0, j_t_max=4.0)


def _line_problem(min_length: float | None = None) -> TravelTimeProblem:
    # a straight line of length 2 + x^2 (shortest at x = 0); the slack, if
    # any, asks for a line at least `min_length` long
    def build(x):
        if abs(x[0]) > 3.0:
            raise GeometryError("too long")
        return Path([Line((0.0, 0.0), (2.0 + x[0] ** 2, 0.0))])

    slacks = None if min_length is None else (lambda path, x: np.array([path.length - min_length]))
    return TravelTimeProblem(build=build, limits=LIM, slacks=slacks, n_slacks=0 if slacks is None else 1,
                             v_end=0.0, a_end=0.0, ds=0.01)


def test_finds_the_shortest_line_and_its_time_against_the_exact_s_curve():
    res = shape_search(_line_problem(), [[-1.0, 1.5]], max_evaluations=60)
    assert res.found and abs(res.x[0]) < 0.05
    assert res.value == pytest.approx(straight_line_time(2.0 + res.x[0] ** 2, LIM), abs=2e-3)
    assert res.value < straight_line_time(2.0 + 0.05 ** 2, LIM) + 2e-3


def test_a_binding_slack_is_met_from_the_feasible_side():
    # the unconstrained optimum (length 2) breaks the slack; 100 s per metre of
    # shortfall against a time that grows by under 1 s per metre
    res = shape_search(_line_problem(min_length=3.0), [[0.5, 2.0]], max_evaluations=80)
    length = 2.0 + res.x[0] ** 2
    assert length == pytest.approx(3.0, abs=2e-3)
    assert res.value == pytest.approx(straight_line_time(3.0, LIM), abs=5e-3)


def test_shapes_that_cannot_be_built_are_counted_not_fatal():
    res = shape_search(_line_problem(), [[-5.0, 4.0, 1.0]], max_evaluations=0)
    assert res.n_failures == 2 and res.n_evaluations == 1
    assert res.x[0] == 1.0 and res.found and res.message == ""


def test_no_buildable_shape_is_reported():
    res = shape_search(_line_problem(), [[-5.0, 4.0]], max_evaluations=10)
    assert not res.found and res.value == FAILED


def test_seeds_are_starting_points_beside_the_grid():
    res = shape_search(_line_problem(), [[2.0]], seeds=[[0.0]], max_evaluations=0)
    assert res.x[0] == 0.0


def test_bad_budget_and_no_start():
    with pytest.raises(MintrajError, match="max_evaluations"):
        shape_search(_line_problem(), [[0.0]], max_evaluations=-1)
    with pytest.raises(MintrajError, match="start"):
        shape_search(_line_problem(), [[]])


@pytest.mark.parametrize("u", [0.001, 0.2, 0.5, 0.85, 0.999])
def test_logit_inverts_sigmoid(u):
    assert sigmoid(logit(u)) == pytest.approx(u, rel=1e-12)
    assert math.isfinite(logit(0.0)) and math.isfinite(logit(1.0))
