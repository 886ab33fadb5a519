"""The fast profile respects its limits on tight curved paths.

Oracle: mintraj.verify.check_trajectory, which differentiates the positions
x(t), y(t) by finite differences (independent of the profile's own arrays).
Required (issue 3): speed <= v_max (1 + 1e-6), acceleration and jerk
ellipse values <= 1.0025, at every sampling step the optimisers use.
"""

from __future__ import annotations

from pathlib import Path as FsPath

import pytest
from hypothesis import HealthCheck, assume, given, seed, settings
from hypothesis import strategies as st

from mintraj import GeometryError, InfeasibleProfileError, Limits, check_trajectory, min_time_profile
from mintraj.geometry import Path
from mintraj.profile.search import search_travel_time

from _profile_paths import random_chain

DATA = FsPath(__file__).parent / "data"

PAPER = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)
WH_UNLOADED = Limits(v_max=2.25, a_r_max=4.0, a_t_max=2.0, j_r_max=16.0, j_t_max=16.0)
WH_LOADED = Limits(v_max=1.0, a_r_max=2.0, a_t_max=1.0, j_r_max=4.0, j_t_max=4.0)

# Paths on which the profile once overshot its limits at its own knots:
# repro_wh_*.json are legs of the warehouse study, repro_rt_22.json a
# racetrack-study path.
REPRO = [
    ("repro_wh_F.json", WH_UNLOADED),
    ("repro_wh_F.json", WH_LOADED),
    ("repro_wh_N.json", WH_UNLOADED),
    ("repro_rt_22.json", PAPER),
]


def _assert_within(traj, lim):
    c = check_trajectory(traj, lim)
    assert c.speed <= 1.0 + 1e-6, c
    assert c.accel <= 1.0025, c
    assert c.jerk <= 1.0025, c


@pytest.mark.parametrize("ds", [0.005, 0.01, 0.02])
@pytest.mark.parametrize("name,lim", REPRO)
def test_regression_paths_within_limits(name, lim, ds):
    path = Path.from_json(DATA / name)
    traj = min_time_profile(path, lim, ds=ds)
    _assert_within(traj, lim)


class _DrawSource:
    """random_chain's draws taken from hypothesis strategies (so they shrink)."""

    def __init__(self, draw):
        self._draw = draw

    def uniform(self, lo, hi):
        return self._draw(st.floats(lo, hi))

    def randint(self, lo, hi):
        return self._draw(st.integers(lo, hi))

    def coin(self):
        return self._draw(st.booleans())

    def choice(self, options):
        return self._draw(st.sampled_from(options))


@st.composite
def chains(draw):
    """A C2 chain of lines and curvature-0-ended Bézier turns (S-bends too)."""
    return random_chain(_DrawSource(draw))


@st.composite
def limit_sets(draw):
    a_t = draw(st.floats(0.5, 2.0))
    ratio = draw(st.sampled_from([2.0, 2.0, 1.0, 1.5]))
    return Limits(v_max=draw(st.floats(1.0, 2.25)), a_r_max=ratio * a_t, a_t_max=a_t,
                  j_r_max=draw(st.floats(4.0, 16.0)), j_t_max=draw(st.floats(4.0, 16.0)))


