"""Issue 16: the refined mode, flying laps, sampling by the motion's scales, full-size tracks."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from mintraj.cli import main
from mintraj.geometry import Path
from mintraj.limits import Limits
from mintraj.optimize.refine import FreeChain, gradient_groups, split_segments
from mintraj.profile import min_time_profile
from mintraj.scenarios.racetrack.refined import refine_racetrack
from mintraj.scenarios.racetrack.sampling import motion_steps
from mintraj.scenarios.racetrack.segmentation import Segmentation, segment_track
from mintraj.scenarios.racetrack.study import PAPER_LIMITS, run_racetrack
from mintraj.scenarios.racetrack.track import (Track, circuit_track, default_track,
                                               packaged_track)
from mintraj.verify import check_trajectory

from test_racetrack_study import _assert_inside, _reduced

CAR = Limits(v_max=80.0, a_r_max=15.0, a_t_max=8.0, j_r_max=60.0, j_t_max=40.0)


def _small_loop() -> Track:
    """A closed 24 m circuit on the paper's scale (the Monza-sized generator, shrunk)."""
    big = circuit_track(length=5800.0, half_width=6.0, spacing=5.0, seed=1)
    c = big.centerline * (24.0 / big.length)
    w = np.full(len(c), 0.45)
    return Track(c[::5], w[::5], w[::5].copy(), closed=True, name="small-loop")


@pytest.fixture(scope="module")
def loop_run():
    # the study's own iteration budget: with fewer, SLSQP can stop before a
    # window is feasible (the run then fails, as it must)
    return run_racetrack(_small_loop(), n_seg=1, n_free=5)


# ------------------------------------------------------------------ sampling


def test_steps_at_the_paper_limits_are_the_validated_ones():
    seg = segment_track(default_track())
    from mintraj.scenarios.racetrack.study import default_bounds

    st = motion_steps(PAPER_LIMITS, default_bounds(seg, 0.0).kappa_max)
    assert st.final == pytest.approx(0.005, rel=1e-12)
    assert st.search == pytest.approx(0.03, rel=1e-12)
    assert st.slack_spacing == pytest.approx(0.04, rel=1e-12)
    assert st.check <= 0.005


def test_steps_scale_with_the_motion():
    """Lengths x L, times x sqrt(L) (v x sqrt(L), a unchanged, j / sqrt(L)): the
    jerk-ramp lengths, and so the steps, scale by L."""
    lam = 400.0
    big = Limits(v_max=1.75 * lam**0.5, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0 / lam**0.5,
                 j_t_max=12.0 / lam**0.5)
    a = motion_steps(PAPER_LIMITS, 2.0)
    b = motion_steps(big, 2.0 / lam)
    assert b.final == pytest.approx(lam * a.final, rel=1e-9)
    assert b.check <= 0.004


# ---------------------------------------------------------- chain operations


def test_split_and_free_chain_reproduce_the_path():
    seg = _reduced(2)
    segs = run_racetrack(seg.track, n_seg=1, n_free=2, segmentation=seg, max_iter=1).path.segments
    halves = split_segments(segs, [2] * len(segs))
    assert len(halves) == 2 * len(segs)
    lam = np.linspace(0.0, 1.0, 41)
    for k, sg in enumerate(segs):
        # de Casteljau at 1/2: the halves are the curve on [0, 1/2] and [1/2, 1]
        np.testing.assert_allclose(halves[2 * k].curve(lam), sg.curve(lam / 2), atol=1e-12)
        np.testing.assert_allclose(halves[2 * k + 1].curve(lam), sg.curve(0.5 + lam / 2),
                                   atol=1e-12)
    again = FreeChain.from_segments(halves).segments()
    for a, b in zip(halves, again):
        np.testing.assert_allclose(a.control_points, b.control_points, atol=1e-9)
    Path(again, check=True)  # still G2 at every joint


@pytest.mark.parametrize("n", [1, 5, 6, 7, 13, 25, 26, 40])
@pytest.mark.parametrize("closed", [False, True])
def test_gradient_groups_keep_their_distance(n, closed):
    groups = gradient_groups(n, closed, 6)
    assert sorted(o for g in groups for o in g) == list(range(n))
    for g in groups:
        for a in g:
            for b in g:
                if a != b:
                    d = abs(a - b)
                    assert (min(d, n - d) if closed else d) >= 6


# ---------------------------------------------------------------- flying lap


