"""`rmr-tui sim` (our simulator on UDP, for any client) and `rmr-tui probe` (is the robot there?)."""

from __future__ import annotations

import asyncio
import contextlib
import sys
from pathlib import Path

import typer

from rmr_tui.brain.settings import LIDAR_RECORDS, PROBE_SECONDS, SCAN_RATE
from rmr_tui.cli.app import app
from rmr_tui.cli.options import (
    ARC_HELP,
    DEFAULT_START,
    ArcChoice,
    BadInput,
    NoisePreset,
    Persona,
    number,
    parse_ipv4,
    parse_start,
    port,
    simulator_world,
)
from rmr_tui.exits import install_stop_signals
from rmr_tui.link.kobuki import ArcFormula
from rmr_tui.link.udp import BASE_LOCAL_PORT, BASE_REMOTE_PORT, LIDAR_LOCAL_PORT, LIDAR_REMOTE_PORT
from sims.world import DEFAULT_WORLD

SIM_AS_HELP = ("Who it pretends to be: robot (a lab Kobuki behind its bridge: 50 Hz, all sub-payloads) or course "
               "(the course's Qt simulator: 40 Hz, no battery or timestamp, its arc formula, 277-point scans at "
               "5 Hz, a robot that stops 20 cm from walls with no bumper).")


@app.command(short_help="Serve the simulator over UDP, for any course client.")
def sim(
    world: Path = typer.Option(DEFAULT_WORLD, help="The world: a course world (cm) or any map file."),
    host: str = typer.Option("127.0.0.1", help="Address to listen on (0.0.0.0 for every interface)."),
    robot_port: int = port(BASE_REMOTE_PORT, "Base port to listen on."),
    lidar_port: int = port(LIDAR_REMOTE_PORT, "Lidar port to listen on."),
    start: str = typer.Option(DEFAULT_START, help="Start pose X,Y,DEG (m, m, deg)."),
    records: int | None = typer.Option(None, min=int(LIDAR_RECORDS.low), max=int(LIDAR_RECORDS.high),
                                          help=LIDAR_RECORDS.help),
    scan_rate: float | None = typer.Option(None, min=SCAN_RATE.low, max=SCAN_RATE.high, help=SCAN_RATE.help),
    seed: int = typer.Option(0, min=0, help="Random seed of the noise."),
    noise: NoisePreset = typer.Option("none", help="Sensor and link noise: none, default (a lab Kobuki) or heavy."),
    like: Persona = typer.Option("robot", help=SIM_AS_HELP),
    arc_formula: ArcFormula | None = typer.Option(
        None, help="How it reads arcs: vendor (the real base) or course (the course simulator); default: as --like."),
) -> None:
    """Serve the simulator over UDP, as the course simulator does, for any course client."""
    from rmr_tui.clock import MonotonicClock
    from rmr_tui.headless.sim_status import show_status
    from sims.noise import preset
    from sims.server import SimServer, listening_message, serve
    from sims.simulator import Simulator
    from sims.world import warm_up

    pose = parse_start(start)
    loaded = simulator_world(world, pose, like)
    if like == "course" and records is not None:
        raise BadInput("--records: the course simulator's scans have their own 1.3 degree steps")
    warm_up()  # the compiled cast, before the first scan is due
    clock = MonotonicClock()
    simulator = Simulator(loaded, start=pose, scan_hz=scan_rate, records=records, seed=seed, start_time=clock.now(),
                          noise=preset(noise), persona=like, arc_formula=arc_formula)

    async def main() -> None:
        ready = asyncio.Event()
        bound: list[SimServer] = []
        task = asyncio.ensure_future(serve(simulator, host, robot_port, lidar_port, clock=clock, ready=ready,
                                           on_bound=bound.append))

        def stop(_signum: int) -> None:
            task.cancel()

        install_stop_signals(stop)
        waiter = asyncio.ensure_future(ready.wait())
        await asyncio.wait({task, waiter}, return_when=asyncio.FIRST_COMPLETED)
        if task.done():
            waiter.cancel()
            task.result()  # raises the bind error
            return
        base, lidar = bound[0].ports
        typer.echo(f"rmr-tui sim ({like}): {world} | {listening_message(host, base, lidar)}; Ctrl-C stops")
        status = asyncio.ensure_future(show_status(bound[0], sys.stdout))  # on a terminal only
        try:
            with contextlib.suppress(asyncio.CancelledError):
                await task
        finally:
            status.cancel()
            await asyncio.gather(status, return_exceptions=True)

    asyncio.run(main())


@app.command(short_help="Listen to a robot for a few seconds and report.")
def probe(
    robot: str = typer.Option(..., help="Robot (or simulator) IPv4 address."),
    seconds: float = number(PROBE_SECONDS),
    json_output: bool = typer.Option(False, "--json", help="Print one JSON object."),
    base_port: int = port(BASE_REMOTE_PORT, "The robot's base port."),
    lidar_port: int = port(LIDAR_REMOTE_PORT, "The robot's lidar port."),
    local_base_port: int = port(BASE_LOCAL_PORT, "Our base port."),
    local_lidar_port: int = port(LIDAR_LOCAL_PORT, "Our lidar port."),
    arc_formula: ArcChoice = typer.Option("auto", help=ARC_HELP),
) -> None:
    """Listen to a robot; exit 0 when both streams are alive, 1 otherwise. Sends no base command."""
    from rmr_tui.headless.probe import format_report, report_json, run_probe

    ip = parse_ipv4(robot)
    report = asyncio.run(run_probe(ip, seconds, base_remote_port=base_port, lidar_remote_port=lidar_port,
                                   base_local_port=local_base_port, lidar_local_port=local_lidar_port,
                                   arc_formula=arc_formula))
    typer.echo(report_json(report) if json_output else format_report(report))
    raise typer.Exit(0 if report.ok else 1)
