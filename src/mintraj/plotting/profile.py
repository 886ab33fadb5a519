"""Speed-profile figures.

:func:`plot_limit_usage` draws what bounds a minimum-time profile: the
speed, the acceleration-ellipse value and the jerk-ellipse value, each
divided by its limit (1 = at the limit), against time on one axis, with the
limit line and bands where a limit is within 1 % of active.
:func:`plot_speed_profile` draws the speed itself in m/s.
:func:`save_profile_figure` writes the figure of ``mintraj profile --plot``
and of the racetrack runs.

matplotlib is imported inside the functions only.
"""

from __future__ import annotations

import os
from os import PathLike

import numpy as np

from ..errors import MintrajError

__all__ = ["plot_limit_usage", "plot_speed_profile", "profile_figure", "save_profile_figure"]

#: A limit counts as active where its normalised value is at least this
#: (within 1 % of the limit).
ACTIVE_LEVEL = 0.99

# one colour per limit, for its curve and its band
_COLOURS = {"speed": "black", "accel": "tab:blue", "jerk": "tab:red"}


def _spans(x, mask):
    """(start, end) of the runs of `mask` along `x`."""
    m = np.asarray(mask, dtype=bool)
    if not m.any():
        return []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], m.astype(np.int8), [0]])))
    out = []
    for lo, hi in zip(edges[::2], edges[1::2]):
        x0, x1 = float(x[lo]), float(x[min(hi, len(x) - 1)])
        out.append((x0, max(x1, x0 + 1e-9)))
    return out


def _bands(ax, x, mask, color, label, y0=0.0, y1=1.0):
    """Shade the x-intervals where `mask` holds (between axis fractions y0 and y1);
    return True if any."""
    spans = _spans(x, mask)
    for i, (x0, x1) in enumerate(spans):
        ax.axvspan(x0, x1, ymin=y0, ymax=y1, color=color, alpha=0.35, lw=0,
                   label=label if i == 0 else None)
    return bool(spans)


def _lim(traj, limits, who):
    lim = limits if limits is not None else traj.limits
    if lim is None:
        raise MintrajError(f"{who} needs limits (the trajectory has none)")
    return lim


def _abscissa(against):
    if against not in ("time", "s"):
        raise MintrajError(f"against must be 'time' or 's', got {against!r}")
    return "time t [s]" if against == "time" else "arc length s [m]"


def _resampled(traj, dt):
    step = dt if dt is not None else max(traj.duration / 3000.0, 1e-6)
    return traj.sample(step)


