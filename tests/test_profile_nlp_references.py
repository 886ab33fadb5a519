"""The fast profile against stored NLP optima (no IPOPT at test time).

tests/data/nlp_references.json keeps the travel times that the reference NLP
(``method="nlp"``, CasADi + IPOPT; an optimiser no one here wrote) found on
the 33 cases of ``_profile_paths.nlp_gap_cases`` (Bézier chains, hairpins,
analytic arcs and S-curves, single turns; the paper's and the warehouse's
limits), written by ``benchmarks/bench_nlp_gap.py``; the live NLP runs in
tests/test_profile_nlp.py.  The default fast profile is within 1 % of each
and not more than 0.5 % below it (the NLP has 80 intervals, the profile a
piece per sample, so it may come out a little below).
"""

from __future__ import annotations

import json
from pathlib import Path as FsPath

import pytest

from _profile_paths import nlp_gap_cases
from mintraj import min_time_profile, travel_time
from mintraj.profile import accel_limited_speed
from mintraj.limits import PAPER_RACETRACK_LIMITS
from mintraj.scenarios.warehouse.layout import LOADED_LIMITS, UNLOADED_LIMITS

REFERENCES = json.loads((FsPath(__file__).parent / "data" / "nlp_references.json").read_text())
LIMITS = {"paper": PAPER_RACETRACK_LIMITS, "unloaded": UNLOADED_LIMITS, "loaded": LOADED_LIMITS}
CASES = dict(nlp_gap_cases())


@pytest.mark.parametrize("ref", REFERENCES["cases"],
                         ids=[f"{c['path']}-{c['limits']}" for c in REFERENCES["cases"]])
def test_within_one_percent_of_the_nlp(ref):
    sampled = CASES[ref["path"]]
    lim = LIMITS[ref["limits"]]
    if sampled.path is not None:
        fast = min_time_profile(sampled, lim).duration
    else:
        # analytic curves: samples without a Path (no Trajectory); the same
        # profile's duration
        fast = travel_time(sampled, lim, polish=None)
    gap = fast / ref["nlp_s"] - 1.0
    assert -5e-3 <= gap <= 1e-2, (fast, ref["nlp_s"])


@pytest.mark.parametrize("ref", REFERENCES["cases"],
                         ids=[f"{c['path']}-{c['limits']}" for c in REFERENCES["cases"]])
def test_step1_is_never_slower_than_the_nlp(ref):
    # step 1 keeps only the speed and acceleration limits: no motion under
    # every limit is faster (up to the NLP's discretisation, 1e-3)
    step1 = accel_limited_speed(CASES[ref["path"]], LIMITS[ref["limits"]])
    assert step1.duration <= ref["nlp_s"] * (1.0 + 1e-3)


def test_every_case_has_a_reference():
    assert {c["path"] for c in REFERENCES["cases"]} == set(CASES)
    assert len(REFERENCES["cases"]) == len(CASES) * len(LIMITS)
