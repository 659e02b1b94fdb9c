"""The one seam between the brain and its faces (the console, `run`, the CLI).

A face asks with intents, each of which returns a ``Result`` (accepted, or refused with a
``Refusal`` and a sentence for people), and it looks with ``snapshot()``, a frozen value in
which every field is typed and the navigation's state is an enum plus data (``NavStatus``).
Display text is made by the faces from these values; nothing here is parsed back.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Literal, Protocol

if TYPE_CHECKING:
    from rmr_tui.brain.known_map import KnownMap
    from rmr_tui.brain.snapshot import SessionSnapshot

__all__ = ["Refusal", "Result", "NavPhase", "NavProgress", "NavStatus", "Outcome", "MappingState",
           "BrainFace", "Point", "NavigatorKind", "PlannerName", "TeleopMode"]

Point = tuple[float, float]
NavigatorKind = Literal["planner", "bug"]
PlannerName = Literal["floodfill", "astar"]
TeleopMode = Literal["latched", "deadman"]


class Refusal(Enum):
    """Why an intent was refused."""

    SHUT_DOWN = "shut down"
    FAULT = "internal error"
    SAFETY = "safety stop"
    NO_FEEDBACK = "no feedback"
    IDENTIFYING = "identifying the robot"
    NO_LIDAR = "no scans"
    NO_GOAL = "no goal"
    BAD_INPUT = "bad input"
    NO_PATH = "no path"
    STILL_ACTIVE = "sensor still active"
    MAP_FILE = "map file"
    NAVIGATING = "navigating"
    NO_MAP = "no map"


@dataclass(frozen=True)
class Result:
    """What became of an intent; true when it was accepted."""

    accepted: bool
    message: str = ""
    refusal: Refusal | None = None
    paths: tuple[Path, ...] = ()  # the files an intent wrote (saving a map)

    def __bool__(self) -> bool:
        return self.accepted

    @classmethod
    def ok(cls, message: str = "") -> Result:
        return cls(True, message)

    @classmethod
    def refused(cls, refusal: Refusal, message: str) -> Result:
        return cls(False, message, refusal)


class NavPhase(Enum):
    """What a navigation is doing."""

    IDLE = "idle"
    PLANNING = "planning"
    FOLLOWING = "following"
    BACKING_OFF = "backing off"
    BUG = "bug"  # the tangent bug drives (alone, or as the planner's fallback)
    PAUSED = "paused"  # no scans from the lidar
    REACHED = "reached"
    FAILED = "failed"


@dataclass(frozen=True)
class NavProgress:
    """A navigator's own state: the phase and what it counts."""

    phase: NavPhase
    waypoint: int = 0  # following: the waypoint driven to, from 1
    waypoints: int = 0
    leg: int = 0  # a tour: the leg driven, from 1
    legs: int = 0
    back_off: int = 0  # backing off: this one, from 1, of at most ``back_offs``
    back_offs: int = 0
    bug_state: str = ""  # the tangent bug's state (rmr_algos.bug.BugState values)


IDLE = NavProgress(NavPhase.IDLE)


@dataclass(frozen=True)
class Outcome:
    """How a navigation ended."""

    reached: bool
    reason: str
    navigator: NavigatorKind
    replans: int = 0
    states: dict[str, float] = field(default_factory=dict)  # seconds per state, for reports


@dataclass(frozen=True)
class NavStatus:
    """The navigation side of a snapshot."""

    progress: NavProgress
    navigator: NavigatorKind  # the one running, or the one ``navigate`` would start
    planner: PlannerName
    paused_because: str = ""
    goal: Point | None = None
    goal_distance_m: float | None = None  # straight line from the pose estimate
    path: tuple[Point, ...] = ()  # planned waypoints, map frame
    tour: tuple[Point, ...] = ()  # the points of a tour being driven
    replans: int = 0
    elapsed_s: float | None = None  # since the running navigation started; None: none runs
    last: Outcome | None = None  # how the last one ended
    chosen: NavigatorKind = "planner"  # the one ``navigate`` starts (while another may be running)

    @property
    def phase(self) -> NavPhase:
        return NavPhase.PAUSED if self.paused_because else self.progress.phase

    @property
    def running(self) -> bool:
        return self.elapsed_s is not None


class MappingState(Enum):
    ON = "on"
    OFF = "off"
    PAUSED_TURNING = "paused: turning"  # a fast turn smears a scan
    PAUSED_LIMIT = "paused: map size limit"  # the map may not grow further


class BrainFace(Protocol):
    """Everything a face may ask of the brain."""

    def start(self) -> None: ...
    def shutdown(self) -> None: ...
    def snapshot(self) -> SessionSnapshot: ...
    def drive(self, direction: str) -> Result: ...
    def stop(self) -> Result: ...
    def release_drive(self) -> Result: ...
    def faster(self) -> Result: ...
    def slower(self) -> Result: ...
    def toggle_teleop_mode(self) -> Result: ...
    def acknowledge(self) -> Result: ...
    def note(self, message: str) -> Result: ...
    def set_goal(self, x: float, y: float) -> Result: ...
    def go_to(self, x: float, y: float) -> Result: ...
    def navigate_to(self, x: float, y: float) -> Result: ...
    def set_pose(self, x: float, y: float, theta: float | None = None) -> Result: ...
    def plan_and_go(self) -> Result: ...
    def navigate(self) -> Result: ...
    def start_tour(self, points: list[Point]) -> Result: ...
    def cancel(self) -> Result: ...
    def cycle_navigator(self) -> Result: ...
    def cycle_planner(self) -> Result: ...
    def toggle_mapping(self) -> Result: ...
    def save_map(self, path: str | Path) -> Result: ...
    def read_map(self, path: str | Path) -> KnownMap | str: ...
    def adopt_map(self, known: KnownMap | str, path: str | Path) -> Result: ...
