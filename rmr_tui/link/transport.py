"""What the link needs from a transport, whatever carries the bytes.

Two transports implement this: UDP sockets to a robot or simulator (``udp``) and an
in-process carrier to the built-in simulator under a virtual clock (``inproc``).
Neither decodes anything: they deliver raw datagrams to a sink.
"""

from __future__ import annotations

from typing import Literal, Protocol

Stream = Literal["base", "lidar"]
Direction = Literal["in", "out"]  # from the robot, to it


class DatagramSink(Protocol):
    """Receives raw datagrams that came from the robot (already filtered by source)."""

    def base_datagram(self, data: bytes) -> None: ...

    def lidar_datagram(self, data: bytes) -> None: ...

    def foreign_datagram(self, stream: Stream) -> None:
        """A datagram arrived from an address that is not the robot's; it was dropped."""
        ...


class Transport(Protocol):
    """Carries datagrams to the robot's base and lidar ports."""

    def attach(self, sink: DatagramSink) -> None: ...

    def send_base(self, data: bytes) -> None: ...

    def send_lidar(self, data: bytes) -> None: ...

    def close(self) -> None: ...

    def describe(self, stream: Stream) -> str:
        """Where this stream goes, for people: ``192.168.1.11:5300`` or ``built-in simulator``."""
        ...
