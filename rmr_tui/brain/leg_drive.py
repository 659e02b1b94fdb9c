"""Following one planned path, the planner navigator's leg: the waypoint follower in the plan's
cost field (it cuts a corner only where the robot fits), the speed cap by the clearance at
the robot, the lidar's strip watch that holds forward motion where something the map lacks
is in the way, and the check, after mapped scans, that the rest of the path still keeps the
lethal clearance on the map as it is now."""

from __future__ import annotations

import math

import numpy as np

from rmr_algos.collision import StripWatch
from rmr_algos.costmap import RobotInField
from rmr_algos.follower import Command, WaypointFollower
from rmr_algos.grid import OccupancyGrid
from rmr_algos.odometry import Pose
from rmr_algos.planning import PlanConfig, PlanResult, plan_ahead_clear
from rmr_algos.regulator_config import RegulatorConfig
from rmr_tui.brain.recovery import RecoveryConfig

__all__ = ["LegDrive"]


class LegDrive:
    """One reached plan being driven."""

    def __init__(self, plan: PlanResult, plan_config: PlanConfig, regulator: RegulatorConfig,
                 recovery: RecoveryConfig, strip: StripWatch) -> None:
        field = plan.field
        room = None if field is None else RobotInField(field, plan_config.robot_radius)
        self.plan = plan
        self.follower = WaypointFollower(plan.waypoints, regulator, room)
        self._plan_config = plan_config
        self._recovery = recovery
        self._strip = strip

    def ahead_clear(self, grid: OccupancyGrid, pose: Pose) -> bool:
        """Whether the rest of the path (from the robot) keeps the clearance on ``grid``."""
        ahead = np.vstack([[pose.x, pose.y], self.follower.remaining()])
        recovery = self._recovery
        return plan_ahead_clear(grid, ahead, self._plan_config, self.plan.approach, recovery.blind_m,
                                recovery.lookahead_m)

    def remaining_m(self, pose: Pose, goal: tuple[float, float]) -> float:
        """The path still to drive, or the straight line to ``goal`` once the leg is done."""
        if self.follower.done:
            return math.hypot(goal[0] - pose.x, goal[1] - pose.y)
        return self.follower.remaining_length(pose)

    def blocked(self, pose: Pose) -> bool:
        """Whether the latest scan has a hit where the robot is about to drive."""
        regulator = self.follower.regulator
        return self._strip.blocked(pose, regulator.v, regulator.omega, self.follower.remaining_length(pose))

    def step(self, pose: Pose, dt: float, blocked: bool) -> Command:
        return self.follower.step(pose, dt, self.clearance(pose), blocked)

    def clearance(self, pose: Pose) -> float | None:
        """Metres from the robot to the nearest obstacle of the map this path was planned on:
        a lookup in the plan's distance field (the grid may have changed since; ``ahead_clear``
        watches for what the map gained)."""
        field = self.plan.field
        return field.clearance_at(pose.x, pose.y) if field is not None else None
