"""The optimisers' search objective (mintraj.profile.search): close to the verified
travel time, and never what a result reports."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mintraj.errors import ArgumentError, InfeasibleProfileError, MintrajError
from mintraj.geometry import Path, QuinticBezier
from mintraj.optimize.gates import Joint
from mintraj.optimize.receding import build_chain
from mintraj.optimize.travel_time import TravelTimeProblem, minimize_travel_time
from mintraj.profile import min_time_profile, travel_time
from mintraj.profile.search import search_travel_time
from mintraj.scenarios.racetrack.heuristics import Heuristic
from mintraj.scenarios.racetrack.segmentation import segment_track
from mintraj.scenarios.racetrack.study import PAPER_LIMITS, default_bounds
from mintraj.scenarios.racetrack.track import default_track

from _profile_paths import CURVED, starts_in_curve

LIM = PAPER_LIMITS
FREE = dict(v_end=None, a_end=None)


def _curated():
    out = {name: f() for name, f in CURVED.items()}
    out["starts_in_curve"] = starts_in_curve()
    return out


@pytest.mark.parametrize("ends", [{}, FREE], ids=["rest_to_rest", "free_end"])
@pytest.mark.parametrize("ds", [None, 0.03])
def test_close_to_the_verified_time_on_smooth_paths(ends, ds):
    # The search estimates the two-step profile (the optimisation stage runs
    # on the optimisers' results only).
    for name, path in _curated().items():
        t_v = travel_time(path, LIM, ds=ds, polish=False, **ends)
        t_s = search_travel_time(path, LIM, ds=ds, **ends)
        assert t_s == pytest.approx(t_v, rel=1e-2), name
        # With the verified profile's own repair budget it is the verified profile.
        assert (search_travel_time(path, LIM, ds=ds, repairs=40, **ends)
                == travel_time(path, LIM, ds=ds, **ends)), name


def _racetrack_candidates(n: int, seed: int):
    """Three-segment windows of the default track near the study's heuristic start,
    perturbed as an optimiser's trial points are (seeded)."""
    tr = default_track()
    seg = segment_track(tr)
    b = default_bounds(seg, 0.0)
    heur = Heuristic(seg, b.p, phi_max=b.phi_max, kappa_max=b.kappa_max)
    g = seg.gates
    rng = np.random.default_rng(seed)
    paths = []
    while len(paths) < n:
        i = int(rng.integers(0, len(g) - 3))
        js, d1, d5 = [Joint(0.0, 0.0, 0.0)], [], []
        for q in range(3):
            nxt, g1, g5 = heur(i + q, js[-1])
            lo, hi = b.p(g[i + q + 1])
            js.append(Joint(float(np.clip(nxt.p + rng.normal(0, 0.1), lo, hi)),
                            nxt.phi + rng.normal(0, 0.1), nxt.kappa * rng.uniform(0.7, 1.3)))
            d1.append(g1 * rng.uniform(0.8, 1.2))
            d5.append(g5 * rng.uniform(0.8, 1.2))
        try:
            paths.append(Path(build_chain(g[i:i + 4], js, d1, d5), check=False))
        except MintrajError:
            continue
    return paths


@pytest.mark.parametrize("seed", [3, 4])
def test_close_to_the_fine_verified_time_on_racetrack_candidates(seed):
    """The search times 3 cm samples; what counts is the verified profile at the
    default 5 mm step (the study's final profile).  The first pass at 3 cm is
    close to it.  The verified profile at 3 cm refines its samples where the
    Hermite curvature misses the curve by more than the limits allow, so it
    is close too (without that its repairs of the coarse sampling once cost
    16 %)."""
    g_search, g_coarse = [], []
    for path in _racetrack_candidates(16, seed=seed):
        # the search estimates the two-step profile (the optimisation stage
        # is for final profiles only)
        t_fine = travel_time(path, LIM, polish=False, **FREE)
        t0 = search_travel_time(path, LIM, ds=0.03, **FREE)
        g_search.append(abs(t0 - t_fine) / t_fine)
        try:
            t_coarse = travel_time(path, LIM, ds=0.03, polish=False, **FREE)
        except InfeasibleProfileError:
            continue
        g_coarse.append(abs(t_coarse - t_fine) / t_fine)
        assert (search_travel_time(path, LIM, ds=0.03, repairs=40, **FREE)
                == travel_time(path, LIM, ds=0.03, **FREE))
    g_search = np.array(g_search)
    # measured on seeds 3 and 4: at most 2.7 %, median 0.3 %
    assert np.all(g_search < 0.04), g_search
    assert np.median(g_search) < 0.01
    assert np.max(g_coarse) < 0.01, g_coarse


