"""``mintraj warehouse matrix``: the travel time between every pair of stations, per load, on Dask."""

from __future__ import annotations

import click

from ..errors import MintrajError
from .warehouse_cmd import warehouse


def _loads(value: str) -> tuple[str, ...]:
    loads = tuple(v.strip() for v in value.split(",") if v.strip())
    bad = [v for v in loads if v not in ("loaded", "unloaded")]
    if not loads or bad or len(set(loads)) != len(loads):
        raise MintrajError(f"--loads must be loaded, unloaded or both separated by a comma, got {value!r}")
    return loads


@warehouse.command("matrix")
@click.option("--layout", "layout_file", type=click.Path(dir_okay=False), default=None,
              help="Floor TOML file (racks, rack blocks, lanes, stations, AGV). "
                   "Default: the embedded six-row floor with 24 stations.")
@click.option("--map", "map_file", type=click.Path(dir_okay=False), default=None,
              help="A MovingAI grid map (.map) instead of --layout.")
@click.option("--cell", type=float, default=None, help="Edge of a map cell, m (with --map).")
@click.option("--stations", "stations_file", type=str, default=None,
              help="With --map: CSV of station cells (name,row,col[,kind]), or 'faces' for a station "
                   "in front of every rack face (the default).")
@click.option("--half-width", type=float, default=0.5, show_default=True,
              help="With --map: the AGV's half-width, m.")
@click.option("--clearance", type=float, default=0.1, show_default=True,
              help="With --map: the AGV's clearance to racks, m.")
@click.option("--loads", "loads_text", default="loaded,unloaded", show_default=True,
              help="Which load states to time.")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Worker processes of the local Dask cluster (default: the machine's cores).")
@click.option("--scheduler", "address", type=str, default=None, metavar="ADDRESS",
              help="Use the running dask.distributed scheduler at ADDRESS instead of a local cluster.")
@click.option("--k", "k", type=click.IntRange(min=1), default=4, show_default=True,
              help="At most this many routes by length are timed per leg.")
@click.option("--polish", type=click.Choice(["auto", "off"]), default="off", show_default=True,
              help="The speed profile's optimisation stage on every route (auto: where the radial "
                   "jerk binds; about 30 times the cost of a leg) or never (the paper's algorithm).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="warehouse-matrix-out",
              show_default=True, help="Directory for matrix.parquet/.csv, turns.json, summary.json, figures.")
@click.option("--quiet", is_flag=True, help="No progress bars or messages on stderr.")
def matrix(layout_file, map_file, cell, stations_file, half_width, clearance, loads_text, workers,
           address, k, polish, out_dir, quiet):
    """Minimum travel time between every ordered pair of stations, loaded and unloaded.

    Every leg starts and ends at rest; the k shortest routes by length are
    timed with the jerk-limited profile and the fastest is kept; every leg is
    verified (limits by the profile's proof and by finite differences,
    clearance to racks every 5 mm). A leg that fails its check stops the run
    with exit status 1.
    """
    from ..io import make_output_dir
    from ..scenarios.warehouse.floor import default_floor, floor_from_movingai, load_floor
    from ..scenarios.warehouse.matrix import (
        LegVerificationError, MatrixOptions, compute_matrix, require_scale,
    )
    from ..scenarios.warehouse.matrix_report import write_matrix_outputs

    require_scale()
    loads = _loads(loads_text)
    if workers is not None and address is not None:
        raise MintrajError("--workers applies to the local cluster; with --scheduler the cluster's "
                           "workers are used")
    if map_file is not None:
        if layout_file is not None:
            raise MintrajError("give either --layout or --map, not both")
        if cell is None:
            raise MintrajError("--map needs --cell (the edge of a grid cell, m)")
        cells = None if stations_file in (None, "faces") else stations_file
        floor = floor_from_movingai(map_file, cell, cells, half_width=half_width, clearance=clearance)
    else:
        if cell is not None or stations_file is not None:
            raise MintrajError("--cell and --stations apply to --map only")
        floor = load_floor(layout_file) if layout_file else default_floor()
    options = MatrixOptions(k=k, polish=None if polish == "auto" else False)
    make_output_dir(out_dir)  # before the run: a bad --out must not cost the run
    say = None if quiet else (lambda msg: click.echo(msg, err=True))
    try:
        result = compute_matrix(floor, loads, options=options, workers=workers, address=address,
                                progress=not quiet, say=say)
    except LegVerificationError as exc:
        click.echo(f"mintraj: error: {exc}", err=True)
        raise click.exceptions.Exit(1) from None
    files = write_matrix_outputs(result, out_dir)
    s = result.summary()
    click.echo(f"{s['layout']}: {s['stations']} stations, {s['legs']} legs, {s['junctions']} junctions, "
               f"{s['turn_sites']} turn sites, {s['distinct_turn_geometries']} distinct turn geometries "
               f"({s['turn_optimizations']} turns optimised)")
    for load, t in s["times"].items():
        click.echo(f"{load}: mean {t['mean_time_s']:.2f} s, worst {t['worst_time_s']:.2f} s "
                   f"({t['worst_leg'][0]} -> {t['worst_leg'][1]})")
    r = s["routes"]
    click.echo(f"routes: {r['routes_timed']} timed (k = {r['k']}); a longer route won {r['legs_won_by_a_longer_route']} "
               f"legs, by at most {r['largest_gain_s']:.3f} s ({r['largest_gain_percent']:.2f} %, "
               f"{r['largest_gain_leg'][0]} -> {r['largest_gain_leg'][1]}, {r['largest_gain_leg'][2]})")
    click.echo(result.check_line())
    rt = s["run_time_s"]
    click.echo(f"run time {rt['total']:.1f} s (turns {rt['turns']:.1f} s, matrix {rt['matrix']:.1f} s) on "
               f"{s['scheduler']}; {s['legs_per_second_per_worker']:.2f} legs/s per worker")
    click.echo(f"wrote {len(files)} files into {out_dir}")
