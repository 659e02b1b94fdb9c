"""The map side of a session: the grid and mapping into it, the localiser, the trail and the
latest scan's hits.

The pose the faces see is the odometry corrected by the localiser (the map -> odometry
correction of ROS), so everything drawn on the map and every goal is in the map's frame.
"""

from __future__ import annotations

import math
from collections import deque
from pathlib import Path

import numpy as np

from rmr_algos.grid import OccupancyGrid
from rmr_algos.localisation import MapLocaliser
from rmr_algos.mapio import MapFormatError, save_map
from rmr_algos.mapping import PAUSE_LIMIT, PAUSE_TURNING, Mapper, scan_to_world
from rmr_algos.odometry import Pose
from rmr_algos.own_map import OwnMapLocaliser
from rmr_algos.transform import IDENTITY, compose, invert
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.interface import MappingState, Refusal, Result
from rmr_tui.brain.known_map import KnownMap, load_known_map
from rmr_tui.link.lidar import Scan

__all__ = ["MapState", "TRAIL_STEP_M", "TRAIL_POINTS", "NO_MAP_FOR_POSE"]

TRAIL_STEP_M = 0.05  # the driven path is remembered at this spacing
TRAIL_POINTS = 20000  # 1 km of trail at that spacing
NO_HITS = np.zeros((0, 2))
NO_MAP_FOR_POSE = ("pose not set: no map is open, and the map being built is in the frame the robot "
                   "started in, so a new pose would only misplace it (o opens a map)")
_PAUSES = {PAUSE_TURNING: MappingState.PAUSED_TURNING, PAUSE_LIMIT: MappingState.PAUSED_LIMIT}


def own_map_wanted(config: BrainConfig) -> bool:
    """Whether, with no map, scans are matched to the map being built: as set, or (None) with
    the bug navigator, whose long runs drift 6-40 cm on odometry alone. The own map knows its
    walls only to half a cell, and a short run, or one standing still on a noiseless
    simulator, slides up to 2.5 cm per axis on it (docs/algorithms.md)."""
    if config.localise_own_map is not None:
        return config.localise_own_map
    return config.navigator == "bug"


