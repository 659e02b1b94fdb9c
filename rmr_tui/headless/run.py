"""`rmr-tui run`: go to a goal (or tour a list of points) with no screen, and report.

On the built-in simulator the run is in virtual time, so it is exact, repeatable and much
faster than real time, and it is scored on the simulator's true pose as well as on the
robot's estimate. On a robot (``--robot IP``) it runs in real time over UDP: it waits until
both streams answer (or gives up with ``NoAnswer``), then plans, then drives; a stop signal
sends the robot its stops at once and ends the run with ``Interrupted``.
"""

from __future__ import annotations

import asyncio
import json
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rmr_algos.grid import OccupancyGrid
from rmr_algos.localisation import MapLocaliser
from rmr_algos.odometry import Pose
from rmr_algos.planning import warm_up
from rmr_tui.brain.arrival import arrival_text
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.interface import Result
from rmr_tui.brain.known_map import load_known_map
from rmr_tui.brain.navigation import Point
from rmr_tui.brain.snapshot import SessionSnapshot
from rmr_tui.clock import MonotonicClock, VirtualClock
from rmr_tui.exits import EXIT_DEADLINE_S, RUN_STOP_SIGNALS, Interrupted, arm_watchdog, install_stop_signals
from rmr_tui.headless.arrival import PathEnd
from rmr_tui.headless.errors import BrainFault, NoAnswer
from rmr_tui.headless.stopping import STOP_CONFIRM_S, UNCONFIRMED_STOP, wait_for_stop
from rmr_tui.link.udp import UdpTransport
from rmr_tui.text import nav_state_text
from rmr_tui.wiring import System, UdpPorts, simulated_system, udp_system
from sims.noise import preset
from sims.persona import PersonaName
from sims.world import DEFAULT_WORLD
from sims.world import warm_up as warm_up_simulator

if TYPE_CHECKING:
    from rmr_tui.record.recorder import Recorder

Progress = Callable[[SessionSnapshot], None]  # told every look at the session (run's live line)
SETTLE_S = 0.5  # feedback flows and the odometry zeroes before the run starts
STEP_S = 0.05  # how often the headless loop looks at the session
DEFAULT_TIMEOUT_S = 120.0
DEFAULT_CONNECT_TIMEOUT_S = 5.0  # a robot that answers nothing for this long is not there


@dataclass(frozen=True)
class RunPlan:
    """What to do: one goal or a tour, on which map, from where, for how long."""

    goals: tuple[Point, ...]
    start: Pose
    map_path: Path | None = None
    world_path: Path = DEFAULT_WORLD
    timeout_s: float = DEFAULT_TIMEOUT_S
    save_map: Path | None = None
    seed: int = 0
    noise: str = "none"  # the simulator's noise preset
    connect_timeout_s: float = DEFAULT_CONNECT_TIMEOUT_S
    persona: PersonaName = "robot"  # who the built-in simulator pretends to be (sims.persona)
    record: Path | None = None  # a new directory: the run recorded there as a ROS 2 bag

    @property
    def is_tour(self) -> bool:
        return len(self.goals) > 1 or self.save_map is not None


