"""The navigation side of a session: the goal, the running navigation and how it ended.

A navigation drives only while the lidar speaks: with no scan for ``scan_timeout_s`` it
pauses (the robot stops, the reason is shown) and goes on when scans return, because the
planner's replanning and the bug both see obstacles only through the lidar.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

from rmr_algos.grid import OccupancyGrid
from rmr_algos.odometry import Pose
from rmr_algos.planning import PLANNERS
from rmr_tui.brain.arrival import arrival_text, moved_end
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.interface import IDLE, NavigatorKind, NavStatus, Outcome, PlannerName, Point, Refusal, Result
from rmr_tui.brain.navigation import NAVIGATORS, BugNavigation, Navigation, Navigator
from rmr_tui.brain.plan_service import PlanService
from rmr_tui.link.lidar import Scan

__all__ = ["NavigationRunner"]

Velocity = tuple[float, float]
ZERO: Velocity = (0.0, 0.0)
NAVIGATOR_WORDS: dict[NavigatorKind, str] = {"planner": "the planner", "bug": "the tangent bug (no map)"}
PLANNER_WORDS: dict[str, str] = {"astar": "A*", "floodfill": "flood fill"}  # for people, not the config


class NavigationRunner:
    """Starts, steps, pauses and ends navigations; remembers the goal and the outcome."""

    def __init__(self, config: BrainConfig, planner: PlanService, say: Callable[[str], None]) -> None:
        self.config = config
        self.planner = planner
        self.say = say
        self.planning = config.planning
        self.navigator: NavigatorKind = config.navigator
        self.goal: Point | None = None
        self.navigation: Navigator | None = None
        self.kind: NavigatorKind = self.navigator  # of the navigation running (or that ran last)
        self.outcome: Outcome | None = None  # how the last navigation ended
        self.started: float | None = None
        self.paused = ""  # why the navigation is paused ("" when it is not)

    # ---- choices ----

    def cycle_navigator(self) -> Result:
        self.navigator = NAVIGATORS[(NAVIGATORS.index(self.navigator) + 1) % len(NAVIGATORS)]
        self.say(f"navigator: {NAVIGATOR_WORDS[self.navigator]} (g and n go with it; p always plans)")
        return Result.ok(self.navigator)

    def cycle_planner(self) -> Result:
        name: PlannerName = PLANNERS[(PLANNERS.index(self.planning.planner) + 1) % len(PLANNERS)]  # type: ignore[assignment]
        self.planning = replace(self.planning, planner=name)
        self.say(f"planner: {PLANNER_WORDS.get(name, name)}")
        return Result.ok(name)

    # ---- life cycle ----

    def begin(self, goals: list[Point], kind: NavigatorKind, grid: OccupancyGrid, pose: Pose, now: float) -> Result:
        """Start a navigation through ``goals`` (the last one is the goal)."""
        navigation: Navigator  # a navigation already running is replaced only once this one starts
        if kind == "bug":
            navigation = BugNavigation(goals[-1], self.config.bug)
            message = "going: tangent bug, no map"
        else:
            config = self.config
            planner = Navigation(goals, self.planning, config.regulator, config.bug, config.recovery,
                                 replan=config.replan, planner=self.planner)
            planner.plan_leg(grid, pose)
            if planner.finished:  # the plan came back at once, without a path
                self.outcome = Outcome(False, f"no path: {planner.failure}", kind)
                self.say(self.outcome.reason)
                return Result.refused(Refusal.NO_PATH, self.outcome.reason)
            navigation = planner
            message = _going(planner, len(goals))
        self.end("navigation replaced by a new goal")  # its outcome is kept, as for any end
        self.navigation = navigation
        self.kind = kind
        self.started = now
        self.paused = ""
        self.say(message)
        return Result.ok(message)

    def end(self, message: str, reached: bool = False) -> None:
        navigation = self.navigation
        if navigation is None:
            return
        self.navigation = None
        self.outcome = Outcome(reached, message, self.kind, navigation.replans, navigation.time_in_states())
        self.paused = ""
        self.say(message)

    # ---- driving ----

    def step(self, grid: OccupancyGrid, pose: Pose, now: float, dt: float, last: Velocity) -> Velocity:
        """The navigation's velocity for this feedback (``last`` again on a repeated
        timestamp); ends the navigation when it finished."""
        navigation = self.navigation
        assert navigation is not None
        if self.paused:
            return ZERO
        if dt <= 0.0:
            return last
        v, w = navigation.step(grid, pose, now, dt)
        if navigation.finished:
            if navigation.reached:
                goal = navigation.goal
                self.end(arrival_text(goal, moved_end(goal, navigation.path)), reached=True)
            elif isinstance(navigation, Navigation) and not navigation.ever_planned:
                self.end(f"no path: {navigation.failure}")
            else:
                self.end(f"gave up: {navigation.failure}")
            return ZERO
        regulator = self.config.regulator
        return _clamp(v, regulator.max_speed), _clamp(w, regulator.max_turn)

    def on_scan(self, grid: OccupancyGrid, pose: Pose, scan: Scan) -> None:
        if self.navigation is not None:
            self.navigation.on_scan(grid, pose, scan)

    def on_blocked(self, reason: str) -> None:
        if self.navigation is not None:
            self.navigation.on_blocked(reason)

    def watch_lidar(self, scan_age_s: float | None, seeing_age_s: float | None) -> None:
        """Pause while no scan came, or none held ranges, for ``scan_timeout_s`` (a lidar
        that sends empty scans is as blind as a silent one); go on when they return."""
        if self.navigation is None:
            return
        timeout = self.config.scan_timeout_s
        if scan_age_s is None or scan_age_s > timeout:
            why = "no scans from the lidar"
        elif seeing_age_s is None or seeing_age_s > timeout:
            why = "the lidar's scans hold no ranges"
        else:
            why = ""
        if why and not self.paused:
            self.paused = why
            self.say(f"navigation paused: {why}")
        elif not why and self.paused:
            self.paused = ""
            self.navigation.resume()
            self.say("navigation resumed: scans are back")

    # ---- faces ----

    def status(self, now: float, pose: Pose) -> NavStatus:
        navigation = self.navigation
        goal = self.goal
        distance = math.hypot(goal[0] - pose.x, goal[1] - pose.y) if goal is not None else None
        if navigation is None:
            return NavStatus(IDLE, self.navigator, self.planning.planner, goal=goal, goal_distance_m=distance,
                             last=self.outcome, chosen=self.navigator)
        goals = navigation.goals
        return NavStatus(
            progress=navigation.progress(), navigator=self.kind, planner=self.planning.planner,
            paused_because=self.paused, goal=goal, goal_distance_m=distance, path=navigation.path,
            tour=tuple(goals) if len(goals) > 1 else (), replans=navigation.replans,
            elapsed_s=now - self.started if self.started is not None else 0.0, last=self.outcome,
            chosen=self.navigator)


def _going(navigation: Navigation, legs: int) -> str:
    """What a planner navigation says when it starts (its plan may still be on the way)."""
    result = navigation.last_plan
    tour = f", tour of {legs}" if legs > 1 else ""
    if navigation.planning or result is None:
        return f"going: planning{tour}"
    if result.reached:
        return f"going: {result.length_m:.2f} m, {len(result.waypoints)} waypoints{tour}"
    return f"no path on the map ({result.reason}): tangent bug"


def _clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))