class MapState:
    """Grid, mapper, localiser, trail and scan hits of one session."""

    def __init__(self, config: BrainConfig, grid: OccupancyGrid | None, localiser: MapLocaliser | None) -> None:
        """``grid`` None: no map is given, so mapping starts from scratch and (unless
        ``config`` says not to) the pose is matched against the map being built."""
        self.config = config
        start = config.start
        self.given = grid is not None  # a map was given (or opened): a pose may be set on it
        if grid is None:
            grid = OccupancyGrid.around(start.x, start.y, resolution=config.map_resolution_m)
            if localiser is None and config.localise and own_map_wanted(config):
                localiser = OwnMapLocaliser(config.localiser)
        self.mapper = Mapper(grid, config.mapping)
        self.localiser = localiser
        self.correction = IDENTITY  # map -> odometry with no localiser: only a pose set moves it
        self.turn_rate = 0.0  # rad/s, from the gyro: a fast turn smears a scan
        self._trail: deque[tuple[float, float]] = deque([(start.x, start.y)], maxlen=TRAIL_POINTS)
        self._trail_array: np.ndarray | None = None  # built on demand, dropped on append
        self._scan_at: tuple[Scan, Pose] | None = None  # the latest scan and where it was taken
        self._hits: np.ndarray | None = NO_HITS
        self._scans = 0

    @property
    def grid(self) -> OccupancyGrid:
        return self.mapper.grid

    def pose(self, odometry: Pose) -> Pose:
        """``odometry`` in the map's frame (corrected by the localiser, if there is one)."""
        if self.localiser is not None:
            return self.localiser.correct(odometry)
        return compose(self.correction, odometry).wrapped()

    def set_pose(self, odometry: Pose, pose: Pose) -> Result:
        """Say where the robot is on the map (RViz's 2D Pose Estimate): the map -> odometry
        correction becomes the one that puts ``odometry`` at ``pose``, the localiser matches
        from there (as uncertain as its basin) and the trail starts afresh. Refused with no
        map given: the map being built is odometry's own, and nothing else to place it on."""
        if not self.given:
            return Result.refused(Refusal.NO_MAP, NO_MAP_FOR_POSE)
        correction = compose(pose, invert(odometry)).wrapped()
        if self.localiser is not None:
            self.localiser.reset(correction)
        else:
            self.correction = correction
        self._trail.clear()
        self._trail.append((pose.x, pose.y))
        self._trail_array = None
        if self._scan_at is not None:  # the latest scan is drawn round the new pose
            self._scan_at, self._hits = (self._scan_at[0], pose), None
        return Result.ok()

    def remember(self, pose: Pose) -> None:
        """Add ``pose`` to the trail once it is ``TRAIL_STEP_M`` from the last point."""
        last_x, last_y = self._trail[-1]
        if math.hypot(pose.x - last_x, pose.y - last_y) >= TRAIL_STEP_M:
            self._trail.append((pose.x, pose.y))
            self._trail_array = None

    def on_scan(self, odometry: Pose, scan: Scan) -> Pose:
        """Localise (every few steady scans), map the scan, and let the walls the map lacked
        that mapping confirms join the localiser's field; returns the pose it was taken at."""
        config = self.config
        steady = abs(self.turn_rate) <= config.localise_max_turn_rate
        self._scans += 1
        if self.localiser is not None and steady and self._scans % config.localise_every_scans == 0:
            self.localiser.update(odometry, scan)
        pose = self.pose(odometry)
        if self.mapper.update(pose, self.turn_rate, scan) and self.localiser is not None:
            self.localiser.confirm_walls(self.grid)  # what the lidar confirmed joins the matching
        self._scan_at = (scan, pose)
        self._hits = None  # drawn in the map frame when a face asks (see hits)
        return pose

    def hits(self) -> np.ndarray:
        """The latest scan's hits in the map frame, computed once per scan and only when a
        face wants them (a headless run never does)."""
        if self._hits is None and self._scan_at is not None:
            scan, pose = self._scan_at
            xs, ys = scan_to_world(pose.x, pose.y, pose.theta, scan.angles, scan.ranges,
                                   self.config.mapping.mount, valid=scan.valid)
            self._hits = np.column_stack((xs, ys))
        return self._hits if self._hits is not None else NO_HITS

    def trail(self) -> np.ndarray:
        if self._trail_array is None:
            self._trail_array = np.array(self._trail, dtype=float)
        return self._trail_array

    def mapping_state(self) -> MappingState:
        if not self.mapper.enabled:
            return MappingState.OFF
        paused = self.mapper.paused
        return _PAUSES.get(paused, MappingState.ON) if paused is not None else MappingState.ON

    def save(self, path: str | Path) -> Result:
        """Save the map (format from the extension): the files written, or why not."""
        try:
            written = save_map(self.grid, Path(path))
        except (MapFormatError, OSError) as error:
            return Result.refused(Refusal.MAP_FILE, f"map not saved: {error}")
        return Result(True, "map saved: " + ", ".join(str(p) for p in written), paths=tuple(written))

    def read(self, path: str | Path) -> KnownMap | str:
        """A map file read (this touches no state: it may run on another thread), or why not."""
        try:
            return load_known_map(Path(path), self.config.map_resolution_m)
        except (MapFormatError, OSError) as error:
            return f"map not loaded: {error}"

    def adopt(self, known: KnownMap | str, path: str | Path) -> Result:
        """Replace the map with one ``read``; a file that did not load leaves the map as it was."""
        if isinstance(known, str):
            return Result.refused(Refusal.MAP_FILE, known)
        self.mapper.grid = known.grid
        self.given = True
        self.correction = IDENTITY
        # The given map replaces the one built so far, and with it the own map's localiser.
        self.localiser = MapLocaliser(known.field, self.config.localiser) if self.config.localise else None
        return Result.ok(f"map loaded: {path}")
