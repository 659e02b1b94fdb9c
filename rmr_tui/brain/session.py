"""The brain's face: the operator's intents and the snapshots the faces draw.

A session is parts with one job each: the motion guard (``motion``: every command on the
wire, the ramp, the safety latch, link loss, blocked wheels), the navigation runner
(``nav_runner``: goals, navigations, outcomes), the map state (``map_state``: grid,
localiser, trail; its intents in ``map_intents``) and the driver (``driver``: what happens
when the robot speaks). Every
intent returns a ``Result`` (``interface``); ``snapshot()`` is all there is to see.
"""

from __future__ import annotations

from rmr_algos.grid import OccupancyGrid
from rmr_algos.localisation import MapLocaliser
from rmr_algos.odometry import Odometry
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.driver import Driver, Parts
from rmr_tui.brain.events import EventLog
from rmr_tui.brain.interface import NavigatorKind, Point, Refusal, Result
from rmr_tui.brain.map_intents import MapIntents, bad_points
from rmr_tui.brain.map_state import MapState
from rmr_tui.brain.motion import ZERO, MotionGuard
from rmr_tui.brain.nav_runner import NavigationRunner
from rmr_tui.brain.plan_service import InlinePlanner, PlanService
from rmr_tui.brain.snapshot import SessionSnapshot
from rmr_tui.brain.teleop import Teleop
from rmr_tui.clock import Clock
from rmr_tui.link.robot_link import RobotLink

__all__ = ["Session"]

NO_GOAL = "no goal: press g to type one, or click the map"


