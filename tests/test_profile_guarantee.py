"""The speed profile's published guarantee, on inputs found from outside
(``../shared/cases``) and on random inputs over the whole range a user may give.

Every returned trajectory keeps the limits over the exact continuous motion:
the profile proves it (``Trajectory.info``'s bounds, 1 = at the limit, within
1 + 5e-4 on the ellipse values and 1 + 1e-6 on the speed), and an
independent check by finite differences of the output positions
(:func:`mintraj.check_trajectory`) agrees.
"""

from __future__ import annotations

import json
import math
from pathlib import Path as FsPath

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mintraj import (
    ArgumentError, GeometryError, InfeasibleProfileError, Limits, MintrajError, Line, Path, QuinticBezier, check_trajectory,
    min_time_profile,
)
from mintraj.profile import accel_limited_speed

CASES = FsPath(__file__).resolve().parents[2] / "shared" / "cases"

# The proof's bounds and the finite-difference check's allowance (its own
# truncation error at 1 ms steps is of the order of 1e-4 on these paths),
# both on the ellipse values (1 = at the limit).
PROOF_ELLIPSE = 1.0 + 5e-4
PROOF_SPEED = 1.0 + 1e-6
FD_ELLIPSE = 1.0 + 1e-3


def _case(name: str) -> dict:
    file = CASES / name
    if not file.exists():
        pytest.skip(f"{file} is not there (the cases live beside the repository)")
    return json.loads(file.read_text())


def _assert_proven_and_checked(traj, lim: Limits, dt: float = 1e-3) -> None:
    info = traj.info
    assert info.bound_speed <= PROOF_SPEED, info
    assert info.bound_accel <= PROOF_ELLIPSE, info
    assert info.bound_jerk <= PROOF_ELLIPSE, info
    check = check_trajectory(traj, lim, dt=dt)
    assert check.speed <= 1.0 + 1e-6, check
    assert check.accel <= FD_ELLIPSE, check
    assert check.jerk <= FD_ELLIPSE, check


# ------------------------------------------------------------ shared cases
def test_cusp_is_refused_up_front():
    """A Bézier whose control polygon folds back was accepted and gave an
    acceleration ellipse of about 3e6."""
    with pytest.raises(MintrajError, match="cusp"):
        Path.from_dict(_case("cusp.json"))


def test_p0_equal_p5_construction_is_refused():
    with pytest.raises(GeometryError, match="cusp"):
        QuinticBezier.from_construction(p0=(0, 0), phi1=0.0, d1=1.0, kappa0=0.0,
                                        p5=(0, 0), phi5=0.0, d5=1.0, kappa5=0.0)


def test_limits_hold_between_knots_with_a_huge_tangential_jerk_limit():
    """Huge j_t_max, small a_t_max: pieces of microseconds.  Merging the
    shortest into their neighbours once broke a_T between knots by 23 %."""
    case = _case("broken-between-knots.json")
    lim = Limits(**case["limits"])
    traj = min_time_profile(Path.from_dict(case["path"]), lim, v_start=case["v_start"],
                            v_end=case["v_end"])
    _assert_proven_and_checked(traj, lim, dt=2e-4)


# method="nlp" on false-refusal.json (IPOPT, default settings; about 30 s):
# the live solve is the slow test below.
FALSE_REFUSAL_NLP_S = 14.0952


def _false_refusal_problem():
    case = _case("false-refusal.json")
    return Path.from_dict(case["path"]), Limits(**case["limits"])


def test_feasible_rest_to_rest_problem_is_solved():
    """Small j_r_max, huge j_t_max: the pass once braked to a stall where a
    piece's end state lay beyond the radial-jerk band (there the ellipse
    leaves no tangential jerk, and the input was pinned to v^3 kappa^2)."""
    path, lim = _false_refusal_problem()
    traj = min_time_profile(path, lim)
    _assert_proven_and_checked(traj, lim)
    assert FALSE_REFUSAL_NLP_S * (1 - 5e-3) <= traj.duration <= FALSE_REFUSAL_NLP_S * 1.01


