"""The lidar sweep in braille, robot-centred: forward is up, the robot's left is screen left.
Without braille (``rmr_tui.render.glyphs``) each cell gets one ASCII character for its layer,
and the robot's centre a ``^``.

A Line API widget: the rows are rebuilt into a strip cache once per new scan, zoom or resize
(one vectorised pass over the points), and ``render_line`` only hands out cached strips.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import partial

import numpy as np
from rich.style import Style
from textual.geometry import Size
from textual.strip import Strip
from textual.widget import Widget

from rmr_algos.kinematics import ROBOT_RADIUS_M
from rmr_tui.link.lidar import Scan
from rmr_tui.render.braille import (
    DOTS_PER_CELL_X,
    DOTS_PER_CELL_Y,
    BrailleCanvas,
    RowCache,
    cell_rows,
    point_bits,
    runs_to_line,
)
from rmr_tui.render.glyphs import CellChars, Glyphs, current
from rmr_tui.ui.repaint import refresh_changed_rows, set_border

# Zoom levels: the radius (m) that fits in the panel. The default fits a 4 m sweep.
RANGES_M: tuple[float, ...] = (1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0)
DEFAULT_RANGE_M = 4.0
RING_SPACING_M = 1.0
# Dots kept free between the outermost ring and the panel edge.
EDGE_MARGIN_DOTS = 1.0
# The heading mark is at least this long (dots) so it shows even when zoomed far out.
MIN_HEADING_DOTS = 3.0
# The robot outline is drawn only when it is at least this big (dots radius).
MIN_ROBOT_OUTLINE_DOTS = 2.0
CHEVRON_HALF_WIDTH = 0.6  # of the chevron's length

# Cell layers, later ones win the colour of a cell they share.
BLANK, RING, HIT, ROBOT, LABEL, MESSAGE = range(6)
STYLES: dict[int, Style] = {
    BLANK: Style(),
    RING: Style(color="grey35"),
    HIT: Style(color="bright_green", bold=True),
    ROBOT: Style(color="bright_yellow", bold=True),
    LABEL: Style(color="grey58"),
    MESSAGE: Style(color="bright_white", bold=True),
}


def cell_chars(cells: CellChars | None) -> dict[int, str] | None:
    """Each layer's character where braille cannot be drawn (None: braille)."""
    if cells is None:
        return None
    return {RING: cells.ring, HIT: cells.hit, ROBOT: cells.robot}


