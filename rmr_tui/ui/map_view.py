"""The map panel: the occupancy map in braille (``rmr_tui.render.map_frame`` draws it), with
follow or pan, zoom, and clicks that pick a goal.

Until the operator zooms, the whole known map is fitted into the panel; following keeps the
robot in view but never slides past the map's edge (``rmr_tui.render.map_fit``). The mouse
wheel zooms, a drag pans (and picks no goal), a click picks a goal.

A Line API widget like the lidar view: the strips are rebuilt only when the grid's version,
the pose, the scan, the path, the view or the size changed, and only the rows that differ are
repainted; ``render_line`` hands them out.
"""

from __future__ import annotations

from collections.abc import Sequence

from textual import events
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget

from rmr_algos.odometry import Pose
from rmr_tui.render.braille import DOTS_PER_CELL_X, DOTS_PER_CELL_Y, Line
from rmr_tui.render.map_fit import Extent, fit_zoom_index, follow_centre, grow, known_extent
from rmr_tui.render.map_frame import AUTO_SPAN_M, M_PER_DOT, ORIGIN_MARK, PAN_FRACTION, MapFrame, MapScene, MapTransform
from rmr_tui.ui.repaint import refresh_changed_rows, set_border

__all__ = ["MapView", "MapScene", "MapTransform", "auto_zoom_index", "M_PER_DOT"]

FIT_FINEST_ZOOM = 1  # the fitted view zooms no finer than this level (a tiny map is not a blur of dots)


