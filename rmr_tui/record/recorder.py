"""What a session sees and does, recorded as a ROS 2 bag (``bag``): the datagrams both ways and
the standard messages other tools read.

The recorder is the link's tap (``RobotLink.tap``): every datagram that came in is written
after the link and the brain have handled it, so the state it produced (the pose, the scan
read, the map, the plan) is written beside it, with the same time. Topics:

- ``/rmr/datagrams`` (``rmr_tui/msg/Datagram``): every datagram, in and out, exactly, so a
  replay feeds the very same bytes through the very same decoders;
- ``/odom`` (nav_msgs/Odometry) and ``/tf`` (odom -> base_link) at the feedback rate: the
  session's estimate (the odometry, corrected by the localiser when there is one: the map and
  odom frames coincide, so map -> odom is not written);
- ``/scan`` (sensor_msgs/LaserScan, counter-clockwise, metres, invalid as inf): each scan's
  records in as many equal bins round the turn;
- ``/map`` (nav_msgs/OccupancyGrid) when the map changed, at most ``MAP_EVERY_S``; ``/plan``
  (nav_msgs/Path) on each new path; ``/goal_pose`` (geometry_msgs/PoseStamped) on each goal;
  ``/battery`` (sensor_msgs/BatteryState) every ``BATTERY_EVERY_S``;
- ``/rmr/events`` (std_msgs/String): each message of the session's log as JSON;
- ``/ground_truth`` (nav_msgs/Odometry) on the built-in simulator: the true pose.

Times are nanoseconds since the epoch: the wall clock when recording began plus the
session's clock since then (virtual time in a virtual run).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from rmr_algos.lidar_model import LidarModel
from rmr_algos.odometry import Pose
from rmr_tui.brain.events import LogEntry
from rmr_tui.brain.interface import BrainFace
from rmr_tui.brain.snapshot import SessionSnapshot
from rmr_tui.clock import Clock, local_time
from rmr_tui.link.robot_link import RobotLink
from rmr_tui.link.transport import Direction, Stream
from rmr_tui.record.bag import BagWriter
from rmr_tui.record.msgdefs import DATAGRAM

__all__ = ["Recorder", "laser_scan", "TOPICS"]

MAP_EVERY_S = 1.0
BATTERY_EVERY_S = 1.0
ODOM, BASE, LASER, MAP = "odom", "base_link", "laser", "map"
TOPICS = {
    "/rmr/datagrams": DATAGRAM,
    "/odom": "nav_msgs/msg/Odometry",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/scan": "sensor_msgs/msg/LaserScan",
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/plan": "nav_msgs/msg/Path",
    "/goal_pose": "geometry_msgs/msg/PoseStamped",
    "/battery": "sensor_msgs/msg/BatteryState",
    "/rmr/events": "std_msgs/msg/String",
    "/ground_truth": "nav_msgs/msg/Odometry",
}
SCAN_PERIOD_S = 0.1  # the RPLidar's sweep at 10 Hz (LaserScan's scan_time)
ZERO_COVARIANCE = [0.0] * 36


class Recorder:
    """Records ``session`` through ``link``'s tap into a new bag at ``directory``."""

    def __init__(self, directory: str | Path, session: BrainFace, link: RobotLink, clock: Clock,
                 lidar: LidarModel, true_pose: Callable[[], Pose] | None = None) -> None:
        self.bag = BagWriter.create(directory)  # BagError: one line, nothing recorded
        self.session, self.link, self.clock, self.lidar = session, link, clock, lidar
        self.true_pose = true_pose
        self._t0 = clock.now()
        self._epoch_ns = int(local_time().timestamp() * 1e9)
        self._map_at = -math.inf
        self._map_version: tuple[int, int] | None = None
        self._battery_at = -math.inf
        self._path: tuple[tuple[float, float], ...] = ()
        self._goal: tuple[float, float] | None = None
        log = session.snapshot().log
        self._last_logged: LogEntry | None = log[-1] if log else None  # what came before is not this bag's
        link.tap = self

    @property
    def directory(self) -> Path:
        return self.bag.directory

    @property
    def failed(self) -> str:
        return self.bag.failed

    def stop(self) -> None:
        """End the recording (the bag is whole after this)."""
        if self.link.tap is self:
            self.link.tap = None
        self.bag.close()

    # ---- the tap ----

    def datagram(self, stream: Stream, direction: Direction, data: bytes, t: float, taken: bool) -> None:
        """Called from the link for every datagram: nothing raised here may reach it (a
        recorder's fault ends the recording, never the session)."""
        try:
            self._record(stream, direction, data, t, taken)
        except Exception as error:  # noqa: BLE001 - see above
            self.bag.abandon(f"recording to {self.directory} stopped: {error!r}")

    def _record(self, stream: Stream, direction: Direction, data: bytes, t: float, taken: bool) -> None:
        ns = self._ns(t)
        stamp = _stamp(ns)
        self.bag.write("/rmr/datagrams", DATAGRAM,
                       {"stamp": stamp, "stream": stream, "direction": direction, "data": data,
                        "session_s": t}, ns)
        if direction == "out" or not taken:  # a bad datagram changed no state: nothing derived
            return
        snap = self.session.snapshot()
        if stream == "base":
            self._feedback(snap, stamp, ns, t)
        else:
            self._scan(snap, stamp, ns, t)
        self._events(snap, stamp, ns)

    def _ns(self, t: float) -> int:
        return self._epoch_ns + int(round((t - self._t0) * 1e9))

    def _feedback(self, snap: SessionSnapshot, stamp: dict[str, int], ns: int, t: float) -> None:
        if snap.feedback is None:
            return
        pose = snap.pose
        self.bag.write("/odom", TOPICS["/odom"], _odometry(stamp, ODOM, pose, snap.commanded), ns)
        self.bag.write("/tf", TOPICS["/tf"], {"transforms": [_transform(stamp, ODOM, BASE, pose)]}, ns)
        if self.true_pose is not None:
            self.bag.write("/ground_truth", TOPICS["/ground_truth"],
                           _odometry(stamp, MAP, self.true_pose(), None), ns)
        nav = snap.nav
        leg = nav.progress.leg
        goal = nav.tour[leg - 1] if nav.tour and 0 < leg <= len(nav.tour) else nav.goal  # a tour: its leg's
        if goal != self._goal:
            self._goal = goal
            if goal is not None:
                self.bag.write("/goal_pose", TOPICS["/goal_pose"],
                               {"header": _header(stamp, MAP), "pose": _pose(Pose(*goal, 0.0))}, ns)
        if nav.path != self._path:
            self._path = nav.path
            self.bag.write("/plan", TOPICS["/plan"], {"header": _header(stamp, MAP), "poses": [
                {"header": _header(stamp, MAP), "pose": _pose(Pose(x, y, 0.0))} for x, y in nav.path]}, ns)
        basic = snap.feedback.basic
        if basic is not None and t - self._battery_at >= BATTERY_EVERY_S:
            self._battery_at = t
            self.bag.write("/battery", TOPICS["/battery"], _battery(stamp, basic.battery_v), ns)

    def _scan(self, snap: SessionSnapshot, stamp: dict[str, int], ns: int, t: float) -> None:
        scan = self.link.latest_scan
        if scan is not None:
            self.bag.write("/scan", TOPICS["/scan"], laser_scan(stamp, scan.angles, scan.ranges, scan.valid,
                                                                 scan.quality, self.lidar), ns)
        grid = snap.grid
        key = (id(grid), grid.version)
        if key != self._map_version and t - self._map_at >= MAP_EVERY_S:
            self._map_version, self._map_at = key, t
            self.bag.write("/map", TOPICS["/map"], _occupancy(stamp, snap), ns)

    def _events(self, snap: SessionSnapshot, stamp: dict[str, int], ns: int) -> None:
        log = snap.log  # the newest entries only: find the last one written by identity, not count
        if not log or log[-1] is self._last_logged:
            return
        start = next((i + 1 for i in range(len(log) - 1, -1, -1) if log[i] is self._last_logged), 0)
        for entry in log[start:]:
            self.bag.write("/rmr/events", TOPICS["/rmr/events"],
                           {"data": json.dumps({"t": round(entry.time_s, 3), "text": entry.text})}, ns)
        self._last_logged = log[-1]


