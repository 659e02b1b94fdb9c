"""`rmr-tui run` (one goal or a tour, no screen) and `rmr-tui trials` (many, in virtual time)."""

from __future__ import annotations

import asyncio
import json
import sys
from dataclasses import replace
from pathlib import Path
from types import ModuleType

import typer

from rmr_algos.mapio import check_save_target
from rmr_algos.odometry import Pose
from rmr_tui.brain.settings import CONNECT_TIMEOUT, NAV_SPEED, OWN_MAP, RUN_TIMEOUT
from rmr_tui.cli.app import app
from rmr_tui.cli.options import (
    ARC_HELP,
    DEFAULT_START,
    RECORD_HELP,
    SIM_LIKE_HELP,
    ArcChoice,
    BadInput,
    NavigatorKind,
    NoisePreset,
    Persona,
    PlannerName,
    navigation_config,
    number,
    parse_ipv4,
    parse_point,
    parse_start,
    port,
    refuse_simulator_options,
    simulator_world,
    switch,
)
from rmr_tui.headless.trials import Pair, Results, Trial
from rmr_tui.link.udp import BASE_LOCAL_PORT, BASE_REMOTE_PORT, LIDAR_LOCAL_PORT, LIDAR_REMOTE_PORT
from sims.world import DEFAULT_WORLD, load_sim_world

TABLE_WIDTH = 120  # a file or a pipe gets the whole trials table


SIMULATOR_ONLY = ("world", "noise", "seed", "sim_like", "realtime")  # what --robot refuses


