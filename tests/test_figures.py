"""Every figure mintraj writes is laid out so that a reader can read it.

Each figure is rendered (Agg) and its text measured with matplotlib's own
bounding boxes, not pixels: no legend overlaps an axis label, a tick label
or a title, and none runs past the figure; every axis label states its
unit; every panel has a title; no text is smaller than 7 pt.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from mintraj import Limits, min_time_profile  # noqa: E402
from mintraj.geometry import demo_path  # noqa: E402

PAPER = Limits(v_max=1.75, a_r_max=1.6, a_t_max=0.8, j_r_max=16.0, j_t_max=12.0)


def _texts(fig):
    out = []
    for ax in fig.axes:
        out += [ax.xaxis.label, ax.yaxis.label, ax.title]
        # only the tick labels matplotlib draws (those inside the view limits)
        lo, hi = sorted(ax.get_xlim())
        out += [t for t in ax.get_xticklabels() if lo <= t.get_position()[0] <= hi]
        lo, hi = sorted(ax.get_ylim())
        out += [t for t in ax.get_yticklabels() if lo <= t.get_position()[1] <= hi]
    if fig.get_suptitle():
        out.append(fig._suptitle)  # matplotlib keeps the title's Text artist only here
    return [t for t in out if t.get_visible() and t.get_text().strip()]


def layout_problems(fig) -> list[str]:
    """What is wrong with the layout of `fig`, rendered (empty if nothing)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)  # a Figure made without pyplot has no renderer
    canvas.draw()
    renderer = canvas.get_renderer()
    page = fig.bbox
    problems = []
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    texts = _texts(fig)
    for t in texts:
        b = t.get_window_extent(renderer)
        if b.x0 < page.x0 - 1 or b.y0 < page.y0 - 1 or b.x1 > page.x1 + 1 or b.y1 > page.y1 + 1:
            problems.append(f"text {t.get_text()!r} runs past the figure")
        if t.get_fontsize() < 7:
            problems.append(f"text {t.get_text()!r} is {t.get_fontsize()} pt")
    for leg in legends:
        b = leg.get_window_extent(renderer)
        if b.x0 < page.x0 - 1 or b.y0 < page.y0 - 1 or b.x1 > page.x1 + 1 or b.y1 > page.y1 + 1:
            problems.append(f"a legend ({b}) runs past the figure ({page})")
        for t in texts:
            if b.overlaps(t.get_window_extent(renderer)):
                problems.append(f"a legend overlaps the text {t.get_text()!r}")
        for t in leg.get_texts():
            if t.get_fontsize() < 7:
                problems.append(f"legend text {t.get_text()!r} is {t.get_fontsize()} pt")
    for ax in fig.axes:
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            if label and not ("[" in label and label.rstrip().endswith("]")):
                problems.append(f"axis label {label!r} gives no unit")
        if not ax.get_ylabel():
            problems.append("an axis without a y label")
        if not ax.get_title() and not fig.get_suptitle():
            problems.append("a panel without a title")
    if any(not ax.get_xlabel() for ax in fig.axes) and not any(ax.get_xlabel() for ax in fig.axes):
        problems.append("no x label at all")
    return problems


@pytest.fixture(scope="module")
def traj():
    return min_time_profile(demo_path(), PAPER)


def test_the_check_sees_a_legend_on_a_label():
    """The oracle itself: a legend placed on the x label is reported."""
    fig = Figure(figsize=(5, 3))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="a long legend entry that sits on the label")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("speed v [m/s]")
    ax.set_title("t")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.02))
    assert any("overlaps the text 'time t [s]'" in p for p in layout_problems(fig))
    ax.get_legend().remove()
    ax.legend(loc="center left", bbox_to_anchor=(0.9, 0.5))
    assert any("runs past the figure" in p for p in layout_problems(fig))


def test_profile_figure(traj):
    from mintraj.plotting.profile import profile_figure

    fig = profile_figure(traj, PAPER, segment_ends=[2.0, 5.0])
    assert layout_problems(fig) == []
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "segment end" in labels and "limit (1 = at the limit)" in labels
    assert any(lab.startswith("jerk limit active") for lab in labels)