@pytest.mark.slow
def test_false_refusal_case_against_a_live_nlp_solve():
    pytest.importorskip("casadi")
    path, lim = _false_refusal_problem()
    nlp = min_time_profile(path, lim, method="nlp")
    assert nlp.duration == pytest.approx(FALSE_REFUSAL_NLP_S, rel=1e-3)
    fast = min_time_profile(path, lim)
    assert nlp.duration * (1 - 5e-3) <= fast.duration <= nlp.duration * 1.01


# ------------------------------------------------ coarse sampling, end states
def _tour_path() -> Path:
    turn = QuinticBezier.from_construction(
        p0=(2.0, 0.0), phi1=0.0, d1=0.8, kappa0=0.0,
        p5=(4.0, 2.0), phi5=math.pi / 2, d5=0.8, kappa5=0.0)
    return Path([Line((0, 0), (2, 0)), turn, Line((4, 2), (4, 4))])


TOUR_LIMITS = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16, j_t_max=12)


@pytest.mark.parametrize("ds", [0.5, 10.0])
def test_a_coarse_step_is_refined_and_the_result_keeps_the_limits(ds):
    """ds = 10 m once gave 6.50 s with the acceleration ellipse at 2.1 x its
    limit: the profile trusted a curvature interpolated over 10 m."""
    traj = min_time_profile(_tour_path(), TOUR_LIMITS, ds=ds)
    assert traj.info.added_samples > 0
    _assert_proven_and_checked(traj, TOUR_LIMITS)
    fine = min_time_profile(_tour_path(), TOUR_LIMITS, ds=0.002)
    assert traj.duration == pytest.approx(fine.duration, rel=5e-3)


def test_a_sampled_path_without_refinement_is_resampled():
    sp = _tour_path().sample(1.0, refine=False)
    traj = min_time_profile(sp, TOUR_LIMITS)
    assert traj.info.added_samples > 0
    _assert_proven_and_checked(traj, TOUR_LIMITS)


@pytest.mark.parametrize("v_start,v_end", [(0.0, 1.75), (1.75, 1.75), (1.75, 0.0)])
def test_every_end_speed_up_to_v_max_on_a_line(v_start, v_end):
    ruckig = pytest.importorskip("ruckig")
    line = Path([Line((0, 0), (10, 0))])
    traj = min_time_profile(line, TOUR_LIMITS, v_start=v_start, v_end=v_end)
    assert traj.v[-1] == v_end
    _assert_proven_and_checked(traj, TOUR_LIMITS)
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [v_start], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [10.0], [v_end], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [1.75], [0.8], [12.0]
    out = ruckig.Trajectory(1)
    ruckig.Ruckig(1).calculate(inp, out)
    assert out.duration * (1 - 1e-9) <= traj.duration <= out.duration * 1.005


def test_a_free_end_frees_speed_and_acceleration():
    line = Path([Line((0, 0), (10, 0))])
    traj = min_time_profile(line, TOUR_LIMITS, v_end=None)
    assert traj.v[-1] == pytest.approx(1.75, rel=1e-5)
    with pytest.raises(ArgumentError, match="a_end = 0.0"):
        min_time_profile(line, TOUR_LIMITS, v_end=None, a_end=0.0)


# ------------------------------------------------------------ random inputs
def _log_uniform(lo: float, hi: float):
    return st.floats(math.log(lo), math.log(hi)).map(math.exp)


limits_over_decades = st.builds(
    lambda v, ar, at, jr, jt: Limits(v_max=v, a_r_max=ar, a_t_max=at, j_r_max=jr, j_t_max=jt),
    _log_uniform(0.2, 5.0), _log_uniform(0.1, 10.0), _log_uniform(0.1, 10.0),
    _log_uniform(0.5, 1e4), _log_uniform(0.5, 1e4))


