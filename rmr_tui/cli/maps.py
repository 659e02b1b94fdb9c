"""`rmr-tui map convert|show` and `rmr-tui plan`: map files and paths, no robot."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import typer

from rmr_algos.map_limits import MAX_RESOLUTION_M, MIN_RESOLUTION_M
from rmr_tui.cli.app import app, map_app
from rmr_tui.cli.options import BadInput, PlannerName, parse_point, parse_start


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


@map_app.command("show", short_help="Print a map as a picture, with a legend.")
def map_show(
    path: Path = typer.Argument(..., help="Map or world to show."),
    cell: float | None = resolution("Cell size in metres for worlds and seed maps."),
    width: int = typer.Option(0, min=0, max=1000, help="Characters wide (default: the terminal's width)."),
    height: int = typer.Option(0, min=0, max=1000, help="Lines high at most (default: the terminal's height)."),
) -> None:
    """Print a map as a braille picture (ASCII without UTF-8), with its size and a legend."""
    from rmr_algos.mapio import load_map
    from rmr_tui.headless.mapshow import print_map

    print_map(load_map(path, resolution=cell), str(path), width or None, height or None)


PNG_SUFFIX = ".png"


@map_app.command("export", short_help="Write a map (and a planned path) as a PNG.")
def map_export(
    source: Path = typer.Argument(..., help="Map or world to draw (.txt world or seed map, .yaml, .pgm)."),
    target: Path = typer.Argument(..., help="The picture to write, a .png file."),
    cell: float | None = resolution("Cell size in metres for worlds and seed maps (default 0.05)."),
    start: str | None = typer.Option(None, help="With --goal: draw the path planned from X,Y[,DEG]."),
    goal: str | None = typer.Option(None, help="With --start: draw the path planned to X,Y."),
    planner: PlannerName = typer.Option("astar", help="astar or floodfill, for the drawn path."),
    force: bool = typer.Option(False, "--force", help="Overwrite a picture that exists."),
) -> None:
    """Write a map as a PNG picture for a report: walls black, free white, unknown grey,
    and a planned path from --start (green) to --goal (red) if given."""
    from rmr_algos.mapio import load_map
    from rmr_tui.headless.map_image import map_image, pixel_scale
    from rmr_tui.headless.png import write_png

    if target.suffix.lower() != PNG_SUFFIX:
        raise BadInput(f"{target}: map export writes a PNG picture: give a name ending in {PNG_SUFFIX}")
    if (start is None) != (goal is None):
        raise BadInput("give --start X,Y and --goal X,Y together (the path between them is drawn)")
    if target.exists() and not force:
        raise BadInput(f"{target} exists: --force to overwrite it")
    if not target.parent.is_dir():
        raise BadInput(f"{target}: no directory {str(target.parent)!r}")
    grid = load_map(source, resolution=cell)
    waypoints: tuple[tuple[float, float], ...] = ()
    if start is not None and goal is not None:
        waypoints = _planned_path(grid, start, goal, planner)
    image = map_image(grid, waypoints)
    write_png(target, image)
    height, width, _ = image.shape
    drawn = f", path {len(waypoints)} waypoints" if waypoints else ""
    typer.echo(f"{source} -> {target} ({width} x {height} pixels, {pixel_scale(grid)} per cell{drawn})")


def _planned_path(grid: Any, start: str, goal: str, planner: PlannerName) -> tuple[tuple[float, float], ...]:
    """The path `plan` would print; bad input when there is none (a picture without it
    would not be what was asked for)."""
    from rmr_algos.planning import PlanConfig, warm_up
    from rmr_algos.planning import plan as plan_path

    pose, end = parse_start(start), parse_point(goal, "--goal")
    warm_up()
    result = plan_path(grid, (pose.x, pose.y), end, PlanConfig(planner=planner))
    if not result.reached:
        raise BadInput(f"no path to draw: {result.reason}")
    return result.waypoints


@app.command(short_help="Plan a path on a map and print it.")
def plan(
    map_path: Path = typer.Option(..., "--map", help="Map or world to plan on."),
    start: str = typer.Option(..., help="Start X,Y[,DEG] in metres (map frame), as run takes it; a path does not "
                                         "depend on the heading."),
    goal: str = typer.Option(..., help="Goal X,Y in metres (map frame)."),
    planner: PlannerName = typer.Option("astar", help="astar (8-connected, smoothed) or floodfill (the course's)."),
    cell: float | None = resolution("Cell size in metres for worlds and seed maps."),
    json_output: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Plan a path on a map; exit 0 when the goal is reachable, 1 when not."""
    from rmr_algos.mapio import load_map
    from rmr_algos.planning import PlanConfig, warm_up
    from rmr_algos.planning import plan as plan_path

    pose, end = parse_start(start), parse_point(goal, "--goal")
    begin = (pose.x, pose.y)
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
