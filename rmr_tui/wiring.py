"""Assembly: build a running system (transport, link, session) for the faces to use.

The UI receives a ready session from here and never imports ``sims``; the headless runner
imports only what it reports on (the noise presets, the default world).
"""

from __future__ import annotations

import asyncio
import contextlib
from dataclasses import dataclass, replace
from pathlib import Path

from rmr_algos.grid import OccupancyGrid
from rmr_algos.localisation import MapLocaliser
from rmr_algos.odometry import Pose
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.plan_service import InlinePlanner, PlanService, ThreadPlanner
from rmr_tui.brain.session import Session
from rmr_tui.clock import Clock, MonotonicClock, VirtualClock
from rmr_tui.link.inproc import InProcessTransport
from rmr_tui.link.replay import ReplayTransport
from rmr_tui.link.robot_link import RobotLink
from rmr_tui.link.transport import Transport
from rmr_tui.link.udp import BASE_LOCAL_PORT, BASE_REMOTE_PORT, LIDAR_LOCAL_PORT, LIDAR_REMOTE_PORT, open_udp
from sims.noise import PRESETS, NoiseConfig
from sims.persona import PersonaName
from sims.simulator import Simulator
from sims.world import DEFAULT_WORLD, SimWorld, load_sim_world

TICK_PERIOD_S = 0.02  # the session's timer tick: link-loss, dead-man and resubscribe checks
TIME_EPS_S = 1e-12  # float noise in sums of virtual time


@dataclass(frozen=True)
class UdpPorts:
    """Where the robot listens and where we bind (the protocol's defaults: docs/protocol.md)."""

    base_remote: int = BASE_REMOTE_PORT
    lidar_remote: int = LIDAR_REMOTE_PORT
    base_local: int = BASE_LOCAL_PORT
    lidar_local: int = LIDAR_LOCAL_PORT


@dataclass
class System:
    """A session wired to a transport, with the loops that keep it running."""

    session: Session
    link: RobotLink
    transport: Transport
    clock: Clock
    sim: Simulator | None = None
    _next_tick: float | None = None  # virtual time of the session's next tick

    async def run(self) -> None:
        """Pump the transport (in-process only) and tick the session until cancelled."""
        pump = None
        if isinstance(self.transport, InProcessTransport):
            pump = asyncio.ensure_future(self.transport.run_realtime(self.clock))
        try:
            while True:
                self.session.tick()
                await asyncio.sleep(TICK_PERIOD_S)
        finally:
            if pump is not None:
                pump.cancel()
                with contextlib.suppress(asyncio.CancelledError):
                    await pump

    def step_virtual(self, seconds: float) -> None:
        """Advance a virtual-clock, in-process system by ``seconds``, deterministically.

        Time jumps from one event to the next (a datagram from the simulator, a command
        arriving at it), so datagrams reach the brain at the moment they are due and nothing
        is spent on the time in between. The session's tick rides on those events when one
        is due; only in a silence (a lost link) does time stop for a tick alone.
        """
        if not isinstance(self.clock, VirtualClock) or not isinstance(self.transport, InProcessTransport):
            raise TypeError("step_virtual needs a VirtualClock and the in-process transport")
        assert self.sim is not None
        end = self.clock.now() + seconds
        if self._next_tick is None:
            self._next_tick = self.clock.now()
        while True:
            now = self.clock.now()
            if self._next_tick <= now + TIME_EPS_S:
                self.session.tick()
                self._next_tick = max(self._next_tick + TICK_PERIOD_S, now)
            if now >= end - TIME_EPS_S:
                return
            event = self.sim.next_event_time()
            silence_tick = self._next_tick + TICK_PERIOD_S  # a tick waits for an event this long at most
            then = min(t for t in (event, silence_tick, end) if t is not None)
            self.clock.set(max(then, now))
            self.transport.pump(self.clock.now())


def simulated_system(
    world: SimWorld | Path | str = DEFAULT_WORLD,
    start: Pose = Pose(0.5, 0.5, 0.0),
    config: BrainConfig = BrainConfig(),
    clock: Clock | None = None,
    seed: int = 0,
    grid: OccupancyGrid | None = None,
    localiser: MapLocaliser | None = None,
    noise: NoiseConfig = PRESETS["none"],
    persona: PersonaName = "robot",
) -> System:
    """The built-in simulator behind the in-process transport; virtual time by default;
    ``persona`` "course" makes it behave as the course's own simulator does.

    The session's odometry starts at the simulator's start pose, so the brain's world frame
    is the world file's frame. ``world`` is a world, or any map file (``load_sim_world``).
    """
    clock = clock if clock is not None else VirtualClock()
    config = replace(config, start=start)
    if isinstance(world, (str, Path)):
        world = load_sim_world(world)
    sim = Simulator(world, start=start, seed=seed, start_time=clock.now(), noise=noise, persona=persona)
    transport = InProcessTransport(sim)
    return _assemble(transport, clock, config, sim, grid, localiser)


async def udp_system(
    robot_ip: str,
    ports: UdpPorts = UdpPorts(),
    config: BrainConfig = BrainConfig(),
    clock: Clock | None = None,
    grid: OccupancyGrid | None = None,
    localiser: MapLocaliser | None = None,
) -> System:
    """A robot (or any simulator) over UDP, in real time. Raises LinkError on bad ports."""
    clock = clock if clock is not None else MonotonicClock()
    transport = await open_udp(
        robot_ip,
        base_remote_port=ports.base_remote,
        lidar_remote_port=ports.lidar_remote,
        base_local_port=ports.base_local,
        lidar_local_port=ports.lidar_local,
    )
    return _assemble(transport, clock, config, None, grid, localiser)


def replay_system(source: str, config: BrainConfig = BrainConfig(), start_s: float = 0.0) -> System:
    """A session fed from a recording (``rmr_tui.headless.replay``) on a virtual clock set to
    each datagram's recorded time; what it sends goes nowhere."""
    clock = VirtualClock(start_s)
    return _assemble(ReplayTransport(source), clock, config, None, None, None)


def _assemble(
    transport: Transport,
    clock: Clock,
    config: BrainConfig,
    sim: Simulator | None,
    grid: OccupancyGrid | None,
    localiser: MapLocaliser | None,
) -> System:
    link = RobotLink(transport, clock, arc_formula=config.arc_formula)  # it attaches itself
    # Virtual time plans inline (exactly repeatable); real time on a worker thread, off the
    # event loop that carries the link.
    planner: PlanService = InlinePlanner() if isinstance(clock, VirtualClock) else ThreadPlanner()
    session = Session(link, clock, config, grid, localiser, planner)
    return System(session=session, link=link, transport=transport, clock=clock, sim=sim)
