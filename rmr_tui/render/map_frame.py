"""The occupancy map in braille (ASCII where the terminal has no UTF-8), north up: x to the
right, y up, in the map (world) frame.

Braille dots carry no colour of their own, so each character cell gets one foreground colour
(the most important layer among its dots: robot, goal, path, scan hits, walls, trail) and one
background: dark grey where the cell is mostly known free, the terminal's own where it is
unknown. Occupied cells are max-pooled into dots, so a one-cell wall never vanishes when
zoomed out; the free fraction is mean-pooled per character cell. Without braille
(``rmr_tui.render.glyphs``) the same layer that picks a cell's colour picks one ASCII
character for it, and free cells show a dot, as colour alone may not come through.

``MapFrame`` draws a scene into lines of Rich segments; the console's map panel
(``rmr_tui.ui.map_view``) shows them, and ``rmr-tui map show`` prints them, with no Textual.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial

import numpy as np
from rich.style import Style

from rmr_algos.grid import OccupancyGrid
from rmr_algos.kinematics import ROBOT_RADIUS_M
from rmr_algos.odometry import Pose
from rmr_tui.render.braille import (
    DOTS_PER_CELL_X,
    DOTS_PER_CELL_Y,
    Line,
    RowCache,
    cell_rows,
    circle_points,
    dots_to_bits,
    point_bits,
    runs_to_line,
)
from rmr_tui.render.glyphs import UNICODE, CellChars, Glyphs, current

# Zoom levels in metres per dot (a dot is square on a usual 1:2 terminal font).
M_PER_DOT: tuple[float, ...] = (0.0125, 0.025, 0.05, 0.1, 0.2, 0.4)
# Until the operator zooms, the finest level that shows this much across the shorter side.
AUTO_SPAN_M = 7.0
PAN_FRACTION = 0.25  # one pan key moves the view by this share of its width or height
FREE_BACKGROUND_FRACTION = 0.5  # a cell at least this free (by area) gets the free background
MAX_WAYPOINT_MARKS = 24  # more waypoints than this are shown as the line only
MIN_ROBOT_OUTLINE_DOTS = 2.0  # the footprint circle is drawn once it is this big (radius)
LINE_SAMPLES_PER_DOT = 2.0
EDGE_NUDGE_CELLS = 1e-6  # bin edges on a cell centre all fall the same way, despite rounding
MAX_LINE_SAMPLES_PER_VIEW = 8

# The Unicode marks (the ASCII ones are in rmr_tui.render.glyphs); headings in eighths of a
# turn, counter-clockwise from +x (east).
ROBOT_ARROWS = UNICODE.robot_arrows
GOAL_MARK = UNICODE.goal
WAYPOINT_MARK = UNICODE.waypoint
ORIGIN_MARK = UNICODE.origin
TOUR_MARKS = "123456789abcdefghijklmnopqrstuvwxyz"

# Cell layers; a later one wins the colour of a cell it shares.
BLANK, TRAIL, WALL, HIT, PATH, ORIGIN, WAYPOINT, TOUR, GOAL, ROBOT, MESSAGE = range(11)
FREE_CELL = MESSAGE + 1  # a blank cell over free floor: a character of its own, no layer's colour
FOREGROUND: dict[int, Style] = {
    BLANK: Style(),
    TRAIL: Style(color="grey50"),
    WALL: Style(color="bright_white", bold=True),
    HIT: Style(color="bright_green", bold=True),
    PATH: Style(color="bright_cyan", bold=True),
    ORIGIN: Style(color="grey66"),
    WAYPOINT: Style(color="bright_cyan", bold=True),
    TOUR: Style(color="magenta", bold=True),
    GOAL: Style(color="bright_magenta", bold=True),
    ROBOT: Style(color="bright_yellow", bold=True),
    MESSAGE: Style(color="bright_white", bold=True),
}
FREE_BACKGROUND = Style(bgcolor="grey23")
NO_BACKGROUND = Style()
NO_POINTS = np.zeros((0, 2))


@dataclass(frozen=True)
class MapScene:
    """What one frame of the map shows (all in the map frame, metres)."""

    grid: OccupancyGrid | None
    pose: Pose | None  # None: a map on its own, no robot (``rmr-tui map show``)
    hits: np.ndarray = field(default_factory=lambda: NO_POINTS)
    trail: np.ndarray = field(default_factory=lambda: NO_POINTS)
    path: tuple[tuple[float, float], ...] = ()
    goal: tuple[float, float] | None = None
    tour: tuple[tuple[float, float], ...] = ()  # a mapping tour's points, numbered on the map
    note: str = ""  # said in the title, e.g. why mapping is paused

    def key(self) -> tuple[object, ...]:
        """Equal keys: nothing visible changed. The grid is live, so its version is taken
        now; arrays compare by identity (the brain makes new ones when they change)."""
        version = -1 if self.grid is None else self.grid.version
        return (id(self.grid), version, self.pose, id(self.hits), id(self.trail),
                self.path, self.goal, self.tour, self.note)


@dataclass(frozen=True)
class MapTransform:
    """Map frame <-> dots and character cells for a view ``width`` x ``height`` cells."""

    centre_x: float
    centre_y: float
    m_per_dot: float
    width: int
    height: int

    @property
    def dot_width(self) -> int:
        return self.width * DOTS_PER_CELL_X

    @property
    def dot_height(self) -> int:
        return self.height * DOTS_PER_CELL_Y

    @property
    def m_per_char(self) -> float:
        """Width of one character cell in metres (the scale label)."""
        return self.m_per_dot * DOTS_PER_CELL_X

    def to_dots(self, x: np.ndarray | float,
                y: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Fractional dot coordinates (column, row from the top-left) of map points."""
        px = (np.asarray(x, dtype=float) - self.centre_x) / self.m_per_dot + self.dot_width / 2.0
        py = (self.centre_y - np.asarray(y, dtype=float)) / self.m_per_dot + self.dot_height / 2.0
        return px, py

    def to_world(self, px: np.ndarray | float,
                 py: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Map point at fractional dot coordinates (the inverse of ``to_dots``)."""
        x = self.centre_x + (np.asarray(px, dtype=float) - self.dot_width / 2.0) * self.m_per_dot
        y = self.centre_y - (np.asarray(py, dtype=float) - self.dot_height / 2.0) * self.m_per_dot
        return x, y

    def cell_centre_world(self, col: int, row: int) -> tuple[float, float]:
        """Map point at the centre of character cell (col, row): where a click points."""
        x, y = self.to_world((col + 0.5) * DOTS_PER_CELL_X, (row + 0.5) * DOTS_PER_CELL_Y)
        return float(x), float(y)

    def to_cell(self, x: float, y: float) -> tuple[int, int] | None:
        """Character cell (col, row) holding a map point, or None when off the view."""
        px, py = self.to_dots(x, y)
        if not (np.isfinite(px) and np.isfinite(py)):
            return None
        col, row = int(px // DOTS_PER_CELL_X), int(py // DOTS_PER_CELL_Y)
        if 0 <= col < self.width and 0 <= row < self.height:
            return col, row
        return None


def _reduce_axis(values: np.ndarray, cells_of: Callable[[np.ndarray], np.ndarray],
                 edges: np.ndarray, resolution: float, reduce: np.ufunc,
                 axis: int) -> tuple[np.ndarray, np.ndarray]:
    """Reduce grid ``values`` along ``axis`` into view bins; returns (binned, cells per bin).

    ``edges`` are the bins' edges in metres (rising, evenly spaced); ``cells_of`` maps metres
    to grid indices along this axis. A bin at least a cell wide takes every cell whose centre
    lies in it (so each cell lands in exactly one bin); a narrower bin takes the cell under
    its own centre. Bins off the grid get 0.
    """
    n = values.shape[axis]
    pad = [(0, 0), (0, 0)]
    pad[axis] = (0, 1)  # one empty cell past the end: the index for "off the grid"
    padded = np.pad(values, pad)
    step = float(edges[1] - edges[0])
    if step >= resolution:
        # First cell whose centre is at or past each edge (nudged so ties split one way).
        first = cells_of(edges + resolution * (0.5 + EDGE_NUDGE_CELLS))
        lo, hi = first[:-1], np.maximum(first[1:], first[:-1] + 1)
        inside = (hi > 0) & (lo < n)
        idx = np.clip(np.concatenate((lo, hi[-1:])), 0, n)
        binned = reduce.reduceat(padded, idx, axis=axis)
        binned = binned[:-1] if axis == 0 else binned[:, :-1]
        count = hi - lo
    else:
        cell = cells_of((edges[:-1] + edges[1:]) / 2.0)
        inside = (cell >= 0) & (cell < n)
        binned = np.take(padded, np.clip(cell, 0, n), axis=axis)
        count = np.ones(len(cell), dtype=np.int64)
    if axis == 0:
        binned[~inside, :] = 0
    else:
        binned[:, ~inside] = 0
    return binned, count


def pool(grid: OccupancyGrid, values: np.ndarray, y_edges: np.ndarray, x_edges: np.ndarray,
         reduce: np.ufunc) -> tuple[np.ndarray, np.ndarray]:
    """Reduce grid ``values`` over view bins (bottom-up rows); returns (pooled, cells per bin).

    The count is of the bin's whole area, on or off the grid.
    """
    def rows_of(y: np.ndarray) -> np.ndarray:
        return grid.world_to_cell(np.zeros_like(y), y)[0]

    def cols_of(x: np.ndarray) -> np.ndarray:
        return grid.world_to_cell(x, np.zeros_like(x))[1]

    res = grid.resolution
    by_rows, row_count = _reduce_axis(values, rows_of, y_edges, res, reduce, axis=0)
    pooled, col_count = _reduce_axis(by_rows, cols_of, x_edges, res, reduce, axis=1)
    return pooled, row_count[:, None] * col_count[None, :]


def grid_layers(grid: OccupancyGrid, view: MapTransform,
                occupied: np.ndarray, free: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(wall dots (dot rows, dot cols) bool, free background (cell rows, cell cols) bool).

    Occupancy is max-pooled into dots, so no wall cell vanishes when zoomed out; the free
    share is summed per character cell. Pooling runs bottom-up (grid rows grow with y) and is
    flipped to screen rows at the end.
    """
    s = view.m_per_dot
    left = view.centre_x - view.dot_width / 2.0 * s
    bottom = view.centre_y - view.dot_height / 2.0 * s

    def edges(start: float, count: int, step_dots: int) -> np.ndarray:
        return start + np.arange(count + 1) * step_dots * s

    walls, _ = pool(grid, occupied.view(np.uint8), edges(bottom, view.dot_height, 1),
                    edges(left, view.dot_width, 1), np.maximum)
    free_cells, area = pool(grid, free.astype(np.int32),
                            edges(bottom, view.height, DOTS_PER_CELL_Y),
                            edges(left, view.width, DOTS_PER_CELL_X), np.add)
    background = free_cells >= FREE_BACKGROUND_FRACTION * area
    return walls[::-1].astype(bool), background[::-1]


def polyline_points(px: np.ndarray, py: np.ndarray, dot_width: int, dot_height: int) -> tuple[np.ndarray, np.ndarray]:
    """Points (dot units) along the segments joining consecutive points, close enough that no
    dot is skipped, in one vectorised pass; a segment running far off a view of that many
    dots gets no more samples than crossing it a few times."""
    if len(px) <= 1:
        return px, py
    dx, dy = np.diff(px), np.diff(py)
    finite = np.isfinite(dx) & np.isfinite(dy)
    n = np.where(finite, np.ceil(np.maximum(abs(dx), abs(dy)) * LINE_SAMPLES_PER_DOT), 0)
    n = np.minimum(n, MAX_LINE_SAMPLES_PER_VIEW * (dot_width + dot_height))
    n = n.astype(np.intp) + 1
    seg = np.repeat(np.arange(len(n)), n)
    first = np.cumsum(n) - n
    t = (np.arange(int(n.sum())) - first[seg]) / np.maximum(n[seg] - 1, 1)
    return px[:-1][seg] + dx[seg] * t, py[:-1][seg] + dy[seg] * t


def tour_mark(number: int) -> str:
    """Tour points are numbered 1-9, then lettered, so each stays one cell wide."""
    return TOUR_MARKS[(number - 1) % len(TOUR_MARKS)]


def robot_arrow(theta: float, arrows: str = ROBOT_ARROWS) -> str:
    """The arrow nearest to the heading (north up, counter-clockwise positive), among
    ``arrows`` evenly spaced round the turn from east."""
    step = int(round(theta / (2 * math.pi / len(arrows)))) % len(arrows)
    return arrows[step]


def cell_chars(cells: CellChars | None) -> dict[int, str] | None:
    """Each layer's character where braille cannot be drawn (None: braille)."""
    if cells is None:
        return None
    return {TRAIL: cells.trail, WALL: cells.wall, HIT: cells.hit, PATH: cells.path,
            ROBOT: cells.robot, FREE_CELL: cells.free}


class MapFrame:
    """Renders scenes for one view. The pooled grid is kept while the grid does not change;
    the robot, the scan, the trail and the path are overlaid on it as bits set from their
    points; a row whose text and colours are those of the last frame keeps its segments (the
    same ``Line`` object, so a panel can tell at once that it needs no repaint)."""

    def __init__(self, view: MapTransform, glyphs: Glyphs | None = None) -> None:
        self.view = view
        self.glyphs = glyphs if glyphs is not None else current()
        self._chars = cell_chars(self.glyphs.cells)
        self._grid_key: int | None = None
        self._wall_bits = np.zeros((view.height, view.width), dtype=np.uint8)
        self._background = np.zeros((view.height, view.width), dtype=bool)
        self._classes: tuple[tuple[float, float, float], np.ndarray, np.ndarray] | None = None  # pooled last
        self._rows: RowCache[Line] = RowCache(view.height)

    def _pool_grid(self, grid: OccupancyGrid | None) -> None:
        key = grid.contents if grid is not None else None  # renewed by every change of the cells
        if key == self._grid_key:
            return
        self._grid_key = key
        if grid is None:
            self._wall_bits[:] = 0
            self._background[:] = False
            self._classes = None
            return
        # A scan changes the log-odds of hundreds of cells but rarely what they show.
        occupied, free = grid.occupied(), grid.free()
        where = (grid.origin_x, grid.origin_y, grid.resolution)
        kept = self._classes
        if kept is not None and kept[0] == where and np.array_equal(kept[1], occupied) \
                and np.array_equal(kept[2], free):
            return
        self._classes = (where, occupied, free)
        walls, self._background = grid_layers(grid, self.view, occupied, free)
        self._wall_bits = dots_to_bits(walls)

    def _bits(self, px: np.ndarray | float, py: np.ndarray | float) -> np.ndarray:
        return point_bits(px, py, self.view.width, self.view.height)

    def render(self, scene: MapScene, message: Sequence[str] = ()) -> list[Line]:
        view = self.view
        if view.width <= 0 or view.height <= 0:
            return [[] for _ in range(max(0, view.height))]
        self._pool_grid(scene.grid)
        none = np.zeros((view.height, view.width), dtype=np.uint8)
        trail_bits = self._bits(*view.to_dots(scene.trail[:, 0], scene.trail[:, 1])) if len(scene.trail) else none
        hit_bits = self._bits(*view.to_dots(scene.hits[:, 0], scene.hits[:, 1])) if len(scene.hits) else none
        path_bits = none
        if scene.path:
            points = np.asarray(scene.path, dtype=float)
            px, py = view.to_dots(points[:, 0], points[:, 1])
            path_bits = self._bits(*polyline_points(px, py, view.dot_width, view.dot_height))
        pose = scene.pose
        radius = ROBOT_RADIUS_M / view.m_per_dot
        robot_bits = none
        if pose is not None and radius >= MIN_ROBOT_OUTLINE_DOTS:
            cx, cy = view.to_dots(pose.x, pose.y)
            robot_bits = self._bits(*circle_points(float(cx), float(cy), radius))

        wall_bits = self._wall_bits
        hit_bits = np.where(wall_bits != 0, 0, hit_bits).astype(np.uint8)  # the map wins where it has the wall
        layers = ((TRAIL, trail_bits), (WALL, wall_bits), (HIT, hit_bits), (PATH, path_bits), (ROBOT, robot_bits))
        bits = np.zeros((view.height, view.width), dtype=np.uint8)
        layer = np.full(bits.shape, BLANK, dtype=np.int8)
        for kind, layer_bits in layers:
            bits |= layer_bits
            layer[layer_bits != 0] = kind
        codes = np.where((layer == BLANK) & self._background, FREE_CELL, layer)
        rows = [list(r) for r in cell_rows(bits, codes, self._chars)]

        g = self.glyphs
        marks: list[tuple[float, float, str, int]] = [(0.0, 0.0, g.origin, ORIGIN)]
        if len(scene.path) <= MAX_WAYPOINT_MARKS:
            marks += [(x, y, g.waypoint, WAYPOINT) for x, y in scene.path]
        marks += [(x, y, tour_mark(n), TOUR) for n, (x, y) in enumerate(scene.tour, start=1)]
        if scene.goal is not None:
            marks.append((scene.goal[0], scene.goal[1], g.goal, GOAL))
        if pose is not None:
            marks.append((pose.x, pose.y, robot_arrow(pose.theta, g.robot_arrows), ROBOT))
        for x, y, char, kind in marks:
            cell = view.to_cell(x, y)
            if cell is not None and layer[cell[1], cell[0]] <= kind:
                rows[cell[1]][cell[0]] = char
                layer[cell[1], cell[0]] = kind
        self._overlay_message(rows, layer, message)
        codes = layer.astype(np.int16) * 2 + self._background  # the colours: layer and background
        return [self._rows.row(i, text, codes[i], partial(self._strip, text, codes[i]))
                for i, text in enumerate("".join(chars) for chars in rows)]

    def _overlay_message(self, rows: list[list[str]], layer: np.ndarray,
                         message: Sequence[str]) -> None:
        """Centred lines just below the middle, a blank cell either side to read well."""
        height, width = layer.shape
        first = max(0, min(height // 2 + 2, height - len(message)))
        for i, line in enumerate(message[: height]):
            text = f" {line} "[:width]
            col = max(0, (width - len(text)) // 2)
            rows[first + i][col:col + len(text)] = list(text)
            layer[first + i, col:col + len(text)] = MESSAGE

    @staticmethod
    def _strip(text: str, codes: np.ndarray) -> Line:
        """Runs of equal (layer, background) codes become one segment each."""
        return runs_to_line(text, codes, lambda c: FOREGROUND[c // 2] + (FREE_BACKGROUND if c % 2 else NO_BACKGROUND))