@pytest.mark.parametrize("which", ["usage", "speed"])
def test_single_panel_profiles(traj, which):
    import matplotlib.pyplot as plt

    from mintraj.plotting.profile import plot_limit_usage, plot_speed_profile

    plot = plot_limit_usage if which == "usage" else plot_speed_profile
    ax = plot(traj, limits=PAPER)
    assert layout_problems(ax.figure) == []
    plt.close(ax.figure)


def test_limit_usage_curves_are_the_normalised_values(traj):
    """The three curves are v/v_max and the two ellipse values: their peaks are
    the trajectory's own (the profile is at its limits on the demo path)."""
    import matplotlib.pyplot as plt

    from mintraj.plotting.profile import plot_limit_usage

    ax = plot_limit_usage(traj, limits=PAPER)
    peaks = {ln.get_label().split(" ")[0]: max(ln.get_ydata()) for ln in ax.get_lines()
             if ln.get_label().startswith(("speed", "acceleration", "jerk"))}
    assert peaks["speed"] == pytest.approx(1.0, abs=1e-3)
    assert peaks["acceleration"] == pytest.approx(1.0, abs=2e-3)
    assert 0.5 < peaks["jerk"] <= 1.0 + 5e-3
    plt.close(ax.figure)


@pytest.fixture(scope="module")
def racetrack_run():
    from mintraj.scenarios.racetrack.segmentation import Segmentation, segment_track
    from mintraj.scenarios.racetrack.study import run_racetrack
    from mintraj.scenarios.racetrack.track import default_track

    tr = default_track()
    seg = segment_track(tr)
    seg = Segmentation(track=tr, centerline=seg.centerline, gates=seg.gates[:3], closed=False)
    return run_racetrack(tr, n_seg=1, n_free=2, segmentation=seg, max_iter=4)


def test_racetrack_figures(racetrack_run, tmp_path):
    from mintraj.plotting.racetrack import track_figure_size, plot_racetrack_path, save_run_figures

    fig = Figure(figsize=track_figure_size(racetrack_run.track), layout="constrained")
    plot_racetrack_path(racetrack_run, ax=fig.subplots())
    assert layout_problems(fig) == []
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "gate point C_i (segment ends)" in labels and "optimised path" in labels
    save_run_figures(racetrack_run, str(tmp_path / "path.png"), str(tmp_path / "profile.png"))
    for name in ("path.png", "profile.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_closed_lap_labels_each_gate_once():
    from mintraj.plotting.racetrack import plot_track
    from mintraj.scenarios.racetrack.segmentation import segment_track
    from mintraj.scenarios.racetrack.track import packaged_track

    tr = packaged_track("aut")
    seg = segment_track(tr)
    fig = Figure(figsize=(8, 8), layout="constrained")
    ax = fig.subplots()
    plot_track(tr, seg, ax=ax)
    names = [t.get_text() for t in ax.texts]
    assert len(names) == len(set(names)) == len(seg.gates) - 1


@pytest.fixture(scope="module")
def warehouse_study():
    from mintraj.scenarios.warehouse import default_layout, run_study

    return run_study(default_layout(), max_evaluations=10, grid=1)


def test_warehouse_figures(warehouse_study):
    from mintraj.plotting.warehouse import plot_floorplan, plot_route_profiles
    from mintraj.scenarios.warehouse.turns import leg_path

    layout = warehouse_study.layout
    st = layout.study
    paths = {name: [leg_path(layout, layout.leg(st.pup, st.symmetric_dop),
                             warehouse_study.turns[name].shape)] for name in ("F", "N")}
    fig = Figure(figsize=(10, 7), layout="constrained")
    plot_floorplan(layout, paths, ax=fig.subplots())
    assert layout_problems(fig) == []
    labels = " ".join(t.get_text() for t in fig.axes[0].get_legend().get_texts())
    assert "F = full" in labels and "N = none" in labels

    fig = Figure(figsize=(11, 2.8 * len(st.dops)))
    plot_route_profiles(warehouse_study, fig=fig)
    assert layout_problems(fig) == []
    assert "F = full" in fig.get_suptitle()