@dataclass
class RunReport:
    """The JSON report; ``true_pose`` and ``error_m`` only on the simulator."""

    reached: bool
    time_s: float
    final_pose: list[float]
    path_length_m: float
    collisions: int
    replans: int
    reason: str
    planner: str
    navigator: str
    goal: list[float]
    states: dict[str, float] = field(default_factory=dict)
    true_pose: list[float] | None = None
    error_m: float | None = None
    estimate_error_m: float = 0.0
    map_saved: list[str] = field(default_factory=list)
    map_not_saved: str = ""  # why --save-map failed (the run then exits 1)
    blocked: int = 0  # how often the wheels stood still under a motion command
    stop_confirmed: bool = True  # the robot was seen standing still after the last stops
    arc_formula: dict[str, str | None] = field(default_factory=dict)  # formula and why
    link: dict[str, int] = field(default_factory=dict)  # bad (implausible among them) and foreign datagrams
    goal_moved_to: list[float] | None = None  # where the plan ended instead of the goal (see headless.arrival)
    recorded: str | None = None  # the bag's directory
    recording_failed: str = ""  # why the recording stopped early (the run went on)

    def to_json(self) -> str:
        return json.dumps({k: v for k, v in asdict(self).items() if v is not None})

    def to_text(self) -> str:
        lines = [
            f"{'reached' if self.reached else 'NOT reached'}: {self.reason}",
            f"time {self.time_s:.2f} s, driven {self.path_length_m:.2f} m, collisions {self.collisions}, "
            f"blocked {self.blocked}, planner {self.planner}",
            f"estimate ({self.final_pose[0]:.3f}, {self.final_pose[1]:.3f}, {self.final_pose[2]:.1f} deg), "
            f"{100 * self.estimate_error_m:.1f} cm from the goal",
        ]
        if self.true_pose is not None and self.error_m is not None:
            lines.append(f"true     ({self.true_pose[0]:.3f}, {self.true_pose[1]:.3f}, {self.true_pose[2]:.1f} deg), "
                         f"{100 * self.error_m:.1f} cm from the goal")
        if self.map_saved:
            lines.append("map saved: " + ", ".join(self.map_saved))
        if self.map_not_saved:
            lines.append(self.map_not_saved)
        if self.recorded is not None:
            lines.append(self.recording_failed or f"recorded: {self.recorded}")
        return "\n".join(lines)


def given_map(plan: RunPlan, config: BrainConfig) -> tuple[OccupancyGrid | None, MapLocaliser | None]:
    """The map the robot is given (may be incomplete) and a localiser against it; (None,
    None) to start with an empty map and pure odometry."""
    if plan.map_path is None:
        return None, None
    known = load_known_map(plan.map_path, config.map_resolution_m)
    return known.grid, MapLocaliser(known.field, config.localiser) if config.localise else None


def run_simulated(plan: RunPlan, config: BrainConfig, progress: Progress | None = None) -> RunReport:
    """The whole run on the built-in simulator in virtual time."""
    grid, localiser = given_map(plan, config)
    system = simulated_system(plan.world_path, plan.start, config, seed=plan.seed, grid=grid,
                              localiser=localiser, noise=preset(plan.noise), persona=plan.persona)
    recorder = start_recording(system, plan, config)
    try:
        system.session.start()
        system.step_virtual(SETTLE_S)
        started = system.clock.now()
        distance0 = system.session.snapshot().distance_m
        refused = _begin(system, plan)
        seen = PathEnd()
        while _going(system, started, plan, seen, progress):
            system.step_virtual(STEP_S)
        report = _finish(system, plan, started, distance0, refused, seen)
    finally:
        if recorder is not None:
            recorder.stop()  # a fault too ends the bag whole (BrainFault goes on up)
    return _recorded(report, recorder)


def start_recording(system: System, plan: RunPlan, config: BrainConfig) -> Recorder | None:
    """The run's recorder, before anything goes on the wire (BagError when its directory
    cannot be a new bag: nothing has moved yet)."""
    if plan.record is None:
        return None
    from rmr_tui.record.recorder import Recorder  # the MCAP writer only for a run that records

    sim = system.sim
    truth = (lambda: sim.true_pose) if sim is not None else None
    return Recorder(plan.record, system.session, system.link, system.clock, config.lidar, true_pose=truth)


def _recorded(report: RunReport, recorder: Recorder | None) -> RunReport:
    """The bag closed (whole) and said in the report."""
    if recorder is not None:
        recorder.stop()
        report.recorded = str(recorder.directory)
        report.recording_failed = recorder.failed
    return report