def test_flying_lap_is_periodic_and_c2_across_the_line(loop_run):
    res = loop_run
    fp = res.summary()
    assert fp["start"] == "flying" and fp["line_speed_m_s"] > 0.0
    segs = res.path.segments
    first, last = segs[0], segs[-1]
    np.testing.assert_allclose(first.control_points[0], last.control_points[-1], atol=1e-9)
    t0, t1 = first.curve(0.0, 1), last.curve(1.0, 1)
    assert abs(t0[0] * t1[1] - t0[1] * t1[0]) < 1e-9 * np.hypot(*t0) * np.hypot(*t1)
    assert first.start_curvature == pytest.approx(last.end_curvature, abs=1e-9)
    tr = res.trajectory
    assert tr.v[0] == pytest.approx(tr.v[-1], abs=1e-5 * PAPER_LIMITS.v_max)
    assert tr.a_t[0] == pytest.approx(tr.a_t[-1], abs=1e-3 * PAPER_LIMITS.a_t_max)
    assert check_trajectory(tr, PAPER_LIMITS).ok()
    _assert_inside(res.track, res.path, 0.0)


def test_flying_lap_is_the_middle_lap_of_three_from_rest(loop_run):
    """An independent construction: three laps from rest to rest; the middle
    one forgets the start and does not see the stop."""
    from mintraj.scenarios.racetrack.lap import flying_lap

    segs = list(loop_run.path.segments)
    # both with the two-step profile alone (the optimisation stage, run on
    # paths of different lengths, would compare two different polishes)
    fly, _, _ = flying_lap(segs, PAPER_LIMITS, ds=0.01)
    three = Path(segs * 3)
    traj = min_time_profile(three, PAPER_LIMITS, ds=0.01, polish=False)
    lap = loop_run.path.length
    t1, t2 = np.interp([lap, 2 * lap], traj.s, traj.t)
    assert fly.duration == pytest.approx(t2 - t1, rel=2e-4)
    assert loop_run.total_time_s < t1 + 1e-9  # faster than the first lap from rest


def test_flying_start_needs_a_closed_track():
    from mintraj.errors import MintrajError

    seg = _reduced(1)
    with pytest.raises(MintrajError, match="open"):
        run_racetrack(seg.track, n_seg=1, n_free=2, segmentation=seg, start="flying")


# ------------------------------------------------------------------- refine


@pytest.fixture(scope="module")
def refined_pair():
    seg = _reduced(2)
    paper = run_racetrack(seg.track, n_seg=1, n_free=5, segmentation=seg, max_iter=4)
    return paper, refine_racetrack(paper, max_iter=6)


def test_refined_lap_is_valid_and_not_slower(refined_pair):
    paper, ref = refined_pair
    assert ref.total_time_s <= paper.total_time_s + 1e-9
    assert len(ref.path.segments) == 2 * len(paper.path.segments)
    assert check_trajectory(ref.trajectory, PAPER_LIMITS).ok()
    _assert_inside(ref.track, ref.path, 0.0)
    Path(ref.path.segments, check=True)
    # the same start as the paper mode: rest at the centre of the start line, kappa = 0
    np.testing.assert_allclose(ref.path.segments[0].control_points[0],
                               paper.path.segments[0].control_points[0], atol=1e-12)
    assert ref.path.segments[0].start_curvature == pytest.approx(0.0, abs=1e-12)
    s = ref.summary()
    assert s["mode"] == "refined"
    assert s["refine"]["paper_total_time_s"] == pytest.approx(paper.total_time_s, abs=1e-6)
    assert s["total_time_s"] == pytest.approx(ref.total_time_s, abs=1e-6)


