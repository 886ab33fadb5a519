"""Figures of the warehouse travel-time matrix: the time heat map and the
floor plan with the lane graph, the optimised turns and the stations.

matplotlib is imported inside the functions only.
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_time_heatmap", "plot_fleet_floorplan"]


def plot_time_heatmap(result, fig=None):
    """Travel time from each station (rows) to each (columns), one panel per load.

    Parameters
    ----------
    result : MatrixResult
    fig : matplotlib Figure, optional

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt

    names = [s.name for s in result.floor.stations]
    pos = {n: i for i, n in enumerate(names)}
    if fig is None:
        fig = plt.figure(figsize=(6.5 * len(result.loads), 6.0))
    axes = np.atleast_1d(fig.subplots(1, len(result.loads), squeeze=False)[0])
    for ax, load in zip(axes, result.loads):
        m = np.full((len(names), len(names)), np.nan)
        for r in result.legs:
            if r.load == load:
                m[pos[r.origin], pos[r.destination]] = r.time_s
        im = ax.imshow(m, cmap="viridis", origin="upper")
        ax.set_title(f"{load}: travel time [s]", fontsize=10)
        ax.set_xticks(range(len(names)), names, rotation=90, fontsize=6)
        ax.set_yticks(range(len(names)), names, fontsize=6)
        ax.set_xlabel("to")
        ax.set_ylabel("from")
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.tight_layout()
    return fig


def plot_fleet_floorplan(result, ax=None):
    """Racks, walls, lanes (arrows on one-way lanes), junctions, every turn
    site's curves (loaded solid, unloaded dashed) and the stations.

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from ..geometry import QuinticBezier

    floor, graph = result.floor, result.graph
    if ax is None:
        _, ax = plt.subplots(figsize=(11, 8))
    if floor.floor is not None:
        f = floor.floor
        ax.add_patch(Rectangle((f.x_min, f.y_min), f.x_max - f.x_min, f.y_max - f.y_min,
                               fill=False, ec="black", lw=2.0))
    for r in floor.racks:
        q = r.rect
        ax.add_patch(Rectangle((q.x_min, q.y_min), q.x_max - q.x_min, q.y_max - q.y_min,
                               fc="0.8", ec="0.4", lw=0.6))
    for ln in floor.lanes:
        (x0, y0), (x1, y1) = ln.start, ln.end
        ax.plot([x0, x1], [y0, y1], color="0.55", lw=0.9, zorder=1)
        if ln.one_way:
            for f in (0.25, 0.5, 0.75):
                xm, ym = x0 + f * (x1 - x0), y0 + f * (y1 - y0)
                dx, dy = (x1 - x0) / ln.length, (y1 - y0) / ln.length
                ax.annotate("", (xm + 0.4 * dx, ym + 0.4 * dy), (xm, ym),
                            arrowprops=dict(arrowstyle="->", color="0.35", lw=1.0))
    styles = {"loaded": dict(color="tab:blue", lw=1.4), "unloaded": dict(color="tab:orange", lw=1.2, ls="--")}
    for load in result.loads:
        first = True
        for site in graph.turns.values():
            turn = result.turns[(site.geometry, load)]
            jq = graph.point(site.junction)
            frame = site.frame()
            for cp in turn.control_points:
                curve = QuinticBezier(jq + np.asarray(cp) @ frame.T)
                pts = curve.curve(np.linspace(0.0, 1.0, 60))
                ax.plot(pts[:, 0], pts[:, 1], zorder=3, label=f"turns, {load}" if first else None,
                        **styles.get(load, {}))
                first = False
    for j in graph.junctions:
        ax.plot(j.x, j.y, "o", color="0.3", ms=3, zorder=4)
        ax.annotate(j.name, (j.x, j.y), textcoords="offset points", xytext=(3, -9), fontsize=6, color="0.3")
    colours = {"pick-up": "tab:red", "drop-off": "tab:green", "charging": "tab:purple",
               "parking": "tab:brown", "other": "black"}
    for kind, colour in colours.items():
        ss = [s for s in floor.stations if s.kind == kind]
        if ss:
            ax.plot([s.x for s in ss], [s.y for s in ss], "s", color=colour, ms=5, zorder=5, label=kind)
    for s in floor.stations:
        ax.annotate(s.name, (s.x, s.y), textcoords="offset points", xytext=(0, 5), ha="center",
                    fontsize=6, color=colours.get(s.kind, "black"))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{floor.name}: {len(floor.stations)} stations, {len(graph.junctions)} junctions, "
                 f"{len(graph.geometries)} distinct turn geometries", fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    ax.autoscale_view()
    return ax
