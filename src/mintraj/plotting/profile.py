"""Speed-profile figure: speed against time or arc length, with the paper's
bands (blue: acceleration ellipse active, red: jerk ellipse active)."""

from __future__ import annotations

import numpy as np

from ..errors import MintrajError

__all__ = ["plot_speed_profile"]


def _bands(ax, x, mask, color, label):
    """Shade the x-intervals where `mask` holds; return True if any."""
    if not np.any(mask):
        return False
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    first = True
    for lo, hi in zip(edges[::2], edges[1::2]):
        x0 = x[lo]
        x1 = x[min(hi, len(x) - 1)]
        if x1 <= x0:
            x1 = x0 + 1e-9
        ax.axvspan(x0, x1, color=color, alpha=0.2, lw=0, label=label if first else None)
        first = False
    return True


def plot_speed_profile(traj, ax=None, against: str = "time", limits=None, dt: float | None = None):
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
        Resampling step for the curve, s (default: duration / 2000).

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    if against not in ("time", "s"):
        raise MintrajError(f"against must be 'time' or 's', got {against!r}")
    lim = limits if limits is not None else traj.limits
    if lim is None:
        raise MintrajError("plot_speed_profile needs limits (the trajectory has none)")
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.5))
    step = dt if dt is not None else max(traj.duration / 2000.0, 1e-6)
    sm = traj.sample(step)
    x = sm.t if against == "time" else sm.s
    acc = sm.accel_ellipse(lim) >= 0.99
    jerk = sm.jerk_ellipse(lim) >= 0.99
    _bands(ax, x, acc, "tab:blue", "acceleration limit active")
    _bands(ax, x, jerk, "tab:red", "jerk limit active")
    ax.plot(x, sm.v, color="k", lw=1.5, label="speed")
    ax.axhline(lim.v_max, color="k", ls="--", lw=1.0, label=r"$v_{\mathrm{max}}$")
    ax.set_xlabel("time t [s]" if against == "time" else "arc length s [m]")
    ax.set_ylabel("speed v [m/s]")
    ax.set_xlim(float(x[0]), float(x[-1]))
    # The speed never exceeds v_max, so the band above it holds the legend
    # without hiding any of the curve.
    ax.set_ylim(0.0, 1.35 * lim.v_max)
    ax.legend(loc="upper center", fontsize="small", ncol=4, framealpha=0.9)
    ax.set_title(f"minimum-time speed profile, T = {traj.duration:.3f} s")
    return ax
