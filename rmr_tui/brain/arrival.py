"""What a navigation that arrived says: the goal, or the nearest point the robot fits when the
planner moved a goal that lies closer to a wall than the robot's radius (within
``GOAL_SNAP_M``). The console's status line and log and `run`'s report say the same words."""

from __future__ import annotations

import math

from rmr_algos.planning import GOAL_SNAP_M
from rmr_tui.brain.interface import Point

__all__ = ["MOVED_M", "SAME_GOAL_M", "moved_end", "arrival_text"]

MOVED_M = 0.001  # a path that ends farther than this from the goal went somewhere else
# A path end farther than the planner ever moves a goal belongs to another leg of a tour.
SAME_GOAL_M = 2 * GOAL_SNAP_M


def moved_end(goal: Point, path: tuple[Point, ...]) -> Point | None:
    """Where a path planned to ``goal`` ends instead of at it (None: at it, or no path)."""
    if not path:
        return None
    end = path[-1]
    return end if MOVED_M < math.dist(end, goal) <= SAME_GOAL_M else None


def arrival_text(goal: Point, moved_to: Point | None = None) -> str:
    """The outcome of a navigation that arrived, in the user's words."""
    if moved_to is None:
        return f"reached ({goal[0]:.2f}, {goal[1]:.2f})"
    off_cm = 100 * math.dist(goal, moved_to)
    return (f"reached ({moved_to[0]:.2f}, {moved_to[1]:.2f}): the goal ({goal[0]:.2f}, {goal[1]:.2f}) is closer to "
            f"a wall than the robot fits, so it went to the nearest point where it does, {off_cm:.1f} cm away")
