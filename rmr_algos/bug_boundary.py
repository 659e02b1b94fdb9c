"""The tangent bug's boundary half: following the blocking boundary and leaving it.

Kamon, Rivlin and Rimon's boundary following: the boundary that blocks the way is followed in
the direction the tangent heuristic chose, keeping d_followed (the least distance to the goal
seen on it); free space whose d_reach beats d_followed is left for (LEAVE_WALL), a closed loop
with d_followed never beaten means the goal cannot be reached. ``TangentBug`` (``bug``) holds
the state; this is its boundary half, kept apart so that each half reads on its own.
"""

from __future__ import annotations

import math

import numpy as np

from rmr_algos.bug_config import BugConfig
from rmr_algos.bug_drive import BugDrive
from rmr_algos.bug_episode import Episode
from rmr_algos.bug_follow import Command, wall_command
from rmr_algos.bug_graph import LEFT, Node, blocking_hit, choose_side
from rmr_algos.bug_scan import SeenBoundary, in_free_space
from rmr_algos.bug_state import BugState, xy_of
from rmr_algos.bug_view import ScanView, boundary_distance
from rmr_algos.transform import Pose

__all__ = ["BoundaryFollowing", "STANDOFF_REACH_M"]

STANDOFF_REACH_M = 1.5  # a blocking hit farther than this is not driven to: its boundary's nearest is


