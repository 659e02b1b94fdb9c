"""Where a run really went: the goal, or the nearest point the robot fits when the planner
moved a goal that lies closer to a wall than the robot's radius.

The brain's outcome says ``reached (x, y)`` with the goal asked for; a plan to a goal inside
the safety margin either ends with a straight approach to the goal itself (the robot fits
there) or ends at the nearest free cell, a few centimetres away. The run's report must say
which, so ``run`` watches the planned path's end while it drives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rmr_tui.brain.arrival import MOVED_M, SAME_GOAL_M, arrival_text
from rmr_tui.brain.interface import NavStatus
from rmr_tui.brain.navigation import Point

__all__ = ["PathEnd", "moved_reason"]


@dataclass
class PathEnd:
    """The end of the latest planned path the run has seen (None before the first)."""

    end: Point | None = None

    def see(self, nav: NavStatus) -> None:
        if nav.path:
            self.end = nav.path[-1]

    def moved_goal(self, goal: Point) -> Point | None:
        """Where the path to ``goal`` ended instead of at it; None when it ended at the goal
        (or no path to it was seen: the bug drove, or nothing was planned)."""
        end = self.end
        if end is None:
            return None
        off = math.dist(end, goal)
        return end if MOVED_M < off <= SAME_GOAL_M else None


def moved_reason(goal: Point, moved_to: Point) -> str:
    """The outcome of a run that arrived at a moved goal (``arrival_text``)."""
    return arrival_text(goal, moved_to)
