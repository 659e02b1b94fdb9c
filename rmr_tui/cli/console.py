"""`rmr-tui` with no command: the console (the TUI) on the built-in simulator or on --robot IP."""

from __future__ import annotations

import asyncio
import contextlib
import sys
from collections.abc import Awaitable, Callable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from rmr_algos.lidar_model import DEFAULT_LIDAR, LidarModel
from rmr_tui.brain.settings import DEADMAN_TIMEOUT, OWN_MAP, TELEOP_SPEED, TELEOP_TURN
from rmr_tui.cli.app import app
from rmr_tui.cli.options import (
    ARC_HELP,
    DEFAULT_START,
    RECORD_HELP,
    SIM_LIKE_HELP,
    ArcChoice,
    BadInput,
    NoisePreset,
    OdometryMode,
    Persona,
    TeleopMode,
    number,
    parse_ipv4,
    parse_start,
    port,
    refuse_simulator_options,
    simulator_world,
    switch,
    teleop_config,
)
from rmr_tui.exits import EXIT_DEADLINE_S, disarm_watchdog
from rmr_tui.headless.stopping import UNCONFIRMED_STOP, settle
from rmr_tui.link.udp import BASE_LOCAL_PORT, BASE_REMOTE_PORT, LIDAR_LOCAL_PORT, LIDAR_REMOTE_PORT
from sims.world import DEFAULT_WORLD

if TYPE_CHECKING:
    from rmr_tui.record.control import RecordingControl
    from rmr_tui.wiring import System

SIGNAL_CODES = 128  # an exit code from here on says a signal ended the console
SIMULATOR_ONLY = ("world", "noise", "seed", "sim_like")  # what --robot refuses


def _show_version(wanted: bool) -> None:
    if wanted:
        from rmr_tui import __version__

        typer.echo(f"rmr-tui {__version__}")
        raise typer.Exit(0)


@app.callback(invoke_without_command=True)
def console(
    ctx: typer.Context,
    robot: str | None = typer.Option(None, help="Robot (or simulator) IPv4 address; omit for the built-in simulator."),
    base_port: int = port(BASE_REMOTE_PORT, "The robot's base port."),
    lidar_port: int = port(LIDAR_REMOTE_PORT, "The robot's lidar port."),
    local_base_port: int = port(BASE_LOCAL_PORT, "Our base port (feedback arrives here)."),
    local_lidar_port: int = port(LIDAR_LOCAL_PORT, "Our lidar port (scans arrive here)."),
    world: Path = typer.Option(DEFAULT_WORLD, help="The built-in simulator's world: a course world or any map file."),
    start: str = typer.Option(DEFAULT_START, help="Start pose X,Y,DEG (m, m, deg) in the map's frame."),
    odometry: OdometryMode = typer.Option("gyro", help="Heading from the gyro or from the encoders."),
    teleop: TeleopMode = typer.Option("latched", help="Teleop mode at start (t switches)."),
    deadman_timeout: float = number(DEADMAN_TIMEOUT),
    max_speed: float = number(TELEOP_SPEED),
    max_turn: float = number(TELEOP_TURN),
    map_path: Path | None = typer.Option(None, "--map", help="Start with this map (and localise the robot on it)."),
    noise: NoisePreset = typer.Option("none", help="Built-in simulator's noise: none, default or heavy."),
    seed: int = typer.Option(0, min=0, help="Built-in simulator's random seed."),
    arc_formula: ArcChoice = typer.Option("auto", help=ARC_HELP),
    sim_like: Persona = typer.Option("robot", help=SIM_LIKE_HELP),
    own_map: bool | None = switch(OWN_MAP),
    record: Path | None = typer.Option(None, help=RECORD_HELP + " ^r starts and stops one any time."),
    keymap: Path | None = typer.Option(None, help="Your own keys, a TOML file (default: keymap.toml in "
                                                  "~/.config/rmr-tui, when it is there)."),
    version: bool = typer.Option(False, "--version", is_eager=True, callback=_show_version,
                                 help="Print the version and exit."),
) -> None:
    """Run the console: the TUI on the built-in simulator, or on --robot IP."""
    if ctx.invoked_subcommand is not None:
        return
    if robot is not None:
        refuse_simulator_options(ctx, SIMULATOR_ONLY)
    from rmr_tui import wiring
    from rmr_tui.clock import MonotonicClock
    from rmr_tui.headless.run import RunPlan, given_map
    from rmr_tui.ui.keymap import KeymapError, default_keymap_path, load_keymap
    from sims.noise import preset

    try:
        keys = load_keymap(keymap or default_keymap_path(), required=keymap is not None)
    except KeymapError as error:
        raise BadInput(str(error)) from None
    config = teleop_config(odometry, teleop, deadman_timeout, max_speed, max_turn, arc_formula, own_map)
    if record is not None and record.exists():
        raise BadInput(f"--record {record}: already exists; a recording needs a new directory")
    pose = parse_start(start)
    grid, localiser = given_map(RunPlan(goals=(), start=pose, map_path=map_path), config)
    if robot is None:
        system = wiring.simulated_system(simulator_world(world, pose, sim_like), pose, config, clock=MonotonicClock(),
                                         seed=seed, grid=grid, localiser=localiser, noise=preset(noise),
                                         persona=sim_like)
        code = asyncio.run(_run_tui(lambda: _ready(system), "built-in simulator", keys, record, config.lidar,
                                    simulated=True))
    else:
        ip = parse_ipv4(robot)
        ports = wiring.UdpPorts(base_port, lidar_port, local_base_port, local_lidar_port)
        config = replace(config, start=pose)  # the same frame as `run --robot`: goals mean the same
        code = asyncio.run(_run_tui(lambda: wiring.udp_system(ip, ports, config, grid=grid, localiser=localiser), ip,
                                    keys, record, config.lidar))
    raise typer.Exit(code)