class BoundaryFollowing:
    """FOLLOW_WALL and LEAVE_WALL, and the change into them; a base of ``TangentBug``, whose
    state it reads and changes through the fields and the two transitions declared here."""

    config: BugConfig
    goal: tuple[float, float]
    state: BugState
    view: ScanView | None  # the latest scan
    target: tuple[float, float] | None
    seen: SeenBoundary
    drive: BugDrive
    _trusted: ScanView | None  # the latest steady scan
    _fresh: bool
    _steady: bool
    _local: np.ndarray
    _endpoint: Node | None
    _episode: Episode | None
    _leave_point: tuple[float, float]

    def _go(self, to: BugState, reason: str) -> None:
        raise NotImplementedError  # TangentBug's: the one place the state changes

    def _to_motion(self, why: str, pose: Pose, distance: float) -> None:
        raise NotImplementedError  # TangentBug's: motion to goal afresh

    def _to_boundary(self, pose: Pose, distance: float, why: str) -> Command | None:
        """Follow the boundary that blocks the way to the goal, in the direction of the endpoint
        headed for (else the tangent heuristic's); or, if free space nearer the goal than that
        boundary is in sight, make for it. From the latest steady scan."""
        c, view = self.config, self._trusted or self.view
        assert view is not None
        here = (pose.x, pose.y)
        k = blocking_hit(view, here, self.goal, c)
        if k < 0:
            self._go(BugState.FAILED, f"{why}, and nothing in sight to follow")
            return None
        blocker = xy_of(view.hits[k])
        label = int(view.labels[k])
        d_followed = boundary_distance(view, label, here, max(c.followed_range, math.dist(here, blocker)),
                                       self.goal)
        wall = np.array(blocker)  # meet the boundary where it blocks, if near, else nearest
        if math.dist(here, blocker) > STANDOFF_REACH_M:
            own = view.hits[view.labels == label]
            wall = own[int(np.argmin(np.hypot(own[:, 0] - here[0], own[:, 1] - here[1])))]
        away = np.array(here) - wall
        standoff = wall + c.wall_distance * away / max(float(np.hypot(*away)), 1e-9)
        side = self._endpoint.side if self._endpoint is not None else choose_side(view, here, self.goal, k)
        self._episode = Episode(side, d_followed, xy_of(standoff))
        self._endpoint = None
        self.target = None
        if view.d_reach < d_followed - c.leave_margin <= distance:
            self._go(BugState.LEAVE_WALL, f"{why}; but free space {view.d_reach:.2f} m from the "
                     f"goal is in sight, nearer than the boundary ({d_followed:.2f} m): heading there")
            return None
        self._go(BugState.FOLLOW_WALL, f"{why}: following the boundary with it on the "
                 f"{'left' if side == LEFT else 'right'}, d_followed {d_followed:.2f} m")
        return None

    def _follow(self, pose: Pose, distance: float, dt: float) -> Command | None:
        c, view, ep = self.config, self.view, self._episode
        assert view is not None and ep is not None
        here = (pose.x, pose.y)
        wall = ep.track(view, self._local, here, pose.theta, self._fresh, c)
        near = float(np.hypot(self._local[:, 0], self._local[:, 1]).min(initial=math.inf))
        at_wall = near <= ep.wall(c)[0] + c.engage_tolerance or math.dist(here, ep.standoff) < c.endpoint_reached
        if self._fresh and self._steady and wall is not None:
            ep.d_followed = min(ep.d_followed, boundary_distance(
                view, int(view.labels[wall.hit]), here, c.followed_range, self.goal))
            if view.d_reach < ep.d_followed - c.leave_margin or view.d_reach == 0.0:
                self._go(BugState.LEAVE_WALL, f"free space {view.d_reach:.2f} m from the goal in "
                         f"sight, nearer than d_followed {ep.d_followed:.2f} m: leaving the boundary")
                return None
            ep.look_for_mouths(view, c)
        if ep.engaged:
            ep.time += dt
            if ep.closed_loop(here, pose.theta, c):
                lap = f"went round the boundary ({ep.length:.1f} m) back to where the following began"
                if not (ep.tight or ep.mouth):
                    self._go(BugState.FAILED, f"{lap}, d_followed {ep.d_followed:.2f} m never beaten, and "
                             f"no opening narrower than {2 * c.wall_distance:.2f} m on the way: "
                             "the goal cannot be reached")
                    return None
                if not ep.tight:
                    self._go(BugState.FOLLOW_WALL, f"{lap}, d_followed {ep.d_followed:.2f} m never "
                             f"beaten: once more at {c.tight_wall_distance:.2f} m from the wall, for "
                             f"passages narrower than {2 * c.wall_distance:.2f} m")
                    ep.again_tight(here, pose.theta)
                    return None
                self._go(BugState.FAILED, f"{lap}, twice (the second time at {c.tight_wall_distance:.2f} m), "
                         f"d_followed {ep.d_followed:.2f} m never beaten: the goal cannot be reached")
                return None
            if ep.over_limit(self.seen.length, c):
                self._go(BugState.FAILED, f"followed the boundary for {ep.length:.1f} m "
                         f"({ep.time:.0f} s), more than {c.follow_limit_factor:g} x the boundary "
                         f"seen ({self.seen.length:.1f} m), without closing the loop")
                return None
        if not (ep.engaged or at_wall):
            self.target = ep.standoff
            return self.drive.towards(pose, ep.standoff, dt, self._local)
        self.target = None
        v, omega = wall_command(self._local, ep.side, c, wall, *ep.wall(c))
        v = self.drive.limited(v, omega, dt, self._local)
        if self.drive.blocked_s > 0.0:  # held up: turn in place from what is in the way
            omega = self.drive.escape * c.max_turn / 2.0
        return self.drive.ramped(v, omega)

    def _leave(self, pose: Pose, distance: float, dt: float) -> Command | None:
        c, view, ep = self.config, self.view, self._episode
        assert view is not None and ep is not None
        if distance < ep.d_followed - c.leave_margin:
            self._to_motion(f"{distance:.2f} m from the goal, nearer than d_followed "
                            f"{ep.d_followed:.2f} m: motion to goal", pose, distance)
            return None
        if self._fresh and self._steady:  # keep the point made for while it is still seen free
            kept = math.dist(self._leave_point, self.goal)
            if view.d_reach < kept or not in_free_space(self._leave_point, view.origin, view.directions,
                                                        view.free, c.leave_margin):
                if view.d_reach >= ep.d_followed - c.leave_margin:
                    return self._to_boundary(pose, distance, "lost the free space nearer the goal "
                                             f"than d_followed ({view.d_reach:.2f} m now)")
                self._leave_point = xy_of(view.reach_point)
        if self.drive.blocked_s > c.stall_time:  # a local minimum short of it: a boundary afresh
            return self._to_boundary(pose, distance, f"held up {self.drive.blocked_s:.1f} s on the way to "
                                     "the free space nearer the goal")
        self.target = self._leave_point
        return self.drive.towards(pose, self._leave_point, dt, self._local)