async def run_on_robot(plan: RunPlan, config: BrainConfig, robot_ip: str, ports: UdpPorts,
                       progress: Progress | None = None) -> RunReport:
    """The same run on a robot (or any simulator) over UDP in real time. The map, the
    localiser's field and the planner's kernels are ready before the link opens: nothing
    slow may run while the robot is being driven."""
    grid, localiser = given_map(plan, config)
    warm_up()
    system = await udp_system(robot_ip, ports, config, MonotonicClock(), grid=grid, localiser=localiser)
    return await _run_live(system, plan, config, progress)


async def run_realtime(plan: RunPlan, config: BrainConfig, progress: Progress | None = None) -> RunReport:
    """The run on the built-in simulator, in real time (to watch it, or to time it)."""
    grid, localiser = given_map(plan, config)
    warm_up()
    warm_up_simulator()
    system = simulated_system(plan.world_path, plan.start, config, MonotonicClock(), seed=plan.seed, grid=grid,
                              localiser=localiser, noise=preset(plan.noise), persona=plan.persona)
    return await _run_live(system, plan, config, progress)


async def _run_live(system: System, plan: RunPlan, config: BrainConfig,
                    progress: Progress | None = None) -> RunReport:
    """Connect, drive, report; a stop signal stops the robot at once and raises Interrupted."""
    try:
        recorder = start_recording(system, plan, config)
    except OSError:  # BagError: the directory cannot be a new bag
        system.transport.close()
        raise
    runner = asyncio.ensure_future(system.run())
    main = asyncio.current_task()
    signalled: list[int] = []

    def on_signal(signum: int) -> None:
        signalled.append(signum)
        system.session.shutdown()  # the stops go out now, before anything can block
        arm_watchdog(EXIT_DEADLINE_S)
        if main is not None:
            main.cancel()

    remove_signals = install_stop_signals(on_signal, RUN_STOP_SIGNALS)
    report: RunReport | None = None
    try:
        system.session.start()
        await _connect(system, plan.connect_timeout_s)
        await asyncio.sleep(SETTLE_S)
        started = system.clock.now()
        distance0 = system.session.snapshot().distance_m
        refused = _begin(system, plan)
        seen = PathEnd()
        while _going(system, started, plan, seen, progress):
            await asyncio.sleep(STEP_S)
        report = _finish(system, plan, started, distance0, refused, seen)
    except asyncio.CancelledError:
        if not signalled:
            raise
    finally:
        system.session.shutdown()
        confirmed = await wait_for_stop(system, STOP_CONFIRM_S)
        if recorder is not None:
            recorder.stop()  # the bag whole, with the stops and the robot seen still
        remove_signals()
        runner.cancel()
        await asyncio.gather(runner, return_exceptions=True)
        system.transport.close()
    if signalled:
        raise Interrupted(signalled[0], confirmed)
    assert report is not None
    _recorded(report, recorder)
    report.stop_confirmed = confirmed
    if not confirmed:
        report.reason += f"; {UNCONFIRMED_STOP}"
    return report


async def _connect(system: System, timeout_s: float) -> None:
    """Wait until both streams answer and the arc formula is known. Meanwhile the session
    hails the base with stops and the link re-subscribes the lidar, so a lost greeting or
    a robot switched on late is picked up. NoAnswer after ``timeout_s``."""
    deadline = system.clock.now() + timeout_s
    while True:
        link = system.session.snapshot().link
        if link.alive and link.lidar_alive and link.arc.formula is not None:
            return
        if system.clock.now() >= deadline:
            raise _no_answer(system, timeout_s)
        await asyncio.sleep(STEP_S)


def _no_answer(system: System, timeout_s: float) -> NoAnswer:
    """What did not answer, on which ports, and what to check: one line."""
    link = system.session.snapshot().link
    silent = [f"{address} ({stream})" for stream, address, alive in
              (("base", link.base_address, link.alive), ("lidar", link.lidar_address, link.lidar_alive))
              if not alive]
    if not silent:
        return NoAnswer(f"no answer from {link.base_address} (its arc formula) within {timeout_s:g} s")
    listened = ""
    if isinstance(system.transport, UdpTransport):
        base, lidar = system.transport.local_ports()
        listened = f", listening on UDP {base} (base) and {lidar} (lidar)"
    robot = link.base_address.rsplit(":", 1)[0]
    return NoAnswer(f"no answer from {' and '.join(silent)} within {timeout_s:g} s{listened}: check that the robot "
                    f"and its bridge are on, that {robot} is its address and its ports are these (--base-port, "
                    f"--lidar-port), and that no firewall drops UDP; rmr-tui probe --robot {robot} tests the link")


