"""One scan as the tangent bug reads it: hits, boundaries, endpoints and the free space, in
the world frame.

Worked out in the lidar's frame (distances are the same in any frame), then carried into the
world by the robot's pose and the lidar's mount, once per scan (10 Hz); the control steps in
between (50 Hz) see the result from their own pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rmr_algos.bug_config import BugConfig
from rmr_algos.bug_scan import (
    SeenBoundary,
    clear_targets,
    closest_free_point,
    corner_points,
    fill_dropouts,
    find_discontinuities,
    scan_xy,
    segment_labels,
    swept_free_lengths,
    to_world,
)
from rmr_algos.transform import Pose

__all__ = ["ScanView", "read_scan", "boundary_distance", "hit_near", "hit_steps", "mouth_in", "ENDPOINT_FRACTIONS"]

# An endpoint's target is pulled in to these fractions of its offset until clear of every hit:
# 0.35 m, 0.30 m, 0.26 m by default, so that a gap of 0.55 m still has a target in its middle.
ENDPOINT_FRACTIONS = (1.0, 0.85, 0.75)


@dataclass(frozen=True)
class ScanView:
    """A scan in the world frame. ``labels`` (per hit) and ``end_labels`` (per endpoint) name
    the stretch of boundary each belongs to; ``d_reach`` is the distance to the goal of the
    closest point of the swept free space, ``reach_point`` that point."""

    origin: tuple[float, float]
    directions: np.ndarray  # world angles of the rays
    free: np.ndarray  # how far the robot's disc can move along each ray (m)
    hits: np.ndarray  # (N, 2)
    labels: np.ndarray  # (N,)
    tips: np.ndarray  # (K, 2) the endpoints' hits
    targets: np.ndarray  # (K, 2) the points offset from them into the gap
    clear: np.ndarray  # (K,) the target lies a clearance from every hit
    sides: np.ndarray  # (K,) +1: the gap is counter-clockwise of the tip (seen from the lidar)
    end_labels: np.ndarray  # (K,)
    steps: np.ndarray  # (N,) how far each hit is from the next counter-clockwise (inf across a gap)
    d_reach: float
    reach_point: np.ndarray  # (2,)
    seen: SeenBoundary


def read_scan(pose: Pose, angles: np.ndarray, ranges: np.ndarray, valid: np.ndarray,
              goal: tuple[float, float], config: BugConfig, seen: SeenBoundary) -> ScanView:
    """Read one scan (lidar-frame CCW rad, m, bool) seen from the robot's ``pose``; its hits
    are added to ``seen``."""
    c = config
    a = np.asarray(angles, dtype=float).reshape(-1)
    r = np.asarray(ranges, dtype=float).reshape(-1)
    flagged = np.asarray(valid, dtype=bool).reshape(-1)
    if not (a.shape == r.shape == flagged.shape):
        raise ValueError("angles, ranges and valid must have the same length")
    ok = c.lidar.hits(a, r, flagged)
    a = np.where(np.isfinite(a), a, 0.0)
    order = np.argsort(a, kind="stable")
    a, r = a[order], np.where(ok, r, np.inf)[order]
    r = fill_dropouts(r, c.dropout_fill, c.discontinuity_jump)
    hit = np.isfinite(r)
    found = find_discontinuities(a, r, c.discontinuity_jump, c.collinear_tolerance, c.lidar.max_range)
    labels = segment_labels(found.edge, hit)
    local = scan_xy(a[hit], r[hit])
    tips, targets = corner_points(a, r, found, c.endpoint_clearance)
    targets, clear = clear_targets(tips, targets, local, c.clearance, ENDPOINT_FRACTIONS)
    lidar = c.lidar.in_world(pose)
    origin = (lidar.x, lidar.y)
    hits = to_world(lidar, local)
    directions = a + lidar.theta
    free = swept_free_lengths(directions, np.where(hit, r, c.open_range), origin, hits, c.clearance)
    d_reach, reach_point = closest_free_point(directions, free, origin, goal)
    seen.add(hits)
    return ScanView(origin, directions, free, hits, labels[hit], to_world(lidar, tips),
                    to_world(lidar, targets), clear, found.far_side, labels[found.near],
                    hit_steps(local, np.nonzero(hit)[0], r.shape[0]), d_reach, reach_point, seen)


def boundary_distance(view: ScanView, label: int, here: tuple[float, float], reach: float,
                      goal: tuple[float, float]) -> float:
    """The least distance to the goal of the hits of one boundary within ``reach`` of the robot
    (``inf`` if none): the far hits of a wall seen at a grazing angle move most with an error
    in the heading."""
    points = view.hits[view.labels == label]
    near = points[np.hypot(points[:, 0] - here[0], points[:, 1] - here[1]) <= reach]
    if near.shape[0] == 0:
        return math.inf
    return float(np.hypot(near[:, 0] - goal[0], near[:, 1] - goal[1]).min())


def hit_near(view: ScanView, point: tuple[float, float]) -> int | None:
    """The index of the hit nearest ``point``: the wall followed, found again in a new scan."""
    if view.hits.shape[0] == 0:
        return None
    return int(np.argmin(np.hypot(view.hits[:, 0] - point[0], view.hits[:, 1] - point[1])))


def hit_steps(points: np.ndarray, rays: np.ndarray, n_rays: int) -> np.ndarray:
    """How far each of the angle-sorted ``points`` (seen on ``rays`` of ``n_rays``) is from the
    next one counter-clockwise: ``inf`` when rays with no return lie between them."""
    if points.shape[0] == 0:
        return np.zeros(0)
    nxt = np.roll(points, -1, axis=0)
    steps = np.hypot(nxt[:, 0] - points[:, 0], nxt[:, 1] - points[:, 1])
    adjacent = (np.roll(rays, -1) - rays) % n_rays == 1
    return np.where(adjacent | (points.shape[0] == 1), steps, np.inf)


def mouth_in(view: ScanView, narrowest: float, widest: float, depth: float, near: float) -> bool:
    """Whether the scan shows a mouth between ``narrowest`` and ``widest`` wide: an endpoint's
    tip within ``near`` of the lidar (farther off, occlusion and grazing make mouths of nothing)
    that far from what lies on the side of its gap, at a range within ``depth`` of its own:
    another tip whose gap faces it (a door's jambs), or a hit of another stretch of boundary (a
    box beside a wall). Not a mouth: the two ends of one box's face (their gaps face away), or
    a wall seen edge-on, split where its hits step apart (one behind the other). Seen askew a
    mouth reads wider than it is, but the lap that passes it sees it from in front."""
    tips = view.tips
    if tips.shape[0] == 0:
        return False
    ox, oy = view.origin
    n = tips.shape[0]
    others = np.concatenate((tips, view.hits))
    bearing = np.arctan2(others[:, 1] - oy, others[:, 0] - ox)
    reach = np.hypot(others[:, 0] - ox, others[:, 1] - oy)
    turn = np.angle(np.exp(1j * (bearing[None, :] - bearing[:n, None])))  # from each tip to each other
    on_gap_side = np.sign(turn) == view.sides[:, None]
    faces_back = np.ones_like(on_gap_side)
    faces_back[:, :n] = np.sign(-turn[:, :n]) == view.sides[None, :]  # a tip's gap must face this one
    other_stretch = np.ones_like(on_gap_side)
    other_stretch[:, n:] = view.end_labels[:, None] != view.labels[None, :]
    level = (np.abs(reach[:n, None] - reach[None, :]) < depth) & (reach[:n, None] <= near)
    apart = np.hypot(tips[:, 0, None] - others[None, :, 0], tips[:, 1, None] - others[None, :, 1])
    wide = (apart >= narrowest) & (apart <= widest)
    return bool(np.any(on_gap_side & faces_back & other_stretch & level & wide))
