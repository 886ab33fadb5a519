"""Figures of the warehouse study: the floor plan (paper fig. 13) and the
speed profiles of the fastest route case (fig. 14).

matplotlib is imported inside the functions only.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

__all__ = ["plot_floorplan", "plot_route_profiles"]

_PATH_STYLE = {"F": dict(color="tab:blue", lw=1.8), "N": dict(color="tab:orange", lw=1.8, ls="--")}


def plot_floorplan(layout, paths: Mapping[str, Sequence] | None = None, ax=None):
    """Draw racks, walls, aisle lines, stations and paths.

    Parameters
    ----------
    layout : Layout
    paths : mapping, optional
        Label (e.g. "F", "N") -> sequence of :class:`~mintraj.geometry.Path`
        drawn in one style; the joints between lines and curves are marked
        with filled dots (as in figure 13).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyBboxPatch, Rectangle

    if ax is None:
        _, ax = plt.subplots(figsize=(9, 5.5))
    if layout.floor is not None:
        f = layout.floor
        ax.add_patch(Rectangle((f.x_min, f.y_min), f.x_max - f.x_min, f.y_max - f.y_min,
                               fill=False, ec="black", lw=2.0))
    for r in layout.racks:
        q = r.rect
        ax.add_patch(Rectangle((q.x_min, q.y_min), q.x_max - q.x_min, q.y_max - q.y_min,
                               fc="0.75", ec="0.3", hatch="//", lw=1.0))
        # The keep-out zone: the rack grown by the margin, with round corners
        # (the set of points closer than the margin, as the clearance check uses).
        ax.add_patch(FancyBboxPatch((q.x_min, q.y_min), q.x_max - q.x_min, q.y_max - q.y_min,
                                    boxstyle=f"round,pad={layout.margin}", fill=False,
                                    ec="0.55", ls=":", lw=0.8))
        ax.text(0.5 * (q.x_min + q.x_max), 0.5 * (q.y_min + q.y_max), r.name,
                ha="center", va="center", fontsize=8)
    for a in layout.aisles:
        west, east = layout.aisle_line(a)
        ax.plot([west[0], east[0]], [west[1], east[1]], color="0.6", lw=0.8, zorder=1)
    for label, group in (paths or {}).items():
        style = _PATH_STYLE.get(label, dict(lw=1.5))
        for i, path in enumerate(group):
            sp = path.sample(0.01)
            ax.plot(sp.x, sp.y, label=f"path {label}" if i == 0 else None, zorder=3, **style)
            jx, jy = sp.x[sp.joint_indices], sp.y[sp.joint_indices]
            ax.plot(jx, jy, "o", color=style.get("color", "k"), ms=4, zorder=4)
    for s in layout.stations:
        ax.plot(s.x, s.y, "s", color="tab:red", ms=7, zorder=5)
        ax.annotate(s.name, (s.x, s.y), textcoords="offset points", xytext=(0, 7),
                    ha="center", fontsize=10, color="tab:red")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"warehouse {layout.name!r}")
    if paths:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.autoscale_view()
    return ax


def plot_route_profiles(result, fig=None):
    """Speed profiles of every pair for the fastest case (figure 14).

    One row per pair; left the loaded leg PUP -> DOP, right the empty leg
    DOP -> PUP, each drawn by
    :func:`mintraj.plotting.profile.plot_speed_profile` (limit dashed, blue
    bands where the acceleration ellipse is active, red where the jerk one is).

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    from .profile import plot_speed_profile

    dops = list(result.layout.study.dops)
    if fig is None:
        fig = plt.figure(figsize=(11, 2.8 * len(dops)))
    axes = np.atleast_2d(fig.subplots(len(dops), 2, squeeze=False))
    pup = result.layout.study.pup
    for row, dop in enumerate(dops):
        best = result.fastest_case(dop)
        for col, (a, b, turn, load, limits) in enumerate(
            (
                (pup, dop, best.pup_to_dop_path, "loaded", result.layout.loaded),
                (dop, pup, best.dop_to_pup_path, "unloaded", result.layout.unloaded),
            )
        ):
            ax = axes[row, col]
            traj = result.legs[(a, b, turn, load)]
            plot_speed_profile(traj, ax=ax, against="time", limits=limits)
            ax.set_title(f"{a} → {b}: path {turn}, {load} ({traj.duration:.2f} s)", fontsize=9)
    fig.tight_layout()
    return fig
