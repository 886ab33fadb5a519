"""``mintraj profile``: the minimum-time speed profile of a path file."""

from __future__ import annotations

import json

import click

from ..errors import MintrajError
from ..limits import PAPER_RACETRACK_LIMITS, Limits
from . import main

__all__ = ["profile"]



def _end_speed(value: str):
    if value.strip().lower() == "free":
        return None
    try:
        return float(value)
    except ValueError:
        raise click.BadParameter(f"expected a speed in m/s or 'free', got {value!r}") from None


@main.command("profile")
@click.argument("path_file", metavar="PATH.json", type=click.Path(dir_okay=False))
@click.option("--limits", "limits_file", type=click.Path(dir_okay=False),
              help="TOML file with v_max, a_r_max, a_t_max, j_r_max, j_t_max.")
@click.option("--v-max", type=float, help="Largest speed, m/s.")
@click.option("--a-r-max", type=float, help="Radial acceleration limit, m/s^2.")
@click.option("--a-t-max", type=float, help="Tangential acceleration limit, m/s^2.")
@click.option("--j-r-max", type=float, help="Radial jerk limit, m/s^3.")
@click.option("--j-t-max", type=float, help="Tangential jerk limit, m/s^3.")
@click.option("--v-start", type=float, default=0.0, show_default=True, help="Start speed, m/s.")
@click.option("--v-end", type=str, default="0", show_default=True,
              help="End speed, m/s, or 'free'.")
@click.option("--dt", type=float, default=0.001, show_default=True,
              help="Time step of the CSV output and of the limit check, s.")
@click.option("--out", "out_file", type=click.Path(dir_okay=False), help="Write the trajectory CSV.")
@click.option("--plot", "plot_file", type=click.Path(dir_okay=False), help="Write the speed figure.")
@click.option("--polish", type=click.Choice(["auto", "on", "off"]), default="auto",
              show_default=True,
              help="The optimisation stage after the paper's two-step algorithm: where "
                   "the radial jerk reaches 80 % of its limit (auto), always, or never.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def profile(path_file, limits_file, v_max, a_r_max, a_t_max, j_r_max, j_t_max, v_start, v_end,
            dt, out_file, plot_file, polish, as_json):
    """Minimum-time, jerk-limited speed profile along the path in PATH.json.

    Limits come from --limits, overridden by the individual flags; without
    either, the paper's racetrack limits (v_max 1.75, a_r_max 1.6,
    a_t_max 0.8, j_r_max 16, j_t_max 12).
    """
    from ..geometry import Path
    from ..profile import min_time_profile
    from ..verify import check_trajectory

    values = PAPER_RACETRACK_LIMITS.as_dict()
    if limits_file is not None:
        values = Limits.from_toml(limits_file).as_dict()
    flags = {"v_max": v_max, "a_r_max": a_r_max, "a_t_max": a_t_max,
             "j_r_max": j_r_max, "j_t_max": j_t_max}
    values.update({k: v for k, v in flags.items() if v is not None})
    limits = Limits.from_mapping(values)
    end = _end_speed(v_end)
    if not dt > 0.0:
        raise MintrajError(f"--dt must be > 0, got {dt!r} s")
    path = Path.from_json(path_file)
    traj = min_time_profile(path, limits, v_start=v_start, v_end=end,
                            a_end=None if end is None else 0.0,
                            polish={"auto": None, "on": True, "off": False}[polish])
    check = check_trajectory(traj, limits, dt=min(dt, traj.duration / 4.0))
    if out_file is not None:
        traj.to_csv(out_file, dt=dt)
    if plot_file is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from ..io import atomic_write
        from ..plotting.profile import plot_speed_profile

        ax = plot_speed_profile(traj, limits=limits)
        fig = ax.figure
        fig.tight_layout()
        fmt = plot_file.rsplit(".", 1)[-1].lower() if "." in plot_file else "png"
        with atomic_write(plot_file, "wb") as fh:
            fig.savefig(fh, format=fmt, dpi=150)
        plt.close(fig)
    samples = int(len(traj.sample(dt)))
    if as_json:
        doc = {
            "duration_s": traj.duration,
            "samples": samples,
            "length_m": traj.length,
            "max_speed_ratio": check.speed,
            "max_accel_ellipse": check.accel,
            "max_jerk_ellipse": check.jerk,
            "limits": limits.as_dict(),
            "v_start": v_start,
            "v_end": end,
        }
        if out_file is not None:
            doc["csv"] = out_file
        if plot_file is not None:
            doc["plot"] = plot_file
        click.echo(json.dumps(doc))
    else:
        click.echo(f"duration      {traj.duration:.6f} s over {traj.length:.6g} m")
        click.echo(f"samples       {samples} at dt = {dt:g} s")
        click.echo(f"max v/v_max   {check.speed:.6f}")
        click.echo(f"max accel ell {check.accel:.6f}")
        click.echo(f"max jerk ell  {check.jerk:.6f}")
        if out_file is not None:
            click.echo(f"wrote {out_file}")
        if plot_file is not None:
            click.echo(f"wrote {plot_file}")