def _begin(system: System, plan: RunPlan) -> Result | None:
    """Start the navigation; the refusal when it would not start (None when it did)."""
    session = system.session
    if plan.is_tour:
        result = session.start_tour(list(plan.goals))
    else:
        result = session.set_goal(*plan.goals[0])
        if result:
            result = session.navigate()
    return None if result else result


def _going(system: System, started: float, plan: RunPlan, seen: PathEnd, progress: Progress | None) -> bool:
    """Whether the navigation still runs within the time (noting its path's end in
    ``seen`` and telling ``progress``); BrainFault if the brain failed."""
    snap = system.session.snapshot()
    if snap.fault:
        raise BrainFault(f"internal error: {snap.fault}; stops were sent")
    seen.see(snap.nav)
    if progress is not None:
        progress(snap)
    return snap.nav.running and system.clock.now() - started < plan.timeout_s


def _finish(system: System, plan: RunPlan, started: float, distance0: float,
            refused: Result | None = None, seen: PathEnd | None = None) -> RunReport:
    session = system.session
    running = session.snapshot().nav
    if running.running:
        session.cancel()
    outcome = session.snapshot().nav.last
    session.shutdown()
    if system.sim is not None and isinstance(system.clock, VirtualClock):
        system.step_virtual(STEP_S)  # the stop reaches the simulator and the robot settles
    snap = session.snapshot()
    reached, reason = (outcome.reached, outcome.reason) if outcome is not None else (False, "did not start")
    if refused is not None:
        reached, reason = False, f"did not start: {refused.message}"
    if running.running:
        reached, reason = False, f"timeout after {plan.timeout_s:g} s ({nav_state_text(running)})"
    goal, pose, view = plan.goals[-1], snap.pose, snap.link
    report = RunReport(
        reached=reached,
        time_s=round(system.clock.now() - started, 3),
        final_pose=_pose_list(pose),
        path_length_m=round(snap.distance_m - distance0, 3),
        collisions=snap.safety_stops,
        replans=outcome.replans if outcome is not None else 0,
        reason=reason,
        planner=snap.nav.planner,
        navigator=outcome.navigator if outcome is not None else snap.nav.navigator,
        states=dict(outcome.states) if outcome is not None else {},
        goal=[goal[0], goal[1]],
        estimate_error_m=round(math.hypot(pose.x - goal[0], pose.y - goal[1]), 4),
        blocked=snap.blocked_events,
        arc_formula={"formula": view.arc.formula, "reason": view.arc.reason},
        link={"bad": view.base.bad + view.lidar.bad, "implausible": view.implausible,
              "foreign": view.base.foreign + view.lidar.foreign},
    )
    moved_to = seen.moved_goal(goal) if seen is not None and reached else None
    if moved_to is not None:
        report.reason = arrival_text(goal, moved_to)
        report.goal_moved_to = [round(moved_to[0], 4), round(moved_to[1], 4)]
    if system.sim is not None:
        true = system.sim.true_pose
        report.true_pose = _pose_list(true)
        report.error_m = round(math.hypot(true.x - goal[0], true.y - goal[1]), 4)
    if plan.save_map is not None:
        saved = session.save_map(plan.save_map)
        if saved:
            report.map_saved = [str(p) for p in saved.paths]
        else:
            report.map_not_saved = saved.message
    return report


def _pose_list(pose: Pose) -> list[Any]:
    return [round(pose.x, 4), round(pose.y, 4), round(math.degrees(pose.theta), 2)]
