"""What the commands share: parsing the user's text, the options built from the settings, and
the configuration those options make.

Every choice is one of the brain's ``Literal`` types and every number one of its ``Number``
settings (``rmr_tui.brain.settings``), so a default, a range or a name is written once.
"""

from __future__ import annotations

import ipaddress
import math
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import typer

from rmr_algos.odometry import OdometryMode, Pose
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.interface import NavigatorKind, PlannerName, TeleopMode
from rmr_tui.brain.settings import OWN_MAP, Number, SettingError, Switch
from rmr_tui.headless.limits import heading_problem, point_problem
from rmr_tui.link.peer import ArcChoice

if TYPE_CHECKING:
    from sims.world import SimWorld

__all__ = ["BadInput", "NoisePreset", "Persona", "number", "port", "parse_ipv4", "parse_start", "parse_point",
           "simulator_world", "refuse_simulator_options", "teleop_config", "navigation_config", "ARC_HELP",
           "SIM_LIKE_HELP", "RECORD_HELP", "DEFAULT_START", "ArcChoice", "NavigatorKind", "OdometryMode",
           "PlannerName", "TeleopMode"]

NoisePreset = Literal["none", "default", "heavy"]  # sims.noise.PRESETS
Persona = Literal["robot", "course"]  # sims.persona.PERSONA_NAMES
DEFAULT_START = "0.5,0.5,0"
COMMAND_LINE = "COMMANDLINE"  # Click's ParameterSource for an option the user typed
ARC_HELP = ("How arcs are sent: vendor (the real Kobuki's firmware), course (the course simulator's), "
            "or auto (course when the peer looks like the course simulator).")
RECORD_HELP = ("Record everything as a ROS 2 bag (MCAP) in this new directory: the datagrams both ways, "
               "/scan, /odom, /tf, /map, /plan, /goal_pose, /battery, /rmr/events.")
SIM_LIKE_HELP = ("Who the built-in simulator pretends to be: robot (a lab Kobuki behind its bridge) or course "
                 "(the course's Qt simulator: 40 Hz, its arc formula, stops 20 cm from walls with no bumper).")


class BadInput(Exception):
    """A user mistake: printed as one line, exit code 2."""


def switch(setting: Switch) -> Any:
    """A typer ``--flag/--no-flag`` option for ``setting``: its default and help."""
    return typer.Option(setting.default, f"--{setting.flag}/--no-{setting.flag}", help=setting.help,
                        show_default=False)


def number(setting: Number, *names: str) -> Any:
    """A typer option for ``setting``: its default and help, and its range checked at once."""
    def check(value: float | None) -> float | None:
        if value is None:
            return None
        try:
            return setting.check(value, "value")
        except SettingError as error:
            raise typer.BadParameter(str(error).removeprefix("value: ")) from None
    return typer.Option(setting.default, *names, help=setting.help, callback=check)


def port(default: int, help_text: str) -> Any:
    return typer.Option(default, min=0, max=65535, help=help_text)


def parse_ipv4(text: str) -> str:
    """A robot's unicast IPv4 address (a broadcast, multicast or 0.0.0.0 reaches no bridge)."""
    try:
        address = ipaddress.IPv4Address(text)
    except ValueError:
        raise BadInput(f"--robot: not an IPv4 address: {text!r}") from None
    if address.is_multicast or address.is_unspecified or address == ipaddress.IPv4Address("255.255.255.255"):
        raise BadInput(f"--robot: {text} is not a robot's address (use the robot's own IPv4 address)")
    return str(address)


def parse_start(text: str, option: str = "--start") -> Pose:
    """`X,Y,DEG` in metres and degrees (DEG optional)."""
    try:
        numbers = [float(p) for p in text.split(",")]
    except ValueError:
        numbers = []
    if len(numbers) not in (2, 3) or not all(math.isfinite(n) for n in numbers):
        raise BadInput(f"{option}: expected X,Y,DEG in metres and degrees, got {text!r}")
    _check_metres(numbers[0], numbers[1], option, text)
    problem = heading_problem(numbers[2]) if len(numbers) == 3 else None
    if problem is not None:
        raise BadInput(f"{option}: {problem}; got {text!r}")
    heading = math.radians(numbers[2]) if len(numbers) == 3 else 0.0
    return Pose(numbers[0], numbers[1], heading)


def parse_point(text: str, option: str) -> tuple[float, float]:
    """`X,Y` in metres."""
    try:
        x, y = (float(p) for p in text.split(","))
    except ValueError:
        raise BadInput(f"{option}: expected X,Y in metres, got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise BadInput(f"{option}: expected finite X,Y in metres, got {text!r}")
    _check_metres(x, y, option, text)
    return x, y


def _check_metres(x: float, y: float, option: str, text: str) -> None:
    """A point no map can hold (1e308, or centimetres typed for metres far out) is refused."""
    problem = point_problem(x, y)
    if problem is not None:
        raise BadInput(f"{option}: {problem}; got {text!r}")


def refuse_simulator_options(ctx: typer.Context, names: tuple[str, ...]) -> None:
    """With --robot the robot is the world: a simulator-only option given on the command line
    would be ignored in silence, so it is refused in one line instead."""
    given = [f"--{name.replace('_', '-')}" for name in names if _typed(ctx, name)]
    if given:
        raise BadInput(f"{', '.join(given)}: only for the built-in simulator; with --robot the robot and its "
                       "surroundings are real (drop the option, or drop --robot)")


def _typed(ctx: typer.Context, name: str) -> bool:
    """Whether the option ``name`` was given on the command line (not left at its default).
    By the source's name: Typer carries its own copy of Click's ParameterSource."""
    source = ctx.get_parameter_source(name)
    return source is not None and source.name == COMMAND_LINE


def simulator_world(path: Path, start: Pose, like: Persona = "robot") -> SimWorld:
    """The simulator's world from any map file (a course world, a map_server PGM + YAML, a seed
    text map), with the start pose checked against it (the course simulator keeps its robot
    20 cm from walls, ours at the robot's radius)."""
    from rmr_algos.kinematics import ROBOT_RADIUS_M
    from sims.course import COURSE_COLLISION_RADIUS_M
    from sims.world import load_sim_world, start_problem

    world = load_sim_world(path)
    clearance = COURSE_COLLISION_RADIUS_M if like == "course" else ROBOT_RADIUS_M
    problem = start_problem(world, start.x, start.y, clearance)
    if problem is not None:
        raise BadInput(f"--start: {problem} in {path}")
    return world


def teleop_config(odometry: OdometryMode, teleop: TeleopMode, deadman_timeout: float, max_speed: float,
                  max_turn: float, arc_formula: ArcChoice, own_map: bool | None = OWN_MAP.default) -> BrainConfig:
    """The console's settings (the ranges were checked when the options were read)."""
    return BrainConfig(max_linear_m_s=max_speed, max_angular_rad_s=max_turn, teleop_mode=teleop,
                       deadman_timeout_s=deadman_timeout, odometry_mode=odometry, arc_formula=arc_formula,
                       localise_own_map=own_map)


def navigation_config(planner: PlannerName, navigator: NavigatorKind, max_speed: float,
                      arc_formula: ArcChoice, own_map: bool | None = OWN_MAP.default) -> BrainConfig:
    """The brain's settings for going to goals with these choices."""
    config = BrainConfig()
    return replace(
        config,
        navigator=navigator,
        localise_own_map=own_map,
        arc_formula=arc_formula,
        planning=replace(config.planning, planner=planner),
        regulator=replace(config.regulator, max_speed=max_speed),
        bug=replace(config.bug, max_speed=min(max_speed, config.bug.max_speed)),
    )
