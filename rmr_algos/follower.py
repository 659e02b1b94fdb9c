"""Driving through waypoints: intermediate ones passed at speed, the last one stopped at.

Passing a waypoint early cuts the corner it marks, and a smoothed path's corners hug the
obstacles; with ``Surroundings`` (the planner's cost field round the robot) a waypoint is
passed early only where the robot fits along the line to the next. Pure and step-based, as
the regulator it drives.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rmr_algos.control import PositionRegulator, Surroundings
from rmr_algos.odometry import Pose
from rmr_algos.regulator_config import RegulatorConfig

__all__ = ["Command", "WaypointFollower", "TIGHT_PASS_M"]

TIGHT_PASS_M = 0.03  # a waypoint this near counts as passed even where the shortcut does not fit


@dataclass(frozen=True)
class Command:
    """One step of the follower: the velocity to drive and where along the path it is."""

    v: float
    omega: float
    done: bool
    index: int  # the waypoint being driven to (the last one once done)
    distance_to_goal: float  # straight-line distance from the estimate to the last waypoint


class WaypointFollower:
    """Drives through waypoints: passes each intermediate one within ``pass_tolerance``
    without stopping, and stops for good within ``goal_tolerance`` of the last.

    Passing a waypoint early cuts the corner it marks; a smoothed path's corners hug the
    obstacles, so with ``surroundings`` the next waypoint is taken early only when the robot
    fits along the line to it, and else from ``TIGHT_PASS_M`` of the waypoint on; the
    regulator asks them before it starts a wide arc."""

    def __init__(self, waypoints: Sequence[Sequence[float]] | np.ndarray,
                 config: RegulatorConfig = RegulatorConfig(), surroundings: Surroundings | None = None) -> None:
        points = np.array(waypoints, dtype=float)
        if points.ndim != 2 or points.shape[1] != 2 or points.shape[0] == 0:
            raise ValueError("waypoints must be a non-empty sequence of (x, y) points")
        if not np.isfinite(points).all():
            raise ValueError("waypoints must be finite")
        points.setflags(write=False)
        self.waypoints = points
        legs = np.hypot(*np.diff(points, axis=0).T)
        # _after[i]: the path's length from waypoint i to the last one
        self._after = np.concatenate([np.cumsum(legs[::-1])[::-1], [0.0]])
        self.config = config
        self.regulator = PositionRegulator(config, surroundings)
        self._index = 0
        self._done = False
        self._surroundings = surroundings

    @property
    def index(self) -> int:
        return self._index

    @property
    def done(self) -> bool:
        return self._done

    def remaining(self) -> np.ndarray:
        """The waypoints still to reach, the current target first; empty once done."""
        if self._done:
            return self.waypoints[:0]
        return self.waypoints[self._index:]

    def remaining_length(self, pose: Pose) -> float:
        """Length of the way still to go: to the current waypoint, then along the path."""
        if self._done:
            return 0.0
        return self._distance_to(pose, self._index) + float(self._after[self._index])

    def _distance_to(self, pose: Pose, index: int) -> float:
        x, y = self.waypoints[index]
        return math.hypot(x - pose.x, y - pose.y)

    def step(self, pose: Pose, dt: float, clearance: float | None = None, forward_blocked: bool = False) -> Command:
        """One control step from the pose estimate; (0, 0) and ``done`` once arrived.
        ``clearance`` and ``forward_blocked`` go to the regulator (``PositionRegulator.step``)."""
        last = len(self.waypoints) - 1
        goal_distance = self._distance_to(pose, last)
        if not self._done:
            while self._index < last and self._may_pass(pose):
                self._index += 1
            target = self.waypoints[self._index]
            v, omega = self.regulator.step(pose, (target[0], target[1]), dt, self._index == last, clearance,
                                           forward_blocked)
            if not (self._index == last and self.regulator.arrived):
                return Command(v, omega, False, self._index, goal_distance)
            self._done = True
            self.regulator.reset()
        return Command(0.0, 0.0, True, last, goal_distance)

    def _may_pass(self, pose: Pose) -> bool:
        """Whether the current (intermediate) waypoint counts as passed at ``pose``."""
        distance = self._distance_to(pose, self._index)
        if distance >= self.config.pass_tolerance:
            return False
        if self._surroundings is None or distance < TIGHT_PASS_M:
            return True
        x, y = self.waypoints[self._index + 1]
        return self._surroundings.fits((pose.x, pose.y), (float(x), float(y)))
