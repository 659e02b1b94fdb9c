"""Where the map panel looks: the whole known map when it fits, and a follow that keeps the
robot in view without showing blank space past the map's edge.

The known map is the bounding box of its walls, with the robot (and the goal) added: at
start-up that box is shown whole at the finest zoom that holds it. When it does not fit
(zoomed in, or a big map), following puts the robot at the centre but slides the view no
further than the box's edge, so half the panel is never blank beside a wall.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rmr_algos.grid import OccupancyGrid

__all__ = ["Extent", "known_extent", "grow", "fit_zoom_index", "follow_centre"]

Extent = tuple[float, float, float, float]  # xmin, ymin, xmax, ymax (metres, map frame)
FIT_MARGIN_M = 0.25  # kept round the known map when it is fitted into the panel


def known_extent(grid: OccupancyGrid | None) -> Extent | None:
    """The bounding box of the walls (occupied cells), or of the known cells while there are
    no walls; None when nothing is known. Walls, because the free cells of rays that left
    through a doorway would stretch the box far past what a person sees as the map."""
    if grid is None:
        return None
    known = grid.occupied()
    if not known.any():
        known = ~grid.unknown()
    rows = np.flatnonzero(known.any(axis=1))
    if len(rows) == 0:
        return None
    cols = np.flatnonzero(known.any(axis=0))
    res = grid.resolution
    xmin, ymin = grid.origin_x + cols[0] * res, grid.origin_y + rows[0] * res
    xmax, ymax = grid.origin_x + (cols[-1] + 1) * res, grid.origin_y + (rows[-1] + 1) * res
    return (float(xmin), float(ymin), float(xmax), float(ymax))


def grow(extent: Extent | None, points: Sequence[tuple[float, float]], margin: float = FIT_MARGIN_M) -> Extent | None:
    """The extent with ``points`` added and ``margin`` all round (None: nothing to show)."""
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    if extent is not None:
        xs += [extent[0], extent[2]]
        ys += [extent[1], extent[3]]
    if not xs:
        return None
    return (min(xs) - margin, min(ys) - margin, max(xs) + margin, max(ys) + margin)


def fit_zoom_index(extent: Extent | None, dot_width: int, dot_height: int, m_per_dot: Sequence[float],
                   finest: int = 0) -> int | None:
    """The finest zoom (from ``finest`` on) at which the extent fits the view; None: none does."""
    if extent is None or dot_width <= 0 or dot_height <= 0:
        return None
    width, height = extent[2] - extent[0], extent[3] - extent[1]
    for index in range(finest, len(m_per_dot)):
        if width <= dot_width * m_per_dot[index] and height <= dot_height * m_per_dot[index]:
            return index
    return None


def follow_centre(robot: tuple[float, float], extent: Extent | None, span: tuple[float, float]) -> tuple[float, float]:
    """The view's centre that keeps the robot in view and the view on the map.

    Per axis: the extent's middle when the extent fits the view's ``span`` (metres) on that
    axis, else the robot's coordinate slid back so the view ends at the extent's edge.
    """
    if extent is None:
        return robot
    centre = []
    for axis in (0, 1):
        low, high, half = extent[axis], extent[axis + 2], span[axis] / 2.0
        if high - low <= span[axis]:
            centre.append((low + high) / 2.0)
        else:
            centre.append(min(max(robot[axis], low + half), high - half))
    return (centre[0], centre[1])
