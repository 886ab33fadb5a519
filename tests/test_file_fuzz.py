"""Every file reader, fed malformed bytes (hypothesis): a valid object or one
MintrajError whose message names the file, never another exception, never a
NaN or None in what it returns.  And the commands: exit status 2, one line,
no traceback, no output file."""

from __future__ import annotations

import math
import os
from importlib import resources
from pathlib import Path as FsPath

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mintraj import Limits, MintrajError
from mintraj.cli import main
from mintraj.geometry import Path, demo_path
from mintraj.scenarios.racetrack.track import Track, default_track
from mintraj.scenarios.warehouse import FloorPlan, Layout, floor_from_movingai, load_floor, load_layout


def _packaged(name: str) -> bytes:
    return resources.files("mintraj").joinpath("data", name).read_bytes()


_MAP = b"type octile\nheight 6\nwidth 8\nmap\n@@@@@@@@\n@......@\n@.@@@@.@\n@......@\n@......@\n@@@@@@@@\n"
_STATIONS = b"name,row,col\nA,1,1\nB,4,6\n"

def _path_file() -> bytes:
    import json

    return json.dumps(demo_path().to_dict(), indent=1).encode()


# The valid files the mutations start from.
SEEDS = {
    "path.json": _path_file,
    "track.csv": lambda: default_track().to_csv_string().encode(),
    "limits.toml": lambda: b"v_max = 1.75\na_r_max = 1.6\na_t_max = 0.8\nj_r_max = 16\nj_t_max = 12\n",
    "layout.toml": lambda: _packaged("warehouse_default.toml"),
    "floor.toml": lambda: _packaged("warehouse_fleet.toml"),
    "map.map": lambda: _MAP,
    "stations.csv": lambda: _STATIONS,
}


def _finite(values) -> bool:
    arr = np.asarray(values, dtype=float)
    return bool(np.all(np.isfinite(arr)))


def _read(name: str, file: FsPath):
    """Read `file` (holding `data`) with the reader for `name`; check the result."""
    if name == "path.json":
        path = Path.from_json(file)
        for seg in path.segments:
            doc = seg.to_dict()
            assert _finite(doc["control_points"] if "control_points" in doc else [doc["start"], doc["end"]])
        assert math.isfinite(path.length) and path.length > 0
    elif name == "track.csv":
        track = Track.from_csv(file)
        assert _finite(track.centerline) and _finite(track.w_right) and _finite(track.w_left)
    elif name == "limits.toml":
        lim = Limits.from_toml(file)
        assert all(math.isfinite(v) and v > 0 for v in lim.as_dict().values())
    elif name == "layout.toml":
        lay = load_layout(file)
        assert isinstance(lay, Layout) and math.isfinite(lay.margin)
        assert _finite([r.rect.as_list() for r in lay.racks] or [[0, 0, 0, 0]])
        assert _finite([[s.x, s.y] for s in lay.stations])
    elif name == "floor.toml":
        plan = load_floor(file)
        assert isinstance(plan, FloorPlan) and math.isfinite(plan.margin)
        assert _finite(plan.obstacles.reshape(-1, 4) if plan.obstacles.size else [[0, 0, 0, 0]])
        assert _finite([[s.x, s.y] for s in plan.stations])
    elif name == "map.map":
        plan = floor_from_movingai(file, cell=1.0, stations=None)
        assert isinstance(plan, FloorPlan) and all(s.name for s in plan.stations)
    elif name == "stations.csv":
        map_file = file.with_name("ok.map")
        map_file.write_bytes(_MAP)
        plan = floor_from_movingai(map_file, cell=1.0, stations=file)
        assert all(isinstance(s.name, str) and s.name for s in plan.stations)
        assert _finite([[s.x, s.y] for s in plan.stations])


@st.composite
def _mutated(draw, name: str):
    """The seed file with a few edits: bytes replaced, inserted (random,
    non-UTF-8, or tokens a reader must refuse), deleted or repeated."""
    data = bytearray(SEEDS[name]())
    tokens = [b"nan", b"inf", b"-inf", b"1e400", b"-1", b"0", b"\xff\xfe", b"\xc3", b"true",
              b'"a"', b"[", b"]", b"{", b",", b"=", b"\n", b"#", b"\x00", b"[[rack]]", b"1_0"]
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(data)))
        op = draw(st.sampled_from(["replace", "insert", "token", "delete", "repeat"]))
        if op == "replace" and data:
            data[min(i, len(data) - 1)] = draw(st.integers(0, 255))
        elif op == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=4))
        elif op == "token":
            data[i:i] = draw(st.sampled_from(tokens))
        elif op == "delete":
            del data[i:i + draw(st.integers(1, 40))]
        else:
            j = draw(st.integers(0, max(len(data) - 1, 0)))
            data[i:i] = data[j:j + draw(st.integers(1, 60))]
    return bytes(data)


