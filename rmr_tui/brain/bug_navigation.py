"""What the session needs of a navigation behaviour (``Navigator``), and the tangent bug alone
as one: no map, only the scan and the pose. The planner navigator (``navigation``) is the
other, and falls back to this one when the map has no path.
"""

from __future__ import annotations

from typing import Protocol

from rmr_algos.bug import BugConfig, TangentBug
from rmr_algos.grid import OccupancyGrid
from rmr_algos.odometry import Pose
from rmr_tui.brain.interface import NavPhase, NavProgress, Point
from rmr_tui.link.lidar import Scan

__all__ = ["Navigator", "BugNavigation"]


class Navigator(Protocol):
    """What the session needs of a navigation behaviour."""

    failure: str
    replans: int
    goals: list[Point]  # more than one: a tour

    @property
    def finished(self) -> bool: ...

    @property
    def reached(self) -> bool: ...

    def progress(self) -> NavProgress: ...

    @property
    def goal(self) -> Point: ...

    @property
    def path(self) -> tuple[Point, ...]: ...

    def time_in_states(self) -> dict[str, float]: ...

    def on_scan(self, grid: OccupancyGrid, pose: Pose, scan: Scan) -> None: ...

    def step(self, grid: OccupancyGrid, pose: Pose, t: float, dt: float) -> tuple[float, float]: ...

    def on_blocked(self, reason: str) -> None:
        """The wheels stand still under a motion command (a wall the bumper missed)."""
        ...

    def resume(self) -> None:
        """Motion goes on after a pause (the lidar was silent): the pause is not being stuck."""
        ...



class BugNavigation:
    """The tangent bug alone: no map, only the scan and the pose."""

    def __init__(self, goal: Point, config: BugConfig) -> None:
        self.bug = TangentBug(goal, config)
        self.goals = [goal]
        self.replans = 0
        self.failure = ""

    def progress(self) -> NavProgress:
        if self.finished:
            return NavProgress(NavPhase.REACHED if self.reached else NavPhase.FAILED)
        return NavProgress(NavPhase.BUG, bug_state=self.bug.state.value)

    @property
    def finished(self) -> bool:
        return self.bug.done or self.bug.failed or bool(self.failure)

    @property
    def reached(self) -> bool:
        return self.bug.done and not self.failure

    @property
    def goal(self) -> Point:
        return self.goals[0]

    @property
    def path(self) -> tuple[Point, ...]:
        return ()

    def time_in_states(self) -> dict[str, float]:
        return {k: round(v, 3) for k, v in self.bug.time_in_state.items()}

    def on_scan(self, grid: OccupancyGrid, pose: Pose, scan: Scan) -> None:
        self.bug.update_scan(pose, scan.angles, scan.ranges, scan.valid)

    def step(self, grid: OccupancyGrid, pose: Pose, t: float, dt: float) -> tuple[float, float]:
        if self.failure:
            return 0.0, 0.0
        v, w = self.bug.step(pose, t, dt)
        if self.bug.failed:
            self.failure = self.bug.reason
        return v, w

    def on_blocked(self, reason: str) -> None:
        self.failure = reason  # the bug has no recovery of its own: it ends here

    def resume(self) -> None:
        pass  # the bug keeps no clock of progress
