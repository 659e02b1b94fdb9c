"""What the faces (TUI, headless) see of a session: one frozen value per refresh."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmr_algos.grid import OccupancyGrid
from rmr_algos.odometry import OdometryMode, Pose
from rmr_tui.brain.events import LogEntry
from rmr_tui.brain.interface import MappingState, NavStatus, TeleopMode
from rmr_tui.link.kobuki import Feedback
from rmr_tui.link.lidar import Scan
from rmr_tui.link.robot_link import LinkView

__all__ = ["SessionSnapshot"]

Velocity = tuple[float, float]


@dataclass(frozen=True)
class SessionSnapshot:
    """A consistent copy of the session state at ``time_s``."""

    time_s: float
    pose: Pose  # map frame: the odometry corrected by the localiser
    commanded: Velocity  # (v m/s, omega rad/s) on the wire now
    target: Velocity  # what teleop or the navigation asks for
    moving: bool
    blocked: str  # "blocked: commanded +0.15 m/s, wheels still" until motion is asked again
    teleop_mode: TeleopMode
    linear_step: float
    angular_step: float
    safety_latched: bool
    safety_reason: str
    fault: str  # a bug in the brain stopped the robot for good ("" when none)
    feedback: Feedback | None
    scan: Scan | None
    link: LinkView
    odometry_mode: OdometryMode
    distance_m: float  # driven, absolute, since the start
    safety_stops: int  # bumper, cliff or wheel-drop stops so far
    stop_confirmed: bool  # after shutdown: the robot was seen standing still
    blocked_events: int  # times the wheels were found blocked
    events: tuple[str, ...]  # the last few messages, newest last
    log: tuple[LogEntry, ...]  # the longer history with times (seconds since the session began)
    uptime_s: float  # seconds since the session began: the log's clock now
    nav: NavStatus
    mapping: MappingState
    grid: OccupancyGrid  # the live map: read it, never change it (its version says when it did)
    hits: np.ndarray  # (N, 2) current scan's hits in the map frame
    trail: np.ndarray  # (M, 2) where the robot has been