def _check_reader(name: str, data: bytes, tmp_path: FsPath) -> None:
    file = tmp_path / ("in_" + name)
    file.write_bytes(data)
    try:
        _read(name, file)
    except MintrajError as exc:
        message = str(exc)
        assert message and "\n" not in message.strip()
        assert os.fspath(file) in message or file.name in message, message
    # any other exception fails the test, with its traceback


@pytest.mark.parametrize("name", sorted(SEEDS))
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_a_mutated_file_is_read_or_refused_with_a_mintraj_error(name, data, tmp_path):
    _check_reader(name, data.draw(_mutated(name)), tmp_path)


@pytest.mark.parametrize("name", sorted(SEEDS))
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(raw=st.binary(max_size=200))
def test_arbitrary_bytes_are_refused_with_a_mintraj_error(name, raw, tmp_path):
    _check_reader(name, raw, tmp_path)


def test_a_file_that_is_not_utf8_names_the_byte(tmp_path):
    f = tmp_path / "limits.toml"
    f.write_bytes(b"v_max = 1.75\n# caf\xe9\n")
    with pytest.raises(MintrajError, match=r"is not UTF-8 text: byte 0xe9 at position 18"):
        Limits.from_toml(f)


# --- the commands -------------------------------------------------------------

_NOT_UTF8 = b"\xff\xfe not text"


def _run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _assert_one_line_exit_2(res, *words):
    assert res.exit_code == 2, res.output
    assert res.exception is None or isinstance(res.exception, SystemExit)
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.output, res.output
    for w in words:
        assert w in lines[0], lines[0]


@pytest.fixture(scope="module")
def line_file(tmp_path_factory):
    from mintraj.geometry import Line

    f = tmp_path_factory.mktemp("fuzz") / "line.json"
    Path([Line((0.0, 0.0), (3.0, 0.0))]).to_json(f)
    return f


@pytest.mark.parametrize("content, words", [
    (_NOT_UTF8, ["not UTF-8 text"]),
    (b"v_max = [1, 2]\na_r_max = 1\na_t_max = 1\nj_r_max = 1\nj_t_max = 1\n", ["v_max must be a number"]),
    (b"v_max = nan\na_r_max = 1\na_t_max = 1\nj_r_max = 1\nj_t_max = 1\n", ["v_max must be finite"]),
    (b"v_max = 1\n[a\n", ["not valid TOML"]),
])
def test_profile_with_a_bad_limits_file_exits_2_and_writes_nothing(line_file, tmp_path, content, words):
    bad = tmp_path / "bad.toml"
    bad.write_bytes(content)
    out = tmp_path / "traj.csv"
    res = _run("profile", line_file, "--limits", bad, "--out", out)
    _assert_one_line_exit_2(res, "bad.toml", *words)
    assert not out.exists()


@pytest.mark.parametrize("content, words", [
    (_NOT_UTF8, ["not UTF-8 text"]),
    (b'{"segments": [{"type": "line", "start": [0, 0], "end": [NaN, 0]}]}', ["must be finite"]),
    (b'{"segments": [{"type": "line", "start": [0, 0], "end": [1, "x"]}]}', ['field "end"']),
    (b"[" * 100000, ["nests its values too deeply"]),
])
def test_profile_with_a_bad_path_file_exits_2_and_writes_nothing(tmp_path, content, words):
    bad = tmp_path / "bad.json"
    bad.write_bytes(content)
    out = tmp_path / "traj.csv"
    res = _run("profile", bad, "--out", out)
    _assert_one_line_exit_2(res, "bad.json", *words)
    assert not out.exists()


def test_racetrack_with_a_bad_track_file_exits_2_and_leaves_no_folder(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_bytes(default_track().to_csv_string().encode().replace(b"0.5", b"0.\xb5", 1))
    out = tmp_path / "out"
    res = _run("racetrack", "--track", bad, "--out", out, "--quiet")
    _assert_one_line_exit_2(res, "bad.csv", "not UTF-8 text")
    assert not out.exists()


@pytest.mark.parametrize("content, words", [
    (_NOT_UTF8, ["not UTF-8 text"]),
    (_packaged("warehouse_default.toml").replace(b"margin", b"margin = nan\n#", 1), ["margin must be finite"]),
])
def test_warehouse_with_a_bad_layout_exits_2_and_leaves_no_folder(tmp_path, content, words):
    bad = tmp_path / "bad.toml"
    bad.write_bytes(content)
    out = tmp_path / "out"
    res = _run("warehouse", "--layout", bad, "--out", out, "--quiet")
    _assert_one_line_exit_2(res, "bad.toml", *words)
    assert not out.exists()