def plot_limit_usage(traj, ax=None, against: str = "time", limits=None, dt: float | None = None,
                     legend: bool = True):
    """Plot v / v_max and the acceleration and jerk ellipse values against time.

    Each curve is its quantity divided by its limit, so all three share one
    axis and 1 means "at the limit": the speed ratio v / v_max, the
    acceleration ellipse value sqrt((a_R/a_Rmax)^2 + (a_T/a_Tmax)^2) and the
    jerk ellipse value sqrt((j_R/j_Rmax)^2 + (j_T/j_Tmax)^2).  Above the curves, one lane
    per limit marks in the curve's colour where that limit is within 1 % of
    active (value >= 0.99).

    Parameters
    ----------
    traj : Trajectory
        The motion.
    ax : matplotlib.axes.Axes, optional
        Axis to draw into; a new figure is made if None.
    against : {"time", "s"}
        Abscissa: time (s) or arc length (m).
    limits : Limits, optional
        Default: the trajectory's limits.
    dt : float, optional
        Resampling step for the curves, s (default: duration / 3000).
    legend : bool
        Draw the legend below the axis (False: leave it to the caller, e.g.
        one legend for a grid of these axes).

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    xlabel = _abscissa(against)
    lim = _lim(traj, limits, "plot_limit_usage")
    if ax is None:
        _, ax = plt.subplots(figsize=(9, 4), layout="constrained")
    sm = _resampled(traj, dt)
    x = sm.t if against == "time" else sm.s
    speed = np.asarray(sm.v) / lim.v_max
    accel = sm.accel_ellipse(lim)
    jerk = sm.jerk_ellipse(lim)
    # The bands are three lanes above the curves (one per limit), so that a
    # limit active most of the time (the acceleration, usually) hides nothing.
    top = 1.32
    for lane, (key, mask, name) in enumerate((
        ("speed", speed >= ACTIVE_LEVEL, "speed"),
        ("accel", accel >= ACTIVE_LEVEL, "acceleration"),
        ("jerk", jerk >= ACTIVE_LEVEL, "jerk"),
    )):
        y0 = 1.04 + 0.095 * lane
        _bands(ax, x, mask, _COLOURS[key], f"{name} limit active (≥ 99 %)",
               y0 / top, (y0 + 0.075) / top)
    ax.axhline(1.0, color="0.45", ls="--", lw=0.9, zorder=1, label="limit (1 = at the limit)")
    ax.plot(x, speed, color=_COLOURS["speed"], lw=1.6,
            label=f"speed v / v_max (v_max = {lim.v_max:g} m/s)")
    ax.plot(x, accel, color=_COLOURS["accel"], lw=1.2,
            label=f"acceleration ellipse √((a_R/{lim.a_r_max:g})² + (a_T/{lim.a_t_max:g})²)")
    ax.plot(x, jerk, color=_COLOURS["jerk"], lw=0.9,
            label=f"jerk ellipse √((j_R/{lim.j_r_max:g})² + (j_T/{lim.j_t_max:g})²)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("fraction of the limit [-]")
    ax.set_xlim(float(x[0]), float(x[-1]))
    ax.set_ylim(0.0, top)
    ax.set_yticks([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    ax.grid(True, axis="y", color="0.9", lw=0.6)
    ax.set_title(f"minimum-time profile: what limits it, T = {traj.duration:.3f} s")
    if legend:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize="small",
                  frameon=False)
    return ax


def plot_speed_profile(traj, ax=None, against: str = "time", limits=None, dt: float | None = None,
                       legend: bool = True):
    """Plot speed with the v_max line and the active-limit bands.

    Parameters
    ----------
    traj : Trajectory
        The motion.
    ax : matplotlib.axes.Axes, optional
        Axis to draw into; a new figure is made if None.
    against : {"time", "s"}
        Abscissa: time (s) or arc length (m).
    limits : Limits, optional
        Default: the trajectory's limits.  Needed for the bands and v_max.
    dt : float, optional
        Resampling step for the curve, s (default: duration / 3000).
    legend : bool
        Draw the legend in the band above v_max (False: leave it to the
        caller, e.g. one legend for a grid of these axes).

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    xlabel = _abscissa(against)
    lim = _lim(traj, limits, "plot_speed_profile")
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.5), layout="constrained")
    sm = _resampled(traj, dt)
    x = sm.t if against == "time" else sm.s
    _bands(ax, x, sm.accel_ellipse(lim) >= ACTIVE_LEVEL, _COLOURS["accel"],
           "acceleration limit active")
    _bands(ax, x, sm.jerk_ellipse(lim) >= ACTIVE_LEVEL, _COLOURS["jerk"], "jerk limit active")
    ax.plot(x, sm.v, color="k", lw=1.5, label="speed")
    ax.axhline(lim.v_max, color="k", ls="--", lw=1.0, label=r"$v_{\mathrm{max}}$ (per load)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("speed v [m/s]")
    ax.set_xlim(float(x[0]), float(x[-1]))
    # The speed never exceeds v_max, so the band above it holds the legend
    # without hiding any of the curve.
    ax.set_ylim(0.0, 1.35 * lim.v_max)
    if legend:
        ax.legend(loc="upper center", fontsize="small", ncol=4, framealpha=0.9)
    ax.set_title(f"minimum-time speed profile, T = {traj.duration:.3f} s")
    return ax


def profile_figure(traj, limits=None, *, title: str | None = None,
                   segment_ends=None):
    """The figure of a profile: speed in m/s above, the limits' use below.

    Parameters
    ----------
    traj : Trajectory
    limits : Limits, optional
        Default: the trajectory's limits.
    title : str, optional
        The figure's title (default: the travel time).
    segment_ends : sequence of float, optional
        Times (s) drawn as dotted vertical lines, e.g. the ends of a
        racetrack's segments.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    lim = _lim(traj, limits, "profile_figure")
    fig = Figure(figsize=(9, 6.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=[1, 1.25])
    sm = _resampled(traj, None)
    top.plot(sm.t, sm.v, color="k", lw=1.6, label="speed v")
    top.axhline(lim.v_max, color="0.3", ls="--", lw=1.0, label=f"v_max = {lim.v_max:g} m/s")
    top.set_ylabel("speed v [m/s]")
    top.set_ylim(0.0, 1.1 * lim.v_max)
    top.grid(True, axis="y", color="0.9", lw=0.6)
    top.legend(loc="lower center", fontsize="small", ncol=2, framealpha=0.9)
    plot_limit_usage(traj, ax=bottom, limits=lim, legend=False)
    bottom.set_title("speed, acceleration and jerk as fractions of their limits")
    for ax in (top, bottom):
        for i, t in enumerate(segment_ends or ()):
            ax.axvline(t, color="0.5", lw=0.7, ls=":",
                       label="segment end" if (i == 0 and ax is bottom) else None)
    top.tick_params(labelbottom=True)
    handles, labels = bottom.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize="small",
               frameon=False)
    fig.suptitle(title or f"minimum-time, jerk-limited profile: T = {traj.duration:.3f} s "
                          f"over {traj.length:.3f} m")
    return fig


def save_profile_figure(traj, file: str | PathLike[str], limits=None, *,
                        title: str | None = None, segment_ends=None, dpi: int = 130) -> None:
    """Write :func:`profile_figure` to `file`, atomically; the format is the extension's."""
    from ..io import atomic_write, check_figure_file

    fmt = check_figure_file(file)
    fig = profile_figure(traj, limits, title=title, segment_ends=segment_ends)
    with atomic_write(os.fspath(file), "wb") as fh:
        fig.savefig(fh, format=fmt, dpi=dpi)
