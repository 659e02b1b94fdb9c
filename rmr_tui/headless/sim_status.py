"""`rmr-tui sim` on a terminal: who talks to it and where the robot is, once a second, on
one line that rewrites itself (nothing when the output is a file or a pipe)."""

from __future__ import annotations

import asyncio
import math
from typing import TextIO

from rmr_tui.headless.live_line import LiveLine
from sims.server import Address, SimServer

__all__ = ["status_text", "show_status", "STATUS_EVERY_S"]

STATUS_EVERY_S = 1.0
NO_CLIENT = "none yet"


def status_text(server: SimServer) -> str:
    """``clients: base 127.0.0.1:53000, lidar 127.0.0.1:52999 | robot 0.50, 0.50 m, 0 deg``."""
    pose = server.sim.true_pose
    return (f"clients: base {_address(server.peer('base'))}, lidar {_address(server.peer('lidar'))} | "
            f"robot {pose.x:.2f}, {pose.y:.2f} m, {math.degrees(pose.theta):.0f} deg")


async def show_status(server: SimServer, stream: TextIO) -> None:
    """The status line until cancelled (then cleared)."""
    line = LiveLine(stream)
    if not line.live:
        return
    try:
        while True:
            line.show(status_text(server))
            await asyncio.sleep(STATUS_EVERY_S)
    finally:
        line.close()


def _address(address: Address | None) -> str:
    return NO_CLIENT if address is None else f"{address[0]}:{address[1]}"
