"""The numbers a user may give for a point or a pose, checked the same way at every edge:
the command line's options and the lines of a pairs file.

A coordinate no map can hold (``1e308``, or centimetres typed for metres far out) or a
heading that is not a turn in degrees is refused with a sentence, before any arithmetic on
it could overflow.
"""

from __future__ import annotations

import math

from rmr_algos.map_limits import MAX_COORDINATE_M

__all__ = ["MAX_HEADING_DEG", "point_problem", "heading_problem"]

MAX_HEADING_DEG = 360.0


def point_problem(x: float, y: float) -> str | None:
    """Why ``(x, y)`` in metres is not a point on any map, or None."""
    if not (math.isfinite(x) and math.isfinite(y)):
        return "X,Y must be finite numbers of metres"
    if abs(x) > MAX_COORDINATE_M or abs(y) > MAX_COORDINATE_M:
        return f"X,Y are metres, within {MAX_COORDINATE_M:g} m of the map's zero"
    return None


def heading_problem(degrees: float) -> str | None:
    """Why ``degrees`` is not a heading, or None."""
    if not math.isfinite(degrees) or abs(degrees) > MAX_HEADING_DEG:
        return f"the heading is in degrees, -{MAX_HEADING_DEG:g}..{MAX_HEADING_DEG:g}"
    return None
