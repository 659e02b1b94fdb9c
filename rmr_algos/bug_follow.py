"""The tangent bug's steering: towards a point, along a wall, and the speed limit that keeps
the body off every wall.

All on robot-frame hits (an (N, 2) array, x forward, y left), vectorised over the hits.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from rmr_algos.bug_config import BugConfig
from rmr_algos.geometry import wrap_angle

__all__ = ["Command", "WallView", "ArcCheck", "steer", "nearest_on_side", "across_distance",
           "front_distance", "wall_command", "arc_free_length", "speed_limit"]

Command = tuple[float, float]
ARC_HORIZON_M = 1.0  # the speed limit looks this far along the arc: 0.5 m/s stops in 0.13 m
ARC_STEP_M = 0.05  # ... in steps of this (a 2.5 cm wall is not stepped over: the body is 35 cm)
ARC_START_M = np.array([0.01, 0.02, 0.03, 0.04])  # ... and finer first: a tight arc's start can dip
STRAIGHT_CURVATURE = 1e-6  # 1/m: below this an arc is a straight line
ACROSS_MIN = math.radians(60.0)  # the far wall of a passage: abeam, 60..120 deg on the other
ACROSS_MAX = math.radians(120.0)  # side (a wall ahead is the next one to follow, not across)
ROUNDING_M = 1e-6  # nearer than radius already: a move may keep its clearance, never lose any
MIN_SPEED_FRACTION = 0.2  # nearer than the set distance the follower slows, down to this
TIGHT_M = 0.02  # a passage this close to the body's width is crept through
BEHIND_BIAS = 0.25  # a hit 180 deg behind abeam counts 25 % farther (90 deg: 12.5 %)
FRONT_BIAS = 0.3  # a hit dead ahead counts 30 % nearer, nothing at 30 deg: an inside corner's
FRONT_COS = math.cos(math.radians(30.0))  # wall takes over at 1.4 x the set distance
CONTINUE_MIN_RAD = math.radians(30.0)  # the boundary goes on if hits lie 30..90 deg on the side,
CONTINUE_M = 0.10  # ... within this of the followed distance
ORBIT_RAMP_RAD = math.radians(20.0)  # the orbit's feed-forward is full once the hit is this far behind


class WallView(NamedTuple):
    """The nearest hit on one side, seen from the robot: its distance, bearing and index."""

    distance: float
    bearing: float  # rad, CCW from the heading
    hit: int  # its index among the hits


def steer(heading_error: float, speed: float, k_heading: float, max_turn: float) -> Command:
    """Turn towards a heading, driving at ``speed`` times the cosine of the error: a target
    behind is turned to in place."""
    omega = max(-max_turn, min(max_turn, k_heading * heading_error))
    return speed * max(0.0, math.cos(heading_error)), omega


def nearest_on_side(robot_xy: np.ndarray, side: int, front_half_angle: float,
                    steps: np.ndarray | None = None, followed: int | None = None,
                    capture: float = 0.0, passage: float = math.inf) -> WallView | None:
    """The nearest hit on the ``side`` half (+1 left, -1 right), front included: bearings b
    with ``side * b > -front_half_angle``. None when that half sees nothing.

    The front is included so that a wall ahead (an inside corner) takes over from the one
    beside as the robot comes up to it, and the robot turns away in time; the other side
    is left out so that a corridor's opposite wall never steals the wall being followed.
    A hit behind abeam counts a little farther, and one dead ahead up to a third nearer, so
    that at an inside corner the wall ahead takes over early enough to turn in, and then wins
    over the one just left.

    Given the ``steps`` between angle-sorted hits and the hit ``followed``, a hit takes over
    only if the hits between them (sweeping from the followed one towards the front) have no
    gap of ``passage`` or more, or if it is nearer than ``capture``: going round the end of a
    wall, the next wall across a passage the body fits through is passed, not followed.
    """
    if robot_xy.shape[0] == 0:
        return None
    bearing = np.arctan2(robot_xy[:, 1], robot_xy[:, 0])
    rho = np.hypot(robot_xy[:, 0], robot_xy[:, 1])
    mask = side * bearing > -front_half_angle
    if steps is not None and followed is not None:
        mask &= (_widest_gap_from(steps, followed, -side) < passage) | (rho < capture)
    if not mask.any():
        return None
    behind = np.maximum(0.0, side * bearing - math.pi / 2.0)
    ahead = np.clip((np.cos(bearing) - FRONT_COS) / (1.0 - FRONT_COS), 0.0, 1.0)
    weight = 1.0 + BEHIND_BIAS * behind / math.pi - FRONT_BIAS * ahead
    k = int(np.argmin(np.where(mask, rho * weight, np.inf)))
    return WallView(float(rho[k]), float(bearing[k]), k)


def _widest_gap_from(steps: np.ndarray, start: int, direction: int) -> np.ndarray:
    """For each hit, the widest step between neighbours on the way to it from hit ``start``,
    going counter-clockwise (``direction`` +1) or clockwise (-1) round the scan."""
    n = steps.shape[0]
    order = (start + direction * np.arange(n)) % n  # the hits in the order they are met
    into = np.roll(steps[order], 1) if direction > 0 else steps[order]  # the step into each hit
    into[0] = 0.0
    widest = np.maximum.accumulate(into)
    out = np.empty(n)
    out[order] = widest
    return out


def across_distance(robot_xy: np.ndarray, side: int) -> float:
    """The nearest hit on the other side, abeam (bearings 60..120 degrees): the far wall of a
    passage; ``inf`` when there is none."""
    if robot_xy.shape[0] == 0:
        return math.inf
    bearing = -side * np.arctan2(robot_xy[:, 1], robot_xy[:, 0])
    mask = (bearing > ACROSS_MIN) & (bearing < ACROSS_MAX)
    if not mask.any():
        return math.inf
    return float(np.hypot(robot_xy[mask, 0], robot_xy[mask, 1]).min())


def front_distance(robot_xy: np.ndarray, half_width: float) -> float:
    """How far ahead (along x) the nearest hit in the robot's path ``2 * half_width`` wide is;
    ``inf`` when the way ahead is clear."""
    if robot_xy.shape[0] == 0:
        return math.inf
    ahead = (robot_xy[:, 0] > 0.0) & (np.abs(robot_xy[:, 1]) < half_width)
    return float(robot_xy[ahead, 0].min()) if ahead.any() else math.inf


def wall_command(robot_xy: np.ndarray, side: int, config: BugConfig, view: WallView | None,
                 distance: float, speed: float) -> Command:
    """The wall-following law: head along the wall (perpendicular to ``view``, the hit
    followed on the wall's side), corrected towards or away from it by the distance error.

    The set distance is ``distance``, or the middle of a passage narrower than twice
    that. Outside corners come out as arcs round them (with the circle's turn rate fed
    forward), inside corners as a turn away as the wall ahead becomes the nearest; anything
    ahead nearer than the set distance slows it.
    No hit on that side: a slow arc towards it."""
    c = config
    if view is None:
        v = speed / 2.0
        return v, side * min(c.max_turn, v / distance)
    wanted = min(distance, (view.distance + across_distance(robot_xy, side)) / 2.0)
    along = wrap_angle(view.bearing - side * math.pi / 2.0)
    correction = c.k_wall_distance * (view.distance - wanted)
    error = along + side * max(-c.max_wall_correction, min(c.max_wall_correction, correction))
    ahead = robot_xy[robot_xy[:, 0] > 0.0]  # slower nearer than the set distance, ahead
    near = float(np.hypot(ahead[:, 0], ahead[:, 1]).min(initial=math.inf))
    slow = (near - c.stop_radius) / max(wanted - c.stop_radius, TIGHT_M)
    v, omega = steer(error, speed * max(MIN_SPEED_FRACTION, min(1.0, slow)), c.k_heading, c.max_turn)
    # Round an outside corner the hit followed falls behind abeam: turn at the circle's rate
    # v / distance at once instead of waiting for the heading error to build up (a P law lags).
    behind = max(0.0, min(1.0, side * along / ORBIT_RAMP_RAD))
    if behind > 0.0 and not _continues(robot_xy, side, view.distance):
        omega += side * behind * v / max(view.distance, TIGHT_M)
    return v, max(-c.max_turn, min(c.max_turn, omega))


def _continues(robot_xy: np.ndarray, side: int, distance: float) -> bool:
    """Whether the boundary goes on beside and ahead (bearings 30..90 degrees on the side, not
    much farther than ``distance``): then the hit behind is not an outside corner's."""
    bearing = side * np.arctan2(robot_xy[:, 1], robot_xy[:, 0])
    rho = np.hypot(robot_xy[:, 0], robot_xy[:, 1])
    beside = (bearing > CONTINUE_MIN_RAD) & (bearing <= math.pi / 2.0) & (rho < distance + CONTINUE_M)
    return bool(beside.any())


class ArcCheck(NamedTuple):
    """How far the arc is free, and the hit that ends it (-1: free all the way)."""

    free: float
    blocker: int


def arc_free_length(robot_xy: np.ndarray, v: float, omega: float, radius: float,
                    horizon: float = ARC_HORIZON_M) -> ArcCheck:
    """How far the robot can drive along the arc of (v, omega) before its disc of ``radius``
    comes nearer a hit than that (or, already nearer, any nearer than now): samples every
    ``ARC_STEP_M`` up to ``horizon``, a (samples x hits) table."""
    if v <= 0.0 or robot_xy.shape[0] == 0:
        return ArcCheck(horizon, -1)
    s = np.concatenate((ARC_START_M, np.arange(ARC_STEP_M, horizon + ARC_STEP_M / 2.0, ARC_STEP_M)))
    k = omega / v
    if abs(k) < STRAIGHT_CURVATURE:
        x, y = s, np.zeros_like(s)
    else:
        x, y = np.sin(k * s) / k, (1.0 - np.cos(k * s)) / k
    now = float(np.hypot(robot_xy[:, 0], robot_xy[:, 1]).min())
    limit = min(radius, now) - ROUNDING_M
    d = np.hypot(x[:, None] - robot_xy[None, :, 0], y[:, None] - robot_xy[None, :, 1])
    bad = d.min(axis=1) < limit
    if not bad.any():
        return ArcCheck(horizon, -1)
    first = int(np.argmax(bad))
    return ArcCheck(float(s[first - 1]) if first else 0.0, int(np.argmin(d[first])))


def speed_limit(free: float, buffer: float, decel: float) -> float:
    """The speed from which braking at ``decel`` stops within ``free`` less ``buffer``."""
    return math.sqrt(2.0 * decel * max(0.0, free - buffer))
