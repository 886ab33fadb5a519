"""Trajectory: exact interpolation of constant-jerk pieces, sampling, export."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from mintraj import ArgumentError, Limits, MintrajError, Trajectory
from mintraj.geometry import Line, Path, demo_path
from mintraj.trajectory import CSV_HEADER

LINE = Path([Line((0.0, 0.0), (10.0, 0.0))])
LIM = Limits(v_max=2.0, a_r_max=1.0, a_t_max=1.0, j_r_max=5.0, j_t_max=5.0)


def _cubic_knots():
    """Knots of a known motion: jerk +2 for 0.5 s, 0 for 1 s, -2 for 0.5 s."""
    pieces = [(0.5, 2.0), (1.0, 0.0), (0.5, -2.0)]
    t, s, v, a = [0.0], [0.0], [0.0], [0.0]
    for h, j in pieces:
        s.append(s[-1] + v[-1] * h + a[-1] * h * h / 2 + j * h**3 / 6)
        v.append(v[-1] + a[-1] * h + j * h * h / 2)
        a.append(a[-1] + j * h)
        t.append(t[-1] + h)
    return np.array(t), np.array(s), np.array(v), np.array(a), pieces


def _exact(tq, pieces):
    s = v = a = 0.0
    t0 = 0.0
    for h, j in pieces:
        if tq <= t0 + h:
            x = tq - t0
            return (s + v * x + a * x * x / 2 + j * x**3 / 6, v + a * x + j * x * x / 2,
                    a + j * x, j)
        s, v, a = s + v * h + a * h * h / 2 + j * h**3 / 6, v + a * h + j * h * h / 2, a + j * h
        t0 += h
    return s, v, a, 0.0


def test_constant_jerk_pieces_are_reproduced_exactly():
    t, s, v, a, pieces = _cubic_knots()
    traj = Trajectory(LINE, t, s, v, a, LIM)
    for tq in np.linspace(0.0, t[-1], 97):
        st = traj.at_time(tq)
        es, ev, ea, ej = _exact(tq, pieces)
        assert st.s == pytest.approx(es, abs=1e-13)
        assert st.v == pytest.approx(ev, abs=1e-12)
        assert st.a_t == pytest.approx(ea, abs=1e-11)
        if tq not in t:
            assert st.j_t == pytest.approx(ej, abs=1e-9)
    assert traj.duration == pytest.approx(2.0)
    assert np.allclose(traj.j_t, [2.0, 0.0, -2.0, -2.0])


def test_at_time_vectorised_and_clamped_on_request():
    t, s, v, a, _ = _cubic_knots()
    traj = Trajectory(LINE, t, s, v, a, LIM)
    st = traj.at_time(np.array([-1.0, 0.25, 99.0]), extrapolate="clamp")
    assert st.s.shape == (3,)
    assert st.s[0] == 0.0 and st.s[2] == pytest.approx(s[-1])
    assert st.x[1] == pytest.approx(st.s[1]) and st.y[1] == 0.0


@pytest.mark.parametrize("tq", [-1.0, -1e-6, 2.0 + 1e-6, 99.0, [0.5, 100.0]])
def test_at_time_outside_the_trajectory_raises(tq):
    t, s, v, a, _ = _cubic_knots()
    traj = Trajectory(LINE, t, s, v, a, LIM)
    with pytest.raises(MintrajError, match="outside the trajectory"):
        traj.at_time(tq)
    with pytest.raises(MintrajError, match="outside the trajectory"):
        traj.sample(0.3).at_time(tq)
    with pytest.raises(MintrajError, match="extrapolate"):
        traj.at_time(0.5, extrapolate="linear")


def test_at_time_accepts_the_ends_to_rounding():
    t, s, v, a, _ = _cubic_knots()
    traj = Trajectory(LINE, t, s, v, a, LIM)
    assert traj.at_time(traj.duration * (1 + 1e-15)).s == pytest.approx(s[-1])
    assert traj.at_time(-1e-15).s == 0.0


def test_time_at_arc_length_inverts_the_exact_motion():
    """Against the closed-form motion's own s(t): the time found reaches s."""
    t, s, v, a, pieces = _cubic_knots()
    traj = Trajectory(LINE, t, s, v, a, LIM)
    for tq in np.linspace(1e-3, t[-1], 41):
        target = _exact(tq, pieces)[0]
        assert traj.time_at_arc_length(target) == pytest.approx(tq, abs=1e-9)
    assert traj.time_at_arc_length(0.0) == pytest.approx(0.0, abs=1e-12)
    assert traj.time_at_arc_length(float(s[-1])) == pytest.approx(t[-1], abs=1e-12)


@pytest.mark.parametrize("bad", [-1e-3, 99.0, float("nan")])
def test_time_at_arc_length_outside_the_motion_is_refused(bad):
    t, s, v, a, _ = _cubic_knots()
    traj = Trajectory(LINE, t, s, v, a, LIM)
    with pytest.raises(ArgumentError, match="s must"):
        traj.time_at_arc_length(bad)