def test_same_input_checks_as_the_verified_profile():
    path = CURVED["quarter_turn"]()
    for kw, exc in ((dict(v_start=10.0), InfeasibleProfileError),
                    (dict(v_start=-0.1), InfeasibleProfileError),
                    (dict(v_end=None, a_end=0.0), ArgumentError),
                    (dict(v_start="1"), ArgumentError),
                    (dict(v_start=math.nan), MintrajError)):
        with pytest.raises(exc):
            min_time_profile(path, LIM, **kw)
        with pytest.raises(exc):
            search_travel_time(path, LIM, **kw)
    with pytest.raises(ArgumentError, match="limits"):
        search_travel_time(path, {"v_max": 1.0})
    with pytest.raises(ArgumentError, match="repairs must be an integer >= 0, got -1"):
        search_travel_time(path, LIM, repairs=-1)
    with pytest.raises(ArgumentError, match="repairs must be an integer >= 0, got 2.0"):
        search_travel_time(path, LIM, repairs=2.0)


def _one_curve(x):
    p0, p5 = np.array([0.0, 0.0]), np.array([2.0, 1.5])
    chord = float(np.hypot(*(p5 - p0)))
    return Path([QuinticBezier.from_construction(p0, 0.0, x[0] * chord, 0.0,
                                                 p5, math.pi / 2, x[1] * chord, 0.0)],
                check=False)


@pytest.mark.parametrize("repairs", [0, 2, None])
def test_a_search_result_reports_the_verified_time(repairs):
    prob = TravelTimeProblem(build=_one_curve, limits=LIM, ds=0.03, search_repairs=repairs)
    res = minimize_travel_time(prob, [0.2, 0.2], [(0.05, 0.9), (0.05, 0.9)], max_iter=10)
    assert res.feasible and res.verified
    # the problem's default end is free
    t_v = min_time_profile(_one_curve(res.x), LIM, ds=0.03, **FREE).duration
    assert res.time == t_v
    if repairs is None:
        # the objective is the two-step profile, the result the final profile
        assert res.time_search == min_time_profile(_one_curve(res.x), LIM, ds=0.03,
                                                   polish=False, **FREE).duration
        assert res.time <= res.time_search
    else:
        assert res.time_search == search_travel_time(_one_curve(res.x), LIM, ds=0.03,
                                                     repairs=repairs, **FREE)


@pytest.mark.parametrize("ends", [{}, FREE], ids=["rest_to_rest", "free_end"])
def test_profile_knots_are_the_profiles_the_entry_points_time(ends):
    from mintraj.profile.core import profile_knots

    path = CURVED["quarter_turn"]()
    t, s, v, a = profile_knots(path, LIM, polish=None, **ends)
    assert t[-1] == min_time_profile(path, LIM, **ends).duration
    # the first pass, unproven, is not slower than the proven profile (whose
    # repairs only lower the speed)
    assert profile_knots(path, LIM, repairs=0, **ends)[0][-1] <= profile_knots(path, LIM, **ends)[0][-1]
    # a motion along the whole path from the start state, forwards only
    assert s[0] == 0.0 and s[-1] == pytest.approx(path.length, abs=1e-9)
    assert np.all(np.diff(t) > 0) and np.all(np.diff(s) >= 0) and np.all(v >= 0)
    assert (v[0], a[0]) == (0.0, 0.0)
    if not ends:
        assert (v[-1], a[-1]) == (0.0, 0.0)
    with pytest.raises(ArgumentError, match="repairs must be an integer >= 0, got True"):
        profile_knots(path, LIM, repairs=True)
