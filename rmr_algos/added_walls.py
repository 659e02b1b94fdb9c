"""Walls the lidar confirms where the given map has nothing, merged into the matching field.

The competition's map lacks some obstacles. The matcher's gate keeps hits on them from
pulling the pose, but next to such an obstacle they can be most of what the lidar sees,
and what is left may not pin the pose well. So what the robot keeps seeing there becomes a
wall of the field it matches against, once it is sure, by these rules:

- evidence comes only from good matches (``WallConfig``): a wall placed from a mis-localised
  scan would hold the wrong pose (the feedback loop of mapping while localising);
- a hit counts only when it is an outlier to the *given* walls (further from them than the
  matcher's gate): those are trusted as they are, and a hit near one is that wall seen
  from a slightly wrong pose, not a new wall;
- a node counts a scan once, and only scans from poses apart count, so standing still
  confirms nothing;
- the mapper's grid must hold the cell confidently occupied: it also weighs the rays that
  pass through, so a thing that went away is not confirmed;
- the node must be the middle of the band over which the range noise spreads a face;
- nothing can stand where the robot has been (its footprint along the matched poses).

A confirmed node lowers a copy of the given field by min over a local patch: the signed
distance of the confirmed nodes around the new ones (``signed_distance``, as a grid map's
field), so a confirmation costs a small distance transform, never a rebuild.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rmr_algos.geometry import wrap_angle
from rmr_algos.grid import OccupancyGrid
from rmr_algos.kinematics import ROBOT_RADIUS_M
from rmr_algos.likelihood_field import LikelihoodField, signed_distance
from rmr_algos.transform import Pose

__all__ = ["WallConfig", "AddedWalls"]

EVIDENCE_MAX = 255  # the evidence counters are bytes; they saturate
TILE_NODES = 32  # new nodes are patched in tiles of this many nodes a side (64 cm at 2 cm)


@dataclass(frozen=True)
class WallConfig:
    """When a thing the given map lacks becomes a wall of the matching field (m, rad).

    - ``min_scans``: good matches from distinct poses that saw the node. 6 is 1.2 s of
      driving at the localiser's 5 Hz; a stray hit does not land on the same 2 cm node six
      times, and the peak test below has counts to compare (with 3, a neighbour's 2 against
      3 decides). Among 3 to 8 on the arena's trials, 5-8 put the estimate closest to the
      truth (95th percentile 0.7 cm against 0.72 cm with 3, worst 0.9 against 1.0).
    - ``min_log_odds``: the mapper's grid must be this sure of the cell: 2.0 (p = 0.88) is
      a given-free cell (-1.0) after four hits (+0.85 each) and no crossing ray (-0.4
      each), well above the planner's 0.62.
    - ``peak_fraction``: and the node must hold at least this fraction of the evidence of
      its busiest neighbour. The range noise spreads a face's hits over two or three nodes
      (sigma 1 cm at 1 m, nodes 2 cm apart) and the field takes the front of the band as
      the surface; a half keeps the band's middle, so the surface is within half a node.
    - ``min_inlier_fraction``: a scan counts only when at least this fraction of its hits
      lie on the map (``MatchResult.inlier_fraction``); right matches in the arena keep
      84-99 %, and 55 % beside a long wall the map lacks, which is just what must join the
      field: 0.5, with ``max_prior_m`` below, leaves out the doubtful ones.
    - ``max_prior_m``: and only when the guess was already this close (the localiser's
      uncertainty before the match): it is tracking, not recovering from a jump.
    - ``max_range``: hits further away are too noisy to place a wall (the A1's sigma is
      2 cm at 3 m, and 1 deg of heading is 5 cm there).
    - ``baseline_m`` / ``baseline_rad``: counted scans are this far apart (or turned).
    - ``footprint_m``: no wall within this of a pose the robot has been at (its radius).
    """

    enabled: bool = True
    min_scans: int = 6
    min_log_odds: float = 2.0
    peak_fraction: float = 0.5
    min_inlier_fraction: float = 0.5
    max_prior_m: float = 0.03
    max_range: float = 3.0
    baseline_m: float = 0.05
    baseline_rad: float = math.radians(5.0)
    footprint_m: float = ROBOT_RADIUS_M

    def __post_init__(self) -> None:
        if not 1 <= self.min_scans < EVIDENCE_MAX:
            raise ValueError(f"min_scans must be in [1, {EVIDENCE_MAX})")
        if not 0.0 <= self.min_inlier_fraction <= 1.0:
            raise ValueError("min_inlier_fraction is a fraction in [0, 1]")
        for name in ("max_prior_m", "max_range", "baseline_m", "baseline_rad", "footprint_m"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0")


class AddedWalls:
    """The given field with the confirmed walls merged in (``field``), and the evidence.

    Nodes are the given field's lattice nodes, by flat index; ``confirmed`` marks the nodes
    that have become walls.
    """

    def __init__(self, known: LikelihoodField, config: WallConfig = WallConfig()) -> None:
        self.known = known
        self.config = config
        self.field = known.copy()
        self.confirmed = np.zeros(known.shape, dtype=bool)
        self._evidence = np.zeros(known.shape, dtype=np.uint8)  # counted scans that hit the node
        self._swept = np.zeros(known.shape, dtype=bool)  # under the robot's footprint once
        self._pending = np.empty(0, dtype=np.intp)  # seen enough; waiting for the grid to be sure
        self._fresh = False  # evidence came since the pending nodes were last looked at
        self._last: Pose | None = None  # the last pose whose scan counted
        k = int(math.ceil(config.footprint_m / known.resolution))
        di, dj = np.mgrid[-k:k + 1, -k:k + 1]
        self._footprint = np.hypot(di, dj) * known.resolution <= config.footprint_m

    @property
    def count(self) -> int:
        """How many nodes have been confirmed."""
        return int(np.count_nonzero(self.confirmed))

    def observe(self, pose: Pose, x: np.ndarray, y: np.ndarray, gate: np.ndarray) -> bool:
        """Count a good match's hits (world points at the matched ``pose``, with the matcher's
        gate for each) as evidence; False when the pose is too near the last counted one."""
        cfg = self.config
        last = self._last
        if last is not None and (math.hypot(pose.x - last.x, pose.y - last.y) < cfg.baseline_m
                                 and abs(wrap_angle(pose.theta - last.theta)) < cfg.baseline_rad):
            return False
        self._last = pose
        self._sweep(pose)
        near = np.hypot(x - pose.x, y - pose.y) <= cfg.max_range
        outlier = near & (self.known.distance_at(x, y) > gate)  # in free space on the given map
        nodes = np.unique(self.known.nodes_at(x[outlier], y[outlier]))
        evidence = self._evidence.reshape(-1)
        evidence[nodes] = np.minimum(evidence[nodes], EVIDENCE_MAX - 1) + 1
        ready = nodes[(evidence[nodes] == cfg.min_scans) & ~self.confirmed.reshape(-1)[nodes]]
        self._pending = np.concatenate([self._pending, ready])
        self._fresh = True
        return True

    def confirm(self, grid: OccupancyGrid) -> int:
        """Nodes seen often enough that ``grid`` holds confidently occupied join the field
        (nodes the robot has covered never do); returns how many joined. The nodes waiting
        are looked at again only after new evidence (or while a tile waits its turn)."""
        pending = self._pending
        if pending.size == 0 or not self._fresh:
            return 0
        self._fresh = False
        rows, cols = grid.world_to_cell(*self.known.node_position(pending))
        inside = grid.inside(rows, cols)
        sure = np.zeros(pending.size, dtype=bool)
        sure[inside] = grid.log_odds[rows[inside], cols[inside]] >= self.config.min_log_odds
        sure &= self._peak(pending)
        swept = self._swept.reshape(-1)[pending]
        self._pending = pending[~sure & ~swept]
        joining = pending[sure & ~swept]
        if joining.size == 0:
            return 0
        # One tile per call bounds its cost (a distance transform of about 100 x 100 nodes);
        # the other tiles' nodes wait for the next scan, a tenth of a second later.
        i, j = np.divmod(joining, self.known.shape[1])
        tiles = (i // TILE_NODES) * (self.known.shape[1] // TILE_NODES + 1) + j // TILE_NODES
        now = tiles == tiles[0]
        self._pending = np.concatenate([self._pending, joining[~now]])
        self._fresh = not now.all()
        self.confirmed.reshape(-1)[joining[now]] = True
        self._patch(i[now], j[now])
        return int(np.count_nonzero(now))

    def _peak(self, nodes: np.ndarray) -> np.ndarray:
        """Which nodes hold at least ``peak_fraction`` of the evidence of their busiest
        neighbour: the range noise spreads a wall's hits over a band of nodes, and the
        field's surface is the band's front, so the band is trimmed to its middle."""
        rows, cols = self.known.shape
        i, j = np.divmod(nodes, cols)
        busiest = np.zeros(nodes.size, dtype=self._evidence.dtype)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                ni, nj = np.clip(i + di, 0, rows - 1), np.clip(j + dj, 0, cols - 1)
                busiest = np.maximum(busiest, self._evidence[ni, nj])
        peak: np.ndarray = self._evidence[i, j] >= self.config.peak_fraction * busiest
        return peak

    def _sweep(self, pose: Pose) -> None:
        """Mark the robot's footprint at ``pose``: no wall can be there."""
        centre = self.known.nodes_at(np.array([pose.x]), np.array([pose.y]))
        if centre.size == 0:
            return
        i, j = divmod(int(centre[0]), self.known.shape[1])
        k = self._footprint.shape[0] // 2
        rows, cols = self.known.shape
        r0, c0 = max(i - k, 0), max(j - k, 0)
        r1, c1 = min(i + k + 1, rows), min(j + k + 1, cols)
        self._swept[r0:r1, c0:c1] |= self._footprint[r0 - i + k:r1 - i + k, c0 - j + k:c1 - j + k]

    def _patch(self, i: np.ndarray, j: np.ndarray) -> None:
        """Lower the field around new nodes (rows ``i``, columns ``j``).

        A new node can lower only the nodes within the clip of it, and their distance
        depends only on the confirmed nodes within the clip of them: so the signed distance
        is computed over the new nodes' box grown by twice the clip, and written over the
        box grown by the clip.
        """
        reach = int(math.ceil(self.field.max_distance / self.field.resolution)) + 1
        rows, cols = self.field.shape

        def box(lo: int, hi: int, grow: int, size: int) -> slice:
            return slice(max(lo - grow, 0), min(hi + grow + 1, size))

        i0, i1, j0, j1 = int(i.min()), int(i.max()), int(j.min()), int(j.max())
        outer_r, outer_c = box(i0, i1, 2 * reach, rows), box(j0, j1, 2 * reach, cols)
        inner_r, inner_c = box(i0, i1, reach, rows), box(j0, j1, reach, cols)
        d = signed_distance(self.confirmed[outer_r, outer_c], self.field.resolution)
        self.field.lower(inner_r, inner_c, d[inner_r.start - outer_r.start:inner_r.stop - outer_r.start,
                                             inner_c.start - outer_c.start:inner_c.stop - outer_c.start])
