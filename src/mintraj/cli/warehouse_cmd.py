"""``mintraj warehouse``: the paper's warehouse study (section 6.2, Table 3)."""

from __future__ import annotations

import click

from . import main


@main.group("warehouse", invoke_without_command=True)
@click.option("--layout", "layout_file", type=click.Path(dir_okay=False), default=None,
              help="Layout TOML file (default: the embedded figure-12-like layout).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="warehouse-out",
              show_default=True, help="Directory for table3.csv/.md, layout.json, legs/, figures.")
@click.option("--max-evaluations", type=click.IntRange(min=0), default=400, show_default=True,
              help="Nelder-Mead budget (speed profiles) per optimised turn.")
@click.option("--grid", type=click.IntRange(min=1), default=4, show_default=True,
              help="Points per parameter of the coarse grid that seeds the optimiser.")
@click.option("--free-joint-curvature", is_flag=True,
              help="Optimise the joint curvature as a fourth parameter (default: arc rule).")
@click.option("--quiet", is_flag=True, help="No progress messages on stderr.")
@click.pass_context
def warehouse(ctx: click.Context, layout_file: str | None, out_dir: str, max_evaluations: int, grid: int,
              free_joint_curvature: bool, quiet: bool) -> None:
    """Optimise the turns F and N and write Table 3 with its trajectories and figures.

    With a subcommand (`mintraj warehouse matrix ...`) only that runs.
    """
    if ctx.invoked_subcommand is not None:
        return
    from ..io import make_output_dir
    from ..scenarios.warehouse import (
        default_layout, load_layout, run_study, table3_markdown, write_study_outputs,
    )

    layout = load_layout(layout_file) if layout_file else default_layout()
    make_output_dir(out_dir)  # before the run: a bad --out must not cost the run
    progress = None if quiet else (lambda msg: click.echo(msg, err=True))
    result = run_study(layout, max_evaluations=max_evaluations, grid=grid,
                       free_joint_curvature=free_joint_curvature, progress=progress)
    files = write_study_outputs(result, out_dir)
    if progress:
        progress(f"wrote {len(files)} files into {out_dir}")
    click.echo(table3_markdown(result), nl=False)
