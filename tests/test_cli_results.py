"""The command line's promises about results and inputs.

A result that breaks a limit or leaves the corridor exits with status 1 and
one sentence saying what and where, and writes nothing unless asked; bad
input exits with status 2 before anything is computed or created.
"""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from click.testing import CliRunner

from mintraj import Limits, min_time_profile
from mintraj.cli import main
from mintraj.geometry import Line, Path, QuinticBezier, demo_path


def run(*args):
    return CliRunner().invoke(main, list(map(str, args)))


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory):
    f = tmp_path_factory.mktemp("paths") / "demo.json"
    demo_path().to_json(f)
    return f


@pytest.fixture(scope="module")
def kinked_file(tmp_path_factory):
    """Two lines meeting at a 0.01 rad heading kink: driving through it at
    speed turns the velocity in no time, which no acceleration limit allows."""
    f = tmp_path_factory.mktemp("paths") / "kink.json"
    Path([Line((0, 0), (3, 0)), Line((3, 0), (6, 0.03))], check=False).to_json(f)
    return f


# ------------------------------------------------------------ exit status 1
def test_a_profile_that_breaks_a_limit_exits_1_and_writes_nothing(kinked_file, tmp_path):
    out, fig = tmp_path / "t.csv", tmp_path / "f.png"
    res = run("profile", kinked_file, "--joint-tolerance", 0.1, "--out", out, "--plot", fig)
    assert res.exit_code == 1, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and "breaks the acceleration limit" in lines[0]
    # where: at the kink, 3 m along the path
    s = float(lines[0].split("s = ")[1].split(" m")[0])
    assert s == pytest.approx(3.0, abs=0.01)
    assert not out.exists() and not fig.exists()


def test_keep_infeasible_writes_the_outputs_marked_and_still_exits_1(kinked_file, tmp_path):
    out, fig = tmp_path / "t.csv", tmp_path / "f.png"
    res = run("profile", kinked_file, "--joint-tolerance", 0.1, "--out", out, "--plot", fig,
              "--keep-infeasible", "--json")
    assert res.exit_code == 1
    doc = json.loads(res.stdout)
    assert doc["feasible"] is False and "acceleration limit" in doc["violation"]
    assert doc["max_accel_ellipse"] > 1.0025
    assert out.read_text().startswith("t,s,x,y") and fig.read_bytes()[:4] == b"\x89PNG"


