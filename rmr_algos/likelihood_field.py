"""The likelihood field a scan is matched against: a clipped signed distance to the walls.

The field is a *signed* distance sampled at nodes and read by bilinear interpolation: a
signed field is linear through a wall, so the interpolated zero crossing is where the wall
is, between nodes (an unsigned one has its minimum at the nearest node, up to half a node
off). From a polygon world (``from_polygons``) the distances are exact; from an occupancy
grid (``from_grid``) the surface is the centre line of the first occupied cells, which is
where a wall lies on average over cell alignments, so a grid map is only as good as half
its cell (2.5 cm at 5 cm). The field is clipped at a small distance, so hits on things the
map does not know lie on a flat plateau and pull nothing.

A field can be lowered in place (``lower``) where walls the map lacked are confirmed
(``rmr_algos.added_walls``); the field of a given map is shared between runs, so only a
``copy`` of it is ever lowered. The field of the map the robot builds itself is rewritten
in blocks (``assign``) as that map changes (``rmr_algos.grid_field``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from rmr_algos.geometry import inside_polygon, polygon_edges
from rmr_algos.grid import OccupancyGrid

__all__ = ["LikelihoodField", "signed_distance", "DEFAULT_MAX_DISTANCE_M"]

# The clip: the basin of attraction (a hit further than this from every wall has no
# gradient) and the outlier plateau; 0.3 m is several times the drift between two scans and
# well below the spacing of walls that could be confused.
DEFAULT_MAX_DISTANCE_M = 0.3
DEFAULT_POLYGON_RESOLUTION_M = 0.02  # node spacing of a field built from exact polygons
PAD_NODES = 2  # border copies around the field, so a lookup never leaves the arrays
NODE_CHUNK = 16384  # nodes per block when computing exact distances (~40 MB of temporaries)
MAX_FIELD_NODES = 2_000_000  # a bigger world gets a coarser field: the arena at 2 cm has 110 000


def signed_distance(occupied: np.ndarray, resolution: float) -> np.ndarray:
    """Signed distance of a lattice of occupied nodes, zero on the first occupied nodes.

    Outside, the distance to the nearest occupied node; inside, minus the distance to the
    nearest free node, less one node, so the field runs linearly through the first
    occupied row.
    """
    from scipy.ndimage import distance_transform_edt  # here, not at import: start-up does not wait

    outside = distance_transform_edt(~occupied, sampling=resolution)
    inside = distance_transform_edt(occupied, sampling=resolution) - resolution
    signed: np.ndarray = np.where(occupied, -inside, outside)
    return signed


class LikelihoodField:
    """A clipped signed distance to the nearest mapped wall, on a node lattice.

    Node (i, j) sits at ``(origin_x + j * resolution, origin_y + i * resolution)``; positive
    in free space, negative inside walls, clipped to ``[-max_distance, max_distance]``. The
    lattice carries ``PAD_NODES`` copies of its border on every side, so points off the map
    read the border value and have no gradient across it. ``distance`` is a read-only view:
    the values change only through ``lower`` and ``assign``.
    """

    def __init__(self, distance: np.ndarray, resolution: float, origin: tuple[float, float],
                 max_distance: float, pad: int = PAD_NODES) -> None:
        if distance.ndim != 2 or min(distance.shape) < 1:
            raise ValueError("distance must be a non-empty 2-D array")
        if not (resolution > 0 and max_distance > 0):
            raise ValueError("resolution and max_distance must be positive")
        d = np.clip(np.asarray(distance, dtype=np.float64), -max_distance, max_distance)
        self._data = np.pad(d, pad, mode="edge") if pad else d.copy()
        self.resolution = float(resolution)
        self.max_distance = float(max_distance)
        self.origin_x = float(origin[0]) - pad * self.resolution
        self.origin_y = float(origin[1]) - pad * self.resolution
        self.distance = self._data.view()
        self.distance.setflags(write=False)
        self._flat = self._data.reshape(-1)

    @property
    def shape(self) -> tuple[int, int]:
        rows, cols = self._data.shape
        return rows, cols

    def copy(self) -> LikelihoodField:
        """An independent field with the same lattice and values (to be lowered)."""
        return LikelihoodField(self._data, self.resolution, (self.origin_x, self.origin_y),
                               self.max_distance, pad=0)

    def lower(self, rows: slice, cols: slice, values: np.ndarray) -> None:
        """Take the minimum with ``values`` over a block of nodes: a wall added there."""
        block = self._data[rows, cols]
        np.minimum(block, np.clip(values, -self.max_distance, self.max_distance), out=block)

    def assign(self, rows: slice, cols: slice, values: np.ndarray) -> None:
        """Overwrite a block of nodes (clipped): the field of a map that changes both ways,
        as the mapper's own grid does (``rmr_algos.grid_field``)."""
        self._data[rows, cols] = np.clip(values, -self.max_distance, self.max_distance)

    def nodes_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Flat indices of the nodes nearest world points; points off the lattice are dropped."""
        rows, cols = self.shape
        i = np.rint((np.asarray(y) - self.origin_y) / self.resolution)
        j = np.rint((np.asarray(x) - self.origin_x) / self.resolution)
        on = (i >= 0) & (i < rows) & (j >= 0) & (j < cols)
        flat: np.ndarray = i[on].astype(np.intp) * cols + j[on].astype(np.intp)
        return flat

    def node_position(self, flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World (x, y) of nodes given by flat index."""
        i, j = np.divmod(flat, self.shape[1])
        return self.origin_x + j * self.resolution, self.origin_y + i * self.resolution

    @classmethod
    def from_grid(cls, grid: OccupancyGrid, max_distance: float = DEFAULT_MAX_DISTANCE_M
                  ) -> LikelihoodField:
        """The field of a grid's occupied cells, one node per cell centre (``signed_distance``)."""
        occupied = grid.occupied()
        res = grid.resolution
        if not occupied.any():
            raise ValueError("the map has no occupied cells to match against")
        origin = (grid.origin_x + res / 2.0, grid.origin_y + res / 2.0)
        return cls(signed_distance(occupied, res), res, origin, max_distance)

    @classmethod
    def from_polygons(cls, polygons: Sequence[np.ndarray],
                      resolution: float = DEFAULT_POLYGON_RESOLUTION_M,
                      max_distance: float = DEFAULT_MAX_DISTANCE_M) -> LikelihoodField:
        """The exact field of a polygon world (metres; the first polygon is the outer wall,
        its outside is wall; the others are solid obstacles), as ``mapio`` parses it.

        Better than a rasterised grid of the same world: the walls are where they are, not
        somewhere in a cell. A world too big for ``MAX_FIELD_NODES`` at ``resolution`` gets
        a coarser field (the bilinear field stays exact at the walls' scale).
        """
        polys = [np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in polygons]
        if not polys:
            raise ValueError("a world needs at least one polygon (the outer wall)")
        pts = np.concatenate(polys)
        span = pts.max(axis=0) - pts.min(axis=0) + 2.0 * max_distance
        resolution = max(resolution, math.sqrt(float(span[0] * span[1]) / MAX_FIELD_NODES))
        lo = np.floor(pts.min(axis=0) / resolution) * resolution - max_distance
        hi = pts.max(axis=0) + max_distance
        cols = int(math.ceil((hi[0] - lo[0]) / resolution)) + 1
        rows = int(math.ceil((hi[1] - lo[1]) / resolution)) + 1
        xs = lo[0] + np.arange(cols) * resolution
        ys = lo[1] + np.arange(rows) * resolution
        gx, gy = np.meshgrid(xs, ys)
        gx, gy = gx.reshape(-1), gy.reshape(-1)
        segments = np.concatenate([polygon_edges(p) for p in polys])
        unsigned = np.empty(gx.shape)
        for start in range(0, gx.size, NODE_CHUNK):
            part = slice(start, start + NODE_CHUNK)
            unsigned[part] = _segment_distance(gx[part], gy[part], segments, max_distance)
        solid = ~inside_polygon(polys[0], gx, gy)
        for poly in polys[1:]:
            solid |= inside_polygon(poly, gx, gy)
        d = np.where(solid, -unsigned, unsigned).reshape(rows, cols)
        return cls(d, resolution, (float(lo[0]), float(lo[1])), max_distance)

    def lookup(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(distance, d/dx, d/dy) at world points, by bilinear interpolation.

        The gradient is the exact derivative of the interpolant (as Hector SLAM takes it), so
        Gauss-Newton descends the very surface it evaluates; it is zero on the plateau.
        """
        rows, cols = self.shape
        inv = 1.0 / self.resolution
        fx = np.clip((x - self.origin_x) * inv, 0.0, cols - 1.0)
        fy = np.clip((y - self.origin_y) * inv, 0.0, rows - 1.0)
        j = np.minimum(fx.astype(np.intp), cols - 2)
        i = np.minimum(fy.astype(np.intp), rows - 2)
        tx = fx - j
        ty = fy - i
        idx = i * cols + j
        f = self._flat
        f00 = f[idx]
        f01 = f[idx + 1]
        f10 = f[idx + cols]
        f11 = f[idx + cols + 1]
        bottom = f00 + tx * (f01 - f00)
        top = f10 + tx * (f11 - f10)
        value = bottom + ty * (top - bottom)
        grad_x = ((f01 - f00) * (1.0 - ty) + (f11 - f10) * ty) * inv
        grad_y = (top - bottom) * inv
        return value, grad_x, grad_y

    def distance_at(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Interpolated signed distance only (for scoring and drawing)."""
        value, _, _ = self.lookup(np.atleast_1d(np.asarray(x, dtype=np.float64)),
                                  np.atleast_1d(np.asarray(y, dtype=np.float64)))
        return value


def _segment_distance(x: np.ndarray, y: np.ndarray, segments: np.ndarray,
                      cap: float) -> np.ndarray:
    """Distance from every point to the nearest segment (capped at ``cap``)."""
    x1, y1 = segments[:, 0][None, :], segments[:, 1][None, :]
    ex, ey = (segments[:, 2] - segments[:, 0])[None, :], (segments[:, 3] - segments[:, 1])[None, :]
    length_sq = ex * ex + ey * ey
    rx, ry = x[:, None] - x1, y[:, None] - y1
    t = np.clip((rx * ex + ry * ey) / np.where(length_sq > 0, length_sq, 1.0), 0.0, 1.0)
    dx, dy = rx - t * ex, ry - t * ey
    nearest: np.ndarray = np.minimum(np.sqrt((dx * dx + dy * dy).min(axis=1)), cap)
    return nearest
