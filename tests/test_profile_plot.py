"""plot_speed_profile: returns the axis, draws speed, v_max and the bands."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402

from mintraj import Limits, MintrajError, min_time_profile  # noqa: E402
from mintraj.geometry import demo_path  # noqa: E402
from mintraj.plotting.profile import plot_speed_profile  # noqa: E402

PAPER = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)


@pytest.fixture(scope="module")
def traj():
    return min_time_profile(demo_path(), PAPER)


@pytest.mark.parametrize("against, label", [("time", "time t [s]"), ("s", "arc length s [m]")])
def test_axes_and_legend(traj, against, label):
    import matplotlib.pyplot as plt

    ax = plot_speed_profile(traj, against=against)
    assert ax.get_xlabel() == label and ax.get_ylabel() == "speed v [m/s]"
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "acceleration limit active" in texts and "jerk limit active" in texts
    vmax_line = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert vmax_line and vmax_line[0].get_ydata()[0] == pytest.approx(1.75)
    end = traj.duration if against == "time" else traj.length
    assert ax.get_xlim()[1] == pytest.approx(end)
    plt.close(ax.figure)


def test_draws_into_given_axis(traj):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2)
    assert plot_speed_profile(traj, ax=axes[1]) is axes[1]
    plt.close(fig)


def test_bad_abscissa(traj):
    with pytest.raises(MintrajError, match="against"):
        plot_speed_profile(traj, against="speed")
