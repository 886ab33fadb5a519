"""The README's API tour runs as written and its limits hold."""

from __future__ import annotations

import re
from pathlib import Path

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
    assert report.speed <= 1 + 1e-6 and report.accel <= 1.005 and report.jerk <= 1.005
    assert namespace["traj"].duration > 0


def test_readme_commands_are_the_ones_ci_runs():
    text = README.read_text(encoding="utf-8")
    commands = re.findall(r"^    \$ (.+)$", text, flags=re.M)
    assert commands[0].startswith("pip install . && mintraj ")
    assert commands[1] == "pip install '.[test]' && pytest"
