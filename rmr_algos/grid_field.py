"""The likelihood field of a growing occupancy grid's confirmed cells, kept in step by tiles.

With no map given, the localiser matches scans against the map the robot is building
(scan-to-map matching, as Hector SLAM does), so the pose stays bounded relative to what was
mapped before instead of drifting with odometry. The field is the one ``LikelihoodField.
from_grid`` would build from the cells the grid is sure of (log-odds at least
``min_log_odds``), one node per cell centre; but rebuilding it every scan would cost more
than the match, so it is kept in step: cells whose confirmation changed are found by one
comparison, and only the boxes around them are recomputed, tile by tile, a bounded number per call (the
others wait for the next scan). When the grid grows by tiles, the field is re-laid on the
grown lattice without recomputing anything (nothing lay beyond the old edge).
"""

from __future__ import annotations

import math

import numpy as np

from rmr_algos.grid import OccupancyGrid
from rmr_algos.likelihood_field import DEFAULT_MAX_DISTANCE_M, PAD_NODES, LikelihoodField, signed_distance

__all__ = ["GridField", "TILE_CELLS", "DEFAULT_TILES_PER_SYNC"]

TILE_CELLS = 32  # changed cells are recomputed by tiles of this many cells a side (1.6 m at 5 cm)
# Tiles recomputed per call: at most 0.3 ms each (a distance transform of 60 x 60 nodes for
# a tile's worth of changes, 29 x 29 for one cell); a scan that confirms a whole room's walls
# at once catches up over a few scans.
DEFAULT_TILES_PER_SYNC = 4
Geometry = tuple[float, float, int, int, float]  # origin x, origin y, rows, cols, resolution


