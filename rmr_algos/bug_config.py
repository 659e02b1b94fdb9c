"""The tangent bug's parameters, in one frozen value, and where the numbers come from.

Distances to walls are from the robot's centre. The numbers are explained in
docs/algorithms.md (the tangent-bug section, "Parameters").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rmr_algos.kinematics import MAX_ANGULAR_SPEED_RAD_S, MAX_LINEAR_SPEED_M_S, ROBOT_RADIUS_M
from rmr_algos.lidar_model import LidarModel

__all__ = ["BugConfig"]


@dataclass(frozen=True)
class BugConfig:
    """The navigator's parameters (SI units, radians; distances from the robot's centre).

    ``lidar`` says where the scan is taken from and which records are hits; rays with no
    return count as free out to ``open_range`` only, since a return can be missed (a dark
    wall, a dropout, the course simulator's 5 m).
    """

    # Speeds and the body.
    max_speed: float = 0.5
    max_turn: float = 1.5
    robot_radius: float = ROBOT_RADIUS_M
    safety_margin: float = 0.05  # straight-line checks keep radius + this from every hit
    stop_margin: float = 0.03  # the body never comes nearer a hit than this: speed allows a stop
    brake_decel: float = 1.0  # m/s^2 the speed limit counts on (the ramp brakes at 5)
    goal_tolerance: float = 0.02
    blocked_goal_radius: float = 0.10  # held up this near the goal: stop there, as near as it gets
    # The scan.
    open_range: float = 4.0
    discontinuity_jump: float = 0.3
    collinear_tolerance: float = 0.08
    dropout_fill: int = 2  # missing rays in a row filled in from agreeing neighbours
    endpoint_clearance: float = 0.35  # the offset of an endpoint's target from its tip
    # Motion to goal.
    progress_tolerance: float = 0.10  # the heuristic distance rising this much: a local minimum
    closer_margin: float = 0.05  # an endpoint must be this much closer to the goal than the robot
    free_hysteresis: float = 0.015  # driving at the goal, the strip must be this much narrower to block
    endpoint_reached: float = 0.10
    endpoint_match: float = 0.5  # an endpoint this near the last one is the same endpoint
    switch_margin: float = 0.20  # another endpoint must be this much better to switch to it
    stall_time: float = 1.0  # s held back by the speed limit: the way is blocked
    # Boundary following.
    wall_distance: float = 0.30
    tight_wall_distance: float = 0.25  # the second lap round a boundary, through passages of 2 x this
    tight_speed: float = 0.25
    engage_tolerance: float = 0.10  # at the wall once within wall_distance + this
    wall_speed: float = 0.5
    k_wall_distance: float = 2.0  # rad of heading correction per m of distance error
    max_wall_correction: float = 0.6  # rad
    k_heading: float = 3.0  # rad/s per rad of heading error
    front_half_angle: float = math.radians(30.0)  # the front sector counted with the side
    # Leaving the boundary, loops, limits.
    leave_margin: float = 0.05  # d_reach must beat d_followed by this
    followed_range: float = 1.5  # d_followed counts the boundary's hits this near the robot
    loop_radius: float = 0.30  # back within this of where following began (and its wall) ...
    loop_drift: float = 0.01  # ... plus this per metre followed (odometry drift)
    loop_away: float = 1.0  # after having been this far from it ...
    loop_heading: float = math.radians(45.0)  # ... heading the same way within this
    follow_limit_factor: float = 2.0  # one boundary episode: at most this x the boundary seen
    run_limit_factor: float = 4.0  # the whole run: at most this x the boundary seen
    limit_slack: float = 5.0  # m added to both limits (a small arena's boundary is short)
    min_average_speed: float = 0.1  # m/s: the time limits are the distance limits at this
    lidar: LidarModel = LidarModel()

    def __post_init__(self) -> None:
        if not 0.0 < self.max_speed <= MAX_LINEAR_SPEED_M_S:
            raise ValueError(f"max_speed must be in (0, {MAX_LINEAR_SPEED_M_S}] m/s")
        if not 0.0 < self.max_turn <= MAX_ANGULAR_SPEED_RAD_S:
            raise ValueError(f"max_turn must be in (0, {MAX_ANGULAR_SPEED_RAD_S:.4f}] rad/s")
        positive = ("robot_radius", "goal_tolerance", "open_range", "discontinuity_jump",
                    "endpoint_clearance", "wall_distance", "wall_speed", "brake_decel",
                    "loop_radius", "loop_away", "min_average_speed", "k_heading")
        for name in positive:
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0.0):
                raise ValueError(f"{name} must be positive")
        if not 0.0 <= self.stop_margin < self.safety_margin - self.free_hysteresis:
            raise ValueError("need 0 <= stop_margin < safety_margin - free_hysteresis")
        if self.wall_distance <= self.clearance:
            raise ValueError("wall_distance must exceed robot_radius + safety_margin")
        if not self.stop_radius < self.tight_wall_distance <= self.wall_distance:
            raise ValueError("need robot_radius + stop_margin < tight_wall_distance <= wall_distance")
        if not self.tight_speed > 0.0:
            raise ValueError("tight_speed must be positive")
        if self.endpoint_clearance <= self.clearance:
            raise ValueError("endpoint_clearance must exceed robot_radius + safety_margin")
        if self.dropout_fill < 0:
            raise ValueError("dropout_fill must be >= 0")

    @property
    def clearance(self) -> float:
        """What straight-line checks keep from every hit: the strip the body sweeps."""
        return self.robot_radius + self.safety_margin

    @property
    def stop_radius(self) -> float:
        """The body plus the least margin: the speed limit stops the robot before this."""
        return self.robot_radius + self.stop_margin

    @property
    def follow_speed(self) -> float:
        return min(self.wall_speed, self.max_speed)
