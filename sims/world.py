"""The simulated world: wall polygons read from the course simulator's world format, or any
map file (``sims.gridworld``) behind the same ``SimWorld`` interface.

A world file lists one polygon per line in centimetres, ``N [x,y] [x,y] ... //comment``.
The first polygon is the outer wall, the others are obstacles; every polygon is closed.
Inside, everything is metres, and the walls are kept as one (M, 4) segment array so that
collision checks and ray casting are single numpy expressions.

The simulator asks a world four things (``SimWorld``): where a ray first hits a wall, the
nearest wall, whether a point is on the floor, and its bounds. ``load_sim_world`` reads any
map file by its content: a polygon world stays a :class:`World`, a map_server PGM + YAML or
a seed text map becomes a :class:`sims.gridworld.GridWorld`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Protocol

import numpy as np

from rmr_algos._jit import use_jit as _use_jit
from rmr_algos.geometry import inside_polygon, polygon_area, polygon_edges
from rmr_algos.grid import OccupancyGrid
from rmr_algos.mapio import MapFormatError, detect_format, load_map, parse_polygon_world, read_text_file
from rmr_algos.raster import rasterise_world

__all__ = ["World", "SimWorld", "WorldFormatError", "parse_world", "load_world", "load_sim_world", "start_problem",
           "cast_on_segments", "warm_up", "DEFAULT_WORLD"]

MIN_POINTS = 2  # a 2-point polygon is a single wall segment
MIN_FLOOR_M2 = 0.01  # an outer wall enclosing less than 10 x 10 cm is a mistake
DEFAULT_WORLD_NAME = "arena.txt"


def shipped_maps() -> Path:
    """The maps that come with rmr-tui: the wheel's copy (the data package ``sims.maps``),
    or the top-level ``maps/`` of a checkout (an editable install or the source tree)."""
    installed = Path(str(resources.files("sims"))) / "maps"
    if (installed / DEFAULT_WORLD_NAME).is_file():
        return installed
    return Path(__file__).resolve().parent.parent / "maps"


DEFAULT_WORLD = shipped_maps() / DEFAULT_WORLD_NAME

WorldFormatError = MapFormatError  # a malformed world: ``FILE:LINE: what is wrong``
PARALLEL_EPS = 1e-12  # |cross(ray, segment)| below this: the ray runs along the segment


class SimWorld(Protocol):
    """What the simulator needs of a world, polygons or grid (metres, radians)."""

    def cast_rays(self, x: float, y: float, directions: np.ndarray, limit: float = math.inf) -> np.ndarray:
        """Distance along each world-frame direction from ``(x, y)`` to the first wall;
        ``inf`` where nothing is hit (a ray may stop looking beyond ``limit``)."""
        ...

    def nearest_wall(self, x: float, y: float) -> tuple[float, float, float]:
        """Distance from ``(x, y)`` to the nearest wall and the nearest wall point."""
        ...

    def floor_problem(self, x: float, y: float) -> str | None:
        """Why ``(x, y)`` is not on the floor (``"is inside an obstacle"``), or None."""
        ...

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the world (metres)."""
        ...

    def known_map(self, resolution: float) -> OccupancyGrid:
        """The whole truth as an occupancy grid (a grid world keeps its own resolution)."""
        ...


