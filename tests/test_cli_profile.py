"""``mintraj profile`` through click's CliRunner."""

from __future__ import annotations

import csv
import json

import pytest
from click.testing import CliRunner

from mintraj.cli import main
from mintraj.geometry import Line, Path, demo_path


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory):
    f = tmp_path_factory.mktemp("paths") / "demo.json"
    demo_path().to_json(f)
    return f


def run(*args):
    return CliRunner().invoke(main, list(map(str, args)))


def test_json_output_with_paper_defaults(demo_file):
    res = run("profile", demo_file, "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert doc["duration_s"] > 0 and doc["samples"] > 1000
    assert doc["limits"] == {"v_max": 1.75, "a_r_max": 1.6, "a_t_max": 0.8,
                             "j_r_max": 16.0, "j_t_max": 12.0}
    assert doc["max_speed_ratio"] <= 1.0 + 1e-6
    assert doc["max_accel_ellipse"] <= 1.0025 and doc["max_jerk_ellipse"] <= 1.0025


def test_limits_file_and_flag_override(demo_file, tmp_path):
    toml = tmp_path / "lim.toml"
    toml.write_text("[limits]\nv_max = 1.0\na_r_max = 1.0\na_t_max = 0.5\nj_r_max = 5.0\nj_t_max = 5.0\n")
    base = json.loads(run("profile", demo_file, "--limits", toml, "--json").output)
    fast = json.loads(run("profile", demo_file, "--limits", toml, "--v-max", "1.5",
                          "--json").output)
    assert base["limits"]["v_max"] == 1.0 and fast["limits"]["v_max"] == 1.5
    assert fast["limits"]["a_t_max"] == 0.5
    assert fast["duration_s"] < base["duration_s"]


def test_csv_and_plot(demo_file, tmp_path):
    out, fig = tmp_path / "t.csv", tmp_path / "f.png"
    res = run("profile", demo_file, "--out", out, "--plot", fig, "--dt", "0.01")
    assert res.exit_code == 0, res.output
    rows = list(csv.reader(out.open()))
    assert rows[0] == "t,s,x,y,heading,curvature,v,a_t,a_r,j_t,j_r".split(",")
    assert float(rows[2][0]) == pytest.approx(0.01)
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_free_end_and_start_speed(tmp_path):
    f = tmp_path / "line.json"
    Path([Line((0.0, 0.0), (3.0, 0.0))]).to_json(f)
    stop = json.loads(run("profile", f, "--json").output)
    free = json.loads(run("profile", f, "--v-end", "free", "--v-start", "0.5", "--json").output)
    assert free["v_end"] is None and free["duration_s"] < stop["duration_s"]


def test_polish_choice(tmp_path):
    """--polish on/off/auto reach the profile: on a tight turn with the
    loaded AGV's limits (auto runs the stage there) the stage is faster."""
    from _profile_paths import sharp_path

    f = tmp_path / "sharp.json"
    sharp_path().to_json(f)
    lim = ["--v-max", 1.0, "--a-r-max", 2.0, "--a-t-max", 1.0, "--j-r-max", 4.0,
           "--j-t-max", 4.0]
    times = {}
    for mode in ("off", "on", "auto"):
        res = run("profile", f, *lim, "--polish", mode, "--json")
        assert res.exit_code == 0, res.output
        doc = json.loads(res.output)
        assert doc["max_jerk_ellipse"] <= 1.0025 and doc["max_accel_ellipse"] <= 1.0025
        times[mode] = doc["duration_s"]
    assert times["on"] < times["off"] and times["auto"] == times["on"]


@pytest.mark.parametrize(
    "args, msg",
    [
        (["--polish", "always"], "'always' is not one of 'auto', 'on', 'off'"),
        (["--v-start", "5"], "v_start = 5.0 m/s is above v_max"),
        (["--v-max", "-1"], "limit v_max must be > 0, got -1.0"),
        (["--v-end", "fast"], "expected a speed in m/s or 'free'"),
        (["--dt", "0"], "--dt must be > 0"),
    ],
)
def test_errors_exit_2_with_one_line(demo_file, args, msg):
    res = run("profile", demo_file, *args)
    assert res.exit_code == 2
    assert msg in res.output


def test_missing_path_file_exits_2(tmp_path):
    res = run("profile", tmp_path / "nope.json")
    assert res.exit_code == 2


@pytest.mark.parametrize("option", ["--out", "--plot"])
def test_unwritable_output_exits_2_naming_the_file(demo_file, tmp_path, option):
    target = tmp_path / "missing-dir" / "out.file"
    res = run("profile", demo_file, option, target)
    assert res.exit_code == 2, res.output
    assert str(target) in res.output and "Traceback" not in res.output
    assert not (tmp_path / "missing-dir").exists()


@pytest.mark.parametrize("command", ["racetrack", "warehouse"])
def test_study_with_an_uncreatable_out_dir_fails_before_the_run(tmp_path, command):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    res = run(command, "--out", blocker / "sub", "--quiet")
    assert res.exit_code == 2, res.output
    assert "output directory" in res.output and str(blocker / "sub") in res.output
    # it failed at once: no study ran, nothing was written
    assert "total time" not in res.output and blocker.read_text() == "not a directory"
