"""Going to a goal: the planner navigator (plan, follow, replan, recover) and the bug.

The planner navigator plans on the map's cost field, follows the waypoints with the position
regulator (slower where the plan's distance field says the robot is close to a wall), and
after every mapped scan checks that the rest of its path keeps the lethal clearance: an obstacle
the map did not have makes it plan again from where it is. With no path on the map (a
wrong map, a closed door) it falls back to the tangent bug, which needs no map. When it
makes no progress for a while it backs off and plans again; it gives up after a few tries.

A tour is a list of goals visited in turn, each leg planned when it starts, so the map built
on the way is used for the next leg (the seed's mapping run through a list of points).
"""

from __future__ import annotations

import math
from typing import Literal

from rmr_algos.bug import BugConfig
from rmr_algos.collision import StripWatch
from rmr_algos.grid import OccupancyGrid
from rmr_algos.odometry import Pose
from rmr_algos.planning import MAP_MAY_BE_WRONG, PlanConfig, PlanResult
from rmr_algos.regulator_config import RegulatorConfig
from rmr_tui.brain.bug_navigation import BugNavigation, Navigator
from rmr_tui.brain.interface import NavigatorKind, NavPhase, NavProgress, Point
from rmr_tui.brain.leg_drive import LegDrive
from rmr_tui.brain.phase_clock import PhaseClock
from rmr_tui.brain.plan_service import InlinePlanner, PlanRequests, PlanService
from rmr_tui.brain.recovery import BackOff, ProgressWatch, RecoveryConfig
from rmr_tui.link.lidar import Scan

__all__ = ["BugNavigation", "Navigation", "Navigator", "NavigatorKind", "NAVIGATORS", "Point", "RecoveryConfig"]

NAVIGATORS: tuple[NavigatorKind, ...] = ("planner", "bug")