@st.composite
def chains(draw, min_segments: int = 1):
    """A C2 chain of 1-3 construction Béziers (straight joints), 5 cm to 20 m."""
    scale = draw(_log_uniform(0.05, 20.0))
    n = draw(st.integers(min_segments, 3))
    point = np.zeros(2)
    heading = 0.0
    segs = []
    for _ in range(n):
        turn = draw(st.floats(-2.0, 2.0))
        length = scale / n * draw(st.floats(0.5, 1.5))
        end_heading = heading + turn
        chord = heading + 0.5 * turn
        p5 = point + length * np.array([math.cos(chord), math.sin(chord)])
        d = length * draw(st.floats(0.2, 0.45))
        segs.append(QuinticBezier.from_construction(
            p0=point, phi1=heading, d1=d, kappa0=0.0, p5=p5, phi5=end_heading, d5=d,
            kappa5=0.0))
        point, heading = p5, end_heading
    return Path(segs)


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(path=chains(), lim=limits_over_decades, free_end=st.booleans())
def test_random_inputs_are_proven_or_refused_never_wrong(path, lim, free_end):
    """Limits over four decades, paths from 5 cm to 20 m, free and fixed
    ends: a result is proven and passes the finite-difference check; a
    refusal is an InfeasibleProfileError (refusals over the population are
    counted by benchmarks/bench_random_profiles.py)."""
    try:
        traj = min_time_profile(path, lim, v_end=None if free_end else 0.0)
    except InfeasibleProfileError:
        return
    dt = min(1e-3, traj.duration / 2000)
    _assert_proven_and_checked(traj, lim, dt=dt)