def test_refine_chain_keeps_only_a_chain_its_dense_check_accepts(loop_run):
    """The slacks sample the curves; the refinement's result is the fastest
    feasible chain the dense check accepts, among the fastest it evaluated,
    or the start (on gbr with the loaded limits the fastest left the
    corridor by 1.9 mm between the slack samples).  With the path's length
    as the cheap objective: a check that refuses every chain shorter than
    a bound gets the fastest chain at or above it, one that refuses all
    gets the start."""
    from mintraj.optimize.refine import refine_chain
    from mintraj.scenarios.racetrack.study import corridor_slacks, default_bounds

    res = loop_run
    bounds = default_bounds(res.segmentation, 0.0)
    slacks = corridor_slacks(res.segmentation, 0.0, bounds,
                             motion_steps(PAPER_LIMITS, bounds.kappa_max))
    chain = FreeChain.from_segments(res.path.segments)

    def run(verify):
        seen = []

        def checked(segs):
            seen.append(sum(sg.length for sg in segs))
            return verify(segs)

        out = refine_chain(chain, lambda segs: np.array([sg.length for sg in segs]),
                           lambda i, sg: slacks(i, [sg]), closed=True, length_scale=0.9,
                           kappa_max=bounds.kappa_max, max_iter=8, group_spacing=3,
                           verify=checked, n_verify=10)
        return out, seen

    free, seen_free = run(lambda segs: True)
    assert len(seen_free) == 1 and free.time < res.path.length - 1e-4
    # a bound just above the fastest chain: the check refuses it and must
    # accept the next one (whichever that is; SLSQP's evaluations are not
    # known in advance, so no bound further up is sure to have one below the
    # start)
    bound = free.time * (1.0 + 1e-9)
    held, seen_held = run(lambda segs: sum(sg.length for sg in segs) >= bound)
    assert held.time >= bound - 1e-12 and held.time < res.path.length
    assert seen_held[0] == pytest.approx(free.time, rel=1e-12) and len(seen_held) >= 2
    assert sum(sg.length for sg in held.chain.segments()) == pytest.approx(held.time, rel=1e-12)
    assert seen_held == sorted(seen_held) and len(seen_held) <= 10
    none, _ = run(lambda segs: False)
    assert none.time == pytest.approx(res.path.length, rel=1e-12)
    np.testing.assert_allclose(np.asarray(none.chain.segments()[3].control_points),
                               np.asarray(res.path.segments[3].control_points), atol=1e-12)


def test_refine_chain_keeps_a_closed_chain_closed_and_inside(loop_run):
    """The refinement's mechanics on a lap, with a cheap objective (the path's
    length, whose optimum is known to be shorter than any racing line):
    the line joint is shared, so the chain stays C2 across the line."""
    from mintraj.optimize.refine import refine_chain
    from mintraj.scenarios.racetrack.study import corridor_slacks, default_bounds

    res = loop_run
    bounds = default_bounds(res.segmentation, 0.0)
    slacks = corridor_slacks(res.segmentation, 0.0, bounds,
                             motion_steps(PAPER_LIMITS, bounds.kappa_max))
    chain = FreeChain.from_segments(res.path.segments)
    out = refine_chain(chain, lambda segs: np.array([sg.length for sg in segs]),
                       lambda i, sg: slacks(i, [sg]), closed=True, length_scale=0.9,
                       kappa_max=bounds.kappa_max, max_iter=8, group_spacing=3)
    segs = out.chain.segments()
    assert out.time < res.path.length - 1e-4
    assert out.time == pytest.approx(sum(sg.length for sg in segs), rel=1e-12)
    Path(segs, check=True)
    np.testing.assert_allclose(segs[0].control_points[0], segs[-1].control_points[-1], atol=1e-12)
    assert segs[0].start_curvature == pytest.approx(segs[-1].end_curvature, abs=1e-9)
    _assert_inside(res.track, Path(segs), 0.0)


@pytest.mark.slow
def test_refined_lap_on_a_closed_track_is_a_flying_lap(loop_run):
    ref = refine_racetrack(loop_run, max_iter=2, split=1)
    assert len(ref.path.segments) == len(loop_run.path.segments)
    assert ref.total_time_s <= loop_run.total_time_s + 1e-9
    assert ref.summary()["start"] == "flying"
    first, last = ref.path.segments[0], ref.path.segments[-1]
    np.testing.assert_allclose(first.control_points[0], last.control_points[-1], atol=1e-9)
    assert first.start_curvature == pytest.approx(last.end_curvature, abs=1e-9)
    # periodic to the flying lap's own tolerance (lap._V_TOL, 1e-5 v_max)
    assert ref.trajectory.v[0] == pytest.approx(ref.trajectory.v[-1], abs=1e-5 * PAPER_LIMITS.v_max)
    assert check_trajectory(ref.trajectory, PAPER_LIMITS).ok()
    _assert_inside(ref.track, ref.path, 0.0)


# ----------------------------------------------------------------------- CLI


def test_cli_refine_writes_both_lap_times(tmp_path):
    full = default_track()
    n = int(np.searchsorted(full.s, 3.5))
    small = Track(full.centerline[:n], full.w_right[:n], full.w_left[:n], name="small")
    f = tmp_path / "small.csv"
    small.to_csv(f)
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["racetrack", "--track", str(f), "--n-seg", "1", "--n-free",
                                  "2", "--refine", "--out", str(out), "--quiet"])
    assert r.exit_code == 0, r.output
    s = json.loads((out / "summary.json").read_text())
    assert s["mode"] == "refined" and s["start"] == "standing"
    assert s["total_time_s"] <= s["refine"]["paper_total_time_s"] + 1e-9
    assert "paper mode" in r.output and "refined" in r.output