class MapView(Widget):
    """The map panel: follow the robot or pan, zoom, and tell the app where a click points."""

    DEFAULT_CSS = """
    MapView {
        width: 1fr;
        height: 1fr;
    }
    """

    class GoalPicked(Message):
        """The operator clicked a map point (map frame, metres)."""

        def __init__(self, x: float, y: float) -> None:
            super().__init__()
            self.x = x
            self.y = y

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self._scene = MapScene(grid=None, pose=Pose(0.0, 0.0, 0.0))
        self._scene_key: tuple[object, ...] | None = None
        self._message: tuple[str, ...] = ()
        self._zoom_index: int | None = None  # None: automatic until the operator zooms
        self.follow = True
        self._centre = (0.0, 0.0)
        self._frame: MapFrame | None = None
        self._strips: list[Strip] | None = None
        self._lines: list[Line] = []  # the frame's rows last turned into strips ...
        self._line_strips: list[Strip] = []  # ... and those strips
        self._known: tuple[tuple[int, int] | None, Extent | None] = (None, None)  # grid key, its extent
        self._drag: tuple[int, int, float, float] | None = None  # screen x, y and centre at the press
        self._dragged = False  # the press moved: its click picks no goal
        self._update_title()

    # ---- state ----

    @property
    def scene(self) -> MapScene:
        return self._scene

    @property
    def message(self) -> tuple[str, ...]:
        return self._message

    @property
    def extent(self) -> Extent | None:
        """The known map with the robot and the goal: what the fitted view shows."""
        grid = self._scene.grid
        key = (id(grid), grid.version) if grid is not None else None
        if key != self._known[0]:
            self._known = (key, known_extent(grid))
        points = [(pose.x, pose.y) for pose in (self._scene.pose,) if pose is not None]
        if self._scene.goal is not None:
            points.append(self._scene.goal)
        return grow(self._known[1], points)

    @property
    def zoom_index(self) -> int:
        if self._zoom_index is not None:
            return self._zoom_index
        width, height = self.size.width * DOTS_PER_CELL_X, self.size.height * DOTS_PER_CELL_Y
        extent = self.extent  # refreshes the known part, which decides below
        if self._known[1] is None:
            extent = None  # no map yet: the usual span round the robot
        fitted = fit_zoom_index(extent, width, height, M_PER_DOT, FIT_FINEST_ZOOM)
        return fitted if fitted is not None else auto_zoom_index(self.size.width, self.size.height)

    @property
    def m_per_dot(self) -> float:
        return M_PER_DOT[self.zoom_index]

    @property
    def centre(self) -> tuple[float, float]:
        pose = self._scene.pose
        if self.follow and pose is not None:
            m = self.m_per_dot
            span = (self.size.width * DOTS_PER_CELL_X * m, self.size.height * DOTS_PER_CELL_Y * m)
            return follow_centre((pose.x, pose.y), self.extent, span)
        return self._centre

    @property
    def transform(self) -> MapTransform:
        """The current view: what ``render_line`` draws and what a click converts with."""
        cx, cy = self.centre
        return MapTransform(cx, cy, self.m_per_dot, self.size.width, self.size.height)

    # ---- inputs ----

    def show(self, scene: MapScene, message: Sequence[str] = ()) -> bool:
        """Take a new scene; redraws only when something visible changed."""
        message = tuple(message)
        key = scene.key()
        if key == self._scene_key and message == self._message:
            return False
        self._scene = scene
        self._scene_key = key
        self._message = message
        self._update_title()
        old, self._strips = self._strips, None
        if old is None or not self.is_mounted:
            self.refresh()
        else:
            refresh_changed_rows(self, old, self._ensure_strips())
        return True

    def zoom(self, steps: int) -> bool:
        """Positive steps zoom in (fewer metres per dot); the centre stays put."""
        current = self.zoom_index
        index = min(len(M_PER_DOT) - 1, max(0, current - steps))
        self._zoom_index = index
        if index == current:
            return False
        self._invalidate()
        return True

    def set_follow(self, follow: bool) -> None:
        """Follow the robot, or stay where the view is now."""
        if not follow:
            self._centre = self.centre
        self.follow = follow
        self._invalidate()

    def pan(self, right: int, up: int) -> None:
        """Move the view by a quarter of its size per step; stops following the robot."""
        view = self.transform
        cx, cy = self.centre
        self._centre = (cx + right * PAN_FRACTION * view.dot_width * view.m_per_dot,
                        cy + up * PAN_FRACTION * view.dot_height * view.m_per_dot)
        self.follow = False
        self._invalidate()

    def on_mouse_scroll_up(self, event: events.MouseScrollUp) -> None:
        event.stop()
        self.zoom(1)

    def on_mouse_scroll_down(self, event: events.MouseScrollDown) -> None:
        event.stop()
        self.zoom(-1)

    def on_mouse_down(self, event: events.MouseDown) -> None:
        cx, cy = self.centre
        self._drag = (event.screen_x, event.screen_y, cx, cy)
        self._dragged = False
        self.capture_mouse()

    def on_mouse_move(self, event: events.MouseMove) -> None:
        """Dragging moves the map with the pointer (and stops following the robot)."""
        if self._drag is None or not event.button:
            return
        x0, y0, cx, cy = self._drag
        dx, dy = event.screen_x - x0, event.screen_y - y0
        if not (dx or dy):
            return
        self._dragged = True
        m = self.m_per_dot
        self._centre = (cx - dx * DOTS_PER_CELL_X * m, cy + dy * DOTS_PER_CELL_Y * m)
        self.follow = False
        self._invalidate()

    def on_mouse_up(self, _event: events.MouseUp) -> None:
        self._drag = None
        self.release_mouse()

    def on_click(self, event: events.Click) -> None:
        if self._dragged:
            self._dragged = False
            return
        offset = event.get_content_offset(self)
        if offset is None:
            return
        x, y = self.transform.cell_centre_world(offset.x, offset.y)
        self.post_message(self.GoalPicked(x, y))

    # ---- drawing ----

    def _invalidate(self) -> None:
        self._strips = None
        self._update_title()
        self.refresh()

    def _update_title(self) -> None:
        scale = self.m_per_dot * DOTS_PER_CELL_X if self.is_mounted else None
        title = "Map" if scale is None else f"Map · {scale:g} m/char"
        cx, cy = self.centre
        where = "follow" if self.follow else f"centre {cx:+.1f} {cy:+.1f}"
        set_border(self, f"{title} · {self._scene.note}" if self._scene.note else title,
                   f"x→ y↑ {ORIGIN_MARK}=0,0 · {where}")

    def on_resize(self) -> None:
        self._frame = None
        self._strips = None
        self._update_title()

    def _ensure_strips(self) -> list[Strip]:
        view = self.transform
        if self._frame is None or self._frame.view != view:
            self._frame = MapFrame(view)
            self._strips = None
        if self._strips is None:
            lines = self._frame.render(self._scene, self._message)
            same_rows = len(self._lines) == len(lines)
            # A row the frame kept (the very same Line) keeps its strip.
            self._strips = [self._line_strips[i] if same_rows and self._lines[i] is line else Strip(line, view.width)
                            for i, line in enumerate(lines)]
            self._lines, self._line_strips = list(lines), self._strips
        return self._strips

    def render_line(self, y: int) -> Strip:
        strips = self._ensure_strips()
        if 0 <= y < len(strips):
            return strips[y]
        return Strip.blank(self.size.width)


def auto_zoom_index(width: int, height: int) -> int:
    """The finest zoom at which the shorter side of the view spans ``AUTO_SPAN_M``."""
    shorter_dots = min(width * DOTS_PER_CELL_X, height * DOTS_PER_CELL_Y)
    for index, m_per_dot in enumerate(M_PER_DOT):
        if shorter_dots * m_per_dot >= AUTO_SPAN_M:
            return index
    return len(M_PER_DOT) - 1