def scan_points(scan: Scan, max_range_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Robot-frame (x forward, y left) of the valid returns within ``max_range_m``."""
    keep = np.asarray(scan.valid, dtype=bool) & (np.asarray(scan.ranges) <= max_range_m)
    r = np.asarray(scan.ranges)[keep]
    a = np.asarray(scan.angles)[keep]
    return r * np.cos(a), r * np.sin(a)


class LidarFrame:
    """Everything one frame of the sweep needs, rendered to strips for a given cell size."""

    def __init__(self, width: int, height: int, range_m: float, glyphs: Glyphs | None = None) -> None:
        self.glyphs = glyphs if glyphs is not None else current()
        self._chars = cell_chars(self.glyphs.cells)
        # The heading: a chevron of braille dots, or where there are no dots one character.
        self._centre_mark = self.glyphs.cells.sweep_robot if self.glyphs.cells is not None else ""
        self.width = width
        self.height = height
        self.range_m = range_m
        self.cx = width * DOTS_PER_CELL_X / 2.0
        self.cy = height * DOTS_PER_CELL_Y / 2.0
        radius_dots = max(0.0, min(self.cx, self.cy) - EDGE_MARGIN_DOTS)
        self.scale = radius_dots / range_m  # dots per metre
        self.rings = BrailleCanvas(width, height)
        self.robot = BrailleCanvas(width, height)
        self.labels: list[tuple[int, int, str]] = []
        self._draw_rings()
        self._draw_robot()
        self._ring_bits = self.rings.cell_bits()
        self._robot_bits = self.robot.cell_bits()
        self._rows: RowCache[Strip] = RowCache(height)

    def to_dots(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Robot frame (m) to dot coordinates: forward up, left to the left."""
        return self.cx - y * self.scale, self.cy - x * self.scale

    def _draw_rings(self) -> None:
        count = int(math.floor(self.range_m / RING_SPACING_M + 1e-9))
        spacing_cells = RING_SPACING_M * self.scale / DOTS_PER_CELL_X
        for k in range(1, count + 1):
            r_m = k * RING_SPACING_M
            self.rings.circle(self.cx, self.cy, r_m * self.scale)
            text = f"{r_m:g}m" if spacing_cells >= 3 or k == count else f"{r_m:g}"
            if spacing_cells < len(text) + 1 and k != count:
                continue  # rings too close for every label: keep the outermost
            # Just inside the ring where it crosses the right-hand horizontal axis.
            col = int((self.cx + r_m * self.scale) // DOTS_PER_CELL_X) - len(text)
            row = int(self.cy // DOTS_PER_CELL_Y)
            if 0 <= row < self.height and col >= 0:
                self.labels.append((row, col, text))

    def _draw_robot(self) -> None:
        radius = ROBOT_RADIUS_M * self.scale
        if radius >= MIN_ROBOT_OUTLINE_DOTS:
            self.robot.circle(self.cx, self.cy, radius)
        if self._centre_mark:
            return
        # A chevron pointing forward (up): the heading mark.
        tip = max(MIN_HEADING_DOTS, radius * 1.5)
        half = tip * CHEVRON_HALF_WIDTH
        self.robot.line(self.cx - half, self.cy + 1, self.cx, self.cy - tip)
        self.robot.line(self.cx + half, self.cy + 1, self.cx, self.cy - tip)

    def render(self, scan: Scan | None, message: Sequence[str] = ()) -> list[Strip]:
        """One strip per cell row: rings dim, hits bright, robot on top, then the text."""
        hit_bits = np.zeros((self.height, self.width), dtype=np.uint8)
        if scan is not None and len(scan):
            x, y = scan_points(scan, self.range_m)
            hit_bits = point_bits(*self.to_dots(x, y), self.width, self.height)
        bits = self._ring_bits | hit_bits | self._robot_bits
        layer = np.full(bits.shape, BLANK, dtype=np.int8)
        layer[self._ring_bits != 0] = RING
        layer[hit_bits != 0] = HIT
        layer[self._robot_bits != 0] = ROBOT
        rows = [list(r) for r in cell_rows(bits, layer, self._chars)]
        if self._centre_mark:
            self._overlay(rows, layer, int(self.cy // DOTS_PER_CELL_Y), int(self.cx // DOTS_PER_CELL_X),
                          self._centre_mark, ROBOT)
        for row, col, text in self.labels:
            self._overlay(rows, layer, row, col, text, LABEL)
        self._overlay_message(rows, layer, message)
        return [self._rows.row(i, text, layer[i], partial(self._strip, text, layer[i]))
                for i, text in enumerate("".join(chars) for chars in rows)]

    def _overlay(self, rows: list[list[str]], layer: np.ndarray, row: int, col: int,
                 text: str, kind: int) -> None:
        if not 0 <= row < self.height:
            return
        text = text[: max(0, self.width - col)]
        rows[row][col:col + len(text)] = list(text)
        layer[row, col:col + len(text)] = kind

    def _overlay_message(self, rows: list[list[str]], layer: np.ndarray,
                         message: Sequence[str]) -> None:
        """Centred lines just below the robot, with a blank cell either side to read well."""
        first = int(self.cy // DOTS_PER_CELL_Y) + 2
        if first + len(message) > self.height:
            first = max(0, self.height - len(message))
        for i, line in enumerate(message):
            text = f" {line} "[: self.width]
            col = max(0, (self.width - len(text)) // 2)
            self._overlay(rows, layer, first + i, col, text, MESSAGE)

    def _strip(self, text: str, layer_row: np.ndarray) -> Strip:
        return Strip(runs_to_line(text, layer_row, STYLES.__getitem__), len(text))


class LidarView(Widget):
    """Shows the latest scan; ``show`` is cheap when nothing changed."""

    DEFAULT_CSS = """
    LidarView {
        width: 1fr;
        height: 1fr;
    }
    """

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self._scan: Scan | None = None
        self._message: tuple[str, ...] = ()
        self._range_index = RANGES_M.index(DEFAULT_RANGE_M)
        self._frame: LidarFrame | None = None
        self._strips: list[Strip] | None = None
        self._update_title()

    @property
    def range_m(self) -> float:
        return RANGES_M[self._range_index]

    @property
    def scan(self) -> Scan | None:
        return self._scan

    @property
    def message(self) -> tuple[str, ...]:
        return self._message

    def show(self, scan: Scan | None, message: Sequence[str] = ()) -> bool:
        """Take a new scan and overlay text; redraws only if either changed."""
        message = tuple(message)
        if scan is self._scan and message == self._message:
            return False
        self._scan = scan
        self._message = message
        old, self._strips = self._strips, None
        if old is None or not self.is_mounted:
            self.refresh()
        else:
            refresh_changed_rows(self, old, self._ensure_strips(self.size))
        return True

    def zoom(self, steps: int) -> bool:
        """Positive steps zoom in (a smaller range fills the panel)."""
        index = min(len(RANGES_M) - 1, max(0, self._range_index - steps))
        if index == self._range_index:
            return False
        self._range_index = index
        self._frame = None
        self._strips = None
        self._update_title()
        self.refresh()
        return True

    _address = ""

    def set_address(self, address: str) -> None:
        """Name the lidar's own address and port under the sweep (the base has its own)."""
        if address != self._address:
            self._address = address
            self._update_title()

    def _update_title(self) -> None:
        sep = current().sep
        set_border(self, f"Lidar {sep} {self.range_m:g} m",
                   f"{self._address} {sep} [ ] zoom" if self._address else "[ ] zoom")

    def on_resize(self) -> None:
        self._frame = None
        self._strips = None

    def _ensure_strips(self, size: Size) -> list[Strip]:
        frame = self._frame
        if frame is None or (frame.width, frame.height) != (size.width, size.height):
            frame = self._frame = LidarFrame(size.width, size.height, self.range_m)
            self._strips = None
        if self._strips is None:
            self._strips = frame.render(self._scan, self._message)
        return self._strips

    def render_line(self, y: int) -> Strip:
        size = self.size
        strips = self._ensure_strips(size)
        if 0 <= y < len(strips):
            return strips[y]
        return Strip.blank(size.width)
