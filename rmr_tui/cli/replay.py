"""`rmr-tui replay DIR --headless`: a recording through today's odometry, mapping and localisation."""

from __future__ import annotations

from pathlib import Path

import typer

from rmr_algos.odometry import OdometryMode
from rmr_tui.cli.app import app
from rmr_tui.cli.options import BadInput, parse_start

CONSOLE_REPLAY_MISSING = ("the console's replay (pause, speed, seek) is not built yet: "
                          "add --headless to run the recording through the brain without a screen")


@app.command(short_help="Run a recording (a bag made with --record or ^r) through the brain again.")
def replay(
    directory: Path = typer.Argument(..., help="The bag: a directory recorded by rmr-tui."),
    headless: bool = typer.Option(False, "--headless", help="No screen: as fast as the CPU allows, then report."),
    save_map: Path | None = typer.Option(None, help="Save the map the replay builds (.txt, .yaml or .pgm)."),
    odometry: OdometryMode = typer.Option("gyro", help="Heading from the gyro or from the encoders."),
    start: str | None = typer.Option(None, help="Start pose X,Y,DEG (default: where the recording's odometry began)."),
    json_output: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Feed a recording's datagrams, the very bytes at the very moments they came, through the
    brain; nothing is sent to any robot. Exit 0, or 2 for a bag it cannot read."""
    from dataclasses import replace

    from rmr_algos.mapio import check_save_target
    from rmr_tui.brain.config import BrainConfig
    from rmr_tui.headless.replay import replay_headless

    if not headless:
        raise BadInput(CONSOLE_REPLAY_MISSING)
    if save_map is not None:
        check_save_target(save_map)
    config = replace(BrainConfig(), odometry_mode=odometry)
    report = replay_headless(directory, config, save_map, parse_start(start) if start is not None else None)
    typer.echo(report.to_json() if json_output else report.to_text())
    if report.map_not_saved:
        raise typer.Exit(1)