def laser_scan(stamp: dict[str, int], angles: np.ndarray, ranges: np.ndarray, valid: np.ndarray,
               quality: np.ndarray, lidar: LidarModel) -> dict[str, Any]:
    """A LaserScan of one sweep: ``len(angles)`` equal bins from -pi, counter-clockwise; each
    bin the nearest valid record in it, inf where none is (REP 117's no return)."""
    n = max(1, len(angles))
    increment = 2.0 * math.pi / n
    out = np.full(n, np.inf)
    strength = np.zeros(n)
    keep = np.asarray(valid, dtype=bool) & np.isfinite(ranges) & np.isfinite(angles)
    bins = np.rint((np.asarray(angles)[keep] + math.pi) / increment).astype(np.int64) % n
    order = np.argsort(-np.asarray(ranges)[keep], kind="stable")  # the nearest written last wins
    out[bins[order]] = np.asarray(ranges)[keep][order]
    strength[bins[order]] = np.asarray(quality)[keep][order]
    return {"header": _header(stamp, LASER), "angle_min": -math.pi, "angle_max": -math.pi + (n - 1) * increment,
            "angle_increment": increment, "time_increment": SCAN_PERIOD_S / n, "scan_time": SCAN_PERIOD_S,
            "range_min": lidar.min_range, "range_max": lidar.max_range,
            "ranges": out.astype(np.float32).tolist(), "intensities": strength.astype(np.float32).tolist()}