def test_the_check_step_does_not_follow_the_export_step(demo_file, tmp_path):
    res = run("profile", demo_file, "--dt", 100, "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["samples"] == 2 and doc["check_dt_s"] <= 1e-3 and doc["feasible"] is True


def test_racetrack_violation_names_the_place(tmp_path):
    """A run whose path is closer to an edge than the margin asks is reported with
    the clearance and the place where it is smallest (the dense clearance's argmin)."""
    import dataclasses

    from mintraj.feasibility import racetrack_violation
    from mintraj.scenarios.racetrack.segmentation import Segmentation, segment_track
    from mintraj.scenarios.racetrack.study import run_racetrack
    from mintraj.scenarios.racetrack.track import default_track

    tr = default_track()
    seg = segment_track(tr)
    seg = Segmentation(track=tr, centerline=seg.centerline, gates=seg.gates[:3], closed=False)
    res = run_racetrack(tr, n_seg=1, n_free=2, segmentation=seg, max_iter=3)
    assert racetrack_violation(res) is None
    tight = dataclasses.replace(res, margin=res.min_clearance + 0.01)
    problem = racetrack_violation(tight)
    assert "comes too close to the edge" in problem and "10.00 mm short" in problem
    x = float(problem.split("x = ")[1].split(" m")[0])
    y = float(problem.split("y = ")[1].split(" m")[0])
    assert tr.clearance(np.array([[x, y]]))[0] == pytest.approx(res.min_clearance, abs=2e-3)


def _polyline_distance(point, poly):
    """Distance from a point to a polyline, numpy only (independent of the library)."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(((point - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    return float(np.min(np.hypot(*(a + t[:, None] * ab - point).T)))


def test_racetrack_run_closer_to_the_edge_than_the_margin_exits_1(tmp_path):
    """A zigzag corridor (±0.3 m every metre, 0.5 m to each edge) with a 0.4 m
    margin: the path cannot keep it, the command says where and writes nothing;
    with --keep-infeasible it writes the run, marked."""
    from mintraj.scenarios.racetrack.track import Track

    f = tmp_path / "zigzag.csv"
    f.write_text("".join(f"{float(i)},{0.3 if i % 2 == 0 else -0.3},0.5,0.5\n" for i in range(11)))
    out = tmp_path / "out"
    args = ["racetrack", "--track", f, "--margin", 0.4, "--n-seg", 1, "--n-free", 2,
            "--no-continuation", "--out", out, "--quiet"]
    res = run(*args)
    assert res.exit_code == 1, res.output
    (line,) = res.output.strip().splitlines()
    assert "the N_seg=1, N_free=2 run on track 'zigzag'" in line and "nothing written" in line
    x = float(line.split("x = ")[1].split(" m")[0])
    y = float(line.split("y = ")[1].split(" m")[0])
    track = Track.from_csv(f)
    edge = min(_polyline_distance(np.array([x, y]), track.right_boundary),
               _polyline_distance(np.array([x, y]), track.left_boundary))
    assert edge < 0.4
    assert not out.exists()
    res = run(*args, "--keep-infeasible")
    assert res.exit_code == 1
    assert json.loads((out / "summary.json").read_text())["inside_corridor"] is False
    assert "comes too close to the edge" in (out / "INFEASIBLE.txt").read_text() or \
        "leaves the corridor" in (out / "INFEASIBLE.txt").read_text()


def test_warehouse_violation_checks_every_leg_against_its_load():
    from mintraj.feasibility import warehouse_violation

    fast = Limits(v_max=2.0, a_r_max=2.0, a_t_max=1.0, j_r_max=8.0, j_t_max=8.0)
    traj = min_time_profile(Path([Line((0, 0), (5, 0))]), fast)
    legs = {("A", "B", "F", "loaded"): traj, ("B", "A", "N", "unloaded"): traj}
    ok = SimpleNamespace(layout=SimpleNamespace(loaded=fast, unloaded=fast), legs=legs)
    assert warehouse_violation(ok) is None
    slow = SimpleNamespace(layout=SimpleNamespace(loaded=fast, unloaded=fast.replace(v_max=1.5)),
                           legs=legs)
    problem = warehouse_violation(slow)
    assert problem.startswith("the unloaded leg B -> A on path N breaks the speed limit")


# -------------------------------------------------- inputs before any work
def test_an_unknown_figure_format_fails_before_any_work(demo_file, tmp_path):
    out = tmp_path / "t.csv"
    res = run("profile", demo_file, "--out", out, "--plot", tmp_path / "fig.xyz")
    assert res.exit_code == 2
    assert "unknown format 'xyz'" in res.output and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize("args, msg", [
    (["--margin", "-0.1"], "--margin must be finite and >= 0"),
    (["--margin", "nan"], "--margin must be finite and >= 0"),
    (["--margin", "0.5"], "too narrow for margin 0.5"),
])
def test_racetrack_bad_inputs_leave_no_folder(tmp_path, args, msg):
    out = tmp_path / "out"
    res = run("racetrack", "--out", out, *args)
    assert res.exit_code == 2, res.output
    assert msg in res.output and not out.exists()


def test_a_too_short_track_leaves_no_folder(tmp_path):
    f = tmp_path / "short.csv"
    f.write_text("0,0,0.5,0.5\n0.1,0,0.5,0.5\n0.2,0,0.5,0.5\n")
    out = tmp_path / "out"
    res = run("racetrack", "--track", f, "--out", out)
    assert res.exit_code == 2, res.output
    assert not out.exists() and "Traceback" not in res.output


def test_warehouse_bad_layout_leaves_no_folder(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = not toml [")
    out = tmp_path / "out"
    res = run("warehouse", "--layout", bad, "--out", out)
    assert res.exit_code == 2 and not out.exists()


def test_a_limits_file_is_completed_by_the_flags(demo_file, tmp_path):
    toml = tmp_path / "lim.toml"
    toml.write_text("v_max = 1.75\na_r_max = 1.6\na_t_max = 0.8\nj_r_max = 16\n")
    res = run("profile", demo_file, "--limits", toml, "--json")
    assert res.exit_code == 2 and "missing limit key(s) j_t_max" in res.output
    res = run("profile", demo_file, "--limits", toml, "--j-t-max", 12, "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["limits"]["j_t_max"] == 12.0


def test_joint_tolerance_accepts_a_path_written_with_few_decimals(tmp_path):
    """A path from another tool, coordinates rounded to 6 decimals: its heading
    mismatch is above the default 1e-6 rad; --joint-tolerance lets it through and
    the profile is still checked."""
    turn = QuinticBezier.from_construction(
        p0=(2.0, 0.0), phi1=0.0, d1=0.8, kappa0=0.0,
        p5=(4.0, 2.0), phi5=math.pi / 2, d5=0.8, kappa5=0.0)
    doc = Path([Line((0, 0), (2, 0)), turn, Line((4, 2), (4, 4))]).to_dict()
    for seg in doc["segments"]:
        for key in ("start", "end", "control_points"):
            if key in seg:
                seg[key] = np.round(np.asarray(seg[key]) + 1.3e-6 * np.pi, 6).tolist()
    doc["segments"][1]["control_points"][1][1] += 4e-6  # a heading kink of ~5e-6 rad
    f = tmp_path / "rounded.json"
    f.write_text(json.dumps(doc))
    res = run("profile", f)
    assert res.exit_code == 2 and "not continuous in heading" in res.output
    assert "--joint-tolerance" in run("profile", "--help").output
    res = run("profile", f, "--joint-tolerance", 1e-4, "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["feasible"] is True


def test_v_end_up_to_v_max_is_not_refused_by_the_command_line(demo_file):
    res = run("profile", demo_file, "--v-end", 1.2, "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["v_end"] == 1.2
    res = run("profile", demo_file, "--v-end", 1.8, "--json")
    assert res.exit_code == 2 and "v_max" in res.output


def test_geometry_argument_errors_are_mintraj_errors():
    from mintraj import ArgumentError, MintrajError

    assert issubclass(ArgumentError, MintrajError)
    with pytest.raises(ArgumentError, match="control points of a quintic Bézier curve must be numbers"):
        QuinticBezier([["a", "b"]] * 6)
    with pytest.raises(ArgumentError, match=r"write Path\(\[segment\]\)"):
        Path(Line((0, 0), (1, 0)))
    with pytest.raises(ArgumentError, match="sequence of segments"):
        Path(3)
