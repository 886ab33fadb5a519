"""The warehouse study: optimal turns F and N, Table 3, the output files.

CI runs the full study once (a module fixture; the README's Table 3 row
gives its time); the CLI test uses a tiny optimisation budget.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.spatial import cKDTree

from mintraj.cli import main
from mintraj.scenarios.warehouse import CASES, default_layout, run_study
from mintraj.verify import check_trajectory



@pytest.fixture(scope="module")
def study():
    return run_study(default_layout())


def _report_values(report):
    return [report.speed, report.accel, report.jerk]


def test_legs_satisfy_their_load_limits(study):
    lay = study.layout
    assert study.legs, "no legs computed"
    for (a, b, turn, load), traj in study.legs.items():
        limits = lay.loaded if load == "loaded" else lay.unloaded
        rep = check_trajectory(traj, limits, dt=1e-3)
        # The profile's promise: speed within 1e-6, both ellipse values within 0.25 %.
        assert rep.ok(), (a, b, turn, load, rep)
        # The loaded legs would break the loaded limits if driven at empty speed:
        # make sure the study really drove them with their own limits.
        if load == "unloaded":
            rep_loaded = check_trajectory(traj, lay.loaded, dt=1e-3)
            assert max(_report_values(rep_loaded)) > 1.025


def test_loaded_legs_go_from_pup_to_dop(study):
    st = study.layout.study
    for (a, b, turn, load) in study.legs:
        assert (a == st.pup) == (load == "loaded")


def _rack_boundary_tree(layout, step=0.002):
    pts = []
    for r in layout.racks:
        x0, y0, x1, y1 = r.rect.as_list()
        nx, ny = int((x1 - x0) / step) + 1, int((y1 - y0) / step) + 1
        tx, ty = np.linspace(x0, x1, nx), np.linspace(y0, y1, ny)
        pts += [np.column_stack([tx, np.full(nx, y0)]), np.column_stack([tx, np.full(nx, y1)]),
                np.column_stack([np.full(ny, x0), ty]), np.column_stack([np.full(ny, x1), ty])]
    return cKDTree(np.vstack(pts))


def test_no_leg_enters_a_rack_or_the_wall(study):
    lay = study.layout
    tree = _rack_boundary_tree(lay)
    f = lay.floor
    for key, traj in study.legs.items():
        xy = np.column_stack([traj.x, traj.y])
        # Dense points along the driven path itself (every 5 mm of arc length).
        geom = traj.path
        x, y, *_ = geom.evaluate(np.linspace(0.0, geom.length, int(geom.length / 0.005) + 2))
        xy = np.vstack([xy, np.column_stack([x, y])])
        d, _ = tree.query(xy)
        inside = np.zeros(len(xy), bool)
        for r in lay.racks:
            x0, y0, x1, y1 = r.rect.as_list()
            inside |= (xy[:, 0] > x0) & (xy[:, 0] < x1) & (xy[:, 1] > y0) & (xy[:, 1] < y1)
        assert not inside.any(), key
        # Boundary sampled every 2 mm: the true distance is at most 1 mm less.
        assert d.min() >= lay.margin - 1e-3, (key, d.min())
        assert (xy[:, 0] - f.x_min).min() >= lay.margin - 1e-9
        assert (f.x_max - xy[:, 0]).min() >= lay.margin - 1e-9


def test_rest_at_both_stations(study):
    for key, traj in study.legs.items():
        assert traj.v[0] == pytest.approx(0.0, abs=1e-9), key
        assert traj.v[-1] == pytest.approx(0.0, abs=1e-9), key
        assert traj.a_t[0] == pytest.approx(0.0, abs=1e-6), key
        assert traj.a_t[-1] == pytest.approx(0.0, abs=1e-6), key
        # Starts at one station and ends at the other.
        st = study.layout
        a, b = key[0], key[1]
        assert np.allclose([traj.x[0], traj.y[0]], st.station(a).point)
        assert np.allclose([traj.x[-1], traj.y[-1]], st.station(b).point)


def test_table3_structure_and_mu(study):
    st = study.layout.study
    assert len(study.rows) == len(CASES) * len(st.dops)
    assert [(r.pup_to_dop_path, r.dop_to_pup_path) for r in study.rows[:: len(st.dops)]] == list(CASES)
    for r in study.rows:
        assert r.travel_time_s == pytest.approx(sum(r.leg_times_s))
        assert r.travel_time_s > 0
    for dop in st.dops:
        rows = {(r.pup_to_dop_path, r.dop_to_pup_path): r for r in study.rows if r.dop == dop}
        fastest = min(rows.values(), key=lambda r: r.travel_time_s)
        assert fastest.mu_percent == pytest.approx(0.0, abs=1e-12)
        assert rows[("F", "N")] is fastest
        for r in rows.values():
            assert r.mu_percent >= 0.0
            ref = rows[("F", "N")].travel_time_s
            assert r.mu_percent == pytest.approx(100 * (r.travel_time_s - ref) / ref)


def test_optimized_turns_beat_the_other_load_on_the_symmetric_pair(study):
    lay = study.layout
    st = lay.study
    tF, tN = study.turns["F"], study.turns["N"]
    loaded_F = study.legs[(st.pup, st.symmetric_dop, "F", "loaded")].duration
    loaded_N = study.legs[(st.pup, st.symmetric_dop, "N", "loaded")].duration
    empty_F = study.legs[(st.symmetric_dop, st.pup, "F", "unloaded")].duration
    empty_N = study.legs[(st.symmetric_dop, st.pup, "N", "unloaded")].duration
    assert loaded_F <= loaded_N and empty_N <= empty_F
    # The optimiser samples every 2 cm, the final legs every 5 mm.  Since the
    # profile verifies and repairs its own pieces (lowering the limit curve
    # where a pass overshoots), its time depends on ds by up to ~1 %.
    assert tF.leg_time == pytest.approx(loaded_F, rel=1e-2) and tN.leg_time == pytest.approx(empty_N, rel=1e-2)


def test_cli_writes_every_output(tmp_path):
    out = tmp_path / "out"
    res = CliRunner().invoke(
        main, ["warehouse", "--out", str(out), "--quiet", "--max-evaluations", "10", "--grid", "2"]
    )
    assert res.exit_code == 0, res.output
    assert "| A | A' |" in res.output
    assert "optimising" not in res.output  # --quiet
    with open(out / "table3.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["pup", "dop", "pup_to_dop_path", "dop_to_pup_path", "travel_time_s", "mu_percent"]
    assert len(rows) == 10
    doc = json.loads((out / "layout.json").read_text())
    assert doc["racks"][1] == [0.0, 4.1, 10.8, 6.5]
    assert set(doc["stations"]) == {"A", "A'", "B", "C"} and doc["margin"] == 0.6
    legs = sorted(p.name for p in (out / "legs").iterdir())
    assert "A-Aprime_F_loaded.csv" in legs and "Aprime-A_N_unloaded.csv" in legs
    assert len(legs) == 12
    with open(out / "legs" / "A-B_F_loaded.csv", newline="") as fh:
        header = next(csv.reader(fh))
        t = [float(row[0]) for row in csv.reader(fh)]
    assert header[:3] == ["t", "s", "x"]
    # Uniform time grid (the last step ends at the duration).
    assert np.allclose(np.diff(t)[:-1], 0.01) and 0 < t[-1] - t[-2] <= 0.01 + 1e-12
    for png in ("floorplan.png", "profiles.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "table3.md").read_text().count("\n") == 14  # the table, a blank line, the note


def test_study_reports_progress_and_the_cli_is_quiet_off_a_terminal(tmp_path):
    messages: list[str] = []
    run_study(default_layout(), max_evaluations=0, grid=1, progress=messages.append)
    assert "optimising path F on A -> A' (loaded)" in messages
    assert any(m.startswith("study done in") for m in messages)
    # the command shows its progress on a terminal only (CliRunner's stderr is not one)
    res = CliRunner().invoke(
        main, ["warehouse", "--out", str(tmp_path / "o"), "--max-evaluations", "0", "--grid", "1"]
    )
    assert res.exit_code == 0, res.output
    assert res.stderr == "" and res.stdout.startswith("| Circular route case")


def test_cli_progress_and_bad_layout(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((default_layout_text()).replace("x = 8.1", "x = 8.1\ny_typo = 1"))
    res = CliRunner().invoke(main, ["warehouse", "--layout", str(bad), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert "unknown key(s) y_typo" in res.output
    assert not (tmp_path / "o").exists()


def default_layout_text() -> str:
    from importlib import resources

    return resources.files("mintraj").joinpath("data", "warehouse_default.toml").read_text("utf-8")


def test_full_study_reproduces_the_papers_pattern(study):
    """Paper, Table 3: F loaded + N empty is fastest for every pair, by ~1 %."""
    st = study.layout.study
    for dop in st.dops:
        rows = {(r.pup_to_dop_path, r.dop_to_pup_path): r for r in study.rows if r.dop == dop}
        assert rows[("F", "N")].mu_percent == 0.0
        # The paper also found F+F faster than N+N; on this layout the two
        # are within 0.1 % of each other and their order is a finding that
        # the README reports, not a property of the method.
        assert 0.0 < rows[("F", "F")].mu_percent < 5.0
        assert 0.0 < rows[("N", "N")].mu_percent < 5.0
