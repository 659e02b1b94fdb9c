"""`rmr-tui map convert|show` and `rmr-tui plan`: map files and paths, no robot."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import typer

from rmr_algos.map_limits import MAX_RESOLUTION_M, MIN_RESOLUTION_M
from rmr_tui.cli.app import app, map_app
from rmr_tui.cli.options import BadInput, PlannerName, parse_point


def resolution(help_text: str) -> Any:
    return typer.Option(None, "--resolution", min=MIN_RESOLUTION_M, max=MAX_RESOLUTION_M, help=help_text)


@map_app.command("convert")
def map_convert(
    source: Path = typer.Argument(..., help="Map or world to read (.txt world or seed map, .yaml, .pgm)."),
    target: Path = typer.Argument(..., help="Map to write; the format comes from the extension (.txt, .yaml, .pgm)."),
    cell: float | None = resolution("Cell size in metres for worlds and seed maps (default 0.05)."),
    force: bool = typer.Option(False, "--force", help="Overwrite a target that exists (never the source)."),
) -> None:
    """Read a map in one format and write it in another."""
    from rmr_algos.mapio import check_save_target, files_written, load_map, save_map

    check_save_target(target)
    clashes = [path for path in files_written(target) if path.exists()]
    if any(_same_file(path, source) for path in clashes):
        raise BadInput(f"{target} would overwrite the map it reads ({source}): give another target")
    if clashes and not force:
        raise BadInput(f"{', '.join(map(str, clashes))} exists: --force to overwrite it")
    grid = load_map(source, resolution=cell)
    written = save_map(grid, target)
    rows, cols = grid.shape
    typer.echo(f"{source} -> {', '.join(str(p) for p in written)} ({cols} x {rows} cells of {grid.resolution:g} m)")


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.samefile(b)
    except OSError:
        return False


@map_app.command("show")
def map_show(
    path: Path = typer.Argument(..., help="Map or world to show."),
    cell: float | None = resolution("Cell size in metres for worlds and seed maps."),
    width: int = typer.Option(0, min=0, max=1000, help="Characters wide (default: the terminal's width)."),
) -> None:
    """Print a map as a braille picture, with its size and resolution."""
    from rmr_algos.mapio import load_map
    from rmr_tui.headless.mapshow import print_map

    print_map(load_map(path, resolution=cell), str(path), width or None)


@app.command()
def plan(
    map_path: Path = typer.Option(..., "--map", help="Map or world to plan on."),
    start: str = typer.Option(..., help="Start X,Y in metres (map frame)."),
    goal: str = typer.Option(..., help="Goal X,Y in metres (map frame)."),
    planner: PlannerName = typer.Option("astar", help="astar (8-connected, smoothed) or floodfill (the course's)."),
    cell: float | None = resolution("Cell size in metres for worlds and seed maps."),
    json_output: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Plan a path on a map; exit 0 when the goal is reachable, 1 when not."""
    from rmr_algos.mapio import load_map
    from rmr_algos.planning import PlanConfig, warm_up
    from rmr_algos.planning import plan as plan_path

    begin, end = parse_point(start, "--start"), parse_point(goal, "--goal")
    grid = load_map(map_path, resolution=cell)
    warm_up()
    result = plan_path(grid, begin, end, PlanConfig(planner=planner))
    if json_output:
        typer.echo(json.dumps(result.to_json()))
    elif result.reached:
        typer.echo(f"{result.planner}: {result.length_m:.2f} m, {len(result.waypoints)} waypoints, "
                   f"{result.plan_ms:.1f} ms on {result.grid_shape[1]} x {result.grid_shape[0]} cells")
        for x, y in result.waypoints:
            typer.echo(f"  {x:8.3f} {y:8.3f}")
    else:
        typer.echo(f"no path: {result.reason}")
    raise typer.Exit(0 if result.reached else 1)
