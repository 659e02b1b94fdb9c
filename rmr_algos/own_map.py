"""Localisation with no map given: scan-to-map matching against the map being built.

Without a map, the pose was pure odometry, and gyro odometry drifts: the tangent bug reached
its goals by the estimate but stopped 6 cm (median) and up to 41 cm from them in truth
after 13-35 m of driving (25 cm at the 95th percentile). The walls the robot has mapped do not drift, so, as Hector SLAM
does, every steady scan is matched against the likelihood field of the grid's confirmed
cells (``rmr_algos.grid_field``) with the same matcher, gate, checks and blending as against
a known map (``rmr_algos.localisation``). The drift then stays bounded relative to the map
built earlier (there is no loop closure: a wall mapped while drifted stays where it was
mapped).

Wrong matches must not run away, since the map is built from the poses they give:

- the first seconds, while the map holds fewer than ``min_cells`` confirmed cells, simply
  use odometry (the map is odometry's then, and agrees with it);
- a cell joins only once the grid is sure of it (``min_log_odds``: several hits and no
  crossing ray), so one scan's smear is not matched against;
- a match needs ``tracking_inlier_fraction`` of its hits on confirmed walls (more than
  against a known map: the confirmed map is young and partial, and what it lacks becomes
  confirmed within a few scans), and the matcher's gate, condition and plausibility checks
  stay as they are;
- the start is known exactly (the map is built in odometry's frame), so the first matches
  track with a tight gate instead of searching the whole basin.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rmr_algos.grid import OccupancyGrid
from rmr_algos.grid_field import DEFAULT_TILES_PER_SYNC, GridField
from rmr_algos.likelihood_field import LikelihoodField
from rmr_algos.localisation import LocaliserConfig, MapLocaliser
from rmr_algos.mapping import ScanLike
from rmr_algos.transform import IDENTITY, Pose

__all__ = ["OwnMapConfig", "OwnMapLocaliser"]

@dataclass(frozen=True)
class OwnMapConfig:
    """When and how scans are matched against the robot's own map (metres, log-odds).

    - ``min_log_odds``: a cell joins the field once the grid holds it at this: 2.0 (p = 0.88)
      is three hits (+0.85 each) with at most one crossing ray (-0.4), so a wall seen for a
      third of a second at 10 Hz; one scan's smear or a stray hit never reaches it.
    - ``keep_log_odds``: and leaves it when the grid no longer believes it occupied (below
      0, unknown): the cells on a wall's edge, hit by some scans and grazed by others,
      would otherwise flicker across 2.0 and cost a tile's recomputation each time.
    - ``min_cells``: no matching before this many cells are confirmed (40 cells is 2 m of
      wall at 5 cm): the first seconds use odometry, which the young map agrees with.
    - ``tracking_inlier_fraction``: a match needs this fraction of its hits within the
      matcher's inlier distance (5 cm) of confirmed walls: 0.5, up from 0.35 against a
      known map, since a young map explains little wrongly (chosen, not swept: the tuning
      arenas' bug runs ended within 10 cm 115 times in 115 arrivals with it).
    - ``tiles_per_sync``: the field's tiles recomputed per sync, once per localiser update
      (``GridField``).
    """

    enabled: bool = True
    min_log_odds: float = 2.0
    keep_log_odds: float = 0.0
    min_cells: int = 40
    tracking_inlier_fraction: float = 0.5
    tiles_per_sync: int = DEFAULT_TILES_PER_SYNC

    def __post_init__(self) -> None:
        if self.min_cells < 1 or self.tiles_per_sync < 1:
            raise ValueError("min_cells and tiles_per_sync must be >= 1")
        if not 0.0 <= self.tracking_inlier_fraction <= 1.0:
            raise ValueError("tracking_inlier_fraction is a fraction in [0, 1]")


def own_map_localiser_config(config: LocaliserConfig, own: OwnMapConfig) -> LocaliserConfig:
    """The matcher's settings against the own map: no added walls (every wall of this map
    is an added one), and the own map's inlier floor while tracking."""
    floor = max(config.tracking_inlier_fraction, own.tracking_inlier_fraction)
    return replace(config, walls=replace(config.walls, enabled=False),
                   tracking_inlier_fraction=floor,
                   min_inlier_fraction=max(config.min_inlier_fraction, floor))


_DEFAULT_LOCALISER = LocaliserConfig()


class OwnMapLocaliser(MapLocaliser):
    """A ``MapLocaliser`` whose field is the map being built; ``confirm_walls(grid)`` (after
    each mapped scan, as for a known map) keeps that field in step with the grid."""

    def __init__(self, config: LocaliserConfig = _DEFAULT_LOCALISER,
                 own: OwnMapConfig = OwnMapConfig(), correction: Pose = IDENTITY) -> None:
        self.own = own
        self.source = GridField(own.min_log_odds, own.keep_log_odds, config.max_distance, own.tiles_per_sync)
        super().__init__(_empty_field(config.max_distance), own_map_localiser_config(config, own), correction)

    def reset(self, correction: Pose = IDENTITY) -> None:
        """Forget the matches and the map's field; the pose is known exactly (the map will
        be built in this frame)."""
        self.known_field = _empty_field(self.config.max_distance)
        super().reset(correction)
        self.source = GridField(self.own.min_log_odds, self.own.keep_log_odds, self.config.max_distance,
                                self.own.tiles_per_sync)
        self.uncertainty_m = self.config.matched_m
        self._matched_since_sync = True

    @property
    def ready(self) -> bool:
        """Whether the own map holds enough confirmed walls to match against."""
        return self.source.field is not None and self.source.count >= self.own.min_cells

    def update(self, odom_pose: Pose, scan: ScanLike) -> bool:
        """Match ``scan`` against the own map, or, while it is too young, keep odometry."""
        self._matched_since_sync = True
        if not self.ready:
            self._last_odom = odom_pose  # the map is odometry's so far: no drift against it
            return False
        return super().update(odom_pose, scan)

    def confirm_walls(self, grid: OccupancyGrid) -> int:
        """Bring the field in step with ``grid`` (a bounded number of tiles); returns how
        many tiles were recomputed. Only the next ``update`` reads the field, so between two
        updates (every other scan, at the session's 5 Hz) the grid is looked at once."""
        if not self._matched_since_sync:
            return 0
        self._matched_since_sync = False
        patched = self.source.sync(grid)
        if self.source.field is not None:
            self.known_field = self.field = self.source.field
        return patched


def _empty_field(max_distance: float) -> LikelihoodField:
    """A stand-in until the grid has been seen: one node on the plateau (nothing matches)."""
    return LikelihoodField(np.full((1, 1), max_distance), 1.0, (0.0, 0.0), max_distance)
