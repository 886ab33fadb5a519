"""Figures of the warehouse study: the floor plan (paper fig. 13) and the
speed profiles of the fastest route case (fig. 14).

matplotlib is imported inside the functions only.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

__all__ = ["plot_floorplan", "plot_route_profiles"]

_PATH_STYLE = {"F": dict(color="tab:blue", lw=1.8), "N": dict(color="tab:orange", lw=1.8, ls="--")}
_PATH_LABEL = {"F": "path F: turn optimised for the loaded AGV (F = full)",
               "N": "path N: turn optimised for the unloaded AGV (N = none)"}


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
        _, ax = plt.subplots(figsize=(9, 6.5), layout="constrained")
    if layout.floor is not None:
        f = layout.floor
        ax.add_patch(Rectangle((f.x_min, f.y_min), f.x_max - f.x_min, f.y_max - f.y_min,
                               fill=False, ec="black", lw=2.0))
    for k, r in enumerate(layout.racks):
        q = r.rect
        ax.add_patch(Rectangle((q.x_min, q.y_min), q.x_max - q.x_min, q.y_max - q.y_min,
                               fc="0.75", ec="0.3", hatch="//", lw=1.0,
                               label="rack" if k == 0 else None))
        # The keep-out zone: the rack grown by the margin, with round corners
        # (the set of points closer than the margin, as the clearance check uses).
        ax.add_patch(FancyBboxPatch((q.x_min, q.y_min), q.x_max - q.x_min, q.y_max - q.y_min,
                                    boxstyle=f"round,pad={layout.margin}", fill=False,
                                    ec="0.55", ls=":", lw=0.8,
                                    label=(f"keep-out: rack + {layout.margin:g} m margin"
                                           if k == 0 else None)))
        ax.text(0.5 * (q.x_min + q.x_max), 0.5 * (q.y_min + q.y_max), r.name,
                ha="center", va="center", fontsize=8)
    for a in layout.aisles:
        west, east = layout.aisle_line(a)
        ax.plot([west[0], east[0]], [west[1], east[1]], color="0.6", lw=0.8, zorder=1)
    for label, group in (paths or {}).items():
        style = _PATH_STYLE.get(label, dict(lw=1.5))
        for i, path in enumerate(group):
            sp = path.sample(0.01)
            ax.plot(sp.x, sp.y, label=_PATH_LABEL.get(label, f"path {label}") if i == 0 else None,
                    zorder=3, **style)
            jx, jy = sp.x[sp.joint_indices], sp.y[sp.joint_indices]
            ax.plot(jx, jy, "o", color=style.get("color", "k"), ms=4, zorder=4,
                    label=f"joints of path {label}" if i == 0 else None)
    for k, s in enumerate(layout.stations):
        ax.plot(s.x, s.y, "s", color="tab:red", ms=7, zorder=5,
                label="station (pick-up / drop-off point)" if k == 0 else None)
        ax.annotate(s.name, (s.x, s.y), textcoords="offset points", xytext=(0, 7),
                    ha="center", fontsize=10, color="tab:red")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"warehouse {layout.name!r}: floor plan" + (" and optimised paths" if paths else ""))
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=8, frameon=False)
    ax.autoscale_view()
    return ax


def plot_route_profiles(result, fig=None):
    """Speed profiles of every pair for the fastest case (figure 14).

    One row per drop-off point; left the loaded leg PUP -> DOP, right the
    empty leg DOP -> PUP, each drawn by
    :func:`mintraj.plotting.profile.plot_speed_profile` (speed, v_max of the
    load dashed, blue bands where the acceleration ellipse is within 1 % of
    its limit, red where the jerk one is), with one legend for all.  Path F
    is the turn optimised for the loaded AGV (F: full), path N the one for
    the unloaded AGV (N: none).

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    from .profile import plot_speed_profile

    dops = list(result.layout.study.dops)
    if fig is None:
        fig = plt.figure(figsize=(11, 2.8 * len(dops)))
    fig.set_layout_engine("constrained")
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
            plot_speed_profile(traj, ax=ax, against="time", limits=limits, legend=False)
            ax.set_title(f"{a} → {b}: path {turn}, {load} AGV, {traj.duration:.2f} s",
                         fontsize=10)
            if row < len(dops) - 1:
                ax.set_xlabel("")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    seen = dict(zip(labels, handles))
    for ax in axes.flat:  # a band that only some panels have still gets its entry
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    fig.legend(list(seen.values()), list(seen.keys()), loc="outside lower center",
               ncol=len(seen), fontsize="small", frameon=False)
    fig.suptitle("Fastest route case for each drop-off point: speed against time.\n"
                 "Path F: the turn optimised for the loaded AGV (F = full); "
                 "path N: for the unloaded AGV (N = none).", fontsize=11)
    return fig
