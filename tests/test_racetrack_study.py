"""The racetrack study (paper section 6.1): a reduced version runs in CI, the full one is slow."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from mintraj.cli import main
from mintraj.geometry import Path
from mintraj.scenarios.racetrack.segmentation import Segmentation, segment_track
from mintraj.scenarios.racetrack.report import table_rows, write_run, write_table
from mintraj.scenarios.racetrack.study import PAPER_LIMITS, run_continued, run_racetrack, run_table
from mintraj.scenarios.racetrack.track import Track, default_track, packaged_track
from mintraj.verify import check_trajectory


def _edge_distance(points, poly):
    """Point-to-polyline distance written with numpy only (independent of the library)."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    out = np.empty(len(points))
    for k0 in range(0, len(points), 500):
        p = points[k0:k0 + 500]
        ap = p[:, None, :] - a[None]
        t = np.clip((ap * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
        q = a[None] + t[..., None] * ab[None]
        out[k0:k0 + 500] = np.sqrt(((p[:, None, :] - q) ** 2).sum(-1)).min(axis=1)
    return out


def _assert_inside(track: Track, path: Path, margin: float):
    """Every point of the path (every 5 mm) is inside the corridor polygon (matplotlib's
    test) and at least `margin` from both edges (numpy distance)."""
    from matplotlib.path import Path as MplPath

    pts = path.sample(0.005).points
    r, lft = track.right_boundary, track.left_boundary
    if track.closed:
        r, lft = np.vstack([r, r[:1]]), np.vstack([lft, lft[:1]])
        inside = MplPath(r).contains_points(pts) ^ MplPath(lft).contains_points(pts)
    else:
        # The path starts and ends on the track's end lines, the polygon's own
        # edges; the polygon test is meaningful for the points in between.
        inside = MplPath(np.vstack([r, lft[::-1]])).contains_points(pts[1:-1])
    assert inside.all(), f"{(~inside).sum()} path points outside the corridor"
    d = np.minimum(_edge_distance(pts, r), _edge_distance(pts, lft))
    assert d.min() >= margin - 1e-9, f"clearance {d.min():.4f} m < margin {margin} m"


def _reduced(n_segments=3) -> Segmentation:
    tr = default_track()
    seg = segment_track(tr)
    return Segmentation(track=tr, centerline=seg.centerline,
                        gates=seg.gates[: n_segments + 1], closed=False)


@pytest.fixture(scope="module")
def reduced_runs():
    seg = _reduced(2)
    return {nf: run_racetrack(seg.track, n_seg=1, n_free=nf, segmentation=seg, margin=0.02,
                              max_iter=6)
            for nf in (2, 5)}


@pytest.mark.parametrize("nf", [2, 5])
def test_reduced_study_path_is_inside_and_c2(reduced_runs, nf):
    res = reduced_runs[nf]
    assert res.inside and res.chain.feasible
    _assert_inside(res.track, res.path, margin=0.02)
    Path(res.path.segments, check=True)  # G2 joints (the library's check)
    for a, b in zip(res.path.segments, res.path.segments[1:]):
        assert a.end_curvature == pytest.approx(b.start_curvature, abs=1e-9)
    assert res.trajectory.v[0] == 0.0 and res.trajectory.v[-1] == pytest.approx(0.0, abs=1e-9)
    ts = res.segment_times_s
    assert len(ts) == 2 and np.all(np.diff(ts) > 0) and ts[-1] == pytest.approx(res.total_time_s)


@pytest.mark.parametrize("nf", [2, 5])
def test_reduced_study_is_within_limits(reduced_runs, nf):
    chk = check_trajectory(reduced_runs[nf].trajectory, PAPER_LIMITS)
    assert chk.ok(), chk


def test_reduced_study_reports_the_verified_profile_not_the_search_objective(reduced_runs):
    from mintraj.profile import min_time_profile

    for res in reduced_runs.values():
        again = min_time_profile(Path(res.path.segments), PAPER_LIMITS, ds=0.005)
        assert res.total_time_s == again.duration
        assert res.summary()["final_profile"]["ds_m"] == 0.005
        assert all(w.time == w.time and w.feasible for w in res.chain.windows)


def test_reduced_study_segment_times_are_read_at_the_joints(reduced_runs):
    res = reduced_runs[5]
    tr = res.trajectory
    for s_joint, t_joint in zip(res.path.joint_s[1:-1], res.segment_times_s[:-1]):
        st = tr.at_time(t_joint)
        assert float(np.asarray(st.s)) == pytest.approx(s_joint, abs=1e-6)


def test_outputs_are_complete_and_consistent(reduced_runs, tmp_path):
    res = reduced_runs[5]
    files = write_run(res, tmp_path / "run")
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    for key in ("segment_times_s", "total_time_s", "n_seg", "n_free", "runtime_s",
                "max_speed_ratio", "max_accel_ellipse", "max_jerk_ellipse", "limits_ok"):
        assert key in summary
    assert summary["total_time_s"] == pytest.approx(res.total_time_s, abs=1e-6)
    chk = check_trajectory(res.trajectory, PAPER_LIMITS)
    assert summary["max_accel_ellipse"] == pytest.approx(chk.accel, abs=1e-5)
    assert summary["max_jerk_ellipse"] == pytest.approx(chk.jerk, abs=1e-5)
    assert summary["limits_ok"] is chk.ok() is True
    back = Path.from_json(files["path.json"])
    assert back.length == pytest.approx(res.path.length, rel=1e-12)
    tr = Track.from_csv(files["track.csv"], closed=False)
    np.testing.assert_array_equal(tr.centerline, res.track.centerline)
    head = (tmp_path / "run" / "trajectory.csv").read_text().splitlines()[0]
    assert head == "t,s,x,y,heading,curvature,v,a_t,a_r,j_t,j_r"
    for png in ("path.png", "profile.png"):
        assert (tmp_path / "run" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_table_files(reduced_runs, tmp_path):
    results = [reduced_runs[2], reduced_runs[5]]
    write_table(results, tmp_path, figures=False)
    header, rows = table_rows(results)
    csv = (tmp_path / "table1.csv").read_text().splitlines()
    assert csv[0] == "N_seg,N_free,t_1_s,total_s"
    assert len(csv) == 3
    md = (tmp_path / "table1.md").read_text()
    assert "| 1 | 5 |" in md
    assert (tmp_path / "nseg1_nfree5" / "summary.json").exists()


def test_cli_rejects_a_bad_track_with_one_line(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("0,0,1,1\n1,0,-1,1\n2,0,1,1\n3,0,1,1\n")
    r = CliRunner().invoke(main, ["racetrack", "--track", str(bad), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2
    assert "negative w_right -1.0 at point 1" in r.output


def test_cli_runs_on_a_small_track(tmp_path):
    # The first 3.5 m of the default track (one segment) as a track file of its own.
    full = default_track()
    n = int(np.searchsorted(full.s, 3.5))
    small = Track(full.centerline[:n], full.w_right[:n], full.w_left[:n], name="small")
    f = tmp_path / "small.csv"
    small.to_csv(f)
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["racetrack", "--track", str(f), "--n-seg", "1", "--n-free", "2",
                                  "--out", str(out), "--quiet"])
    assert r.exit_code == 0, r.output
    s = json.loads((out / "summary.json").read_text())
    assert s["n_seg"] == 1 and s["n_free"] == 2 and s["inside_corridor"]
    assert s["total_time_s"] == pytest.approx(s["segment_times_s"][-1])


def test_run_continued_is_the_last_row_of_a_continued_table(monkeypatch):
    import types

    from mintraj.scenarios.racetrack import study

    # a clock that advances 1 s per reading of the study's own timer: the run
    # time counts the readings, not the machine's speed
    readings = iter(range(10**6))
    monkeypatch.setattr(study, "time", types.SimpleNamespace(perf_counter=lambda: next(readings)))
    seg = _reduced(2)
    res = run_continued(seg.track, n_seg=2, n_free=5, segmentation=seg, max_iter=4)
    one, two = run_table(seg.track, runs=((1, 5), (2, 5)), segmentation=seg, max_iter=4,
                         ftol=1e-4)
    assert res.n_seg == 2 and res.n_free == 5
    assert res.total_time_s == pytest.approx(two.total_time_s, rel=1e-12)
    # the row's run time covers its own run only (2 readings); the continued
    # run's covers the search with N_seg = 1 before it as well
    assert two.runtime_s == 1
    assert res.runtime_s == 3
    assert check_trajectory(res.trajectory, PAPER_LIMITS).ok()


def test_table_continuation_refines_the_smaller_window():
    """With continuation (the default), N_seg = 2 starts from the N_seg = 1
    result and may only refine it: never clearly slower."""
    seg = _reduced(3)
    one, two = run_table(seg.track, runs=((1, 5), (2, 5)), segmentation=seg, max_iter=6)
    assert two.total_time_s <= one.total_time_s + 0.01, (one.total_time_s, two.total_time_s)
    for r in (one, two):
        assert r.inside and check_trajectory(r.trajectory, PAPER_LIMITS).ok()


def test_a_window_checks_densely_where_its_kept_joint_fixes_the_next_segment(monkeypatch):
    """A window keeps its first segment and with it the next segment's start
    joint (position, heading, curvature).  The dense corridor check after a
    window covers the kept segment and the first quarter (of the curve
    parameter) of the window's next segment, so a kept joint that leaves the next segment no way to
    start inside the corridor is searched again with more margin (on gbr
    with the loaded limits such a joint made the lap leave the corridor by
    2.2 mm 0.25 m after it, where no later window could move it)."""
    from mintraj.scenarios.racetrack.corridor import CorridorSlacks

    seen = []
    verify = CorridorSlacks.verify

    def recorded(self, i, segment, **kw):
        seen.append((i, np.asarray(segment.control_points).copy()))
        return verify(self, i, segment, **kw)

    monkeypatch.setattr(CorridorSlacks, "verify", recorded)
    seg = _reduced(3)
    res = run_racetrack(seg.track, n_seg=2, n_free=5, segmentation=seg, max_iter=4)
    kept = res.chain.segments
    windows = seen[:-len(kept)]  # the rest is the result's own dense check, one per segment
    # windows 0 and 1 hold two segments: each checks its kept segment, then
    # the head of the next one, which starts at the kept segment's end
    for k in (0, 1):
        i_kept = [n for n, (i, _) in enumerate(windows) if i == k][-1]
        i_head, head = windows[i_kept + 1]
        assert i_head == k + 1
        assert windows[i_kept][1] == pytest.approx(np.asarray(kept[k].control_points), abs=1e-12)
        assert head[0] == pytest.approx(np.asarray(kept[k].control_points)[-1], abs=1e-12)
        # a piece of it, checked before the next window's search, not that search's result
        assert np.hypot(*(head[-1] - np.asarray(kept[k + 1].control_points)[-1])) > 1e-3


def test_a_window_starts_where_the_previous_one_ended(monkeypatch):
    """Each window's search starts from the previous window's result and, for
    the segment entering the window, from the previous window's look-ahead
    (the heuristic's segment from the previous result's last joint), not from
    a heuristic segment guessed from some other joint: the start the previous
    window was timed and checked with."""
    import mintraj.optimize.receding as receding

    starts = []
    search = receding.minimize_travel_time

    def recorded(problem, x0, bounds, **kw):
        res = search(problem, x0, bounds, **kw)
        starts.append((problem.build(np.asarray(x0), check=False),
                       problem.build(res.x, check=False)))
        return res

    monkeypatch.setattr(receding, "minimize_travel_time", recorded)
    seg = _reduced(4)
    run_racetrack(seg.track, n_seg=2, n_free=5, segmentation=seg, max_iter=4)
    assert len(starts) == 4  # one search per window, none repeated
    # window 1 holds segments 1, 2 and the look-ahead 3; window 2 segments 2, 3
    for k, entering in ((1, -2), (2, -1)):
        start, _ = starts[k]
        _, previous = starts[k - 1]
        # the warm-started segment before it: the previous window's second
        assert start.segments[entering - 1].control_points == pytest.approx(
            previous.segments[-2].control_points, rel=1e-12, abs=1e-12)
        assert start.segments[entering].control_points == pytest.approx(
            previous.segments[-1].control_points, rel=1e-12, abs=1e-12)


def test_a_continued_window_never_starts_from_a_refolded_initial_segment():
    """Under continuation the segment entering a window comes from the
    initial chain (its d1, d5 and end joint) but starts where the window's
    previous segment now ends.  Re-anchored there, an initial segment with
    a long start tangent folds into a near-cusp; the window's search could
    time none of its points, kept that start, and the final profile refused
    the lap ("segment 3 has a cusp or nearly"), as on gbr with the loaded
    limits.  Such a segment is replaced by the heuristic's segment from that
    joint, so every window starts from a timed point and the lap is valid."""
    import dataclasses

    from mintraj.optimize.receding import _chord

    seg = _reduced(4)
    chain = run_racetrack(seg.track, n_seg=1, n_free=5, segmentation=seg, max_iter=4).chain
    d1 = np.array(chain.d1, dtype=float)
    d5 = np.array(chain.d5, dtype=float)
    # within the search's bounds (d <= 0.9 chord), but folding once its start moves
    d1[3], d5[3] = 0.9 * _chord(seg.gates, 3), 0.3 * _chord(seg.gates, 3)
    res = run_racetrack(seg.track, n_seg=1, n_free=5, segmentation=seg, max_iter=4,
                        initial=dataclasses.replace(chain, d1=d1, d5=d5))
    assert all(math.isfinite(w.time_start) and w.feasible for w in res.chain.windows)
    assert res.check.ok()
    assert res.min_clearance >= 0.0


@pytest.mark.slow
def test_full_table_on_the_default_track(tmp_path):
    results = run_table(default_track())
    write_table(results, tmp_path)
    tot = {(r.n_seg, r.n_free): r.total_time_s for r in results}
    for r in results:
        assert r.inside
        assert check_trajectory(r.trajectory, PAPER_LIMITS).ok()
    assert all(9.0 <= t <= 12.5 for t in tot.values()), tot
    for ns in (1, 2, 3):
        assert tot[(ns, 5)] <= tot[(ns, 2)] + 0.05, tot
    # with continuation a larger window refines the smaller one's result
    for nf in (2, 5):
        assert tot[(3, nf)] <= tot[(2, nf)] + 0.02 and tot[(2, nf)] <= tot[(1, nf)] + 0.02, tot


@pytest.mark.slow
def test_full_lap_of_aut():
    tr = packaged_track("aut")
    res = run_racetrack(tr, n_seg=3, n_free=5)
    assert res.inside
    _assert_inside(tr, res.path, 0.0)
    assert math.isfinite(res.total_time_s)


def test_shipped_tracks_load_by_name():
    from mintraj.scenarios.racetrack.track import load_track, packaged_track_names

    assert {"aut", "gbr"} <= set(packaged_track_names())
    aut = load_track("aut")
    assert aut.closed and 80.0 < aut.length < 110.0
    assert load_track("default").name == "default"


@pytest.mark.parametrize("value", ["no-such-track", "nowhere/x.csv"])
def test_cli_rejects_an_unknown_track_with_one_line(tmp_path, value):
    r = CliRunner().invoke(main, ["racetrack", "--track", value, "--out", str(tmp_path / "o")])
    assert r.exit_code == 2
    assert f"track {value!r} is neither a file nor a shipped track" in r.output
    assert len(r.output.strip().splitlines()) == 1
