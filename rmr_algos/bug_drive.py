"""How the tangent bug's wishes become commands: ramped as the position regulator ramps its
own, and limited so the robot can stop before its body comes within ``stop_margin`` of a hit
along the arc it drives. Being held back by that limit is counted: a stall ends motion to
goal, and turning in place away from what is in the way gets the robot free."""

from __future__ import annotations

import math

import numpy as np

from rmr_algos.bug_config import BugConfig
from rmr_algos.bug_follow import Command, arc_free_length, speed_limit, steer
from rmr_algos.control import PositionRegulator, ramp_toward
from rmr_algos.geometry import wrap_angle
from rmr_algos.regulator_config import RegulatorConfig
from rmr_algos.transform import Pose

__all__ = ["BugDrive", "STALL_SPEED_M_S", "SPEED_BUFFER_M"]

STALL_SPEED_M_S = 0.05  # held below this by the speed limit counts as blocked
SPEED_BUFFER_M = 0.05  # the speed limit's stop comes this much early (scan age, link delay)


class BugDrive:
    """The bug's last command and what holds it back."""

    def __init__(self, config: BugConfig) -> None:
        self.config = config
        self.regulator = PositionRegulator(RegulatorConfig(
            max_speed=config.max_speed, max_turn=config.max_turn,
            goal_tolerance=config.goal_tolerance,
            near_radius=max(RegulatorConfig.near_radius, config.goal_tolerance),
            pass_tolerance=max(RegulatorConfig.pass_tolerance, config.goal_tolerance),
            arc_turn_limit=math.pi))  # the bug steers its own arcs round what it sees
        self._ramp = (RegulatorConfig.ramp_fraction, RegulatorConfig.brake_fraction)
        self.v = 0.0
        self.omega = 0.0
        self.blocked_s = 0.0  # how long held back by the limit
        self.escape = 1.0  # held up: the way to turn in place (+1 left)

    def hand_over(self) -> None:
        """The regulator takes over from the bug's own laws at the speed they left."""
        self.regulator.reset()
        self.regulator.v, self.regulator.omega = self.v, self.omega

    def towards(self, pose: Pose, point: tuple[float, float], dt: float, local: np.ndarray) -> Command:
        c = self.config
        error = wrap_angle(math.atan2(point[1] - pose.y, point[0] - pose.x) - pose.theta)
        v, omega = steer(error, c.max_speed, c.k_heading, c.max_turn)
        return self.ramped(self.limited(v, omega, dt, local), omega)

    def limited(self, v: float, omega: float, dt: float, local: np.ndarray, to_go: float = math.inf) -> float:
        """``v`` capped so that the robot can stop before its body comes within ``stop_margin``
        of a hit (``local``: robot frame) along the arc it drives (no cap if the arc is free
        for the ``to_go`` metres left to a stop); being held back counts towards a stall."""
        c = self.config
        arc = arc_free_length(local, v, omega, c.stop_radius)
        limit = math.inf if arc.free >= to_go else speed_limit(arc.free, SPEED_BUFFER_M, c.brake_decel)
        held = v > 0.0 and limit < STALL_SPEED_M_S  # wants to move, may not
        if held and self.blocked_s == 0.0:  # turn from what is in the way, one way until free
            self.escape = -math.copysign(1.0, float(local[arc.blocker, 1]))
        self.blocked_s = self.blocked_s + dt if held else 0.0
        return min(v, limit)

    def held(self, v: float, omega: float) -> Command:
        """A command from the regulator (already ramped): remember it as the one driven."""
        self.v, self.omega = v, omega
        return v, omega

    def ramped(self, v: float, omega: float) -> Command:
        """A command of the navigator's own laws, ramped as the regulator ramps its own."""
        c = self.config
        up, down = self._ramp
        self.v = ramp_toward(self.v, v, up * c.max_speed, down * c.max_speed)
        self.omega = ramp_toward(self.omega, omega, up * c.max_turn, down * c.max_turn)
        return self.v, self.omega