def _stamp(ns: int) -> dict[str, int]:
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _header(stamp: dict[str, int], frame: str) -> dict[str, Any]:
    return {"stamp": stamp, "frame_id": frame}


def _quaternion(theta: float) -> dict[str, float]:
    return {"x": 0.0, "y": 0.0, "z": math.sin(theta / 2.0), "w": math.cos(theta / 2.0)}


def _pose(pose: Pose) -> dict[str, Any]:
    return {"position": {"x": pose.x, "y": pose.y, "z": 0.0}, "orientation": _quaternion(pose.theta)}


def _transform(stamp: dict[str, int], parent: str, child: str, pose: Pose) -> dict[str, Any]:
    return {"header": _header(stamp, parent), "child_frame_id": child,
            "transform": {"translation": {"x": pose.x, "y": pose.y, "z": 0.0},
                          "rotation": _quaternion(pose.theta)}}


def _odometry(stamp: dict[str, int], frame: str, pose: Pose, velocity: tuple[float, float] | None) -> dict[str, Any]:
    """``velocity``: (v, omega) as commanded (the session's; the truth has none)."""
    v, omega = velocity if velocity is not None else (0.0, 0.0)
    return {"header": _header(stamp, frame), "child_frame_id": BASE,
            "pose": {"pose": _pose(pose), "covariance": ZERO_COVARIANCE},
            "twist": {"twist": {"linear": {"x": v, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": omega}},
                      "covariance": ZERO_COVARIANCE}}


def _battery(stamp: dict[str, int], volts: float) -> dict[str, Any]:
    nan = math.nan
    return {"header": _header(stamp, BASE), "voltage": volts, "temperature": nan, "current": nan, "charge": nan,
            "capacity": nan, "design_capacity": nan, "percentage": nan, "power_supply_status": 0,
            "power_supply_health": 0, "power_supply_technology": 0, "present": volts > 0.0,
            "cell_voltage": [], "cell_temperature": [], "location": "kobuki", "serial_number": ""}


def _occupancy(stamp: dict[str, int], snap: SessionSnapshot) -> dict[str, Any]:
    """The grid as ROS holds it: rows from the origin up, -1 unknown, 0 free, 100 occupied."""
    grid = snap.grid
    data = np.full(grid.shape, -1, dtype=np.int8)
    data[grid.free()] = 0
    data[grid.occupied()] = 100
    rows, cols = grid.shape
    return {"header": _header(stamp, MAP),
            "info": {"map_load_time": stamp, "resolution": grid.resolution, "width": cols, "height": rows,
                     "origin": _pose(Pose(grid.origin_x, grid.origin_y, 0.0))},
            "data": data.reshape(-1)}  # an array: record.cdr writes it in one copy
