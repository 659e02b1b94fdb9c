"""A numpy braille canvas: each character cell holds 2 x 4 dots, so a terminal becomes a
bitmap four times finer vertically and twice horizontally.

Dots are addressed as (column, row) from the top-left, like pixels. Plotting is vectorised:
the canvas keeps a boolean dot grid and folds it into cell bit masks in one reduction, so a
lidar scan of hundreds of points costs a few numpy calls, not a Python loop.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Generic, TypeVar

import numpy as np
from rich.segment import Segment
from rich.style import Style

BRAILLE_BASE = 0x2800
DOTS_PER_CELL_X = 2
DOTS_PER_CELL_Y = 4
# Unicode braille bit of the dot at [row within cell, column within cell].
DOT_BITS = np.array(
    [[0x01, 0x08],
     [0x02, 0x10],
     [0x04, 0x20],
     [0x40, 0x80]],
    dtype=np.uint8,
)
# Samples per dot of circumference when drawing a circle: enough that no dot is skipped.
CIRCLE_SAMPLES_PER_DOT = 2.0
MIN_CIRCLE_SAMPLES = 8
BLANK = " "


class BrailleCanvas:
    """``width`` x ``height`` character cells = ``2 width`` x ``4 height`` dots."""

    def __init__(self, width: int, height: int) -> None:
        if width < 0 or height < 0:
            raise ValueError("canvas size must not be negative")
        self.width = width
        self.height = height
        self.dots = np.zeros((height * DOTS_PER_CELL_Y, width * DOTS_PER_CELL_X), dtype=bool)

    @property
    def dot_width(self) -> int:
        return self.width * DOTS_PER_CELL_X

    @property
    def dot_height(self) -> int:
        return self.height * DOTS_PER_CELL_Y

    def clear(self) -> None:
        self.dots[:] = False

    def plot(self, px: np.ndarray | float, py: np.ndarray | float) -> int:
        """Set the dots nearest to (px, py) (dot units, may be fractional); points off the
        canvas or not finite are dropped. Returns how many points landed."""
        x = np.floor(np.asarray(px, dtype=float)).ravel()
        y = np.floor(np.asarray(py, dtype=float)).ravel()
        inside = (
            np.isfinite(x) & np.isfinite(y)
            & (x >= 0) & (x < self.dot_width) & (y >= 0) & (y < self.dot_height)
        )
        self.dots[y[inside].astype(np.intp), x[inside].astype(np.intp)] = True
        return int(np.count_nonzero(inside))

    def circle(self, cx: float, cy: float, radius: float) -> None:
        """Outline of a circle centred on dot (cx, cy), radius in dots."""
        self.plot(*circle_points(cx, cy, radius))

    def line(self, x0: float, y0: float, x1: float, y1: float) -> None:
        """A straight segment between two dot positions."""
        n = int(np.ceil(max(abs(x1 - x0), abs(y1 - y0)) * CIRCLE_SAMPLES_PER_DOT)) + 1
        t = np.linspace(0.0, 1.0, n)
        self.plot(x0 + (x1 - x0) * t, y0 + (y1 - y0) * t)

    def cell_bits(self) -> np.ndarray:
        """(height, width) uint8 braille bit masks, one per cell."""
        return dots_to_bits(self.dots)

    def rows(self, blank: str = BLANK) -> list[str]:
        """The canvas as text, one string per cell row; empty cells become ``blank``."""
        return bits_to_rows(self.cell_bits(), blank)


def circle_points(cx: float, cy: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Points (dot units) along a circle centred on dot (cx, cy), close enough that no dot of
    its outline is skipped; none for a radius that is not positive."""
    if radius <= 0:
        return np.zeros(0), np.zeros(0)
    n = max(MIN_CIRCLE_SAMPLES, int(np.ceil(2 * np.pi * radius * CIRCLE_SAMPLES_PER_DOT)))
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return cx + radius * np.cos(a), cy + radius * np.sin(a)


