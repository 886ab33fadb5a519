"""``mintraj profile``: the minimum-time speed profile of a path file."""

from __future__ import annotations

import json
import math

import click

from ..errors import MintrajError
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
              help="TOML file with v_max, a_r_max, a_t_max, j_r_max, j_t_max; the flags "
                   "below complete and override it.")
@click.option("--v-max", type=float, help="Largest speed, m/s.")
@click.option("--a-r-max", type=float, help="Radial acceleration limit, m/s^2.")
@click.option("--a-t-max", type=float, help="Tangential acceleration limit, m/s^2.")
@click.option("--j-r-max", type=float, help="Radial jerk limit, m/s^3.")
@click.option("--j-t-max", type=float, help="Tangential jerk limit, m/s^3.")
@click.option("--v-start", type=float, default=0.0, show_default=True, help="Start speed, m/s.")
@click.option("--v-end", type=str, default="0", show_default=True,
              help="End speed, m/s (0 to v_max), or 'free'.")
@click.option("--dt", type=float, default=0.001, show_default=True,
              help="Time step of the CSV output, s (the limit check always uses 1 ms or finer).")
@click.option("--out", "out_file", type=click.Path(dir_okay=False), help="Write the trajectory CSV.")
@click.option("--plot", "plot_file", type=click.Path(dir_okay=False),
              help="Write the profile figure (format from the extension: png, pdf, svg ...).")
@click.option("--polish", type=click.Choice(["auto", "on", "off"]), default="auto",
              show_default=True,
              help="The optimisation stage after the paper's two-step algorithm: where "
                   "the radial-jerk limit costs the two-step profile more than 0.2 % of "
                   "its time (auto), always, or never.")
@click.option("--joint-tolerance", type=float, default=None,
              help="Accept joints of the path file that mismatch by up to this much in "
                   "position (m), heading (rad) and curvature (1/m, relative to max(1, |kappa|)); "
                   "default 1e-6. For files written with few decimals by other tools.")
@click.option("--keep-infeasible", is_flag=True,
              help="Write the outputs even if the result breaks a limit (exit status 1 all the same).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@click.option("--quiet", is_flag=True, help="Nothing on stderr but errors.")
def profile(path_file, limits_file, v_max, a_r_max, a_t_max, j_r_max, j_t_max, v_start, v_end,
            dt, out_file, plot_file, polish, joint_tolerance, keep_infeasible, as_json, quiet):
    """Minimum-time, jerk-limited speed profile along the path in PATH.json.

    Limits come from --limits, completed and overridden by the individual
    flags; without a file, the flags override the paper's racetrack limits
    (v_max 1.75, a_r_max 1.6, a_t_max 0.8, j_r_max 16, j_t_max 12).  The
    result is checked by finite differences of its positions at 1 ms; if it
    breaks a limit the command says where and exits with status 1.
    """
    from .progress import CompileNotice

    with CompileNotice(quiet):
        _profile(path_file, limits_file, v_max, a_r_max, a_t_max, j_r_max, j_t_max, v_start,
                 v_end, dt, out_file, plot_file, polish, joint_tolerance, keep_infeasible,
                 as_json)


def _profile(path_file, limits_file, v_max, a_r_max, a_t_max, j_r_max, j_t_max, v_start, v_end,
             dt, out_file, plot_file, polish, joint_tolerance, keep_infeasible, as_json):
    from ..feasibility import check_step, limit_violation, require
    from ..io import check_figure_file, check_output_file
    from ..limits import PAPER_RACETRACK_LIMITS, Limits

    # every input first: nothing is computed or written before all are good
    if not (math.isfinite(dt) and dt > 0.0):
        raise MintrajError(f"--dt must be > 0, got {dt!r} s")
    if out_file is not None:
        check_output_file(out_file)
    if plot_file is not None:
        check_figure_file(plot_file)
    flags = {"v_max": v_max, "a_r_max": a_r_max, "a_t_max": a_t_max,
             "j_r_max": j_r_max, "j_t_max": j_t_max}
    flags = {k: v for k, v in flags.items() if v is not None}
    if limits_file is not None:
        limits = Limits.from_toml(limits_file, overrides=flags)
    else:
        limits = Limits.from_mapping({**PAPER_RACETRACK_LIMITS.as_dict(), **flags})
    end = _end_speed(v_end)
    tolerances = {}
    if joint_tolerance is not None:
        if not (math.isfinite(joint_tolerance) and joint_tolerance > 0.0):
            raise MintrajError(f"--joint-tolerance must be finite and > 0, got {joint_tolerance!r}")
        tolerances = dict(position_tol=joint_tolerance, heading_tol=joint_tolerance,
                          curvature_tol=joint_tolerance)

    from ..geometry import Path
    from ..profile import min_time_profile
    from ..verify import check_trajectory

    path = Path.from_json(path_file, **tolerances)
    traj = min_time_profile(path, limits, v_start=v_start, v_end=end,
                            a_end=None if end is None else 0.0,
                            polish={"auto": None, "on": True, "off": False}[polish])
    check = check_trajectory(traj, limits, dt=check_step(traj.duration))
    problem = limit_violation(check, "the profile", traj)
    if problem is not None and not keep_infeasible:
        require(problem + "; nothing written (--keep-infeasible writes it anyway)")
    if out_file is not None:
        traj.to_csv(out_file, dt=dt)
    if plot_file is not None:
        from ..plotting.profile import save_profile_figure

        save_profile_figure(traj, plot_file, limits=limits,
                            title=None if problem is None else "INFEASIBLE: breaks a limit")
    samples = int(len(traj.sample(dt)))
    if as_json:
        doc = {
            "duration_s": traj.duration,
            "samples": samples,
            "length_m": traj.length,
            "feasible": problem is None,
            **check.as_dict(),
            "limits": limits.as_dict(),
            "v_start": v_start,
            "v_end": end,
        }
        if problem is not None:
            doc["violation"] = problem
        if out_file is not None:
            doc["csv"] = out_file
        if plot_file is not None:
            doc["plot"] = plot_file
        click.echo(json.dumps(doc))
    else:
        click.echo(f"duration      {traj.duration:.6f} s over {traj.length:.6g} m")
        click.echo(f"samples       {samples} at dt = {dt:g} s")
        click.echo(f"max v/v_max   {check.speed:.6f}   (checked every {check.dt * 1e3:.3g} ms)")
        click.echo(f"max accel ell {check.accel:.6f}")
        click.echo(f"max jerk ell  {check.jerk:.6f}")
        if out_file is not None:
            click.echo(f"wrote {out_file}")
        if plot_file is not None:
            click.echo(f"wrote {plot_file}")
    if problem is not None:
        require(problem + " (outputs kept on request)")
