"""``rmr-tui replay DIR --headless``: a recording's datagrams through today's brain.

The very bytes that came from the robot (``/rmr/datagrams``, direction in) reach a fresh
session's link at the very moments they came (the recording session's own clock, stored with
each datagram), with the session's ticks between them as ``wiring.System.step_virtual`` gives
them; odometry, mapping and localisation run as they ran, as fast as the CPU allows. What the
brain sends goes nowhere. Replaying a bag recorded on the built-in simulator rebuilds the map
it saved, cell for cell, and its final pose. ``--odometry`` (and any later change to the
brain) shows what the same data gives another way: a student tunes mapping at home.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, replace
from itertools import chain
from pathlib import Path

from rmr_algos.odometry import Pose
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.session import Session
from rmr_tui.clock import VirtualClock
from rmr_tui.link.replay import ReplayTransport
from rmr_tui.record.bagread import BagReadError, first_pose, read_datagrams
from rmr_tui.wiring import TICK_PERIOD_S, TIME_EPS_S, replay_system

__all__ = ["ReplayReport", "replay_headless"]


@dataclass
class ReplayReport:
    """What the replay went through and where it ended."""

    duration_s: float
    datagrams: int
    feedback: int  # from the base
    scans: int  # from the lidar
    sent_nowhere: int  # what the replayed brain would have sent
    distance_m: float
    final_pose: list[float]  # x, y, heading in degrees: the estimate after the last datagram
    start: list[float]
    map_saved: list[str] = field(default_factory=list)
    map_not_saved: str = ""

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    def to_text(self) -> str:
        x, y, deg = self.final_pose
        lines = [f"replayed {self.duration_s:.1f} s: {self.feedback} feedback, {self.scans} scans, "
                 f"driven {self.distance_m:.2f} m",
                 f"final pose ({x:.3f}, {y:.3f}, {deg:.1f} deg)"]
        if self.map_saved:
            lines.append("map saved: " + ", ".join(self.map_saved))
        if self.map_not_saved:
            lines.append(self.map_not_saved)
        return "\n".join(lines)


def replay_headless(directory: Path, config: BrainConfig = BrainConfig(), save_map: Path | None = None,
                    start: Pose | None = None) -> ReplayReport:
    """Replay ``directory``; ``start`` defaults to where the recording's odometry began.
    BagReadError (one line) when it is not such a recording."""
    datagrams = read_datagrams(directory)
    first = next(datagrams, None)
    if first is None:
        raise BagReadError(f"{directory}: the recording holds no datagrams")
    if start is None:
        begun = first_pose(directory)
        start = Pose(*begun) if begun is not None else config.start
    system = replay_system(str(directory), replace(config, start=start), start_s=first.session_s)
    session, clock, transport = system.session, system.clock, system.transport
    assert isinstance(clock, VirtualClock) and isinstance(transport, ReplayTransport)
    session.start()
    counts = {"base": 0, "lidar": 0}
    total = 0
    next_tick = first.session_s
    for datagram in chain([first], datagrams):
        total += 1
        while next_tick + TICK_PERIOD_S < datagram.session_s - TIME_EPS_S:  # a silence: ticks alone
            clock.set(next_tick + TICK_PERIOD_S)
            next_tick = _tick(session, next_tick, clock.now())
        clock.set(max(datagram.session_s, clock.now()))
        if datagram.direction == "in":
            counts[datagram.stream] += 1
            transport.deliver(datagram.stream, datagram.data)
        next_tick = _tick(session, next_tick, clock.now())  # after the pump, as step_virtual
    session.shutdown()
    snap = session.snapshot()
    pose = snap.pose
    report = ReplayReport(
        duration_s=round(clock.now() - first.session_s, 3), datagrams=total, feedback=counts["base"],
        scans=counts["lidar"], sent_nowhere=transport.dropped, distance_m=round(snap.distance_m, 3),
        final_pose=[round(pose.x, 4), round(pose.y, 4), round(math.degrees(pose.theta), 2)],
        start=[round(start.x, 4), round(start.y, 4), round(math.degrees(start.theta), 2)])
    if save_map is not None:
        saved = session.save_map(save_map)
        if saved:
            report.map_saved = [str(p) for p in saved.paths]
        else:
            report.map_not_saved = saved.message
    return report


def _tick(session: Session, next_tick: float, now: float) -> float:
    """The session's tick when one is due at ``now``, as ``System.step_virtual`` gives it; the
    next one's time."""
    if next_tick <= now + TIME_EPS_S:
        session.tick()
        return max(next_tick + TICK_PERIOD_S, now)
    return next_tick