@dataclass(frozen=True, eq=False)
class World:
    """Wall polygons in metres; the first is the outer wall."""

    polygons: tuple[np.ndarray, ...]
    _segments: np.ndarray = field(init=False, repr=False)
    _seg_cols: tuple[np.ndarray, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.polygons:
            raise ValueError("a world needs at least one polygon (the outer wall)")
        polys = []
        for poly in self.polygons:
            arr = np.array(poly, dtype=float).reshape(-1, 2)
            if arr.shape[0] < MIN_POINTS:
                raise ValueError(f"a polygon needs at least {MIN_POINTS} points")
            arr.setflags(write=False)
            polys.append(arr)
        object.__setattr__(self, "polygons", tuple(polys))
        segs = np.concatenate([polygon_edges(p) for p in polys])
        segs.setflags(write=False)
        object.__setattr__(self, "_segments", segs)
        # Precomputed once for the per-step collision query (the hot path of the simulator).
        x1, y1 = segs[:, 0].copy(), segs[:, 1].copy()
        ex, ey = segs[:, 2] - x1, segs[:, 3] - y1
        length_sq = ex * ex + ey * ey
        inv = 1.0 / np.where(length_sq > 0, length_sq, 1.0)
        object.__setattr__(self, "_seg_cols", (x1, y1, ex, ey, ex * inv, ey * inv))

    def segments(self) -> np.ndarray:
        """All wall segments as a read-only (M, 4) array of ``x1, y1, x2, y2`` (metres)."""
        return self._segments

    def nearest_wall(self, x: float, y: float) -> tuple[float, float, float]:
        """Distance (m) from ``(x, y)`` to the nearest wall and the nearest wall point."""
        x1, y1, ex, ey, ex_n, ey_n = self._seg_cols
        rx = x - x1
        ry = y - y1
        t = rx * ex_n + ry * ey_n
        np.maximum(t, 0.0, out=t)
        np.minimum(t, 1.0, out=t)
        dx = t * ex - rx
        dy = t * ey - ry
        dist_sq = dx * dx + dy * dy
        k = int(dist_sq.argmin())
        tk = float(t[k])
        return (math.sqrt(float(dist_sq[k])), float(x1[k]) + tk * float(ex[k]),
                float(y1[k]) + tk * float(ey[k]))

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` over every polygon point (metres)."""
        pts = np.concatenate(self.polygons)
        xmin, ymin = pts.min(axis=0)
        xmax, ymax = pts.max(axis=0)
        return float(xmin), float(ymin), float(xmax), float(ymax)

    def cast_rays(self, x: float, y: float, directions: np.ndarray, limit: float = math.inf) -> np.ndarray:
        """Ranges to the first segment hit along each direction (every ray is exact, so
        ``limit`` is not needed)."""
        return cast_on_segments(self._segments, x, y, directions)

    def floor_problem(self, x: float, y: float) -> str | None:
        """On the floor: inside the outer wall, outside every obstacle."""
        outer, *obstacles = self.polygons
        if not inside_polygon(outer, x, y):
            return "is outside the arena's outer wall"
        if any(inside_polygon(p, x, y) for p in obstacles):
            return "is inside an obstacle"
        return None

    def known_map(self, resolution: float) -> OccupancyGrid:
        """The polygons rasterised (``rmr_algos.raster``), as the map readers do."""
        return rasterise_world(list(self.polygons), resolution)


def cast_on_segments(segments: np.ndarray, x: float, y: float, directions: np.ndarray,
                     *, use_jit: bool | None = None) -> np.ndarray:
    """Distance along each world-frame direction (rad) from ``(x, y)`` to the first segment hit;
    ``inf`` where a ray hits nothing.

    Solves ``origin + t * d = p1 + u * e`` for all rays and segments at once:
    ``t = cross(p1 - o, e) / cross(d, e)``, ``u = cross(p1 - o, d) / cross(d, e)``. ``use_jit``:
    the compiled loop (``sims.ray_kernel``) or these numpy lines; None, the loop if numba is there.
    """
    if _use_jit(use_jit):
        from sims.ray_kernel import cast_kernel  # numba only once the simulator casts

        return cast_kernel(np.ascontiguousarray(segments, dtype=np.float64), float(x), float(y),
                           np.cos(directions), np.sin(directions), PARALLEL_EPS)
    dx = np.cos(directions)[:, None]
    dy = np.sin(directions)[:, None]
    px = (segments[:, 0] - x)[None, :]
    py = (segments[:, 1] - y)[None, :]
    ex = (segments[:, 2] - segments[:, 0])[None, :]
    ey = (segments[:, 3] - segments[:, 1])[None, :]
    denom = dx * ey - dy * ex
    denom[np.abs(denom) <= PARALLEL_EPS] = np.inf  # parallel: no crossing
    inv = 1.0 / denom
    u = px * dy
    u -= py * dx
    u *= inv
    t = px * ey - py * ex  # the same for every ray: a (1, M) row
    t = t * inv
    t[(t <= 0.0) | (u < 0.0) | (u > 1.0)] = np.inf
    nearest: np.ndarray = t.min(axis=1)
    return nearest


def warm_up() -> None:
    """Load (or compile) the compiled cast now: a simulator serving in real time should not
    spend its first scan on it."""
    segments = np.array([[1.0, -1.0, 1.0, 1.0]])
    segments.setflags(write=False)  # as a World's are: numba compiles read-only arrays apart
    cast_on_segments(segments, 0.0, 0.0, np.zeros(1))


def parse_world(text: str, source: str = "<world>") -> World:
    """Parse world text (centimetres) into a :class:`World` (metres).

    The one parser of this format lives in ``rmr_algos.mapio`` (maps are read from worlds
    too); its errors already read ``FILE:LINE: what is wrong``, and it refuses worlds beyond
    the bounds of ``rmr_algos.map_limits`` (a coordinate of 1e300, a world 100 km across), so
    the simulator never starts in one. The outer wall must enclose some floor, or there is
    nowhere to put the robot.
    """
    polygons = parse_polygon_world(text, source)
    if polygon_area(polygons[0]) < MIN_FLOOR_M2:
        raise WorldFormatError(f"{source}: the outer wall (the first polygon) encloses no floor")
    return World(tuple(polygons))


def start_problem(world: SimWorld, x: float, y: float, clearance: float) -> str | None:
    """Why the robot cannot start at (x, y), or None: it must stand on the floor (inside the
    outer wall, outside every obstacle; on a grid, a free cell), at least ``clearance`` from
    any wall."""
    problem = world.floor_problem(x, y)
    if problem is not None:
        return f"({x:.2f}, {y:.2f}) {problem}"
    distance, _, _ = world.nearest_wall(x, y)
    if distance < clearance:
        return f"({x:.2f}, {y:.2f}) is {100 * distance:.0f} cm from a wall; the robot needs {100 * clearance:.1f} cm"
    return None


def load_world(path: str | Path) -> World:
    """Read and parse a world file; raises WorldFormatError (one line naming the file and
    line) or OSError, nothing else."""
    path = Path(path)
    return parse_world(read_text_file(path), str(path))


def load_sim_world(path: str | Path) -> SimWorld:
    """The simulator's world from any map file, told apart by content
    (``rmr_algos.mapio.detect_format``): a course polygon world as :class:`World`, a map_server
    PGM + YAML or a seed text map as a :class:`GridWorld` of its occupied cells (a seed map
    lists only those, so every other cell of it is floor). Raises MapFormatError or OSError."""
    path = Path(path)
    kind = detect_format(path)
    if kind == "world":
        return load_world(path)
    from sims.gridworld import GridWorld  # its compiled ray cast (numba) only for map-file worlds

    grid = load_map(path, unlisted="free") if kind == "seedmap" else load_map(path)
    return GridWorld(grid, str(path))