class Session(MapIntents):
    """Teleop, navigation and maps around one RobotLink, behind the motion guard."""

    def __init__(
        self,
        link: RobotLink,
        clock: Clock,
        config: BrainConfig,
        grid: OccupancyGrid | None = None,
        localiser: MapLocaliser | None = None,
        planner: PlanService | None = None,
    ) -> None:
        """``grid`` is the map the robot is given (mapping adds to it); ``localiser`` corrects
        the odometry's drift against that map's walls; ``planner`` computes plans (inline
        unless told otherwise: a worker thread in real time)."""
        events = EventLog(now=clock.now)
        self.parts = Parts(
            link=link, clock=clock, config=config, events=events,
            odometry=Odometry(config.odometry_mode, config.start), teleop=Teleop(config),
            guard=MotionGuard(link, clock, (config.accel_linear, config.accel_angular), events.say),
            maps=MapState(config, grid, localiser),
            nav=NavigationRunner(config, planner if planner is not None else InlinePlanner(), events.say),
        )
        self.driver = Driver(self.parts)
        self._lidar_warned = False
        link.set_listener(self.driver)

    def tick(self) -> None:
        """About 50 Hz, from the loop that runs the link (``wiring.System``)."""
        self.driver.tick()

    # ---- intents ----

    def start(self) -> None:
        """Greet the robot (a stop first) and subscribe to the lidar."""
        self.parts.guard.start()

    def shutdown(self) -> None:
        """The last stops; idempotent and never raises on a network error."""
        self.parts.teleop.stop()
        self.parts.guard.shutdown()
        self.parts.nav.planner.close()

    def drive(self, direction: str) -> Result:
        """A direction press; refused with the reason while motion may not start."""
        p = self.parts
        refused = self._refusal("press ignored")
        if refused is not None:
            return refused
        if p.nav.navigation is not None:
            p.nav.end("navigation cancelled: teleop took over")
            p.guard.ramp.reset()
        if not self._lidar_warned and not p.link.lidar_alive():
            self._lidar_warned = True
            p.events.say("driving without the lidar: nothing sees obstacles")
        p.teleop.press(direction, p.clock.now())
        return Result.ok()

    def stop(self) -> Result:
        """Stop at once (no ramp), even when idle: the stop key is the brake."""
        if not self.parts.guard.shut_down:
            self.parts.nav.end("navigation cancelled")
            self.parts.halt()
        return Result.ok()

    def cancel(self) -> Result:
        """Stop navigating (or touring) and stop the robot."""
        p = self.parts
        p.nav.end("navigation cancelled")
        if not p.guard.shut_down and (p.guard.moving or p.teleop.current != ZERO):
            p.halt()
        return Result.ok()

    def release_drive(self) -> Result:
        """The keyboard goes to typing (a prompt, the palette): a latched drive is let go,
        since its stop key is now text. Navigation carries on; it needs no keys."""
        p = self.parts
        if p.teleop.current != ZERO:
            p.teleop.stop()
            return self._say(Result.ok("drive released while typing"))
        return Result.ok()

    def faster(self) -> Result:
        self.parts.teleop.faster()
        return Result.ok()

    def slower(self) -> Result:
        self.parts.teleop.slower()
        return Result.ok()

    def toggle_teleop_mode(self) -> Result:
        """Switch latched <-> deadman; the target is zeroed and the ramp brings motion down."""
        return self._say(Result.ok(f"teleop: {self.parts.teleop.toggle_mode()} mode"))

    def note(self, message: str) -> Result:
        """A face's own news (a recording started or stopped) in the log, with the rest."""
        return self._say(Result.ok(message))

    def acknowledge(self) -> Result:
        """Release a safety stop once no bumper, cliff or wheel-drop bit is set."""
        safety = self.parts.guard.safety
        if not safety.latched:
            return self._say(Result.ok("nothing to acknowledge: c clears a safety stop (bumper, cliff, wheel drop)"))
        if safety.acknowledge():
            return self._say(Result.ok("acknowledged"))
        return self._say(Result.refused(Refusal.STILL_ACTIVE, f"still active: {safety.reason}"))

    def set_goal(self, x: float, y: float) -> Result:
        """Remember a goal (metres, map frame) without moving."""
        refused = bad_points([(x, y)], "goal")
        if refused is not None:
            return self._say(refused)
        self.parts.nav.goal = (float(x), float(y))
        return self._say(Result.ok(f"goal ({x:.2f}, {y:.2f}) set: n goes with the {self.parts.nav.navigator}, "
                                   "p plans and goes"))

    def go_to(self, x: float, y: float) -> Result:
        """Set the goal and plan and go at once."""
        refused = bad_points([(x, y)], "goal")
        if refused is not None:
            return self._say(refused)
        self.parts.nav.goal = (float(x), float(y))
        return self.plan_and_go()

    def navigate_to(self, x: float, y: float) -> Result:
        """Set the goal and go there at once with the chosen navigator (planner or bug)."""
        refused = bad_points([(x, y)], "goal")
        if refused is not None:
            return self._say(refused)
        self.parts.nav.goal = (float(x), float(y))
        return self.navigate()

    def navigate(self) -> Result:
        """Go to the goal with the chosen navigator (the planner, or the bug with no map)."""
        return self._go(self.parts.nav.navigator)

    def plan_and_go(self) -> Result:
        """Plan from the pose estimate to the goal on the current map and start following."""
        return self._go("planner")

    def start_tour(self, points: list[Point]) -> Result:
        """Drive through ``points`` in turn with mapping on (the seed's mapping run)."""
        refused = bad_points(points, "tour point")
        if refused is not None:
            return self._say(refused)
        started = self._navigate(list(points), "planner")
        if started:  # a refused tour changes nothing
            self.parts.maps.mapper.enabled = True
            self.parts.nav.goal = points[-1]
        return started

    def cycle_navigator(self) -> Result:
        return self.parts.nav.cycle_navigator()

    def cycle_planner(self) -> Result:
        return self.parts.nav.cycle_planner()

    # ---- internals ----

    def _refusal(self, what_became: str) -> Result | None:
        """Why motion may not start now (None: it may); the event says so too."""
        if self.driver.fault is not None:
            return self._say(Result.refused(Refusal.FAULT, f"internal error, motion is off: {what_became}"))
        refusal = self.parts.guard.refusal()
        if refusal is None:
            return None
        kind, reason = refusal
        return self._say(Result.refused(kind, reason if kind is Refusal.SAFETY else f"{reason}: {what_became}"))

    def _go(self, kind: NavigatorKind) -> Result:
        goal = self.parts.nav.goal
        if goal is None:
            return self._say(Result.refused(Refusal.NO_GOAL, NO_GOAL))
        return self._navigate([goal], kind)

    def _navigate(self, goals: list[Point], kind: NavigatorKind) -> Result:
        p = self.parts
        refused = self._refusal("cannot navigate")
        if refused is not None:
            return refused
        if p.link.lidar.last_time is None:
            lidar = p.link.transport.describe("lidar")
            return self._say(Result.refused(Refusal.NO_LIDAR, f"no scans from {lidar}: cannot navigate"))
        started = p.nav.begin(goals, kind, p.maps.grid, p.pose, p.clock.now())
        if started:
            p.teleop.stop()
        return started

    # ---- what the faces see ----

    def snapshot(self) -> SessionSnapshot:
        p, driver = self.parts, self.driver
        now = p.clock.now()
        guard, teleop = p.guard, p.teleop
        if p.nav.navigation is not None:
            target = guard.commanded  # the navigation's own command is the target
        else:
            target = ZERO if guard.safety.latched or teleop.expired(now) else teleop.current
        pose = p.pose
        fault = driver.fault
        return SessionSnapshot(
            time_s=now, pose=pose, commanded=guard.commanded, target=target, moving=guard.moving,
            blocked=guard.blocked_notice, teleop_mode=teleop.mode, linear_step=teleop.linear_step,
            angular_step=teleop.angular_step, safety_latched=guard.safety.latched,
            safety_reason=guard.safety.reason,
            fault=f"{type(fault).__name__}: {fault}" if fault is not None else "",
            feedback=p.link.latest_feedback, scan=p.link.latest_scan, link=p.link.view(now),
            odometry_mode=p.odometry.mode, distance_m=p.odometry.distance_m,
            safety_stops=driver.safety_stops, blocked_events=guard.wheels.events, stop_confirmed=guard.stop_confirmed,
            events=p.events.recent(), log=p.events.log(), uptime_s=p.events.uptime(),
            nav=p.nav.status(now, pose), mapping=p.maps.mapping_state(),
            grid=p.maps.grid, hits=p.maps.hits(), trail=p.maps.trail(),
        )
