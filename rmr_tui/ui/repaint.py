"""Repaint only what changed: the rows of a view whose strips differ, a border title only when
its text does.

Textual repaints (and writes to the terminal) the regions marked dirty; a whole-widget refresh
sends every row again, which on a 200x60 terminal over SSH is most of the bytes a frame costs.
The map and the lidar views rebuild their strips on each scan, but a scan moves the dots of a
few rows, and a robot standing still changes none. Assigning a border title repaints the whole
widget even when the text is the same, so the panels set theirs through ``set_border``.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence

from textual.geometry import Region
from textual.strip import Strip
from textual.widget import Widget

__all__ = ["refresh_changed_rows", "set_border"]


def refresh_changed_rows(widget: Widget, old: Sequence[Strip] | None, new: Sequence[Strip]) -> int:
    """Mark dirty the rows of ``widget`` whose strips differ from ``old`` (all of them when
    there were none, or a different number); returns how many rows were marked."""
    if old is None or len(old) != len(new):
        widget.refresh()
        return len(new)
    width = widget.size.width
    regions: list[Region] = []
    start = -1
    for y, (before, after) in enumerate(zip(old, new)):
        if before != after:
            if start < 0:
                start = y
            continue
        if start >= 0:
            regions.append(Region(0, start, width, y - start))
            start = -1
    if start >= 0:
        regions.append(Region(0, start, width, len(new) - start))
    if regions:
        widget.refresh(*regions)
    return sum(region.height for region in regions)


def set_border(widget: Widget, title: str | None = None, subtitle: str | None = None) -> None:
    """Set the border title and subtitle (None: leave it) where they differ from the text last
    set here (the widget hands its titles back as markup, which need not equal the text)."""
    shown_title, shown_subtitle = _BORDERS.get(widget, (None, None))
    if title is not None and title != shown_title:
        widget.border_title = title
        shown_title = title
    if subtitle is not None and subtitle != shown_subtitle:
        widget.border_subtitle = subtitle
        shown_subtitle = subtitle
    _BORDERS[widget] = (shown_title, shown_subtitle)


_BORDERS: weakref.WeakKeyDictionary[Widget, tuple[str | None, str | None]] = weakref.WeakKeyDictionary()