@settings(max_examples=30, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(path=chains(min_segments=2), lim=limits_over_decades, n_samples=st.integers(40, 400))
def test_a_state_of_a_proven_trajectory_starts_the_rest_of_its_path(path, lim, n_samples):
    """The state of a proven trajectory at a joint, as the start of the rest
    of the path sampled otherwise (a receding horizon starts each window from
    such a state): what the profile returns from it is proven and starts
    there.  The rest of that trajectory is a motion from the state within the
    limits, so every refusal here is a false one; they are known (about a
    fifth, `benchmarks/bench_start_states.py` counts them, and
    still_refused/start_from_a_proven_trajectory.json is one), so a refusal
    passes this test and the stored case is the strict xfail."""
    try:
        first = min_time_profile(path, lim)
    except InfeasibleProfileError:
        return
    state = first.at_time(first.time_at_arc_length(float(path.segments[0].length)))
    rest = Path(list(path.segments[1:]))
    try:
        traj = min_time_profile(rest, lim, v_start=float(state.v), a_start=float(state.a_t),
                                ds=rest.length / n_samples)
    except InfeasibleProfileError:
        return
    assert traj.v[0] == float(state.v)
    assert traj.a_t[0] == pytest.approx(float(state.a_t), abs=1e-12 * lim.a_t_max)
    dt = min(1e-3, traj.duration / 2000)
    _assert_proven_and_checked(traj, lim, dt=dt)


def test_the_margins_add_up_to_the_published_guarantee():
    from mintraj.profile import tolerances

    proof_value = math.sqrt(1.0 + tolerances.PROOF_ELLIPSE_SQ) - 1.0
    assert proof_value <= PROOF_ELLIPSE - 1.0
    # the sampled curvature costs a_R, or j_T and both terms of j_R, one share each
    assert proof_value + 3.0 * tolerances.GEOMETRY_SHARE <= tolerances.ELLIPSE_PUBLISHED
    assert tolerances.PROOF_SPEED <= tolerances.SPEED_PUBLISHED


# Stored problems with the NLP's optimum (each file's "found" says how it was
# found), one folder per what is known of them.
_DATA = FsPath(__file__).parent / "data"


# ------------------------------------------------ formerly refused problems
# Feasible rest-to-rest problems of the random "decades" population
# (benchmarks/bench_random_profiles.py --seed 1) that the profile refused; the
# NLP's optimum is stored with each (nlp_s).  The greedy pass braked into a
# stall: its braking manoeuvre was committed to a threshold taken for a state
# on the envelope, and the cones of such passes lowered the envelope to zero.
# decades_seed7_path33 (seed 7, a 6 mm-radius curve with j_t_max = 498 m/s^3)
# failed otherwise: the greedy's recovery and boundary-following pieces broke
# the jerk ellipse at their end, the repair loop lowered the speed (which
# cannot cure that) until an end cone from rest stalled, braking so hard that
# it stopped before the next sample instead of creeping.
# decades_forced_upward_input (another draw of the same generator, at a
# given ds) failed where v^3 kappa^2 exceeds j_t,max: the jerk ellipse then
# forces the acceleration to rise, and the follow threshold did not count it.
_FORMERLY_REFUSED = sorted((_DATA / "false_refusals").glob("*.json"))
_COARSE_DS_CASE = _DATA / "refused_at_coarse_ds" / "default_track_loaded_split.json"
# Of those, the ones still more than 1 % slower than the NLP's optimum (the
# greedy brakes deeper into the speed minima of these jerk-bound paths than
# the optimum, and the optimisation stage does not recover all of it).
_STILL_SLOW = {"decades_seed1_path90", "decades_seed1_path116", "decades_seed1_path138",
               "decades_seed1_path161", "decades_seed1_path192"}


def _stored_ends(case: dict) -> dict:
    """The boundary state a stored case gives (rest to rest when it gives none)."""
    return {k: case[k] for k in ("v_start", "a_start", "v_end", "a_end") if k in case}


def _solve_stored(case_file):
    """A stored case solved as it was found: at its `ds` where it gives one."""
    case = json.loads(case_file.read_text())
    lim = Limits(**case["limits"])
    return case, lim, min_time_profile(Path.from_dict(case["path"]), lim, ds=case.get("ds"),
                                       **_stored_ends(case))


@pytest.mark.parametrize("case_file", _FORMERLY_REFUSED, ids=lambda f: f.stem)
def test_formerly_refused_problems_are_solved(case_file):
    case, lim, traj = _solve_stored(case_file)
    _assert_proven_and_checked(traj, lim)
    # never faster than the optimum by more than the NLP's own discretisation
    assert traj.duration >= case["nlp_s"] * 0.99


@pytest.mark.parametrize("case_file", [
    pytest.param(f, marks=pytest.mark.xfail(
        strict=True, reason="more than 1 % slower than the NLP's optimum (see _STILL_SLOW)"))
    if f.stem in _STILL_SLOW else f
    for f in _FORMERLY_REFUSED], ids=lambda f: f.stem)
def test_formerly_refused_problems_are_within_1_percent_of_the_nlp(case_file):
    case, lim, traj = _solve_stored(case_file)
    assert traj.duration <= case["nlp_s"] * 1.01


# Problems the profile solves, proven, but far slower than the NLP's optimum
# (each file's "found" says how it was found and what is known): a strict
# xfail until the profile comes within 1 %, and the NLP's optimum checked
# live in the slow run.
_FAR_FROM_OPTIMUM = sorted((_DATA / "far_from_optimum").glob("*.json"))


@pytest.mark.parametrize("case_file", _FAR_FROM_OPTIMUM, ids=lambda f: f.stem)
def test_far_from_optimum_problems_are_proven(case_file):
    case, lim, traj = _solve_stored(case_file)
    _assert_proven_and_checked(traj, lim)
    assert traj.duration >= case["nlp_s"] * 0.99


@pytest.mark.xfail(strict=True, reason="far slower than the NLP's optimum (see the file's found)")
@pytest.mark.parametrize("case_file", _FAR_FROM_OPTIMUM, ids=lambda f: f.stem)
def test_far_from_optimum_problems_are_within_1_percent_of_the_nlp(case_file):
    case, lim, traj = _solve_stored(case_file)
    assert traj.duration <= case["nlp_s"] * 1.01


# Step 1 keeps only the speed and acceleration limits, so no motion under
# every limit is faster: its time should lie below every stored NLP optimum
# (up to the NLP's own discretisation, 1e-3).  Where it does not, at the
# default sampling, it is step 1's own discretisation: over each interval
# it takes the acceleration bound of the tighter end, a first-order loss
# where that bound changes fast (test below): a strict xfail until the
# sampling bounds that loss.
_STEP1_ABOVE_OPTIMUM = {"decades_seed1_path152", "decades_seed7_path33"}


@pytest.mark.parametrize("case_file", [
    pytest.param(f, marks=pytest.mark.xfail(
        strict=True, reason="step 1's discretisation at the default sampling"))
    if f.stem in _STEP1_ABOVE_OPTIMUM else f
    for f in _FORMERLY_REFUSED + _FAR_FROM_OPTIMUM + [_COARSE_DS_CASE]],
    ids=lambda f: f.stem)
def test_step1_is_never_slower_than_the_nlp_optimum(case_file):
    case = json.loads(case_file.read_text())
    step1 = accel_limited_speed(Path.from_dict(case["path"]), Limits(**case["limits"]))
    assert step1.duration <= case["nlp_s"] * (1.0 + 1e-3)


@pytest.mark.parametrize("name", sorted(_STEP1_ABOVE_OPTIMUM))
def test_step1_above_the_optimum_is_its_discretisation(name):
    """At 16 times the default samples step 1 is no slower than the optimum,
    and its loss falls with the step."""
    case_file = next(f for f in _FORMERLY_REFUSED + _FAR_FROM_OPTIMUM if f.stem == name)
    case = json.loads(case_file.read_text())
    path, lim = Path.from_dict(case["path"]), Limits(**case["limits"])
    times = [accel_limited_speed(path, lim, ds=path.length / n).duration
             for n in (1000, 4000, 16000)]
    assert times[0] > case["nlp_s"] * (1.0 + 1e-3)
    assert times[0] > times[1] > times[2]
    assert times[2] <= case["nlp_s"] * (1.0 + 1e-3)


# Feasible problems the profile still refuses (each file's "found" says how
# it was found): a strict xfail until the profile solves them, proven and
# within 1 % of the NLP's optimum (which the slow run checks live).
_STILL_REFUSED = sorted((_DATA / "still_refused").glob("*.json"))
# Valid curves the sampling refuses as "a cusp or nearly" (each file's
# "found" says how it was found and why): the curve is no cusp (its
# parametric speed stays well above zero), and a strict xfail until the
# profile samples and solves it.
_REFUSED_CURVES = sorted((_DATA / "refused_curves").glob("*.json"))


@pytest.mark.parametrize("case_file", [
    *(pytest.param(f, marks=pytest.mark.xfail(
        strict=True, raises=InfeasibleProfileError,
        reason="a known false refusal (see the file's found)")) for f in _STILL_REFUSED),
    *(pytest.param(f, marks=pytest.mark.xfail(
        strict=True, raises=GeometryError,
        reason="a valid curve refused by the sampling (see the file's found)"))
      for f in _REFUSED_CURVES)], ids=lambda f: f.stem)
def test_still_refused_problems_are_solved(case_file):
    case, lim, traj = _solve_stored(case_file)
    _assert_proven_and_checked(traj, lim)
    assert traj.duration <= case["nlp_s"] * 1.01


@pytest.mark.parametrize("case_file", _REFUSED_CURVES, ids=lambda f: f.stem)
def test_refused_curves_are_no_cusps(case_file):
    path = Path.from_dict(json.loads(case_file.read_text())["path"])
    for seg in path.segments:
        if isinstance(seg, QuinticBezier):
            u = np.linspace(0.0, 1.0, 20001)
            cp = np.asarray(seg.control_points)
            d = 5.0 * np.diff(cp, axis=0)
            speed = np.hypot(*sum(math.comb(4, i) * np.outer(u ** i * (1 - u) ** (4 - i), d[i])
                                  for i in range(5)).T)
            assert speed.min() >= 0.1 * speed.max()


@pytest.mark.slow
@pytest.mark.parametrize("case_file", _FORMERLY_REFUSED + _FAR_FROM_OPTIMUM + _STILL_REFUSED,
                         ids=lambda f: f.stem)
def test_the_nlp_finds_the_stored_optimum(case_file):
    pytest.importorskip("casadi")
    case = json.loads(case_file.read_text())
    nlp = min_time_profile(Path.from_dict(case["path"]), Limits(**case["limits"]), method="nlp",
                           **_stored_ends(case))
    assert nlp.duration == pytest.approx(case["nlp_s"], rel=5e-3)


# A feasible problem the profile refused at two of five sampling steps (the
# file's "found" says why and what fixed it): at every step the result is
# proven and within 1 % of the NLP's optimum.


def _coarse_ds_case():
    case = json.loads(_COARSE_DS_CASE.read_text())
    return case, Path.from_dict(case["path"]), Limits(**case["limits"])


@pytest.mark.parametrize("ds", json.loads(_COARSE_DS_CASE.read_text())["solved_ds"])
def test_the_split_loaded_lap_is_solved_and_near_the_nlp(ds):
    case, path, lim = _coarse_ds_case()
    traj = min_time_profile(path, lim, ds=ds)
    _assert_proven_and_checked(traj, lim)
    assert case["nlp_s"] * 0.995 <= traj.duration <= case["nlp_s"] * 1.01


# Start states taken from other profiles of the same path, braking on the
# deceleration ceiling, that the profile refused at some sampling steps
# (each file's "found" says why and what fixed it): a racetrack window's
# entry state, refused at three of five steps, and two from
# benchmarks/bench_start_states.py, refused on coarse samples by the start
# check.  At every step stored, proven, starting in their state, within 1 %
# of the NLP's optimum and of the trajectory they were taken from.
_ENTRY_CASE = _DATA / "refused_entry_state" / "circuit_window_entry.json"
_ENTRY_STATES = [(f, ds) for f in sorted((_DATA / "refused_entry_state").glob("*.json"))
                 for ds in (json.loads(f.read_text())["refused_ds"]
                            + json.loads(f.read_text()).get("solved_ds", []))]


def _entry_case():
    case = json.loads(_ENTRY_CASE.read_text())
    return case, Path.from_dict(case["path"]), Limits(**case["limits"]), _stored_ends(case)


@pytest.mark.parametrize("case_file, ds", _ENTRY_STATES,
                         ids=[f"{f.stem}-ds{ds:.4g}" for f, ds in _ENTRY_STATES])
def test_a_start_on_the_braking_boundary_is_kept_not_refused(case_file, ds):
    case = json.loads(case_file.read_text())
    lim = Limits(**case["limits"])
    traj = min_time_profile(Path.from_dict(case["path"]), lim, ds=ds, **_stored_ends(case))
    _assert_proven_and_checked(traj, lim)
    assert traj.v[0] == pytest.approx(case["v_start"], rel=1e-12)
    assert traj.a_t[0] == pytest.approx(case["a_start"], rel=1e-9)
    assert case["nlp_s"] * 0.995 <= traj.duration <= case["nlp_s"] * 1.01
    if "witness_s" in case:
        assert traj.duration <= case["witness_s"] * 1.01


def test_a_start_that_is_too_fast_is_refused_by_name_at_any_sampling():
    """The start check is a necessary condition, not a loose one: 1 % above
    the speed from which the limits (no jerk) can brake to rest in 1 m is
    refused as v_start, on coarse and fine samples."""
    lim = Limits(v_max=2.0, a_r_max=1.0, a_t_max=0.5, j_r_max=10.0, j_t_max=10.0)
    v_brake = math.sqrt(2.0 * lim.a_t_max * 1.0)
    line = Path([Line((0.0, 0.0), (1.0, 0.0))])
    for ds in (0.2, 0.01, 0.001):
        with pytest.raises(InfeasibleProfileError, match="cannot be braked down"):
            min_time_profile(line, lim, ds=ds, v_start=1.01 * v_brake)


def test_a_refusal_after_recoveries_names_what_failed_first():
    """The stalling start of still_refused/start_stalls_before_the_end_cone:
    its recoveries lower the limit curve until the start check fails too;
    the message names the latest stall (the recoveries moved it from 0.1088
    to 0.1056 m) and the first pass's, not v_start."""
    case = json.loads((_DATA / "still_refused" / "start_stalls_before_the_end_cone.json")
                      .read_text())
    with pytest.raises(InfeasibleProfileError,
                       match=r"speed falls to zero at s = 0\.105\d* m.*after 10 recoveries.*"
                             r"first pass had stopped at s = 0\.1088 m"):
        min_time_profile(Path.from_dict(case["path"]), Limits(**case["limits"]), ds=case["ds"],
                         **_stored_ends(case))


@pytest.mark.slow
def test_the_nlp_solves_the_entry_state_case():
    pytest.importorskip("casadi")
    case, path, lim, ends = _entry_case()
    nlp = min_time_profile(path, lim, method="nlp", **ends)
    assert nlp.duration == pytest.approx(case["nlp_s"], rel=5e-3)


@pytest.mark.slow
def test_the_nlp_solves_the_split_loaded_lap():
    pytest.importorskip("casadi")
    case, path, lim = _coarse_ds_case()
    assert min_time_profile(path, lim, method="nlp").duration == pytest.approx(case["nlp_s"], rel=5e-3)
