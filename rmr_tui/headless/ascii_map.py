"""A map in plain ASCII, for an output that cannot carry braille (``LANG=C``,
``PYTHONIOENCODING=ascii``): ``#`` wall, ``.`` free, blank unknown, north up.

Each character covers a block of cells, about twice as tall as wide as a terminal's font is;
a block with any wall in it is a wall (a one-cell wall never vanishes), one at least half
free is free, the rest unknown.
"""

from __future__ import annotations

import math

import numpy as np

from rmr_algos.grid import OccupancyGrid

__all__ = ["WALL", "FREE", "UNKNOWN", "CHAR_ASPECT", "ascii_picture"]

WALL, FREE, UNKNOWN = "#", ".", " "
CHAR_ASPECT = 2.0  # a terminal character is about twice as tall as it is wide
FREE_FRACTION = 0.5  # a character at least this free (by cells) shows free floor


def ascii_picture(grid: OccupancyGrid, columns: int, rows: int) -> tuple[list[str], float]:
    """The whole map in at most ``columns`` x ``rows`` characters, and the metres one
    character is wide."""
    xmin, ymin, xmax, ymax = grid.bounds()
    m_per_char = max((xmax - xmin) / columns, (ymax - ymin) / (rows * CHAR_ASPECT), grid.resolution)
    char_height = m_per_char * CHAR_ASPECT
    width = max(1, math.ceil((xmax - xmin) / m_per_char - 1e-9))
    height = max(1, math.ceil((ymax - ymin) / char_height - 1e-9))
    cell_rows, cell_cols = np.indices(grid.shape)
    xs, ys = grid.cell_to_world(cell_rows.ravel(), cell_cols.ravel())
    col = np.minimum(((xs - xmin) / m_per_char).astype(np.int64), width - 1)
    row = np.minimum(((ymax - ys) / char_height).astype(np.int64), height - 1)  # north up
    flat = row * width + col
    size = width * height
    cells = np.bincount(flat, minlength=size)
    walls = np.bincount(flat, weights=grid.occupied().ravel(), minlength=size)
    free = np.bincount(flat, weights=grid.free().ravel(), minlength=size)
    chars = np.full(size, UNKNOWN)
    chars[free >= FREE_FRACTION * np.maximum(cells, 1)] = FREE
    chars[walls > 0] = WALL
    picture = ["".join(line).rstrip() for line in chars.reshape(height, width)]
    return picture, m_per_char
