"""Figures of the racetrack study: the corridor with its gates and the optimised path.

matplotlib is imported inside the functions only (never at package import).
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_track", "plot_racetrack_path", "save_run_figures"]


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
        _, ax = plt.subplots(figsize=(7, 6))
    close = (lambda a: np.vstack([a, a[:1]])) if track.closed else (lambda a: a)
    for edge in (track.right_boundary, track.left_boundary):
        e = close(edge)
        ax.plot(e[:, 0], e[:, 1], color="0.2", lw=1.2)
    c = close(track.centerline)
    ax.plot(c[:, 0], c[:, 1], color="0.6", lw=0.8, ls="--", label="centerline")
    if segmentation is not None and gates:
        for i, g in enumerate(segmentation.gates):
            a, b = g.position(-1.0), g.position(1.0)
            ax.plot([a[0], b[0]], [a[1], b[1]], color="tab:orange", lw=1.0)
            ax.plot(*g.point, "o", color="tab:orange", ms=4)
            ax.annotate(f"C{i + 1}", g.point, textcoords="offset points", xytext=(4, 4),
                        fontsize=7, color="tab:orange")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return ax


def plot_racetrack_path(result, ax=None, *, control_points: bool = True):
    """Draw a :class:`RacetrackResult`: corridor, C_i, m_i, the path and its control points.

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 6))
    plot_track(result.track, result.segmentation, ax=ax)
    sp = result.path.sample(0.01)
    ax.plot(sp.x, sp.y, color="tab:blue", lw=1.8, label="path")
    if control_points:
        for k, sg in enumerate(result.path.segments):
            cp = sg.control_points
            ax.plot(cp[:, 0], cp[:, 1], ":", color="tab:green", lw=0.7,
                    marker="s", ms=2.5, label="control points" if k == 0 else None)
    ax.set_title(f"{result.track.name}: N_seg={result.n_seg}, N_free={result.n_free}, "
                 f"T={result.total_time_s:.2f} s")
    ax.legend(loc="best", fontsize=7)
    return ax


def save_run_figures(result, path_png: str, profile_png: str) -> None:
    """Write ``path.png`` and ``profile.png`` of a run (Agg backend, atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import atomic_write

    try:
        from .profile import plot_speed_profile
    except ImportError:  # the shared speed-profile figure is not installed
        plot_speed_profile = _plot_speed_simple

    fig, ax = plt.subplots(figsize=(7, 6))
    plot_racetrack_path(result, ax=ax)
    fig.tight_layout()
    with atomic_write(path_png, "wb") as fh:
        fig.savefig(fh, format="png", dpi=130)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 3.5))
    plot_speed_profile(result.trajectory, ax=ax, limits=result.limits)
    ts = result.segment_times_s
    for t in ts[:-1]:
        ax.axvline(t, color="0.5", lw=0.6, ls=":")
    ax.set_title(f"N_seg={result.n_seg}, N_free={result.n_free}: total {result.total_time_s:.2f} s")
    fig.tight_layout()
    with atomic_write(profile_png, "wb") as fh:
        fig.savefig(fh, format="png", dpi=130)
    plt.close(fig)


def _bands(ax, t, mask, color):
    """Shade the time intervals where `mask` holds."""
    if not np.any(mask):
        return
    m = np.asarray(mask, dtype=bool)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], m.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2]):
        ax.axvspan(t[a], t[min(b, len(t) - 1)], color=color, alpha=0.25, lw=0)


def _plot_speed_simple(traj, ax=None, limits=None):
    """Speed over time with v_max dashed, blue bands where the acceleration ellipse
    is active and red bands where the jerk ellipse is active."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.5))
    t = np.asarray(traj.t)
    ax.plot(t, traj.v, color="k", lw=1.3, label="speed")
    if limits is not None:
        ax.axhline(limits.v_max, color="k", ls="--", lw=0.8, label="v_max")
    _bands(ax, t, traj.accel_active, "tab:blue")
    _bands(ax, t, traj.jerk_active, "tab:red")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("v [m/s]")
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(bottom=0)
    return ax
