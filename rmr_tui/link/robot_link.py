"""The robot link: decodes what a transport delivers and keeps the link's health.

It is the ``DatagramSink`` of a transport (UDP or in-process, it cannot tell them apart),
turns datagrams into ``Feedback`` and ``Scan`` objects for a listener (the session), keeps
per-stream counters, greets the base and subscribes to the lidar, and re-subscribes when
scans stop coming (a bridge that restarted forgets who to answer).

Feedback that decodes but cannot be true (``plausibility``) counts as bad and reaches no
one; the first few good datagrams tell which arc formula the peer drives (``peer``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from rmr_tui.clock import Clock
from rmr_tui.link.errors import CodecError
from rmr_tui.link.kobuki import Command, Feedback, decode_feedback, encode_commands, greeting
from rmr_tui.link.lidar import Scan, decode_scan
from rmr_tui.link.peer import ArcChoice, ArcDecision, PeerIdentifier
from rmr_tui.link.plausibility import FeedbackGate, Verdict
from rmr_tui.link.stats import StatsView, StreamStats
from rmr_tui.link.transport import Direction, Stream, Transport

__all__ = [
    "LinkListener", "LinkView", "RobotLink", "DatagramTap", "LIDAR_SUBSCRIBE",
    "FEEDBACK_TIMEOUT_S", "LIDAR_TIMEOUT_S", "RESUBSCRIBE_S",
]

LIDAR_SUBSCRIBE = b"\x00"
FEEDBACK_TIMEOUT_S = 0.3
LIDAR_TIMEOUT_S = 1.0
RESUBSCRIBE_S = 1.0


class LinkListener(Protocol):
    """Who hears decoded messages (the session)."""

    def on_feedback(self, fb: Feedback, t: float) -> None: ...

    def on_scan(self, scan: Scan, t: float) -> None: ...

    def on_discontinuity(self, reason: str, t: float) -> None:
        """The encoders or the gyro jumped (a restarted bridge): re-anchor, do not integrate."""
        ...


@dataclass(frozen=True)
class LinkView:
    """A frozen picture of the link for the faces."""

    base_address: str
    lidar_address: str
    base: StatsView
    lidar: StatsView
    alive: bool
    lidar_alive: bool
    points_per_scan: int
    resubscribes: int = 0
    arc: ArcDecision = ArcDecision(None, "")
    implausible: int = 0  # of ``base.bad``: datagrams that decoded but could not be true


class DatagramTap(Protocol):
    """Sees every datagram as it crossed the wire (a recorder): those that came in after the
    link and its listener have handled them, so the state they produced can be read;
    ``taken`` says whether the link took it (decoded and plausible) or counted it bad."""

    def datagram(self, stream: Stream, direction: Direction, data: bytes, t: float, taken: bool) -> None: ...


class RobotLink:
    """Decodes a transport's datagrams, tracks link health and sends commands."""

    def __init__(
        self,
        transport: Transport,
        clock: Clock,
        listener: LinkListener | None = None,
        feedback_timeout_s: float = FEEDBACK_TIMEOUT_S,
        lidar_timeout_s: float = LIDAR_TIMEOUT_S,
        resubscribe_s: float = RESUBSCRIBE_S,
        arc_formula: ArcChoice = "auto",
    ) -> None:
        self.transport = transport
        self.clock = clock
        self.listener = listener
        self.feedback_timeout_s = feedback_timeout_s
        self.lidar_timeout_s = lidar_timeout_s
        self.resubscribe_s = resubscribe_s
        self.base = StreamStats()
        self.lidar = StreamStats()
        self.latest_feedback: Feedback | None = None
        self.latest_scan: Scan | None = None
        self.resubscribes = 0
        self.commands_sent = 0
        self._last_subscribe: float | None = None
        self._last_hail: float | None = None
        self.hails = 0
        self.gate = FeedbackGate()
        self.peer = PeerIdentifier(arc_formula)
        self.tap: DatagramTap | None = None  # a recorder, while one records
        transport.attach(self)

    def set_listener(self, listener: LinkListener | None) -> None:
        self.listener = listener

    # ---- DatagramSink ----

    def base_datagram(self, data: bytes) -> None:
        t = self.clock.now()
        taken = self._take_feedback(data, t)
        if self.tap is not None:
            self.tap.datagram("base", "in", bytes(data), t, taken)

    def _take_feedback(self, data: bytes, t: float) -> bool:
        try:
            feedback = decode_feedback(data)
        except CodecError:
            self.base.record_bad(t)
            return False
        if feedback.basic is None:  # every bridge sends the basic sensor data: this is noise
            self.base.record_bad(t)
            return False
        verdict = self.gate.judge(feedback, t)
        if verdict is Verdict.REJECT:
            self.base.record_bad(t)
            return False
        self.base.record_good(t)
        self.latest_feedback = feedback
        self.peer.observe(feedback)
        if self.listener is not None:
            if verdict is Verdict.REANCHOR:
                self.listener.on_discontinuity(self.gate.last_problem, t)
            self.listener.on_feedback(feedback, t)
        return True

    def lidar_datagram(self, data: bytes) -> None:
        t = self.clock.now()
        taken = True
        try:
            scan = decode_scan(data)
        except CodecError:
            self.lidar.record_bad(t)
            taken = False
        else:
            self.lidar.record_good(t)
            self.latest_scan = scan
            if self.listener is not None:
                self.listener.on_scan(scan, t)
        if self.tap is not None:
            self.tap.datagram("lidar", "in", bytes(data), t, taken)

    def foreign_datagram(self, stream: Stream) -> None:
        (self.base if stream == "base" else self.lidar).record_foreign()

    # ---- sending ----

    def start(self) -> None:
        """Greet the base and subscribe to the lidar: the bridge answers only after that."""
        self.greet()
        self.subscribe_lidar()

    def greet(self) -> None:
        """The greeting: a stop first (a console that crashed may have left the robot
        driving), then the course client's gains and beep."""
        self.send(*greeting())

    def send(self, *commands: Command) -> None:
        """One command datagram (with the power-rail prefix) to the base."""
        data = encode_commands(*commands)
        self.transport.send_base(data)
        self.commands_sent += 1
        self._last_hail = self.clock.now()
        if self.tap is not None:
            self.tap.datagram("base", "out", data, self._last_hail, True)

    def hail(self) -> None:
        """A command that moves nothing (the power-rail prefix alone): the bridge answers
        whoever spoke last, so this (re)claims the feedback stream."""
        self.send()

    def subscribe_lidar(self) -> None:
        """Send the lidar subscribe byte (the bridge then streams scans to us)."""
        self.transport.send_lidar(LIDAR_SUBSCRIBE)
        self._last_subscribe = self.clock.now()
        if self.tap is not None:
            self.tap.datagram("lidar", "out", bytes(LIDAR_SUBSCRIBE), self._last_subscribe, True)

    def tick(self, hail: bool = True) -> None:
        """Re-subscribe when no scan came for ``resubscribe_s`` (since a scan or a subscribe),
        and (with ``hail``) hail the base when no feedback came for as long (since feedback
        or a command): a robot switched on after the console, a restarted bridge, or another
        client that took the streams over, is won back within a second. A session hails
        with stops of its own instead (``hail=False``).

        Does nothing before ``start()``: the first subscribe belongs to it.
        """
        if self._last_subscribe is None:
            return
        now = self.clock.now()
        heard_or_hailed = [t for t in (self.base.last_time, self._last_hail) if t is not None]
        if hail and (not heard_or_hailed or now - max(heard_or_hailed) >= self.resubscribe_s):
            self.hail()
            self.hails += 1
        last_scan = self.lidar.last_time
        since = self._last_subscribe if last_scan is None else max(last_scan, self._last_subscribe)
        if now - since >= self.resubscribe_s:
            self.subscribe_lidar()
            self.resubscribes += 1

    def close(self) -> None:
        self.transport.close()

    # ---- health ----

    def _now(self, now: float | None) -> float:
        return self.clock.now() if now is None else now

    def feedback_alive(self, now: float | None = None) -> bool:
        age = self.base.age(self._now(now))
        return age is not None and age <= self.feedback_timeout_s

    def lidar_alive(self, now: float | None = None) -> bool:
        age = self.lidar.age(self._now(now))
        return age is not None and age <= self.lidar_timeout_s

    def view(self, now: float | None = None) -> LinkView:
        t = self._now(now)
        return LinkView(
            base_address=self.transport.describe("base"),
            lidar_address=self.transport.describe("lidar"),
            base=self.base.view(t),
            lidar=self.lidar.view(t),
            alive=self.feedback_alive(t),
            lidar_alive=self.lidar_alive(t),
            points_per_scan=len(self.latest_scan) if self.latest_scan is not None else 0,
            resubscribes=self.resubscribes,
            arc=self.peer.decision,
            implausible=self.gate.rejected,
        )

    @property
    def arc_formula(self) -> ArcDecision:
        return self.peer.decision
