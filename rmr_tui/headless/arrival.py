"""Where a run really went: the goal, or the nearest point the robot fits when the planner
moved a goal that lies closer to a wall than the robot's radius.

A plan to a goal inside the safety margin either ends with a straight approach to the goal
itself (the robot fits there) or ends at the nearest free cell, a few centimetres away. The
brain's outcome says which (``rmr_tui.brain.arrival``); the run's JSON also gives the point
(``goal_moved_to``), so ``run`` keeps the latest planned path while it drives.
"""

from __future__ import annotations

from dataclasses import dataclass

from rmr_tui.brain.arrival import moved_end
from rmr_tui.brain.interface import NavStatus
from rmr_tui.brain.navigation import Point

__all__ = ["PathEnd"]


@dataclass
class PathEnd:
    """The latest planned path the run has seen (empty before the first)."""

    path: tuple[Point, ...] = ()

    def see(self, nav: NavStatus) -> None:
        if nav.path:
            self.path = nav.path

    def moved_goal(self, goal: Point) -> Point | None:
        """Where the path to ``goal`` ended instead of at it; None when it ended at the goal
        (or no path to it was seen: the bug drove, or nothing was planned)."""
        return moved_end(goal, self.path)
