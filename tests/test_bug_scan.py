"""The tangent bug's parts on hand-made scans: edges, boundaries, free space, nodes, the wall
law, the speed limit, loop closure."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rmr_algos.bug import BugConfig, BugState, TangentBug
from rmr_algos.bug_episode import Episode
from rmr_algos.bug_follow import arc_free_length, nearest_on_side, wall_command
from rmr_algos.bug_graph import LEFT, RIGHT, best_node, choose_side
from rmr_algos.bug_scan import (
    SeenBoundary,
    clear_of,
    closest_free_point,
    corner_points,
    corridors_clear,
    fill_dropouts,
    find_discontinuities,
    in_free_space,
    path_lengths_through,
    segment_labels,
    swept_free_lengths,
    to_robot,
    to_world,
    zone_block_distance,
)
from rmr_algos.bug_view import hit_steps, read_scan
from rmr_algos.odometry import Pose

DT = 0.02
DEG = np.arange(-180, 180)  # one ray per whole degree, CCW
RAYS = np.radians(DEG)
JUMP, COLLINEAR, MAX_RANGE, CLEARANCE = 0.3, 0.08, 4.0, 0.35
CONFIG = BugConfig()
WALL = (CONFIG.wall_distance, CONFIG.follow_speed)


def circle_scan(radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return RAYS.copy(), np.full(RAYS.shape, radius), np.ones(RAYS.shape, dtype=bool)


def edges(ranges: np.ndarray) -> list[tuple[float, int]]:
    found = find_discontinuities(RAYS, ranges, JUMP, COLLINEAR, MAX_RANGE)
    return sorted(zip(np.degrees(RAYS[found.near]).round(), found.far_side))


def cast(segments: list[tuple[float, float, float, float]]) -> tuple[np.ndarray, ...]:
    """A 360-ray scan from the origin facing +x of wall segments ``x1, y1, x2, y2``."""
    seg = np.array(segments, dtype=float)
    dx, dy = np.cos(RAYS)[:, None], np.sin(RAYS)[:, None]
    ex, ey = seg[None, :, 2] - seg[None, :, 0], seg[None, :, 3] - seg[None, :, 1]
    px, py = seg[None, :, 0], seg[None, :, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = dx * ey - dy * ex
        t = (px * ey - py * ex) / denom  # along the ray
        u = (px * dy - py * dx) / denom  # along the segment
    ranges = np.where((t > 0) & (u >= 0) & (u <= 1), t, np.inf).min(axis=1)
    valid = np.isfinite(ranges) & (ranges <= 6.0)
    return RAYS.copy(), np.where(valid, ranges, 0.0), valid


def wall_scan_across(y_left: float, y_right: float, x: float = 0.7) -> tuple[np.ndarray, ...]:
    """A robot at the origin facing +x, a wall across its way at ``x`` from ``y_right`` to
    ``y_left``, nothing else within range."""
    with np.errstate(divide="ignore", invalid="ignore"):
        y = x * np.tan(RAYS)
        ranges = np.where(np.cos(RAYS) > 0, x / np.cos(RAYS), np.inf)
    valid = np.isfinite(ranges) & (y <= y_left) & (y >= y_right)
    return RAYS.copy(), np.where(valid, ranges, 0.0), valid


# ---- edges and boundaries ----

def test_a_near_sector_has_two_edges_with_their_far_sides() -> None:
    ranges = np.full(RAYS.shape, 3.0)
    ranges[(DEG >= 10) & (DEG <= 40)] = 1.0
    assert edges(ranges) == [(10.0, -1), (40.0, 1)]


def test_a_return_next_to_no_return_is_an_edge() -> None:
    ranges = np.full(RAYS.shape, 2.0)
    ranges[(DEG > 0) & (DEG < 20)] = np.inf
    assert edges(ranges) == [(0.0, 1), (20.0, -1)]


def test_a_wall_seen_at_a_grazing_angle_has_no_edge() -> None:
    with np.errstate(divide="ignore"):
        ranges = 0.4 / np.sin(RAYS)  # the wall y = 0.4, beside the robot
    ranges = np.where((ranges > 0.0) & (ranges < 6.0), ranges, np.inf)
    finite = np.isfinite(ranges)
    steps = np.abs(np.diff(ranges[finite]))
    assert (steps[ranges[finite][1:] < MAX_RANGE] > JUMP).any()  # big jumps, yet no edge
    assert edges(ranges) == []


def test_a_corner_seen_edge_on_against_a_far_wall_is_still_an_edge() -> None:
    """A box side seen edge-on: its last hit, its neighbour and the far wall's first hit are
    near one line, but the step to the far wall is abrupt."""
    with np.errstate(divide="ignore"):
        ranges = np.where(np.sin(RAYS) > 0, 3.0 / np.sin(RAYS), np.inf)  # a far wall y = 3
    side = (DEG >= 30) & (DEG <= 60)  # a side along the ray at 30 deg, seen edge-on
    ranges[side] = 1.0 + 0.02 * (DEG[side] - 30)
    ranges[DEG == 30] = 1.6  # its end, on the 30 deg ray's line
    found = find_discontinuities(RAYS, ranges, JUMP, COLLINEAR, 6.0)
    assert 30.0 in np.degrees(RAYS[found.near]).round() or 31.0 in np.degrees(RAYS[found.near]).round()


def test_dropouts_on_a_wall_are_filled_but_a_gap_is_not() -> None:
    ranges = np.full(RAYS.shape, 2.0)
    ranges[[10, 50, 51]] = np.inf  # one and two dark records on one wall
    ranges[100:110] = np.inf  # a gap of ten rays
    ranges[200] = np.inf
    ranges[201] = 3.0  # a missing ray next to a jump: not the same wall
    filled = fill_dropouts(ranges, 2, JUMP)
    assert np.isfinite(filled[[10, 50, 51]]).all() and filled[10] == 2.0
    assert np.isinf(filled[100:110]).all() and np.isinf(filled[200])


def test_boundaries_are_labelled_between_edges_round_the_circle() -> None:
    ranges = np.full(RAYS.shape, 3.0)
    ranges[(DEG >= 10) & (DEG <= 40)] = 1.0  # a box in front of a round room
    found = find_discontinuities(RAYS, ranges, JUMP, COLLINEAR, MAX_RANGE)
    labels = segment_labels(found.edge, np.isfinite(ranges))
    box, room = labels[(DEG >= 10) & (DEG <= 40)], labels[(DEG < 10) | (DEG > 40)]
    assert len(set(box)) == 1 and len(set(room)) == 1 and box[0] != room[0]  # the room wraps


def test_endpoint_targets_are_offset_sideways_into_the_gap() -> None:
    ranges = np.full(RAYS.shape, 3.0)
    ranges[(DEG >= 0) & (DEG <= 30)] = 1.0
    found = find_discontinuities(RAYS, ranges, JUMP, COLLINEAR, MAX_RANGE)
    tips, targets = corner_points(RAYS, ranges, found, CLEARANCE)
    assert np.hypot(*(targets - tips).T) == pytest.approx(np.full(2, CLEARANCE))
    turn = np.arctan2(targets[:, 1], targets[:, 0]) - np.arctan2(tips[:, 1], tips[:, 0])
    assert np.all(np.sign(turn) == found.far_side)
    hits = np.column_stack((ranges * np.cos(RAYS), ranges * np.sin(RAYS)))
    assert clear_of(targets, hits, 0.2).all() and not clear_of(tips, hits, 0.2).any()


def test_a_narrow_gap_has_its_target_pulled_into_its_middle() -> None:
    """A gap of 0.6 m at x = 1 in a wall across the way, a room behind: the endpoint's target
    0.35 m out would be 0.25 m from the far side; pulled in, it clears both by the clearance."""
    angles, ranges, valid = cast([(1.0, 0.3, 1.0, 3.0), (1.0, -3.0, 1.0, -0.3), (4.0, -3.0, 4.0, 3.0)])
    view = read_scan(Pose(), angles, ranges, valid, (3.0, 0.0), CONFIG, SeenBoundary())
    middle = view.targets[view.clear & (np.abs(view.targets[:, 1]) < 0.3)]
    assert middle.shape[0] >= 1
    assert clear_of(middle, view.hits, CONFIG.clearance).all()


# ---- free space, d_reach, strips ----

def test_the_swept_free_length_stops_the_disc_short_of_what_it_would_touch() -> None:
    wall = np.column_stack((np.full(41, 1.0), np.linspace(-1.0, 1.0, 41)))
    free = swept_free_lengths(np.array([0.0, math.pi]), np.array([1.0, 4.0]), (0.0, 0.0), wall, 0.2)
    assert free[0] == pytest.approx(0.8, abs=0.01) and free[1] == 4.0  # ahead, and away from it
    gap = np.array([[1.0, 0.15], [1.0, -0.15]])  # a 0.3 m gap is too narrow for a 0.4 m disc
    assert swept_free_lengths(np.array([0.0]), np.array([4.0]), (0.0, 0.0), gap, 0.2)[0] < 1.0


def test_d_reach_is_the_free_point_nearest_the_goal() -> None:
    directions = np.radians(np.arange(0.0, 360.0, 1.0))
    free = np.full(directions.shape, 2.0)
    d, point = closest_free_point(directions, free, (0.0, 0.0), (3.0, 0.0))
    assert d == pytest.approx(1.0) and tuple(point) == pytest.approx((2.0, 0.0))
    d, _ = closest_free_point(directions, free, (0.0, 0.0), (1.0, 1.0))
    assert d == pytest.approx(0.0, abs=1e-9)  # the goal itself is in sight
    assert in_free_space((1.5, 0.0), (0.0, 0.0), directions, free, 0.0)
    assert not in_free_space((2.5, 0.0), (0.0, 0.0), directions, free, 0.05)


def test_zone_and_corridors_towards_targets() -> None:
    wall = np.column_stack((np.full(21, 1.0), np.linspace(-1.0, 1.0, 21)))
    assert zone_block_distance(wall, (0.0, 0.0), (3.0, 0.0), 1.5, 0.225) == pytest.approx(1.0)
    assert zone_block_distance(wall, (0.0, 0.0), (3.0, 0.0), 0.8, 0.225) == math.inf
    assert zone_block_distance(wall, (0.0, 0.0), (0.9, 0.0), 1.5, 0.225) == math.inf  # beyond it
    targets = np.array([[2.0, 0.0], [0.5, 2.0], [0.9, 0.0]])
    assert list(corridors_clear(wall, (0.0, 0.0), targets, 0.2)) == [False, True, True]


# ---- the local tangent graph ----

@pytest.mark.parametrize("y_left, y_right", [(0.6, -1.5), (1.5, -0.6), (0.9, -0.7)])
def test_the_endpoint_chosen_makes_the_way_through_it_shortest(y_left: float, y_right: float) -> None:
    goal = (2.5, 0.0)
    bug = TangentBug(goal)
    bug.update_scan(Pose(), *wall_scan_across(y_left, y_right))
    assert bug.endpoints.shape == (2, 2)
    bug.step(Pose(), 0.0, DT)
    assert bug.state is BugState.GO_TO_ENDPOINT, bug.transitions
    lengths = path_lengths_through((0.0, 0.0), goal, bug.endpoints)
    assert bug.target == pytest.approx(tuple(bug.endpoints[int(np.argmin(lengths))]))
    assert np.sign(bug.target[1]) == (1 if y_left < -y_right else -1)  # the nearer end


def test_endpoints_farther_from_the_goal_than_the_robot_are_no_nodes() -> None:
    """Inside a U whose mouth is behind: a local minimum at once."""
    u = cast([(0.7, -0.5, 0.7, 0.5), (-1.0, 0.5, 0.7, 0.5), (-1.0, -0.5, 0.7, -0.5)])
    view = read_scan(Pose(), *u, (2.0, 0.0), CONFIG, SeenBoundary())
    assert view.targets.shape[0] >= 2  # the mouth's two ends
    assert best_node(view, (0.0, 0.0), (2.0, 0.0), CONFIG, CONFIG.clearance, None) is None
    bug = TangentBug((2.0, 0.0))
    bug.update_scan(Pose(), *u)
    bug.step(Pose(), 0.0, DT)
    assert bug.state is BugState.FOLLOW_WALL and "no endpoint nearer" in bug.transitions[0].reason


def test_the_tangent_heuristic_follows_towards_the_better_end() -> None:
    goal = (2.5, 0.0)
    view = read_scan(Pose(), *wall_scan_across(0.6, -1.5), goal, CONFIG, SeenBoundary())
    k = int(np.argmin(np.abs(view.hits[:, 1])))  # the wall straight ahead
    assert choose_side(view, (0.0, 0.0), goal, k) == RIGHT  # round its left end, wall on the right
    view = read_scan(Pose(), *wall_scan_across(1.5, -0.6), goal, CONFIG, SeenBoundary())
    k = int(np.argmin(np.abs(view.hits[:, 1])))
    assert choose_side(view, (0.0, 0.0), goal, k) == LEFT


def test_a_free_way_drives_straight_to_the_goal_and_no_scan_means_standing_still() -> None:
    bug = TangentBug((2.0, 0.0))
    assert bug.step(Pose(), 0.0, DT) == (0.0, 0.0)  # nothing seen yet
    bug.update_scan(Pose(), *circle_scan(3.0))
    v, omega = bug.step(Pose(), DT, DT)
    assert v > 0.0 and omega == pytest.approx(0.0)
    assert bug.state is BugState.GO_TO_GOAL and not bug.transitions
    assert bug.d_reach == pytest.approx(0.0) and bug.best_distance == pytest.approx(2.0)


def test_hits_are_kept_in_the_world_frame() -> None:
    bug = TangentBug((5.0, 0.0))
    pose = Pose(1.0, 2.0, math.pi / 2)
    bug.update_scan(pose, *circle_scan(1.0))
    assert np.hypot(bug.hits[:, 0] - 1.0, bug.hits[:, 1] - 2.0) == pytest.approx(np.ones(360))
    ahead = bug.hits[np.argmin(np.abs(RAYS))]  # the ray straight ahead points along +y
    assert tuple(ahead) == pytest.approx((1.0, 3.0))
    assert bug.seen.length == pytest.approx(2 * math.pi, rel=0.3)  # the ring's cells


# ---- the wall law and the speed limit ----

def wall_beside(distance: float, side: int, length: float = 4.0) -> np.ndarray:
    """Robot-frame hits of a straight wall parallel to the heading, ``distance`` off on ``side``."""
    return np.column_stack((np.linspace(-length / 2, length / 2, 81), np.full(81, side * distance)))


@pytest.mark.parametrize("side", [LEFT, RIGHT])
def test_the_wall_law_holds_the_set_distance(side: int) -> None:
    at = wall_beside(CONFIG.wall_distance, side)
    v, omega = wall_command(at, side, CONFIG, nearest_on_side(at, side, CONFIG.front_half_angle), *WALL)
    assert v == pytest.approx(CONFIG.follow_speed, rel=0.05) and abs(omega) < 0.05
    near = wall_beside(0.24, side)
    v, omega = wall_command(near, side, CONFIG, nearest_on_side(near, side, CONFIG.front_half_angle), *WALL)
    assert -side * omega > 0.1 and v < CONFIG.follow_speed  # away from it, slower
    ahead = np.vstack((wall_beside(CONFIG.wall_distance, side), [[0.25, y] for y in np.linspace(-1, 1, 21)]))
    view = nearest_on_side(ahead, side, CONFIG.front_half_angle)
    v, omega = wall_command(ahead, side, CONFIG, view, *WALL)
    assert -side * omega > 0.5  # an inside corner: turn away from the wall


def test_another_wall_across_a_passage_is_passed_not_followed() -> None:
    """Round the end of the wall followed (on the left, behind), the next wall ahead across a
    passage wider than the body takes over only when very near; one joined to it does."""
    followed = np.array([[-0.3, 0.30], [-0.35, 0.30]])  # the end of the wall followed
    across = np.array([[0.4, -0.05], [0.4, -0.01]])  # ahead, angle-sorted after the end
    hits = np.vstack((across, followed))  # scan order: counter-clockwise from -180 deg
    order = np.argsort(np.arctan2(hits[:, 1], hits[:, 0]))
    hits = hits[order]
    wide = hit_steps(hits, np.arange(4), 360)  # ... 0.76 m from the end to the next wall
    end = int(np.nonzero(np.isclose(hits[:, 0], -0.3))[0][0])
    view = nearest_on_side(hits, LEFT, CONFIG.front_half_angle, wide, end, 0.25, 0.41)
    assert view is not None and view.hit == end
    assert nearest_on_side(hits, LEFT, CONFIG.front_half_angle).hit != end  # without, it would
    joined = np.full(4, 0.01)  # an inside corner: the wall ahead is joined to the one followed
    assert nearest_on_side(hits, LEFT, CONFIG.front_half_angle, joined, end, 0.25, 0.41).hit != end


def test_the_speed_limit_stops_the_body_short_of_a_wall() -> None:
    wall = np.column_stack((np.full(41, 1.0), np.linspace(-1.0, 1.0, 41)))
    free, blocker = arc_free_length(wall, 0.5, 0.0, CONFIG.stop_radius)
    assert 1.0 - CONFIG.stop_radius - 0.05 <= free <= 1.0 - CONFIG.stop_radius
    assert abs(wall[blocker, 1]) < 0.1  # the wall straight ahead ends it
    assert arc_free_length(wall, 0.5, 2.0, CONFIG.stop_radius).free > free  # turning away frees it
    close = np.column_stack((np.full(41, 0.2), np.linspace(-1.0, 1.0, 41)))  # too near already
    assert arc_free_length(-close, 0.5, 0.0, CONFIG.stop_radius) == (1.0, -1)  # moving away is free


# ---- loop closure ----

def test_a_loop_closes_only_back_at_the_start_along_the_same_wall_heading_the_same_way() -> None:
    ep = Episode(LEFT, 1.0, (0.0, 0.0))
    ep.followed = (0.0, 0.3)
    ep.engage((0.0, 0.0), 0.0)
    ep.length = 6.0
    assert not ep.closed_loop((0.05, 0.0), 0.0, CONFIG)  # never went away
    assert not ep.closed_loop((2.0, 0.0), 0.0, CONFIG)
    assert ep.away
    assert not ep.closed_loop((0.05, 0.0), math.pi, CONFIG)  # the other way along it
    ep.followed = (0.0, -0.3)
    assert not ep.closed_loop((0.05, 0.0), 0.0, CONFIG)  # another wall
    ep.followed = (0.05, 0.3)
    assert ep.closed_loop((0.05, 0.0), 0.1, CONFIG)
    assert not ep.over_limit(10.0, CONFIG) and ep.over_limit(0.4, CONFIG)


def test_config_is_checked() -> None:
    with pytest.raises(ValueError):
        BugConfig(wall_distance=0.2)  # inside robot radius + margin
    with pytest.raises(ValueError):
        BugConfig(max_speed=0.0)
    with pytest.raises(ValueError):
        BugConfig(stop_margin=0.1)  # more than the safety margin
    with pytest.raises(ValueError):
        TangentBug((0.0, 0.0)).step(Pose(), 0.0, 0.0)


# ---- frames ----

@settings(max_examples=40, deadline=None)
@given(x=st.floats(-5, 5), y=st.floats(-5, 5), theta=st.floats(-math.pi, math.pi),
       seed=st.integers(0, 2**16))
def test_world_and_robot_frames_are_inverse(x: float, y: float, theta: float, seed: int) -> None:
    pts = np.random.default_rng(seed).uniform(-3, 3, (10, 2))
    pose = Pose(x, y, theta)
    assert to_robot(pose, to_world(pose, pts)) == pytest.approx(pts, abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(dx=st.floats(-3, 3), dy=st.floats(-3, 3), turn=st.floats(-math.pi, math.pi),
       seed=st.integers(0, 2**16))
def test_the_free_space_moves_with_the_scene(dx: float, dy: float, turn: float, seed: int) -> None:
    """Moving and turning the robot, its goal and the hits together changes neither the strip
    towards the goal nor d_reach."""
    pts = np.random.default_rng(seed).uniform(-2, 2, (30, 2))
    goal = np.array([1.5, 0.4])
    directions = np.radians(np.arange(0.0, 360.0, 2.0))
    reach = np.full(directions.shape, 3.0)
    before = zone_block_distance(pts, (0.0, 0.0), tuple(goal), 1.0, 0.225)
    free = swept_free_lengths(directions, reach, (0.0, 0.0), pts, 0.2)
    d_before, _ = closest_free_point(directions, free, (0.0, 0.0), (1.5, 0.4))
    pose = Pose(dx, dy, turn)
    moved_goal = to_world(pose, goal[None, :])[0]
    moved = to_world(pose, pts)
    after = zone_block_distance(moved, (dx, dy), tuple(moved_goal), 1.0, 0.225)
    assert after == pytest.approx(before, abs=1e-9) or (math.isinf(before) and math.isinf(after))
    free_after = swept_free_lengths(directions + turn, reach, (dx, dy), moved, 0.2)
    d_after, _ = closest_free_point(directions + turn, free_after, (dx, dy), tuple(moved_goal))
    assert d_after == pytest.approx(d_before, abs=1e-6)
