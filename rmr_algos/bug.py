"""TangentBug (Kamon, Rivlin and Rimon, IJRR 1998): no map, only the scan and the pose.

A state machine with named states, every change logged with its reason:

- GO_TO_GOAL, GO_TO_ENDPOINT: motion to goal, towards the node of the local tangent graph
  (``bug_graph``) with the least heuristic distance d(x, n) + d(n, goal): the goal itself when
  the strip towards it is free, else the best endpoint O_i closer to the goal than the robot.
  When that distance stops decreasing (a local minimum), no such node is in sight, or the
  way is blocked: boundary following.
- FOLLOW_WALL: boundary following, the direction chosen by the tangent heuristic. It keeps
  d_followed (``bug_episode``) and reads d_reach, the distance to the goal of the closest point
  of the visible free space (``bug_view``); d_reach < d_followed: LEAVE_WALL. Back where the
  following began, having gone round, d_followed never beaten: the goal cannot be reached.
- LEAVE_WALL: the paper's transition: straight for the d_reach point until nearer the goal
  than d_followed, then motion to goal again.
- REACHED, FAILED: stopped at the goal; or gave up (``reason`` says why).

Scans arrive at 10 Hz, control steps at 50 Hz: each scan is read once in the world frame and
seen from the pose of each step. Every command is limited so that the robot can stop before
its body comes within ``stop_margin`` of a hit along the arc it drives.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from rmr_algos.bug_boundary import BoundaryFollowing
from rmr_algos.bug_config import BugConfig
from rmr_algos.bug_drive import BugDrive
from rmr_algos.bug_episode import Episode, run_limit
from rmr_algos.bug_follow import Command
from rmr_algos.bug_graph import LEFT, RIGHT, Node, best_node
from rmr_algos.bug_scan import SeenBoundary, to_robot
from rmr_algos.bug_state import BugState, Transition, xy_of, xy_text
from rmr_algos.bug_view import ScanView, read_scan
from rmr_algos.transform import Pose

__all__ = ["BugState", "BugConfig", "Transition", "TangentBug", "LEFT", "RIGHT"]

MAX_TRANSITIONS_PER_STEP = 4  # a step may chain a few transitions, never loop in them
STEADY_TURN_RAD_S = 0.6  # a scan taken turning faster is smeared (0.7 deg per 20 ms of delay)
EMPTY_POINTS = np.zeros((0, 2))
EMPTY_POINTS.setflags(write=False)
DEFAULT_CONFIG = BugConfig()


class TangentBug(BoundaryFollowing):
    """The navigator; feed it scans (``update_scan``) and call ``step`` every control period."""

    def __init__(self, goal: tuple[float, float], config: BugConfig = DEFAULT_CONFIG) -> None:
        self.goal = (float(goal[0]), float(goal[1]))
        if not all(math.isfinite(g) for g in self.goal):
            raise ValueError("the goal must be finite")
        self.config = config
        self.state = BugState.GO_TO_GOAL
        self.transitions: list[Transition] = []
        self.time_in_state: dict[str, float] = {s.value: 0.0 for s in BugState}
        self.best_distance = math.inf
        self.reason = ""
        self.target: tuple[float, float] | None = None  # the point driven to now
        self.scans = 0
        self.driven = 0.0  # m, by the estimate
        self.view: ScanView | None = None  # the latest scan
        self.seen = SeenBoundary()
        self._trusted: ScanView | None = None  # the latest scan taken while turning slowly
        self._fresh = False  # a scan came since the last step
        self._steady = True  # ... taken while turning slowly
        self.drive = BugDrive(config)  # the commands: ramped, limited by the arc ahead
        self._time = 0.0
        self._start_distance = math.inf
        self._last_xy: tuple[float, float] | None = None
        self._local = EMPTY_POINTS  # the hits in the robot frame of this step
        self._h_min = math.inf  # the least heuristic distance of this motion to goal
        self._endpoint: Node | None = None  # the endpoint headed for
        self._leave_point = self.goal  # leaving the boundary: the free point made for
        self._episode: Episode | None = None
        self._handlers: dict[BugState, Callable[[Pose, float, float], Command | None]] = {
            BugState.GO_TO_GOAL: self._motion_to_goal,
            BugState.GO_TO_ENDPOINT: self._motion_to_goal,
            BugState.FOLLOW_WALL: self._follow,
            BugState.LEAVE_WALL: self._leave,
        }

    # ---- the public face ----

    @property
    def done(self) -> bool:
        return self.state is BugState.REACHED

    @property
    def failed(self) -> bool:
        return self.state is BugState.FAILED

    @property
    def finished(self) -> bool:
        return self.done or self.failed

    @property
    def hits(self) -> np.ndarray:
        """World-frame hits of the latest scan."""
        return self.view.hits if self.view is not None else EMPTY_POINTS

    @property
    def endpoints(self) -> np.ndarray:
        """World-frame targets of the latest scan's endpoints (those clear of every hit)."""
        return self.view.targets[self.view.clear] if self.view is not None else EMPTY_POINTS

    @property
    def d_followed(self) -> float:
        return self._episode.d_followed if self._episode is not None else math.inf

    @property
    def d_reach(self) -> float:
        return self._trusted.d_reach if self._trusted is not None else math.inf

    @property
    def follow_side(self) -> str:
        """"left" or "right" while following a wall, else ""."""
        if self._episode is None or self.state is not BugState.FOLLOW_WALL:
            return ""
        return "left" if self._episode.side == LEFT else "right"

    def update_scan(self, pose: Pose, angles: np.ndarray, ranges: np.ndarray,
                    valid: np.ndarray) -> None:
        """Take one scan (lidar-frame CCW rad, m, bool) seen from ``pose`` (the robot's).

        A scan taken while turning fast is smeared (the sweep, the link's delay): a wall seen
        at a grazing angle moves by metres along itself. It still guards the body, but the
        decisions on boundaries (d_followed, d_reach, which boundary blocks) wait for a steady
        one."""
        self.view = read_scan(pose, angles, ranges, valid, self.goal, self.config, self.seen)
        self.scans += 1
        self._fresh = True
        self._steady = abs(self.drive.omega) <= STEADY_TURN_RAD_S
        if self._steady:
            self._trusted = self.view

    def step(self, pose: Pose, t: float, dt: float) -> tuple[float, float]:
        """(v m/s, omega rad/s) for one control period of ``dt`` s at time ``t``."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be positive and finite, got {dt!r}")
        self._time = float(t)
        state = self.state
        distance = math.hypot(self.goal[0] - pose.x, self.goal[1] - pose.y)
        self.best_distance = min(self.best_distance, distance)
        self._odometer(pose)
        command: Command | None = None
        if not (self.finished or self.view is None):
            if not math.isfinite(self._start_distance):
                self._start_distance = distance
            self._local = to_robot(pose, self.view.hits)
            self._check_run_limit()
            for _ in range(MAX_TRANSITIONS_PER_STEP):
                handler = self._handlers.get(self.state)
                if handler is None:  # a transition ended the run
                    break
                command = handler(pose, distance, dt)
                if command is not None:
                    break
            self._fresh = False
        self.time_in_state[state.value] += dt
        return command if command is not None else self.drive.ramped(0.0, 0.0)  # stopped, or blind

    # ---- transitions ----

    def _go(self, to: BugState, reason: str) -> None:
        self.transitions.append(Transition(self._time, self.state, to, reason))
        if to is BugState.GO_TO_GOAL:
            # The regulator takes over from the velocity being driven, not from a stop.
            self.drive.hand_over()
        if to is BugState.LEAVE_WALL and self._trusted is not None:
            self._leave_point = xy_of(self._trusted.reach_point)
        if to in (BugState.REACHED, BugState.FAILED):
            self.reason = reason
            self.target = None
        self.drive.blocked_s = 0.0
        self.state = to

    # ---- motion to goal ----

    def _motion_to_goal(self, pose: Pose, distance: float, dt: float) -> Command | None:
        c, view = self.config, self.view
        assert view is not None
        here = (pose.x, pose.y)
        # Hysteresis inwards: driving at the goal, only a narrower strip blocks it (the speed
        # limit guards the body), so that the strip agrees with d_reach's clearance.
        width = c.clearance - (c.free_hysteresis if self.state is BugState.GO_TO_GOAL else 0.0)
        last = self._endpoint.point if self._endpoint is not None else None
        node = best_node(view, here, self.goal, c, width, last)
        if node is None:
            return self._to_boundary(pose, distance, "the way to the goal is blocked and no "
                                     "endpoint nearer the goal is in sight")
        if node.h > self._h_min + c.progress_tolerance:
            return self._to_boundary(pose, distance, f"the heuristic distance rose from "
                                     f"{self._h_min:.2f} to {node.h:.2f} m: a local minimum")
        self._h_min = min(self._h_min, node.h)
        if not node.is_goal and math.dist(here, node.point) < c.endpoint_reached:
            return self._to_boundary(pose, distance, f"at the endpoint {xy_text(node.point)} and "
                                     "the way is still blocked")
        wanted = BugState.GO_TO_GOAL if node.is_goal else BugState.GO_TO_ENDPOINT
        if self.state is not wanted:
            self._go(wanted, f"the way to the goal is free, {distance:.2f} m" if node.is_goal else
                     f"the way to the goal is blocked: heading for the endpoint {xy_text(node.point)}, "
                     f"{node.h:.2f} m to the goal through it")
        self.target = node.point
        self._endpoint = None if node.is_goal else node
        if node.is_goal:
            v, omega = self.drive.regulator.step(pose, self.goal, dt, final=True)
            if self.drive.regulator.arrived:
                self._go(BugState.REACHED, f"stopped {100.0 * distance:.1f} cm from the goal")
                return self.drive.held(0.0, 0.0)
            self.drive.regulator.v = v = self.drive.limited(v, omega, dt, self._local, distance)
            command = self.drive.held(v, omega)
        else:
            command = self.drive.towards(pose, node.point, dt, self._local)
        if self.drive.blocked_s > c.stall_time:
            if node.is_goal and distance < c.blocked_goal_radius:  # as near as the walls allow
                self._go(BugState.REACHED, f"stopped {100.0 * distance:.1f} cm from the goal: a wall "
                         f"within {100 * c.stop_margin:.0f} cm of the body bars the rest")
                return self.drive.ramped(0.0, 0.0)
            return self._to_boundary(pose, distance, f"held up {self.drive.blocked_s:.1f} s by "
                                     "something in the way")
        return command

    def _to_motion(self, why: str, pose: Pose, distance: float) -> None:
        """Motion to goal afresh: its heuristic distance counts from here."""
        self._h_min, self._endpoint = math.inf, None
        assert self.view is not None
        node = best_node(self.view, (pose.x, pose.y), self.goal, self.config, self.config.clearance, None)
        self._go(BugState.GO_TO_GOAL if node is not None and node.is_goal else BugState.GO_TO_ENDPOINT, why)

    # ---- limits ----

    def _check_run_limit(self) -> None:
        c = self.config
        limit = run_limit(self.seen.length, self._start_distance, c)
        elapsed = sum(self.time_in_state.values())
        if self.driven > limit or elapsed > limit / c.min_average_speed:
            self._go(BugState.FAILED, f"drove {self.driven:.1f} m in {elapsed:.0f} s, more than "
                     f"{c.run_limit_factor:g} x the boundary seen ({self.seen.length:.1f} m)")

    # ---- output ----

    def _odometer(self, pose: Pose) -> None:
        here = (pose.x, pose.y)
        if self._last_xy is not None:
            moved = math.dist(here, self._last_xy)
            self.driven += moved
            ep = self._episode
            if ep is not None and ep.engaged and self.state is BugState.FOLLOW_WALL:
                ep.length += moved
        self._last_xy = here
