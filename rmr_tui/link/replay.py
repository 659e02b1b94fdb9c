"""The transport of a replay: datagrams come from a recording, and what the brain sends goes
nowhere (no command ever reaches a robot in replay); sends are counted, for the report."""

from __future__ import annotations

from rmr_tui.link.transport import DatagramSink, Stream

__all__ = ["ReplayTransport"]


class ReplayTransport:
    """``deliver`` hands a recorded datagram to the link, as a socket would."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.sink: DatagramSink | None = None
        self.dropped = 0  # datagrams the brain sent, which went nowhere

    def attach(self, sink: DatagramSink) -> None:
        self.sink = sink

    def deliver(self, stream: Stream, data: bytes) -> None:
        if self.sink is None:
            return
        if stream == "base":
            self.sink.base_datagram(data)
        else:
            self.sink.lidar_datagram(data)

    def send_base(self, data: bytes) -> None:
        self.dropped += 1

    def send_lidar(self, data: bytes) -> None:
        self.dropped += 1

    def close(self) -> None:
        self.sink = None

    def describe(self, stream: Stream) -> str:
        return f"recording {self.source}"
