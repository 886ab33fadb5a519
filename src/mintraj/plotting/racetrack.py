"""Figures of the racetrack study: the corridor with its gates and the optimised path.

matplotlib is imported inside the functions only (never at package import).
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_track", "plot_racetrack_path", "save_run_figures", "track_figure_size"]


def _gate_label_positions(gates, closed: bool):
    """(index, label point) of the gates to label: each label sits just beyond
    the gate's left end (outside the corridor); on a closed lap the last gate,
    which is the first one again, is not labelled twice."""
    out = []
    for i, g in enumerate(gates):
        if closed and i == len(gates) - 1 and i > 0 and np.allclose(g.point, gates[0].point):
            continue
        a, b = np.asarray(g.position(-1.0)), np.asarray(g.position(1.0))
        direction = b - a
        norm = float(np.hypot(*direction)) or 1.0
        out.append((i, b + 0.15 * direction / norm * max(norm, 0.4)))
    return out


def plot_track(track, segmentation=None, ax=None, *, gates: bool = True):
    """Draw the corridor edges, the centerline and (optionally) the points C_i and lines m_i.

    Parameters
    ----------
    track : Track
    segmentation : Segmentation, optional
    ax : matplotlib Axes, optional
    gates : bool
        Draw C_i and m_i when a segmentation is given.

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=track_figure_size(track), layout="constrained")
    close = (lambda a: np.vstack([a, a[:1]])) if track.closed else (lambda a: a)
    for k, edge in enumerate((track.right_boundary, track.left_boundary)):
        e = close(edge)
        ax.plot(e[:, 0], e[:, 1], color="0.2", lw=1.2, label="corridor edges" if k == 0 else None)
    c = close(track.centerline)
    ax.plot(c[:, 0], c[:, 1], color="0.6", lw=0.8, ls="--", label="centerline")
    if segmentation is not None and gates:
        for i, g in enumerate(segmentation.gates):
            a, b = g.position(-1.0), g.position(1.0)
            ax.plot([a[0], b[0]], [a[1], b[1]], color="tab:orange", lw=1.0,
                    label="gate line m_i" if i == 0 else None)
            ax.plot(*g.point, "o", color="tab:orange", ms=4,
                    label="gate point C_i (segment ends)" if i == 0 else None)
        for i, at in _gate_label_positions(segmentation.gates, track.closed):
            ax.annotate(f"C{i + 1}", at, ha="center", va="center", fontsize=8,
                        color="tab:orange")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return ax


def track_figure_size(track, width: float = 9.0) -> tuple[float, float]:
    """A figure size (inches) that fits `track`'s aspect ratio (little white
    space), with room below for the legend; `width` in inches."""
    pts = np.vstack([track.right_boundary, track.left_boundary])
    span = np.ptp(pts, axis=0) + 1e-9
    height = float(np.clip(width * span[1] / span[0], 2.5, 9.0))
    return (width, height + 1.6)


def plot_racetrack_path(result, ax=None, *, control_points: bool = True):
    """Draw a :class:`RacetrackResult`: corridor, C_i, m_i, the path and its control points.

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=track_figure_size(result.track), layout="constrained")
    plot_track(result.track, result.segmentation, ax=ax)
    sp = result.path.sample(0.01)
    ax.plot(sp.x, sp.y, color="tab:blue", lw=1.8, label="optimised path")
    if control_points:
        for k, sg in enumerate(result.path.segments):
            cp = sg.control_points
            ax.plot(cp[:, 0], cp[:, 1], ":", color="tab:green", lw=0.7,
                    marker="s", ms=2.5, label="Bézier control points" if k == 0 else None)
    ax.set_title(f"track {result.track.name!r}: optimised path, N_seg = {result.n_seg}, "
                 f"N_free = {result.n_free}, travel time {result.total_time_s:.2f} s")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3, fontsize=8,
              frameon=False)
    return ax


def save_run_figures(result, path_png: str, profile_png: str) -> None:
    """Write ``path.png`` and ``profile.png`` of a run (atomically)."""
    from matplotlib.figure import Figure

    from ..io import atomic_write
    from .profile import save_profile_figure

    fig = Figure(figsize=track_figure_size(result.track), layout="constrained")
    plot_racetrack_path(result, ax=fig.subplots())
    with atomic_write(path_png, "wb") as fh:
        fig.savefig(fh, format="png", dpi=130)

    save_profile_figure(
        result.trajectory, profile_png, result.limits,
        title=(f"track {result.track.name!r}, N_seg = {result.n_seg}, N_free = {result.n_free}: "
               f"travel time {result.total_time_s:.2f} s (dotted: segment ends)"),
        segment_ends=list(result.segment_times_s[:-1]),
    )