class GridField:
    """``field``: the clipped signed distance to the grid's confirmed cells (None before the
    first ``sync``); ``count``: how many confirmed cells it holds. A cell is confirmed once
    the grid holds it at ``min_log_odds`` and stays so while at ``keep_log_odds``.

    Invariant after every recomputed tile: ``field`` equals the signed distance of the
    ``confirmed`` mask everywhere, exactly as a full rebuild of that mask (a test checks it).
    The mask lags the grid by the tiles still waiting.
    """

    def __init__(self, min_log_odds: float, keep_log_odds: float | None = None,
                 max_distance: float = DEFAULT_MAX_DISTANCE_M,
                 tiles_per_sync: int = DEFAULT_TILES_PER_SYNC) -> None:
        keep = min_log_odds if keep_log_odds is None else keep_log_odds
        if not (max_distance > 0 and tiles_per_sync >= 1 and keep <= min_log_odds):
            raise ValueError("need max_distance > 0, tiles_per_sync >= 1 and keep_log_odds <= min_log_odds")
        self.min_log_odds = float(min_log_odds)
        self.keep_log_odds = float(keep)
        self.max_distance = float(max_distance)
        self.tiles_per_sync = int(tiles_per_sync)
        self.field: LikelihoodField | None = None
        self.count = 0
        self._confirmed = np.zeros((0, 0), dtype=bool)  # padded by PAD_NODES, never set in the pad
        self._geometry: Geometry | None = None
        self._version = -1  # the grid's version when it was last compared in full

    @property
    def confirmed(self) -> np.ndarray:
        """The confirmed cells the field holds, on the grid's lattice (read-only view)."""
        p = PAD_NODES
        view = self._confirmed[p:-p, p:-p].view()
        view.setflags(write=False)
        return view

    def sync(self, grid: OccupancyGrid) -> int:
        """Bring the field towards ``grid`` (re-laid if the grid grew, then at most
        ``tiles_per_sync`` changed tiles recomputed); returns how many tiles were."""
        geometry = (grid.origin_x, grid.origin_y, *grid.shape, grid.resolution)
        if geometry != self._geometry:
            self._relay(geometry)
        elif grid.version == self._version:
            return 0
        p = PAD_NODES
        held = self._confirmed[p:-p, p:-p]
        cells = grid.log_odds
        # Hysteresis: a cell joins at min_log_odds and leaves below keep_log_odds, so a wall's
        # edge cells, hit by some scans and grazed by others, do not flicker in and out.
        now = np.where(held, cells >= self.keep_log_odds, cells >= self.min_log_odds)
        changed = now != held
        i, j = np.nonzero(changed)
        if i.size == 0:
            self._version = grid.version
            return 0
        cols_of_tiles = grid.shape[1] // TILE_CELLS + 1
        tiles, counts = np.unique((i // TILE_CELLS) * cols_of_tiles + j // TILE_CELLS, return_counts=True)
        busiest = tiles[np.argsort(-counts, kind="stable")[:self.tiles_per_sync]]
        tile_of = (i // TILE_CELLS) * cols_of_tiles + j // TILE_CELLS
        for tile in busiest.tolist():
            here = tile_of == tile
            self._recompute(now, i[here], j[here])
        # Seen in full only when nothing waits; else the waiting tiles are looked at next call.
        self._version = grid.version if busiest.size == tiles.size else -1
        self.count = int(np.count_nonzero(self._confirmed))
        return int(busiest.size)

    def _relay(self, geometry: Geometry) -> None:
        """Move the mask and the field onto a new lattice: the grid grew by whole tiles (or is
        a different grid: then start empty)."""
        ox, oy, rows, cols, res = geometry
        p = PAD_NODES
        confirmed = np.zeros((rows + 2 * p, cols + 2 * p), dtype=bool)
        data = np.full(confirmed.shape, self.max_distance)
        old = self._geometry
        if old is not None and self.field is not None and old[4] == res:
            dr, dc = round((old[1] - oy) / res), round((old[0] - ox) / res)
            old_rows, old_cols = self._confirmed.shape
            if dr >= 0 and dc >= 0 and dr + old_rows <= rows + 2 * p and dc + old_cols <= cols + 2 * p:
                # The old pad holds true distances (nothing was confirmed there), and beyond
                # the old edge nothing can be confirmed yet: a plain copy is exact.
                confirmed[dr:dr + old_rows, dc:dc + old_cols] = self._confirmed
                data[dr:dr + old_rows, dc:dc + old_cols] = self.field.distance
        self._confirmed = confirmed
        self.count = int(np.count_nonzero(confirmed))
        self.field = LikelihoodField(data, res, (ox + res / 2.0 - p * res, oy + res / 2.0 - p * res),
                                     self.max_distance, pad=0)
        self._geometry = geometry
        self._version = -1

    def _recompute(self, now: np.ndarray, i: np.ndarray, j: np.ndarray) -> None:
        """Take the changed cells (rows ``i``, columns ``j``) from ``now`` and rewrite the
        field within the clip of them.

        A cell changes the nodes within the clip of it only, and those depend only on the
        cells within the clip of them: the signed distance is computed over the changed
        cells' box grown by twice the clip and written over the box grown by the clip (a
        single cell: 29 x 29 nodes at 5 cm).
        """
        assert self.field is not None
        p = PAD_NODES
        self._confirmed[p + i, p + j] = now[i, j]
        reach = int(math.ceil(self.max_distance / self.field.resolution)) + 1
        size_r, size_c = self._confirmed.shape

        def box(lo: int, hi: int, grow: int, size: int) -> slice:
            return slice(max(lo - grow, 0), min(hi + 1 + grow, size))

        r0, r1, c0, c1 = p + int(i.min()), p + int(i.max()), p + int(j.min()), p + int(j.max())
        outer_r, outer_c = box(r0, r1, 2 * reach, size_r), box(c0, c1, 2 * reach, size_c)
        inner_r, inner_c = box(r0, r1, reach, size_r), box(c0, c1, reach, size_c)
        mask = self._confirmed[outer_r, outer_c]
        inner = (slice(inner_r.start - outer_r.start, inner_r.stop - outer_r.start),
                 slice(inner_c.start - outer_c.start, inner_c.stop - outer_c.start))
        if mask.any():
            values = signed_distance(mask, self.field.resolution)[inner]
        else:  # nothing within reach: the plateau (a transform of no walls is meaningless)
            values = np.full((inner_r.stop - inner_r.start, inner_c.stop - inner_c.start), self.max_distance)
        self.field.assign(inner_r, inner_c, values)
