"""``mintraj warehouse``: the paper's warehouse study (section 6.2, Table 3)."""

from __future__ import annotations

import click

from . import main


@main.group("warehouse", invoke_without_command=True)
@click.option("--layout", "layout_file", type=click.Path(dir_okay=False), default=None,
              help="Layout TOML file (default: the embedded figure-12-like layout).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="warehouse-out",
              show_default=True, help="Directory for table3.csv/.md, layout.json, legs/, figures "
                                      "(created when the results are written).")
@click.option("--max-evaluations", type=click.IntRange(min=0), default=400, show_default=True,
              help="Nelder-Mead budget (speed profiles) per optimised turn.")
@click.option("--grid", type=click.IntRange(min=1), default=4, show_default=True,
              help="Points per parameter of the coarse grid that seeds the optimiser.")
@click.option("--free-joint-curvature", is_flag=True,
              help="Optimise the joint curvature as a fourth parameter (default: arc rule).")
@click.option("--keep-infeasible", is_flag=True,
              help="Write the outputs even if a leg breaks its limits (marked by INFEASIBLE.txt; "
                   "exit status 1 all the same).")
@click.option("--quiet", is_flag=True, help="No progress display on stderr.")
@click.pass_context
def warehouse(ctx: click.Context, layout_file: str | None, out_dir: str, max_evaluations: int,
              grid: int, free_joint_curvature: bool, keep_infeasible: bool,
              quiet: bool) -> None:
    """Optimise the turns F and N and write Table 3 with its trajectories and figures.

    Path F is the turn optimised for the loaded AGV (F: full), path N the one
    for the unloaded AGV (N: none); in Table 3, N_F reads "path N driven
    loaded".  Every leg is checked against its load's limits at 1 ms; a leg
    that breaks them is an error (exit status 1, nothing written unless
    --keep-infeasible).  With a subcommand (`mintraj warehouse matrix ...`)
    only that runs.
    """
    if ctx.invoked_subcommand is not None:
        return
    from .progress import CompileNotice

    with CompileNotice(quiet):
        _warehouse(layout_file, out_dir, max_evaluations, grid, free_joint_curvature,
                   keep_infeasible, quiet)


def _warehouse(layout_file, out_dir, max_evaluations, grid, free_joint_curvature,
               keep_infeasible, quiet):
    from ..feasibility import require, warehouse_violation, write_infeasible_marker
    from ..io import check_output_dir, make_output_dir
    from ..scenarios.warehouse import (
        default_layout, load_layout, run_study, table3_markdown, write_study_outputs,
    )
    from .progress import Progress

    # every input first: a bad value must neither cost the run nor leave a folder
    check_output_dir(out_dir)
    layout = load_layout(layout_file) if layout_file else default_layout()

    with Progress(quiet, total=None, unit="stage", desc="warehouse") as bar:
        def progress(msg: str) -> None:
            # the study's indented lines report a finished stage's result
            if msg.startswith(" "):
                bar.note(msg.strip())
            else:
                bar.stage(msg)

        result = run_study(layout, max_evaluations=max_evaluations, grid=grid,
                           free_joint_curvature=free_joint_curvature, progress=progress)
        bar.stage("checking every leg against its limits")
        problem = warehouse_violation(result)
    if problem is not None and not keep_infeasible:
        require(problem + "; nothing written (--keep-infeasible writes it anyway)")
    make_output_dir(out_dir)
    files = write_study_outputs(result, out_dir)
    click.echo(table3_markdown(result), nl=False)
    click.echo(f"wrote {len(files)} files into {out_dir}")
    if problem is not None:
        marker = write_infeasible_marker(out_dir, problem)
        require(problem + f" (outputs kept on request, marked by {marker})")
