"""The tangent bug's states and transitions, shared by its motion-to-goal and boundary halves."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

__all__ = ["BugState", "Transition", "xy_of", "xy_text"]


class BugState(StrEnum):
    """The navigator's states; the value is what the TUI and the report show."""

    GO_TO_GOAL = "go_to_goal"  # motion to goal: the goal node, straight at it
    GO_TO_ENDPOINT = "go_to_endpoint"  # motion to goal through the best endpoint O_i
    FOLLOW_WALL = "follow_wall"  # boundary following
    LEAVE_WALL = "leave_wall"  # the transition: to the d_reach point, then motion to goal
    REACHED = "reached"  # stopped at the goal
    FAILED = "failed"  # gave up; ``reason`` says why


@dataclass(frozen=True)
class Transition:
    """One change of state, when and why."""

    time_s: float
    from_state: BugState
    to_state: BugState
    reason: str


def xy_of(point: np.ndarray) -> tuple[float, float]:
    """A point of an array as plain floats (for targets kept between steps)."""
    return float(point[0]), float(point[1])


def xy_text(point: tuple[float, float]) -> str:
    """A point as the transition reasons write it."""
    return f"({point[0]:.2f}, {point[1]:.2f})"
