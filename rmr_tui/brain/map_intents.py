"""The operator's intents on the map, the map half of ``Session``: mapping on and off, maps
saved, read and opened, and the robot's pose said (RViz's 2D Pose Estimate); and the check
every point an operator types passes (``bad_points``)."""

from __future__ import annotations

import math
from pathlib import Path

from rmr_algos.map_limits import MAX_COORDINATE_M
from rmr_algos.odometry import Pose
from rmr_tui.brain.driver import Parts
from rmr_tui.brain.interface import Point, Refusal, Result
from rmr_tui.brain.known_map import KnownMap
from rmr_tui.brain.motion import ZERO

__all__ = ["MapIntents", "bad_points"]


class MapIntents:
    """The map's intents over the session's ``parts``; every result is said in the log."""

    parts: Parts

    def _say(self, result: Result) -> Result:
        if result.message:
            self.parts.events.say(result.message)
        return result

    def toggle_mapping(self) -> Result:
        mapper = self.parts.maps.mapper
        mapper.enabled = not mapper.enabled
        return self._say(Result.ok(f"mapping {'on' if mapper.enabled else 'off'}"))

    def save_map(self, path: str | Path) -> Result:
        """Save the map (format from the extension); ``paths`` are the files written."""
        return self._say(self.parts.maps.save(path))

    def read_map(self, path: str | Path) -> KnownMap | str:
        """Read a map file, or say why not; safe off the event loop (it changes nothing)."""
        return self.parts.maps.read(path)

    def adopt_map(self, known: KnownMap | str, path: str | Path) -> Result:
        """Take a map ``read_map`` returned (on the event loop); a failure leaves the map as it
        was. Refused while navigating: the path and the pose belong to the map in use."""
        if self.parts.nav.navigation is not None:
            return self._say(Result.refused(Refusal.NAVIGATING,
                                            f"map not opened: cancel the navigation first ({path})"))
        return self._say(self.parts.maps.adopt(known, path))

    def load_map(self, path: str | Path) -> Result:
        """Both steps at once (for callers with no event loop to spare)."""
        return self.adopt_map(self.read_map(path), path)

    def set_pose(self, x: float, y: float, theta: float | None = None) -> Result:
        """Say where the robot is on the map (x, y metres, ``theta`` radians; None keeps the
        heading), as RViz's 2D Pose Estimate: the localiser starts from there. A navigation
        running is cancelled and the robot stopped first: its path and progress were worked
        out from the pose now said to be wrong. Refused with no map to set it on."""
        refused = bad_points([(x, y)], "pose")
        if refused is None and theta is not None and not math.isfinite(theta):
            refused = Result.refused(Refusal.BAD_INPUT, "the heading must be a finite number")
        if refused is not None:
            return self._say(refused)
        p = self.parts
        heading = p.pose.theta if theta is None else float(theta)
        pose = Pose(float(x), float(y), heading).wrapped()
        if not p.maps.given:
            return self._say(p.maps.set_pose(p.odometry.pose, pose))
        if p.nav.navigation is not None:
            p.nav.end("navigation cancelled: the pose was set")
            p.guard.ramp.reset()
        if not p.guard.shut_down and (p.guard.moving or p.teleop.current != ZERO):
            p.halt()
        p.maps.set_pose(p.odometry.pose, pose)
        return self._say(Result.ok(f"pose set: ({pose.x:.2f}, {pose.y:.2f}) heading "
                                   f"{math.degrees(pose.theta):.0f} deg; the localiser starts from there"))


def bad_points(points: list[Point], what: str) -> Result | None:
    """Why these points cannot be goals (None: they can): not finite, or farther out than
    any map reaches (centimetres typed for metres, say)."""
    if not points:
        return Result.refused(Refusal.BAD_INPUT, "no points given")
    for x, y in points:
        if not (math.isfinite(x) and math.isfinite(y)):
            return Result.refused(Refusal.BAD_INPUT, f"{what} must be two finite numbers")
        if abs(x) > MAX_COORDINATE_M or abs(y) > MAX_COORDINATE_M:
            return Result.refused(Refusal.BAD_INPUT, f"{what} ({x:g}, {y:g}) is beyond any map: "
                                                     f"coordinates are metres (within {MAX_COORDINATE_M:g} m): "
                                                     "did you type centimetres?")
    return None
