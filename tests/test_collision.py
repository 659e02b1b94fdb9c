"""The lidar's strip watch: which hits stop forward motion, straight and on arcs either way,
how far ahead it looks, and that a goal near a wall stays reachable. Scans are cast by the
simulator's lidar in a real world file, so the mount and the frames are the ones a run uses."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rmr_algos.collision import BASE_REACH_M, REACTION_S, STRIP_MARGIN_M, StripWatch, hits_in_strip, reach_for
from rmr_algos.costmap import FIT_MARGIN_M, RobotInField, cost_field
from rmr_algos.kinematics import ROBOT_RADIUS_M
from rmr_algos.lidar_model import DEFAULT_LIDAR
from rmr_algos.mapio import parse_polygon_world
from rmr_algos.planning import PlanConfig, plan
from rmr_algos.raster import rasterise_world
from rmr_algos.transform import Pose
from sims.lidar import SimulatedLidar
from sims.world import parse_world

RADIUS = ROBOT_RADIUS_M
HALF = RADIUS + STRIP_MARGIN_M
ROOM = "4 [0,0] [300,0] [300,200] [0,200] //outer wall\n"  # 3 x 2 m, walls at x = 0 and 3


def _points(*xy: tuple[float, float]) -> np.ndarray:
    return np.array(xy, dtype=np.float64).reshape(-1, 2)


def test_a_hit_straight_ahead_within_the_reach_blocks_and_one_beyond_does_not() -> None:
    pose = Pose(1.0, 1.0, 0.0)
    assert hits_in_strip(pose, _points((1.3, 1.0)), RADIUS, reach=0.2) == 1  # disc front at 0.2 + 0.195
    assert hits_in_strip(pose, _points((1.0 + 0.2 + HALF + 0.01, 1.0)), RADIUS, reach=0.2) == 0


def test_the_strip_is_as_wide_as_the_robot_and_its_margin() -> None:
    pose = Pose(1.0, 1.0, math.pi / 2)  # facing +y: "across" is x
    inside = _points((1.0 + HALF - 0.005, 1.1), (1.0 - HALF + 0.005, 1.1))
    outside = _points((1.0 + HALF + 0.005, 1.1), (1.0 - HALF - 0.005, 1.1))
    assert hits_in_strip(pose, inside, RADIUS, reach=0.3) == 2
    assert hits_in_strip(pose, outside, RADIUS, reach=0.3) == 0


def test_hits_behind_the_centre_never_block() -> None:
    """A wall passed at the margin, or one the robot backs away from, is not in its way."""
    pose = Pose(1.0, 1.0, 0.0)
    beside_and_behind = _points((0.95, 1.0 + RADIUS + 0.01), (0.9, 1.0), (0.8, 0.95))
    assert hits_in_strip(pose, beside_and_behind, RADIUS, reach=0.3) == 0


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_an_arc_sweeps_the_side_it_turns_to(side: float) -> None:
    """On an arc of radius 0.5 m a hit on the arc's path blocks, the same hit straight ahead
    (where a straight check would look) does not, either way round."""
    pose = Pose(1.0, 1.0, 0.0)
    turn = side * math.pi / 3  # 60 deg along the arc
    on_arc = _points((1.0 + 0.5 * math.sin(turn * side), 1.0 + side * 0.5 * (1 - math.cos(turn))))
    straight_ahead = _points((1.0 + 0.5, 1.0))
    curvature = side / 0.5
    reach = 0.5 * abs(turn) + 0.01
    assert hits_in_strip(pose, on_arc, RADIUS, reach, curvature) == 1
    assert hits_in_strip(pose, on_arc, RADIUS, reach, -curvature) == 0
    assert hits_in_strip(pose, straight_ahead, RADIUS, reach, curvature) == 0
    assert hits_in_strip(pose, straight_ahead, RADIUS, reach, 0.0) == 1


@given(speed=st.floats(-1.0, 1.0), to_goal=st.floats(0.0, 5.0))
@settings(max_examples=200, deadline=None)
def test_the_reach_grows_with_speed_and_never_passes_the_goal(speed: float, to_goal: float) -> None:
    reach = reach_for(speed, to_goal)
    assert 0.0 <= reach <= to_goal
    assert reach == pytest.approx(min(to_goal, BASE_REACH_M + REACTION_S * abs(speed)))


def _watch_in(world_text: str, pose: Pose) -> StripWatch:
    world = parse_world(world_text, "room")
    angles, ranges = SimulatedLidar().scan(world, pose.x, pose.y, pose.theta)
    valid = np.isfinite(ranges)
    watch = StripWatch(DEFAULT_LIDAR, RADIUS)
    watch.see(pose, angles, np.where(valid, ranges, 0.0), valid)
    return watch


def test_a_scan_of_a_wall_ahead_blocks_driving_at_it_but_not_turning_away() -> None:
    pose = Pose(3.0 - RADIUS - 0.15, 1.0, 0.0)  # 15 cm short of touching the right wall
    watch = _watch_in(ROOM, pose)
    assert watch.blocked(pose, 0.3, 0.0, to_goal=2.0)  # reach 0.17 m: into the wall
    assert not watch.blocked(pose, 0.1, 0.0, to_goal=0.05)  # the goal is short of it
    assert not watch.blocked(pose, 0.0, 0.0, to_goal=0.0)
    far = Pose(1.5, 1.0, 0.0)
    assert not _watch_in(ROOM, far).blocked(far, 0.5, 0.0, to_goal=3.0)  # 1.3 m of room, reach 0.23


def test_a_goal_the_planner_fits_near_a_wall_is_not_blocked_at_the_end() -> None:
    """A goal 2.5 cm of clearance from a wall: the disc where the robot stops needs only the
    planner's centimetre, so the lidar's watch lets the robot arrive."""
    goal_x = 3.0 - RADIUS - 0.025
    pose = Pose(goal_x - 0.06, 1.0, 0.0)
    watch = _watch_in(ROOM, pose)
    assert not watch.blocked(pose, 0.05, 0.0, to_goal=0.06)
    assert watch.blocked(pose, 0.05, 0.0, to_goal=0.06 + 0.025 - FIT_MARGIN_M + 0.01)  # past it: no


def test_the_robot_in_a_field_fits_an_arc_that_turns_away_from_a_wall_only() -> None:
    grid = rasterise_world(list(parse_polygon_world(ROOM, "room")), 0.02)
    room = RobotInField(cost_field(grid), RADIUS)
    pose = Pose(1.5, 2.0 - RADIUS - 0.08, 0.0)  # 8 cm below the top wall, heading along it
    assert room.arc_fits(pose, 0.3, -0.6, 1.0)  # curving down, away from it
    assert not room.arc_fits(pose, 0.3, 0.6, 1.0)  # curving up, into it
    assert room.arc_fits(pose, 0.0, 1.5, 1.0)  # turning in place moves nothing
    assert room.fits((1.0, 1.0), (2.0, 1.0)) and not room.fits((1.0, 1.0), (1.0, 1.95))


def test_a_goal_inside_the_safety_margin_gets_a_straight_approach_where_the_robot_fits() -> None:
    """20 cm from the wall the robot fits (17.5 cm and a centimetre) though the planner's
    lethal band covers it: the plan ends on the goal itself. At 15 cm it does not fit, and
    the plan ends on the nearest cell outside the band."""
    grid = rasterise_world(list(parse_polygon_world(ROOM, "room")), 0.02)
    fits = plan(grid, (0.6, 1.0), (3.0 - 0.20, 1.0), PlanConfig())
    assert fits.reached and fits.approach and fits.waypoints[-1] == (3.0 - 0.20, 1.0)
    assert math.hypot(*np.subtract(fits.waypoints[-1], fits.waypoints[-2])) < 0.1
    too_close = plan(grid, (0.6, 1.0), (3.0 - 0.15, 1.0), PlanConfig())
    assert too_close.reached and not too_close.approach
    end_x, _ = too_close.waypoints[-1]
    assert 3.0 - end_x >= PlanConfig().clearance_m - 0.02