def dots_to_bits(dots: np.ndarray) -> np.ndarray:
    """A (4 rows, 2 cols per cell) boolean dot grid folded into (rows, cols) uint8 bit masks."""
    height, width = dots.shape[0] // DOTS_PER_CELL_Y, dots.shape[1] // DOTS_PER_CELL_X
    blocks = dots.reshape(height, DOTS_PER_CELL_Y, width, DOTS_PER_CELL_X)
    weighted = blocks * DOT_BITS[None, :, None, :]
    bits: np.ndarray = weighted.sum(axis=(1, 3), dtype=np.uint16).astype(np.uint8)
    return bits


def point_bits(px: np.ndarray | float, py: np.ndarray | float, width: int, height: int) -> np.ndarray:
    """The (height, width) bit masks that plotting the points on a canvas of that many cells
    would give (``BrailleCanvas.plot``, then ``cell_bits``), at a cost per point rather than per
    dot: a scan or a trail on a large map touches few of its cells."""
    x = np.floor(np.asarray(px, dtype=float)).ravel()
    y = np.floor(np.asarray(py, dtype=float)).ravel()
    inside = (np.isfinite(x) & np.isfinite(y) & (x >= 0) & (x < width * DOTS_PER_CELL_X)
              & (y >= 0) & (y < height * DOTS_PER_CELL_Y))
    xi, yi = x[inside].astype(np.intp), y[inside].astype(np.intp)
    bits = np.zeros((height, width), dtype=np.uint8)
    np.bitwise_or.at(bits, (yi // DOTS_PER_CELL_Y, xi // DOTS_PER_CELL_X),
                     DOT_BITS[yi % DOTS_PER_CELL_Y, xi % DOTS_PER_CELL_X])
    return bits


def bits_to_rows(bits: np.ndarray, blank: str = BLANK) -> list[str]:
    """Turn a (rows, cols) array of braille bit masks into one string per row.

    Empty cells become ``blank`` (a space by default: some terminals draw U+2800 as a box).
    """
    codes = bits.astype(np.uint32) + BRAILLE_BASE
    codes[bits == 0] = ord(blank)
    if codes.size == 0:
        return [""] * bits.shape[0]
    # UTF-32 bytes of each row decode in one call instead of chr() per cell.
    flat = np.ascontiguousarray(codes, dtype="<u4").tobytes().decode("utf-32-le")
    w = bits.shape[1]
    return [flat[i * w:(i + 1) * w] for i in range(bits.shape[0])]


def cell_rows(bits: np.ndarray, codes: np.ndarray, chars: Mapping[int, str] | None) -> list[str]:
    """The cells as text: braille from their dots, or, where the terminal cannot show braille
    (``chars`` given), one character per cell looked up by its ``codes`` (unknown codes blank)."""
    if chars is None:
        return bits_to_rows(bits)
    table = np.full(max([0, *chars]) + 1, BLANK, dtype="<U1")
    for code, char in chars.items():
        table[code] = char
    picked = np.where((codes >= 0) & (codes < len(table)), table[np.clip(codes, 0, len(table) - 1)], BLANK)
    return ["".join(row) for row in picked]


Line = list[Segment]  # one row of styled text, as Rich draws it (a Textual Strip wraps one)


def runs_to_line(text: str, codes: np.ndarray, style_of: Callable[[int], Style]) -> Line:
    """A row of characters as segments: each run of equal ``codes`` becomes one segment (a
    handful per row, not one per cell), styled by ``style_of(code)``."""
    if not text:
        return []
    cuts = np.flatnonzero(np.diff(codes)) + 1
    starts = np.concatenate(([0], cuts))
    ends = np.concatenate((cuts, [len(text)]))
    return [Segment(text[s:e], style_of(int(codes[s]))) for s, e in zip(starts, ends)]


RowT = TypeVar("RowT")


class RowCache(Generic[RowT]):
    """Each row's rendering (segments, a strip), kept while the row's text and codes stay the
    same: from one frame to the next most rows of a view do not change, and a row handed back
    as the very same object needs neither building nor repainting."""

    def __init__(self, height: int) -> None:
        self._rows: list[tuple[tuple[str, bytes], RowT] | None] = [None] * max(0, height)

    def row(self, i: int, text: str, codes: np.ndarray, make: Callable[[], RowT]) -> RowT:
        key = (text, codes.tobytes())
        kept = self._rows[i]
        if kept is not None and kept[0] == key:
            return kept[1]
        made = make()
        self._rows[i] = (key, made)
        return made