async def _ready(system: System) -> System:
    return system


def recording_control(system: System, lidar: LidarModel) -> RecordingControl:
    """``^r`` and ``--record``: recorders on this system's link (the true pose on the simulator)."""
    from rmr_tui.record.control import RecordingControl
    from rmr_tui.record.recorder import Recorder

    sim = system.sim
    truth = (lambda: sim.true_pose) if sim is not None else None
    return RecordingControl(lambda directory: Recorder(directory, system.session, system.link, system.clock,
                                                       lidar, true_pose=truth))


async def _run_tui(build: Callable[[], Awaitable[System]], label: str, keys: dict[str, str],
                   record: Path | None = None, lidar: LidarModel = DEFAULT_LIDAR, simulated: bool = False) -> int:
    """Build the system inside the loop (UDP endpoints need one), run the app, always stop.
    Once the first frame shows, and before the link opens, the compiled kernels load: the
    planner's, and the built-in simulator's cast when it is ``simulated``. A recording (``record``
    or ``^r``) ends after the last stop, so the bag holds it.

    Returns the app's exit code: 0 after q, 1 after an uncaught error, 128 + N after signal N.
    """
    from rmr_algos.planning import warm_up
    from rmr_tui.ui.app import RmrApp
    from sims.world import warm_up as warm_up_simulator

    def prepare() -> None:
        warm_up()
        if simulated:
            warm_up_simulator()

    system = await build()
    recording = recording_control(system, lidar)
    tui = RmrApp(system.session, runner=system.run, robot_label=label, exit_deadline_s=EXIT_DEADLINE_S, keymap=keys,
                 prepare=prepare, recording=recording)
    try:
        if record is not None:
            system.session.note(recording.start(record))
        system.session.start()
        await tui.run_async()
    finally:
        system.session.shutdown()
        confirmed = await settle(system)
        recording.stop()
        system.transport.close()
    code = tui.return_code or 0
    if code < SIGNAL_CODES:
        disarm_watchdog()  # a signal's watchdog stays armed: nothing may keep the process alive
    if not confirmed:
        with contextlib.suppress(OSError):  # the terminal may be gone
            print(f"rmr-tui: {UNCONFIRMED_STOP}", file=sys.stderr)
    return code
