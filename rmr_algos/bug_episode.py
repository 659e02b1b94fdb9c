"""One boundary-following episode of the tangent bug: the wall followed, d_followed, loop
closure, limits.

Kept apart from the state machine so that its bookkeeping reads as the paper states it: the
robot follows the boundary, keeping the least distance to the goal of the boundary followed
(d_followed), until it leaves for free space nearer the goal; coming back to where following
began, along the same wall and heading the same way, with d_followed never beaten, it has gone
round the boundary and the goal cannot be reached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rmr_algos.bug_config import BugConfig
from rmr_algos.bug_follow import WallView, nearest_on_side
from rmr_algos.bug_view import ScanView, hit_near, mouth_in
from rmr_algos.geometry import wrap_angle

__all__ = ["Episode", "run_limit"]

Point = tuple[float, float]
ALIGNED_RAD = math.radians(30.0)  # the wall this near abeam: following proper, the loop starts
FOLLOWED_NEAR_M = 0.6  # the wall followed farther than this: lost, any wall on the side will do
MOUTH_TOLERANCE_M = 0.05  # a mouth up to this much wider than twice the wall distance may still be one


@dataclass
class Episode:
    """The bookkeeping of one episode; ``engage`` once the robot follows the wall proper."""

    side: int  # +1: the wall on the left, -1: on the right
    d_followed: float
    standoff: Point  # where it meets the boundary, if not there yet
    engaged: bool = False
    start: Point = (0.0, 0.0)  # where following proper began ...
    start_heading: float = 0.0  # ... heading this way ...
    start_wall: Point = (0.0, 0.0)  # ... along this hit
    length: float = 0.0  # m followed since then
    time: float = 0.0  # s since then
    away: bool = False  # has been loop_away from the start
    followed: Point | None = None  # the hit followed now (world)
    hit: int | None = None  # its index in the latest scan
    tight: bool = False  # the second lap, nearer the wall
    mouth: bool = False  # this lap saw a mouth that only the second lap may take

    def wall(self, config: BugConfig) -> tuple[float, float]:
        """The set distance to the wall and the speed of this lap."""
        if self.tight:
            return config.tight_wall_distance, min(config.tight_speed, config.max_speed)
        return config.wall_distance, config.follow_speed

    def look_for_mouths(self, view: ScanView, config: BugConfig) -> None:
        """Note a mouth the body fits through but the first lap may take for wall: narrower
        than twice the wall distance (plus ``MOUTH_TOLERANCE_M`` for the noise), wider than
        twice the stop radius. Only such a mouth is a reason to go round again."""
        if not (self.engaged and not self.tight and not self.mouth):
            return
        self.mouth = mouth_in(view, 2.0 * config.stop_radius, 2.0 * config.wall_distance + MOUTH_TOLERANCE_M,
                              config.discontinuity_jump, config.followed_range)

    def again_tight(self, here: Point, heading: float) -> None:
        """Round once more, nearer the wall: the first lap, at ``wall_distance``, takes a
        passage narrower than twice that for a wall (a 0.6 m door at 0.3 m), the second opens
        those down to twice ``tight_wall_distance``. d_followed is kept."""
        d_followed = self.d_followed
        self.tight, self.length, self.time, self.away = True, 0.0, 0.0, False
        self.engage(here, heading)
        self.d_followed = d_followed

    def track(self, view: ScanView, local: np.ndarray, here: Point, heading: float, fresh: bool,
              config: BugConfig) -> WallView | None:
        """The hit to follow now (``local``: the scan's hits in the robot frame): the nearest
        on the side joined to the one followed (``nearest_on_side``); following proper begins
        once it is within the set distance and abeam."""
        c = config
        if fresh and self.followed is not None:  # the wall followed, in the new scan
            self.hit = hit_near(view, self.followed)
        if self.followed is not None and math.dist(here, self.followed) > FOLLOWED_NEAR_M:
            self.hit = None
        wall = nearest_on_side(local, self.side, c.front_half_angle, view.steps, self.hit,
                               c.stop_radius + c.safety_margin, 2.0 * c.stop_radius)
        if wall is None:
            return None
        self.hit, self.followed = wall.hit, (float(view.hits[wall.hit, 0]), float(view.hits[wall.hit, 1]))
        if (not self.engaged and wall.distance <= self.wall(c)[0] + c.engage_tolerance
                and abs(wrap_angle(wall.bearing - self.side * math.pi / 2.0)) < ALIGNED_RAD):
            self.engage(here, heading)
        return wall

    def engage(self, here: Point, heading: float) -> None:
        """Following proper begins: the loop is counted from here. d_followed starts again from
        the boundary now followed (an obstacle nearer than the one that blocked may be it)."""
        self.engaged, self.start, self.start_heading = True, here, heading
        self.start_wall = self.followed or here
        self.d_followed = math.inf

    def closed_loop(self, here: Point, heading: float, config: BugConfig) -> bool:
        """Back within the loop radius (which grows with the length followed, for the odometry's
        drift) of the start and of its wall, heading the same way, after having been away."""
        c = config
        from_start = math.dist(here, self.start)
        self.away = self.away or from_start > c.loop_away
        if not self.away or self.followed is None:
            return False
        radius = c.loop_radius + c.loop_drift * self.length
        turned = abs(wrap_angle(heading - self.start_heading))
        return (from_start < radius and math.dist(self.followed, self.start_wall) < radius
                and turned < c.loop_heading)

    def over_limit(self, seen_length: float, config: BugConfig) -> bool:
        """Followed longer (or for longer) than ``follow_limit_factor`` times the boundary seen:
        the loop closure was missed."""
        limit = self.limit(seen_length, config)
        return self.length > limit or self.time > limit / config.min_average_speed

    @staticmethod
    def limit(seen_length: float, config: BugConfig) -> float:
        return config.follow_limit_factor * seen_length + config.limit_slack


def run_limit(seen_length: float, start_distance: float, config: BugConfig) -> float:
    """The whole run's limit (m; at ``min_average_speed``, s): ``run_limit_factor`` times the
    boundary seen plus twice the start's distance to the goal."""
    return config.run_limit_factor * seen_length + 2.0 * start_distance + config.limit_slack
