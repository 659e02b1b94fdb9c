"""`rmr-tui map export`: a map as a picture for a report, north up, in map_server's colours
(walls black, free floor white, unknown grey), with a planned path drawn on it if asked.

One map cell is a square of ``scale`` pixels, the scale chosen so the picture is about
``TARGET_PIXELS`` on its longer side (never below one pixel a cell, never huge).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from rmr_algos.grid import OccupancyGrid

__all__ = ["map_image", "pixel_scale", "WALL_RGB", "FREE_RGB", "UNKNOWN_RGB", "PATH_RGB", "START_RGB", "GOAL_RGB"]

WALL_RGB = (0, 0, 0)
FREE_RGB = (255, 255, 255)
UNKNOWN_RGB = (205, 205, 205)  # map_server's grey for unknown
PATH_RGB = (0, 90, 230)
START_RGB = (0, 160, 0)
GOAL_RGB = (220, 0, 0)
TARGET_PIXELS = 800  # the longer side, about
MAX_SCALE = 16  # pixels per cell
MARK_RADIUS_CELLS = 2.0  # the start and goal dots
SAMPLES_PER_PIXEL = 2.0  # along a path segment


def pixel_scale(grid: OccupancyGrid) -> int:
    """Pixels per cell for a picture about TARGET_PIXELS on its longer side."""
    return int(min(MAX_SCALE, max(1, TARGET_PIXELS // max(grid.shape))))


def map_image(grid: OccupancyGrid, path: Sequence[tuple[float, float]] = (), scale: int | None = None) -> np.ndarray:
    """The (H, W, 3) picture of ``grid``, row 0 at the top (north), with ``path`` (map
    frame, metres) drawn as a line from a green start dot to a red goal dot."""
    scale = scale or pixel_scale(grid)
    states = np.full(grid.shape + (3,), UNKNOWN_RGB, dtype=np.uint8)
    states[grid.free()] = FREE_RGB
    states[grid.occupied()] = WALL_RGB
    image = np.ascontiguousarray(np.repeat(np.repeat(states[::-1], scale, axis=0), scale, axis=1))
    if len(path) >= 2:
        width = max(1, scale // 2)
        for (x0, y0), (x1, y1) in zip(path[:-1], path[1:]):
            _segment(image, grid, scale, (x0, y0), (x1, y1), width, PATH_RGB)
        _dot(image, grid, scale, path[0], START_RGB)
        _dot(image, grid, scale, path[-1], GOAL_RGB)
    return image


def _pixel(grid: OccupancyGrid, scale: int, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixel (row, col) of map points, north up."""
    xmin, _, _, ymax = grid.bounds()
    cols = np.floor((x - xmin) / grid.resolution * scale).astype(np.int64)
    rows = np.floor((ymax - y) / grid.resolution * scale).astype(np.int64)
    return rows, cols


def _paint(image: np.ndarray, rows: np.ndarray, cols: np.ndarray, colour: tuple[int, int, int]) -> None:
    height, width, _ = image.shape
    keep = (rows >= 0) & (rows < height) & (cols >= 0) & (cols < width)
    image[rows[keep], cols[keep]] = colour


def _segment(image: np.ndarray, grid: OccupancyGrid, scale: int, a: tuple[float, float], b: tuple[float, float],
             width: int, colour: tuple[int, int, int]) -> None:
    length_px = math.dist(a, b) / grid.resolution * scale
    t = np.linspace(0.0, 1.0, max(2, math.ceil(length_px * SAMPLES_PER_PIXEL)))
    rows, cols = _pixel(grid, scale, a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
    half = width // 2
    for dr in range(-half, width - half):
        for dc in range(-half, width - half):
            _paint(image, rows + dr, cols + dc, colour)


def _dot(image: np.ndarray, grid: OccupancyGrid, scale: int, point: tuple[float, float],
         colour: tuple[int, int, int]) -> None:
    radius = max(2, round(MARK_RADIUS_CELLS * scale))
    row, col = (int(v[0]) for v in _pixel(grid, scale, np.array([point[0]]), np.array([point[1]])))
    dr, dc = np.mgrid[-radius:radius + 1, -radius:radius + 1]
    inside = dr * dr + dc * dc <= radius * radius
    _paint(image, row + dr[inside], col + dc[inside], colour)