@seed(20261213)
@settings(max_examples=80, deadline=None, derandomize=False,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(path=chains(), lim=limit_sets(), ds=st.floats(0.003, 0.03))
def test_random_tight_chains_within_limits(path, lim, ds):
    sp = path.sample(0.01)
    kmax = float(max(abs(sp.curvature)))
    assume(1.0 <= kmax <= 3.5)
    assume(path.length / ds <= 4000)
    try:
        traj = min_time_profile(path, lim, ds=ds)
    except GeometryError:
        assume(False)
    except InfeasibleProfileError:
        # A rest-to-rest motion exists on every such path (slow enough, every
        # limit holds), so a refusal is a weakness: still rare (a few in a
        # thousand of these tight chains), it is allowed here; returning a
        # violating profile is not.  Refusals found so far are regression
        # cases below.
        return
    _assert_within(traj, lim)


def test_former_refusal_end_cone():
    """A path on which the end cone used to fail (found by the property test
    above): the pass now recovers by lowering the limit curve locally."""
    path = Path.from_json(DATA / "refusal_endcone.json")
    for ds in (0.005, 0.01):
        _assert_within(min_time_profile(path, _KNOWN_REFUSAL, ds=ds), _KNOWN_REFUSAL)


# Random chains (seeded survey of 60 chains x 3 limit sets at ds = L/300)
# on which a pass used to give up: the end cone stalled (48, 51) or the
# forward pass stalled (18, 39, 52).  Checked at the default sampling.
@pytest.mark.parametrize("name,lim", [
    ("refusal_chain48.json", WH_LOADED),
    ("refusal_chain51.json", WH_UNLOADED),
    ("refusal_chain51.json", WH_LOADED),
    ("refusal_chain52.json", WH_LOADED),
    ("refusal_chain18.json", WH_LOADED),
    ("refusal_chain39.json", WH_LOADED),
])
def test_former_refusals_recover(name, lim):
    path = Path.from_json(DATA / name)
    _assert_within(min_time_profile(path, lim), lim)


_KNOWN_REFUSAL = Limits(v_max=1.7049022219498977, a_r_max=3.9058902989260886,
                        a_t_max=1.9529451494630443, j_r_max=4.499117480569299,
                        j_t_max=13.832019938655257)


def test_repair_failure_names_the_arc_length():
    """If the verification-repair loop cannot make a pass clean, the profile
    is refused with the arc length, never returned: a racetrack optimiser's
    trial window (paper limits, 3 cm steps, free end; found among the
    perturbed candidates of test_profile_search) whose repairs do not
    converge in the loop's 40 rounds.  (Probably a false refusal: if a change
    of the kernels solves it, check the result here instead.)"""
    path = Path.from_json(DATA / "repair_budget_exhausted_window.json")
    with pytest.raises(InfeasibleProfileError,
                       match=r"could not be brought within the limits near arc length s = 7\.06"
                             r".* after 40 repairs"):
        min_time_profile(path, PAPER, ds=0.03, v_end=None)


# Racetrack window paths (paper limits, the optimiser's 3 cm step) on which
# the greedy once switched again and again by rounding amounts at v_max and
# overflowed its knot arrays (an internal error after seconds).
@pytest.mark.parametrize("name,v_start", [
    ("default_window_kernel_capacity.json", 0.0),
    ("aut_window_kernel_capacity_1.json", 0.0),
    ("aut_window_kernel_capacity_2.json", 1.7499947500035),
])
@pytest.mark.parametrize("v_end", [0.0, None])
def test_no_zeno_switching_at_v_max(name, v_start, v_end):
    path = Path.from_json(DATA / name)
    traj = min_time_profile(path, PAPER, ds=0.03, v_start=v_start, v_end=v_end,
                            a_end=None if v_end is None else 0.0)
    _assert_within(traj, PAPER)


def test_shallower_repair_dents_are_kept_only_when_clean_and_faster():
    """Once a repaired pass is clean, the dents are made shallower where the
    pass stays clean: on a warehouse leg (loaded AGV, 5 mm samples) whose
    first pass breaks a limit, faster than the fully dented profile (by
    0.35 % when measured), proven, and within the limits by the
    finite-difference check."""
    lim = WH_LOADED
    path = Path.from_json(DATA / "repro_wh_F.json")
    # the two-step profile alone (the optimisation stage would hide the dents),
    # on the samples of 5 mm steps it refines
    samples = min_time_profile(path, lim, ds=0.005, polish=False).sampled_path
    relaxed = min_time_profile(samples, lim, polish=False)
    info = relaxed.info
    assert 0 < info.repairs < 40 and info.relax_passes > 0
    # The fully dented profile is the pass after the same number of repairs,
    # before any dent is made shallower: the search objective stops there.
    dented = search_travel_time(samples, lim, repairs=info.repairs)
    assert relaxed.duration < dented * (1.0 - 1e-3), (relaxed.duration, dented)
    assert max(info.bound_accel, info.bound_jerk) <= 1.0 + 5e-4 and info.bound_speed <= 1.0 + 5e-7
    _assert_within(relaxed, lim)


def test_tight_chain_with_repairs_against_the_nlp():
    """A random tight chain (seed 11, chain 43 of benchmarks/bench_random_chains.py)
    whose first pass breaks a limit and is repaired: the two-step result is
    proven within the limits and keeps them by finite differences, is never
    faster than the NLP optimum, and the default (with the optimisation
    stage, which the radial jerk triggers here) is within 1 % of it."""
    path = Path.from_json(DATA / "random_chain_seed11_43.json")
    two_step = min_time_profile(path, WH_UNLOADED, polish=False)
    assert two_step.info.repairs > 0
    assert max(two_step.info.bound_accel, two_step.info.bound_jerk) <= 1.0 + 5e-4
    _assert_within(two_step, WH_UNLOADED)
    default = min_time_profile(path, WH_UNLOADED)
    assert default.info.polish_ran
    _assert_within(default, WH_UNLOADED)
    pytest.importorskip("casadi")
    optimum = min_time_profile(path, WH_UNLOADED, method="nlp").duration
    assert two_step.duration >= optimum * (1.0 - 5e-3)
    assert default.duration <= optimum * 1.01, (default.duration, optimum)


def test_near_cusp_within_limits_between_samples():
    """Random chain 60 of the benchmark's seed 3 (curvature up to 32 1/m):
    the profile broke the jerk limit by 0.8 % (finite differences, 1.0077)
    while the uniform 5 mm samples misrepresented dkappa/ds; with the
    refined samples it keeps the limits."""
    path = Path.from_json(DATA / "random_chain_seed3_60.json")
    _assert_within(min_time_profile(path, WH_UNLOADED), WH_UNLOADED)