@pytest.mark.parametrize("args, match", [
    (["--table", "--refine"], "--refine applies to a single run"),
    (["--start", "flying"], "a flying lap needs a closed track"),
])
def test_cli_rejects_bad_combinations(tmp_path, args, match):
    r = CliRunner().invoke(main, ["racetrack", *args, "--out", str(tmp_path / "o"), "--quiet"])
    assert r.exit_code == 2, r.output
    assert match in r.output


def test_cli_exits_1_when_a_lap_breaks_a_check(tmp_path, monkeypatch):
    import mintraj.feasibility as feasibility

    monkeypatch.setattr(feasibility, "racetrack_violation", lambda res: "the lap breaks a limit")
    full = default_track()
    n = int(np.searchsorted(full.s, 3.5))
    small = Track(full.centerline[:n], full.w_right[:n], full.w_left[:n], name="small")
    f = tmp_path / "small.csv"
    small.to_csv(f)
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["racetrack", "--track", str(f), "--n-seg", "1", "--n-free",
                                  "2", "--out", str(out), "--quiet"])
    assert r.exit_code == 1
    assert "the lap breaks a limit" in r.output
    assert not (out / "summary.json").exists()


# ---------------------------------------------------------- full-size tracks


def test_a_stretch_of_a_monza_sized_circuit():
    """CI's reduced version of the full-size lap: three segments of the 5.8 km
    circuit with car-like limits and a 1 m margin."""
    tr = circuit_track(seed=1)
    seg = segment_track(tr)
    part = Segmentation(track=tr, centerline=seg.centerline, gates=seg.gates[:4], closed=False)
    res = run_racetrack(tr, CAR, n_seg=2, n_free=5, margin=1.0, segmentation=part,
                        start="standing", v_end=None)
    assert res.summary()["final_profile"]["ds_m"] > 0.05  # not the robot's 5 mm
    assert check_trajectory(res.trajectory, CAR).ok()
    pts = res.path.sample(0.005).points
    assert tr.clearance(pts).min() >= 1.0 - 1e-9


@pytest.mark.slow
def test_full_lap_of_a_monza_sized_circuit():
    tr = circuit_track(seed=1)
    res = run_racetrack(tr, CAR, n_seg=3, n_free=5, margin=1.0)
    assert res.summary()["start"] == "flying"
    assert check_trajectory(res.trajectory, CAR).ok()
    assert tr.clearance(res.path.sample(0.005).points).min() >= 1.0 - 1e-9


# ------------------------------------------------------------------ corridor


def test_margin_is_clearance_to_the_resolved_edges_at_aut_fold():
    """At aut's sharp corner the inner edge's raw polyline folds over itself;
    the resolved edge cuts the fold at its crossing, and clearance (so the
    margin) is the distance to the resolved edges, which never cross."""
    from mintraj.geometry.polyline import first_self_crossing

    tr = packaged_track("aut")
    raw = {"right": tr.right_edge, "left": tr.left_edge}
    res = {"right": tr.right_boundary, "left": tr.left_boundary}
    folded = [k for k in raw if first_self_crossing(np.ascontiguousarray(raw[k]), True)[0] >= 0]
    assert folded, "aut's raw edges are expected to fold"
    for k in folded:
        assert first_self_crossing(np.ascontiguousarray(res[k]), True)[0] < 0
    # near (9.3, -0.94): points of the corridor between the raw fold and the
    # resolved edge are inside, and their clearance is their distance to the
    # resolved edges (a numpy oracle)
    k = folded[0]
    near = np.hypot(*(raw[k] - [9.3, -0.94]).T) < 0.6
    assert near.any()
    centre = tr.centerline[np.argmin(np.hypot(*(tr.centerline - [9.3, -0.94]).T))]
    pts = centre + np.linspace(-0.3, 0.3, 61)[:, None] * np.array([[1.0, 0.0]])
    clear = tr.clearance(pts)

    def dist(p, poly):
        a, b = poly, np.roll(poly, -1, axis=0)
        ab = b - a
        t = np.clip(((p - a) * ab).sum(1) / (ab * ab).sum(1), 0, 1)
        return np.hypot(*(a + t[:, None] * ab - p).T).min()

    ref = np.array([min(dist(p, tr.right_boundary), dist(p, tr.left_boundary)) for p in pts])
    inside = clear > 0
    np.testing.assert_allclose(clear[inside], ref[inside], atol=1e-9)
    assert math.isfinite(float(clear.max()))