class Navigation:
    """The planner navigator over a goal or a tour of goals."""

    def __init__(
        self,
        goals: list[Point],
        plan_config: PlanConfig,
        regulator: RegulatorConfig,
        bug: BugConfig | None = None,
        recovery: RecoveryConfig = RecoveryConfig(),
        replan: bool = True,
        planner: PlanService | None = None,
    ) -> None:
        """``planner`` computes the plans (inline by default; a worker thread in real time,
        when a replan's result arrives some steps later and the old path is followed until then)."""
        if not goals:
            raise ValueError("a navigation needs at least one goal")
        self.goals = list(goals)
        self.plan_config = plan_config
        self.regulator = regulator
        self.bug_config = bug if bug is not None else BugConfig(max_speed=regulator.max_speed)
        self.recovery = recovery
        self.replan_enabled = replan
        self.leg_index = 0
        self._plans = PlanRequests(planner if planner is not None else InlinePlanner())
        self.last_plan: PlanResult | None = None
        self.ever_planned = False  # a path was found at least once (else a failure is "no path")
        self.replans = 0
        self.failure = ""
        self._leg: LegDrive | None = None
        self._fallback: BugNavigation | None = None
        self._back_off = BackOff(recovery)
        self._progress = ProgressWatch(recovery)
        self._strip = StripWatch(self.bug_config.lidar, plan_config.robot_radius)  # hits ahead, map or not
        self._was_blocked = False
        self._clock = PhaseClock()
        self._scans = 0
        self._outcome: Literal["", "reached", "failed"] = ""

    # ---- what the session reads ----

    @property
    def recoveries(self) -> int:
        """Back-offs made so far."""
        return self._back_off.count

    @property
    def finished(self) -> bool:
        return self._outcome != ""

    @property
    def reached(self) -> bool:
        return self._outcome == "reached"

    @property
    def goal(self) -> Point:
        return self.goals[min(self.leg_index, len(self.goals) - 1)]

    @property
    def path(self) -> tuple[Point, ...]:
        if self._fallback is not None or self.last_plan is None:
            return ()
        return self.last_plan.waypoints

    def time_in_states(self) -> dict[str, float]:
        """Seconds per phase ("follow path", "back off", "bug") and, once the bug has driven,
        per bug state too."""
        return self._clock.as_dict(self._fallback)

    # ---- planning ----

    @property
    def planning(self) -> bool:
        """A plan has been asked for and its result has not arrived yet."""
        return self._plans.awaited

    def plan_leg(self, grid: OccupancyGrid, pose: Pose) -> None:
        """Ask for a plan of the current leg from ``pose`` (see ``_planned``)."""
        self._plans.ask(grid, (pose.x, pose.y), self.goal, self.plan_config, self._planned)

    def _planned(self, result: PlanResult) -> None:
        """The newest plan arrived: follow it; without a path fall back to the bug or fail.
        One that comes after the end is dropped."""
        if self.finished:
            return
        self.last_plan = result
        self._progress.reset()
        if result.reached:
            self.ever_planned = True
            self._leg = LegDrive(result, self.plan_config, self.regulator, self.recovery, self._strip)
            return
        self._leg = None
        if self.recovery.fallback_to_bug and result.failure in MAP_MAY_BE_WRONG:
            self._fallback = BugNavigation(self.goal, self.bug_config)
        else:
            self._fail(result.reason)

    def on_scan(self, grid: OccupancyGrid, pose: Pose, scan: Scan) -> None:
        """After a mapped scan: plan again if the rest of the path is no longer clear."""
        self._strip.see(pose, scan.angles, scan.ranges, scan.valid)
        if self._fallback is not None:
            self._fallback.on_scan(grid, pose, scan)
            return
        leg = self._leg
        if leg is None or not self.replan_enabled or self._back_off.active or self.planning:
            return
        self._scans += 1
        if self._scans % self.recovery.check_every_scans:
            return
        if not leg.ahead_clear(grid, pose):
            self.replans += 1
            self.plan_leg(grid, pose)

    # ---- control ----

    def step(self, grid: OccupancyGrid, pose: Pose, t: float, dt: float) -> tuple[float, float]:
        """One control step; plans the next leg when the last one arrived."""
        if self.finished:
            return 0.0, 0.0
        self._clock.add(self._phase(), dt)
        if self._fallback is not None:
            return self._fallback_step(grid, pose, t, dt)
        if self._back_off.active:
            return self._back_off_step(grid, pose, t)
        if self._leg is None:
            if not self.planning:
                self.plan_leg(grid, pose)
            if self._leg is None:
                return 0.0, 0.0
        if self._back_off.pending:
            return self._start_back_off(t, self._back_off.pending)
        if self._progress.stuck(self._remaining_m(pose), t):
            return self._start_back_off(t)
        blocked = self._leg.blocked(pose)
        if blocked and not self._was_blocked and self.replan_enabled and not self.planning:
            self.replans += 1  # what blocks may be in the map by now; if not, the robot waits
            self.plan_leg(grid, pose)
        self._was_blocked = blocked
        if self._leg is None:
            return 0.0, 0.0
        command = self._leg.step(pose, dt, blocked)
        if not command.done:
            return command.v, command.omega
        self._leg_done(t)
        return 0.0, 0.0

    def _leg_done(self, t: float) -> None:
        self.leg_index += 1
        self._leg = None
        self._end_fallback()
        self._progress.reset()
        if self.leg_index >= len(self.goals):
            self._outcome = "reached"

    def _fallback_step(self, grid: OccupancyGrid, pose: Pose, t: float, dt: float) -> tuple[float, float]:
        fallback = self._fallback
        assert fallback is not None
        v, w = fallback.step(grid, pose, t, dt)
        if fallback.reached:
            self._leg_done(t)
            return 0.0, 0.0
        if fallback.finished:
            self._fail(f"no path on the map, and the bug gave up: {fallback.failure}")
        return v, w

    # ---- stuck and recovery ----

    def on_blocked(self, reason: str) -> None:
        """Blocked wheels are treated like a bump: back off and plan again; blocked while
        backing off (or once the back-offs are used up) it gives up with that reason."""
        if self.finished:
            return
        if self._fallback is not None or self._back_off.active:
            self._fail(reason)
            return
        self._back_off.pending = reason

    def resume(self) -> None:
        self._progress.reset()

    def _remaining_m(self, pose: Pose) -> float:
        if self._leg is None:
            return math.hypot(self.goal[0] - pose.x, self.goal[1] - pose.y)
        return self._leg.remaining_m(pose, self.goal)

    def _start_back_off(self, t: float, why: str = "") -> tuple[float, float]:
        if not self._back_off.start(t):
            self._fail(why or f"stuck: no progress after {self.recoveries} back-offs")
            return 0.0, 0.0
        return self._back_off.command()

    def _back_off_step(self, grid: OccupancyGrid, pose: Pose, t: float) -> tuple[float, float]:
        if not self._back_off.over(t):
            return self._back_off.command()
        self.replans += 1
        self._leg = None  # the old path got us stuck: wait for the new one
        self.plan_leg(grid, pose)
        return 0.0, 0.0

    def _phase(self) -> str:
        """The coarse state that ``time_in_states`` counts (the bug counts its own)."""
        if self._fallback is not None:
            return "bug"
        if self._back_off.active:
            return "back off"
        return "follow path"

    def _fail(self, reason: str) -> None:
        self._outcome = "failed"
        self.failure = reason
        self._leg = None
        self._end_fallback()

    def _end_fallback(self) -> None:
        if self._fallback is not None:
            self._clock.fallback_ended(self._fallback)
        self._fallback = None

    def progress(self) -> NavProgress:
        """The phase and its counts, read off the navigator's own fields."""
        if self._outcome:
            return NavProgress(NavPhase.REACHED if self.reached else NavPhase.FAILED)
        legs = len(self.goals) if len(self.goals) > 1 else 0
        leg = self.leg_index + 1 if legs else 0
        if self._fallback is not None:
            return NavProgress(NavPhase.BUG, leg=leg, legs=legs, bug_state=self._fallback.bug.state.value)
        if self._back_off.active:
            return NavProgress(NavPhase.BACKING_OFF, leg=leg, legs=legs, back_off=self.recoveries,
                               back_offs=self.recovery.max_recoveries)
        if self._leg is None:
            return NavProgress(NavPhase.PLANNING, leg=leg, legs=legs)
        follower = self._leg.follower
        return NavProgress(NavPhase.FOLLOWING, waypoint=follower.index + 1, waypoints=len(follower.waypoints),
                           leg=leg, legs=legs)
