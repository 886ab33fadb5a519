"""The README's API tour runs as written and its limits hold."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    text = README.read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has no python example"
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(blocks[0], str(README), "exec"), namespace)
    assert (tmp_path / "traj.csv").read_text().startswith("t,s,x,y,heading,curvature,v,a_t,a_r,j_t,j_r\n")
    report = namespace["report"]
    assert report.speed <= 1 + 1e-6 and report.accel <= 1.0025 and report.jerk <= 1.0025
    assert namespace["traj"].duration > 0


def test_readme_commands_are_the_ones_ci_runs():
    text = README.read_text(encoding="utf-8")
    commands = re.findall(r"^    \$ (.+)$", text, flags=re.M)
    assert commands[0].startswith("pip install . && mintraj ")
    assert commands[1] == "pip install '.[test]' && pytest"


def _code_blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)


def test_readme_input_file_examples_are_valid(tmp_path):
    """The minimal example of every input file format loads as written."""
    import json

    from mintraj import Limits, Path
    from mintraj.scenarios.racetrack.track import Track
    from mintraj.scenarios.warehouse import load_layout

    (path_doc,) = _code_blocks("json")
    path = Path.from_dict(json.loads(path_doc))
    assert len(path.segments) == 3 and path.length > 4.0
    limits_doc, layout_doc = _code_blocks("toml")
    (tmp_path / "limits.toml").write_text(limits_doc)
    assert Limits.from_toml(tmp_path / "limits.toml") == Limits(
        v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)
    (track_doc,) = _code_blocks("text")
    (tmp_path / "track.csv").write_text(track_doc)
    track = Track.from_csv(tmp_path / "track.csv")
    assert len(track.centerline) == 6 and not track.closed
    (tmp_path / "layout.toml").write_text(layout_doc)
    layout = load_layout(tmp_path / "layout.toml")
    assert layout.study.pup == "A" and layout.loaded.v_max == 1.0


def _readme_table1() -> list[list[str]]:
    sys.path.insert(0, str(README.parent / "benchmarks"))
    try:
        from readme_tables import readme_block
    finally:
        sys.path.pop(0)
    lines = readme_block(README.read_text(encoding="utf-8"), "table1").strip().splitlines()
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in lines[2:]]


def test_readme_table1_has_the_rows_the_command_prints():
    """The reduced check: the six (N_seg, N_free) rows of Table 1 in the command's
    order, each with the command's 2-decimal times (the slow test compares the digits)."""
    from mintraj.scenarios.racetrack.study import TABLE_RUNS

    rows = _readme_table1()
    assert [(int(r[0]), int(r[1])) for r in rows] == list(TABLE_RUNS)
    for r in rows:
        assert all(re.fullmatch(r"\d+\.\d\d", c) for c in r[2:]), r


@pytest.mark.slow
def test_readme_table1_is_what_the_command_prints(tmp_path):
    """Re-run `mintraj racetrack --table` and compare its printed digits with the README's."""
    from click.testing import CliRunner

    from mintraj.cli import main

    sys.path.insert(0, str(README.parent / "benchmarks"))
    try:
        from readme_tables import table1_rows
    finally:
        sys.path.pop(0)
    res = CliRunner().invoke(main, ["racetrack", "--table", "--quiet", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    _, printed = table1_rows(res.stdout)
    assert _readme_table1() == printed, (
        "README Table 1 differs from `mintraj racetrack --table`; "
        "rewrite it with `python benchmarks/readme_tables.py --only table1`")