def test_sample_keeps_the_motion():
    t, s, v, a, pieces = _cubic_knots()
    traj = Trajectory(LINE, t, s, v, a, LIM)
    sm = traj.sample(0.3)
    assert np.allclose(np.diff(sm.t)[:-1], 0.3)
    assert sm.t[-1] == traj.duration
    assert sm.duration == traj.duration
    for tq in (0.1, 0.77, 1.93):
        assert sm.at_time(tq).s == pytest.approx(_exact(tq, pieces)[0], abs=1e-13)


def test_geometry_arrays_on_a_curved_path():
    path = demo_path()
    t = np.array([0.0, 4.0, 8.0])
    s = np.array([0.0, 3.0, path.length])
    traj = Trajectory(path, t, s, np.array([0.0, 1.0, 0.0]), np.zeros(3), LIM)
    x, y, hd, k, dk = path.evaluate(s)
    assert np.allclose(traj.x, x) and np.allclose(traj.heading, hd)
    assert np.allclose(traj.a_r, traj.v**2 * k)
    # the active flags from the knots' own ellipse values, computed here
    ellipse = np.hypot(traj.a_r / LIM.a_r_max, traj.a_t / LIM.a_t_max)
    np.testing.assert_array_equal(traj.accel_active, ellipse >= 0.99)


def test_to_csv_full_precision(tmp_path):
    t, s, v, a, _ = _cubic_knots()
    traj = Trajectory(LINE, t, s, v, a, LIM)
    out = tmp_path / "traj.csv"
    traj.to_csv(out)
    rows = list(csv.reader(out.open()))
    assert ",".join(rows[0]) == CSV_HEADER == "t,s,x,y,heading,curvature,v,a_t,a_r,j_t,j_r"
    assert len(rows) == len(t) + 1
    assert [float(x) for x in rows[2][:2]] == [t[1], s[1]]  # repr round-trips exactly
    traj.to_csv(out, dt=0.01)
    assert len(list(csv.reader(out.open()))) == 202


def test_to_csv_atomic(tmp_path):
    t, s, v, a, _ = _cubic_knots()
    traj = Trajectory(LINE, t, s, v, a, LIM)
    out = tmp_path / "traj.csv"
    out.write_text("old\n")
    with pytest.raises(MintrajError):
        traj.to_csv(out, dt=-1.0)
    assert out.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["traj.csv"]


@pytest.mark.parametrize(
    "t, s, v, a, msg",
    [
        ([0.0], [0.0], [0.0], [0.0], "at least 2 knots"),
        ([0.1, 1.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0], "start at t = 0"),
        ([0.0, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0], "increase strictly"),
        ([0.0, 1.0], [1.0, 0.0], [0.0, 0.0], [0.0, 0.0], "must not decrease"),
        ([0.0, 1.0], [0.0, 1.0], [-1.0, 0.0], [0.0, 0.0], "speed must be >= 0"),
        ([0.0, 1.0], [0.0, np.nan], [0.0, 0.0], [0.0, 0.0], "non-finite"),
    ],
)
def test_bad_knots(t, s, v, a, msg):
    with pytest.raises(MintrajError, match=msg):
        Trajectory(LINE, t, s, v, a)


def test_limits_needed_for_ellipses():
    t, s, v, a, _ = _cubic_knots()
    traj = Trajectory(LINE, t, s, v, a)
    with pytest.raises(MintrajError, match="limits"):
        traj.accel_active
    assert traj.jerk_ellipse(LIM).shape == (4,)


def test_wrong_argument_types_are_argument_errors():
    t, s, v, a, _ = _cubic_knots()
    with pytest.raises(ArgumentError, match="path must be a mintraj Path or SampledPath.*got str"):
        Trajectory("line.json", t, s, v, a)
    with pytest.raises(ArgumentError, match="limits must be a mintraj.Limits or None, got dict"):
        Trajectory(LINE, t, s, v, a, LIM.as_dict())
    with pytest.raises(ArgumentError, match="trajectory array v must hold numbers"):
        Trajectory(LINE, t, s, ["fast"] * len(t), a)
    traj = Trajectory(LINE, t, s, v, a, LIM)
    with pytest.raises(ArgumentError, match="times must be numbers"):
        traj.at_time("1 s")
    with pytest.raises(ArgumentError, match="extrapolate"):
        traj.at_time(1.0, extrapolate="hold")
    with pytest.raises(ArgumentError, match="dt must be a number, got '10ms'"):
        traj.sample("10ms")
    with pytest.raises(ArgumentError, match="limits must be a mintraj.Limits, got tuple"):
        traj.accel_ellipse((1.0, 1.0))


def test_path_is_the_path_whether_given_as_path_or_samples():
    t, s, v, a, _ = _cubic_knots()
    samples = LINE.sample(0.1)
    from_samples = Trajectory(samples, t, s, v, a)
    assert from_samples.path is LINE and from_samples.sampled_path is samples
    from_path = Trajectory(LINE, t, s, v, a)
    assert from_path.path is LINE and from_path.sampled_path is None
    np.testing.assert_array_equal(from_samples.x, from_path.x)