@app.command("run", short_help="Go to a goal, or tour points, with no screen; report.")
def run_command(
    ctx: typer.Context,
    goal: str | None = typer.Option(None, help="Goal X,Y in metres (map frame)."),
    tour: bool = typer.Option(False, "--tour", help="Drive through the POINTS given as arguments, mapping on the way."),
    points: list[str] | None = typer.Argument(None, help="With --tour: points X,Y in metres.", show_default=False),
    map_path: Path | None = typer.Option(None, "--map", help="The map the robot is given (may be incomplete)."),
    sim: bool = typer.Option(False, "--sim", help="Run on the built-in simulator (the default without --robot)."),
    world: Path = typer.Option(DEFAULT_WORLD, help="The simulator's world, the truth: a course world or any map file."),
    start: str = typer.Option(DEFAULT_START, help="Start pose X,Y,DEG in the map's frame."),
    planner: PlannerName = typer.Option("astar", help="astar or floodfill."),
    navigator: NavigatorKind = typer.Option("planner", help="planner (map, replanning, bug as fallback) or bug."),
    noise: NoisePreset = typer.Option("none", help="The simulator's noise: none, default (a lab Kobuki) or heavy."),
    max_speed: float = number(NAV_SPEED),
    realtime: bool = typer.Option(False, "--realtime",
                                  help="Run the built-in simulator in real time (over the in-process link)."),
    timeout: float = number(RUN_TIMEOUT),
    save_map: Path | None = typer.Option(None, help="Save the map built on the way (.txt, .yaml or .pgm)."),
    record: Path | None = typer.Option(None, help=RECORD_HELP),
    robot: str | None = typer.Option(None, help="Drive a robot (or any simulator) over UDP in real time."),
    base_port: int = port(BASE_REMOTE_PORT, "The robot's base port."),
    lidar_port: int = port(LIDAR_REMOTE_PORT, "The robot's lidar port."),
    local_base_port: int = port(BASE_LOCAL_PORT, "Our base port."),
    local_lidar_port: int = port(LIDAR_LOCAL_PORT, "Our lidar port."),
    seed: int = typer.Option(0, min=0, help="Random seed of the simulator."),
    arc_formula: ArcChoice = typer.Option("auto", help=ARC_HELP),
    sim_like: Persona = typer.Option("robot", help=SIM_LIKE_HELP),
    connect_timeout: float = number(CONNECT_TIMEOUT),
    own_map: bool | None = switch(OWN_MAP),
    json_output: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Go to a goal (or tour points) with no screen and report; exit 0 when reached, 1 when not."""
    from rmr_tui import wiring
    from rmr_tui.brain.snapshot import SessionSnapshot
    from rmr_tui.headless.live_line import LiveLine
    from rmr_tui.headless.run import RunPlan, run_on_robot, run_realtime, run_simulated
    from rmr_tui.headless.run_progress import PROGRESS_EVERY_S, progress_text

    if (goal is None) == (not tour) or (tour and not points) or (points and not tour):
        raise BadInput("give --goal X,Y or --tour X1,Y1 X2,Y2 ... (one of them)")
    if goal is not None:
        goals: tuple[tuple[float, float], ...] = (parse_point(goal, "--goal"),)
    else:
        goals = tuple(parse_point(p, "--tour") for p in points or [])
    if sim and robot is not None:
        raise BadInput("--sim and --robot exclude each other: one robot at a time")
    if robot is not None:
        refuse_simulator_options(ctx, SIMULATOR_ONLY)
    if save_map is not None:
        check_save_target(save_map)  # before the run: a typo must not cost the map it builds
    if record is not None and record.exists():
        raise BadInput(f"--record {record}: already exists; a recording needs a new directory")
    config = navigation_config(planner, navigator, max_speed, arc_formula, own_map)
    run_plan = RunPlan(goals=goals, start=parse_start(start), map_path=map_path, world_path=world,
                       timeout_s=timeout, save_map=save_map, seed=seed, noise=noise,
                       connect_timeout_s=connect_timeout, persona=sim_like, record=record)
    line = LiveLine(sys.stderr, PROGRESS_EVERY_S)  # on a terminal only: stdout stays the report

    def progress(snap: SessionSnapshot) -> None:
        line.show(lambda: progress_text(snap))

    try:
        if robot is not None:
            ip = parse_ipv4(robot)
            ports = wiring.UdpPorts(base_port, lidar_port, local_base_port, local_lidar_port)
            report = asyncio.run(run_on_robot(run_plan, replace(config, start=run_plan.start), ip, ports, progress))
        else:
            simulator_world(world, run_plan.start, sim_like)  # a start in a wall is bad input, not a run
            report = (asyncio.run(run_realtime(run_plan, config, progress)) if realtime
                      else run_simulated(run_plan, config, progress))
    finally:
        line.close()
    typer.echo(report.to_json() if json_output else report.to_text())
    raise typer.Exit(0 if report.reached and not report.map_not_saved else 1)


@app.command(short_help="Many runs in virtual time, in parallel: a table.")
def trials(
    world: Path = typer.Option(DEFAULT_WORLD, help="The simulator's world, the truth: a course world or any map file."),
    map_path: Path | None = typer.Option(None, "--map", help="The map the robot is given (may be incomplete)."),
    pairs: Path | None = typer.Option(None, help="A file of start/goal pairs: one 'SX,SY[,DEG] GX,GY' per line."),
    random_pairs: int = typer.Option(0, "--random", min=0, max=1000, help="Draw this many random pairs instead."),
    worlds: Path | None = typer.Option(None, help="A set of arenas instead (DIR/NNN/world.txt, map.txt, pairs.txt: "
                                                  "rmr-tui world generate writes them)."),
    seeds: int = typer.Option(5, min=1, max=1000, help="Runs per pair, seeds 0..K-1 (noise and jitter)."),
    navigator: NavigatorKind = typer.Option("planner", help="planner or bug (with --worlds, the bug gets no map)."),
    planner: PlannerName = typer.Option("astar", help="astar or floodfill."),
    noise: NoisePreset = typer.Option("default", help="none, default or heavy."),
    max_speed: float = number(NAV_SPEED),
    timeout: float = number(RUN_TIMEOUT),
    workers: int = typer.Option(0, min=0, max=64, help="Processes (default: one per core)."),
    scheduler: str | None = typer.Option(None, help="Run on a Dask cluster instead: tcp://HOST:PORT of its scheduler."),
    pair_seed: int = typer.Option(0, min=0, help="Seed for --random pairs."),
    record: Path | None = typer.Option(None, help="Record each trial as a ROS 2 bag DIR/pair-NNN-seed-S "
                                                  "(DIR must be new)."),
    own_map: bool | None = switch(OWN_MAP),
    json_output: bool = typer.Option(False, "--json", help="Print one JSON object (the table goes to stderr)."),
) -> None:
    """Many headless runs in virtual time, in parallel: success, time and final error."""
    from rich.console import Console

    from rmr_tui.headless import trial_report as report
    from rmr_tui.headless import trials as t
    from rmr_tui.headless.run import RunPlan

    sources = sum(x for x in (pairs is not None, random_pairs > 0, worlds is not None))
    if sources != 1:
        raise BadInput("give --pairs FILE, --random N or --worlds DIR (one of them)")
    config = navigation_config(planner, navigator, max_speed, "auto", own_map)
    base = RunPlan(goals=((0.0, 0.0),), start=Pose(), map_path=map_path, world_path=world, timeout_s=timeout,
                   noise=noise)
    settings: dict[str, object] = {"navigator": navigator, "planner": planner, "noise": noise, "seeds": seeds,
                                   "max_speed": max_speed}
    if worlds is not None:
        try:
            arenas = t.load_arenas(worlds, with_maps=navigator == "planner")
        except t.NoArenas as error:
            raise BadInput(f"--worlds: {error}") from None
        for arena in arenas:
            _check_pairs(arena.world_path, arena.pairs)
        todo = t.arena_trials(arenas, seeds, base, config)
        shortest = [length for arena in arenas
                    for length in t.shortest_paths(load_sim_world(arena.world_path), arena.pairs)]
        settings.update(worlds=str(worlds), arenas=len(arenas))
    else:
        truth = load_sim_world(world)
        try:
            chosen = t.parse_pairs(pairs) if pairs is not None else t.random_pairs(truth, random_pairs, pair_seed)
        except t.NoPairs as error:
            raise BadInput(f"--random: {error}") from None
        _check_pairs(world, chosen)
        t.known_map_check(map_path, config.map_resolution_m)
        todo = t.make_trials(chosen, seeds, base, config)
        shortest = t.shortest_paths(truth, chosen)
        settings.update(world=str(world), map=str(map_path) if map_path else None, pairs=len(chosen))
    if record is not None:
        if record.exists():
            raise BadInput(f"--record {record}: already exists; the recordings need a new directory")
        todo = t.recorded(todo, record)
    results = _run_with_progress(t, todo, workers, scheduler)
    out = Console(stderr=True) if json_output else Console(highlight=False)
    if not out.is_terminal:
        out.width = TABLE_WIDTH
    if worlds is not None:
        rows, summary = report.summarise_arenas(arenas, shortest, results, max_speed)
        report.print_arena_table(rows, summary, settings, out)
    else:
        rows, summary = report.summarise(chosen, shortest, results, max_speed)  # type: ignore[assignment]
        report.print_table(rows, summary, settings, out)  # type: ignore[arg-type]
    if json_output:
        typer.echo(json.dumps(report.trials_json(rows, summary, results, settings)))


def _check_pairs(world_path: Path, pairs: list[Pair]) -> None:
    """A start inside a wall, or a goal off the floor (in a wall, outside the arena), is bad
    input, not a trial that fails: it was run and counted as 0/2 with exit 0."""
    from rmr_algos.kinematics import ROBOT_RADIUS_M
    from sims.world import start_problem

    truth = load_sim_world(world_path)
    for count, pair in enumerate(pairs, start=1):
        problem = start_problem(truth, pair.start.x, pair.start.y, ROBOT_RADIUS_M)
        if problem is not None:
            raise BadInput(f"pair {count}: the start {problem} in {world_path}")
        gx, gy = pair.goal
        problem = truth.floor_problem(gx, gy)
        if problem is not None:
            raise BadInput(f"pair {count}: the goal ({gx:.2f}, {gy:.2f}) {problem} in {world_path}")


def _run_with_progress(t: ModuleType, todo: list[Trial], workers: int, scheduler: str | None) -> Results:
    """The trials, with a progress bar (and its ETA) on a terminal."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn, TimeRemainingColumn

    from rmr_tui.headless.cluster import ClusterError

    err = Console(stderr=True)
    with Progress("trials", BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn(),
                  console=err, transient=True, disable=not err.is_terminal) as progress:
        task = progress.add_task("trials", total=len(todo))
        try:
            results: Results = t.run_trials(todo, workers or None, lambda n: progress.advance(task, n), scheduler)
        except ClusterError as error:
            raise BadInput(f"--scheduler: {error}") from None
    return results
