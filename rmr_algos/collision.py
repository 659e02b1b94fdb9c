"""The last line of defence: lidar hits in the strip the robot is about to drive through.

A navigation plans on the map, and the map learns an obstacle it lacked only from the scans
the mapper takes; it takes none while the robot turns fast (a sweep would smear). So a sharp
turn beside an obstacle the map lacks can end in the obstacle before the map shows it (seen:
a corridor's closed end, met after a 120 deg turn, bumped 25 cm later). This check needs no
map: the latest scan's hits, carried into the robot's frame, in the strip as wide as the
robot plus ``STRIP_MARGIN_M`` that its disc sweeps while its centre drives ``reach`` on,
stop forward motion until the map has caught up (or the robot has turned away).
"""

from __future__ import annotations

import math

import numpy as np

from rmr_algos._jit import use_jit as _use_jit
from rmr_algos.costmap import FIT_MARGIN_M
from rmr_algos.lidar_model import LidarModel
from rmr_algos.transform import Pose, apply, apply_inverse

__all__ = ["STRIP_MARGIN_M", "BASE_REACH_M", "REACTION_S", "reach_for", "hits_in_strip", "StripWatch"]

STRIP_MARGIN_M = 0.02  # beyond the robot's radius on each side: the pose's and the scan's error
BASE_REACH_M = 0.08  # at a standstill: the ramp's brake needs under 1 cm, the rest is the scan's age
REACTION_S = 0.3  # and this long at the current speed: a scan every 0.1 s, a check every step
MIN_SPEED_M_S = 0.02  # slower, the arc is the one the robot will start on: take it straight
STRAIGHT_CURVATURE = 1e-3  # 1/m: a turn wider than 1 km is a straight line


def reach_for(speed: float, to_goal: float) -> float:
    """How far on the robot must see its way free: a base distance and ``REACTION_S`` at
    ``speed``, but never past the goal (a goal 20 cm from a wall must stay reachable)."""
    return max(0.0, min(BASE_REACH_M + REACTION_S * abs(speed), to_goal))


def hits_in_strip(pose: Pose, hits_xy: np.ndarray, radius: float, reach: float, curvature: float = 0.0,
                  at_goal: bool = False, *, use_jit: bool | None = None) -> int:
    """How many world-frame hits (N x 2) the robot's disc (``radius`` plus the margin) would
    sweep over while its centre drives ``reach`` from ``pose`` along an arc of ``curvature``
    (1/m, left positive; 0 straight). Only hits ahead of the robot's centre count: a wall
    passed at the margin is beside it, not in its way. When the reach ends ``at_goal`` the
    disc there, where the robot stops, keeps only the planner's ``FIT_MARGIN_M``: a goal the
    plan found room for 2.5 cm from a wall stays reachable through the lidar's noise.
    ``use_jit``: the compiled loop (``fit_kernels.strip_hits``) or these numpy lines; None,
    the loop if numba is there."""
    if hits_xy.size == 0:
        return 0
    half = radius + STRIP_MARGIN_M
    end_half = radius + FIT_MARGIN_M if at_goal else half
    straight = abs(curvature) < STRAIGHT_CURVATURE
    if _use_jit(use_jit):  # every control step: one compiled loop instead of a dozen array operations
        from rmr_algos import fit_kernels  # numba when first asked, not at import

        return int(fit_kernels.strip_hits(hits_xy, pose.x, pose.y, math.cos(pose.theta), math.sin(pose.theta),
                                          half, reach, curvature, straight, end_half))
    x, y = apply_inverse(pose, hits_xy[:, 0], hits_xy[:, 1])
    if straight:
        along, across = x, np.abs(y)
        end_x, end_y = reach, 0.0
    else:
        r = 1.0 / curvature  # the centre of the turn is (0, r) in the robot frame
        across = np.abs(np.hypot(x, y - r) - abs(r))
        along = abs(r) * np.mod(np.arctan2(x, np.sign(r) * (r - y)), 2.0 * np.pi)  # arc length to it
        turned = reach * curvature
        end_x, end_y = r * np.sin(turned), r * (1.0 - np.cos(turned))
    swept = ((along < reach) & (across <= half)) | (np.hypot(x - end_x, y - end_y) <= end_half)
    return int(np.count_nonzero(swept & (x > 0.0)))


class StripWatch:
    """The latest scan's hits, kept in the world frame, and whether any lies ahead."""

    def __init__(self, lidar: LidarModel, radius: float) -> None:
        self.lidar = lidar
        self.radius = radius
        self._hits = np.empty((0, 2))

    def see(self, pose: Pose, angles: np.ndarray, ranges: np.ndarray, valid: np.ndarray) -> None:
        """Take a scan taken at ``pose``."""
        keep = self.lidar.hits(angles, ranges, valid)
        x, y = self.lidar.to_robot(angles[keep], ranges[keep])
        wx, wy = apply(pose, x, y)
        self._hits = np.column_stack((wx, wy))

    def blocked(self, pose: Pose, speed: float, turn: float, to_goal: float) -> bool:
        """Whether driving on from ``pose`` at (``speed``, ``turn``) meets a hit first."""
        curvature = turn / speed if abs(speed) > MIN_SPEED_M_S else 0.0
        reach = reach_for(speed, to_goal)
        return hits_in_strip(pose, self._hits, self.radius, reach, curvature, at_goal=reach >= to_goal) > 0
