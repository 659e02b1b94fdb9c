"""What the console's panels show, made from a snapshot: the map scene, the text over the views,
and whether the terminal is still there."""

from __future__ import annotations

import select

from rmr_tui.brain.interface import MappingState
from rmr_tui.brain.snapshot import SessionSnapshot
from rmr_tui.render.map_frame import MapScene

__all__ = ["lidar_message", "map_note", "map_scene", "map_message", "terminal_gone"]


def lidar_message(snap: SessionSnapshot) -> tuple[str, ...]:
    """Text over the sweep while there is nothing (or nothing fresh) to draw."""
    link = snap.link
    if snap.feedback is None:
        return (f"no data from {link.base_address} yet", f"lidar {link.lidar_address}: still trying")
    if snap.scan is None:
        return (f"no scan from {link.lidar_address} yet", "still trying")
    if not link.lidar_alive:
        return (f"lidar {link.lidar_address} LOST", "showing the last scan")
    return ()


def map_note(snap: SessionSnapshot) -> str:
    """The map's title remark: mapping off, or why it is paused (short: the title is 40
    columns at 80x24)."""
    if snap.mapping is MappingState.OFF:
        return "mapping off"
    return "" if snap.mapping is MappingState.ON else snap.mapping.value


def map_scene(snap: SessionSnapshot) -> MapScene:
    """The part of a snapshot the map panel draws."""
    nav = snap.nav
    return MapScene(grid=snap.grid, pose=snap.pose, hits=snap.hits, trail=snap.trail,
                    path=nav.path, goal=nav.goal, tour=nav.tour, note=map_note(snap))


def map_message(snap: SessionSnapshot) -> tuple[str, ...]:
    """Text over the map while the robot has not been heard from (the map itself may show)."""
    if snap.feedback is None:
        return (f"no data from {snap.link.base_address} yet", "still trying")
    return ()


def terminal_gone() -> bool:
    """Whether stdin or stdout has hung up (its terminal or pipe is gone)."""
    poller = select.poll()
    for fd in (0, 1):
        poller.register(fd, 0)  # no events asked: only hang-ups and errors are reported
    return any(events & (select.POLLHUP | select.POLLERR | select.POLLNVAL) for _, events in poller.poll(0))

