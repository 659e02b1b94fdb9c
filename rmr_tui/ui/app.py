"""The console's Textual face: a thin App that draws session snapshots and sends intents.

It computes nothing about the robot. A timer reads ``session.snapshot()`` at the frame rate
and hands it to the widgets, which redraw only what changed; keys, clicks and the prompt
become session intents. The optional ``runner`` coroutine (pump the link, tick the session)
runs as a background task for the life of the app.

Layout: the map (default) or the lidar sweep on the left, ``v`` switching; from
``WIDE_COLUMNS`` on both are shown side by side and ``v`` picks which one zooms. The message
log (``e``) opens under them; ``?`` shows every key. Below ``MIN_SIZE`` one line says the
size needed (the keys still work: space still stops).
"""

from __future__ import annotations

import sys
from collections.abc import Awaitable, Callable
from typing import TYPE_CHECKING, Any

from textual import events
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.css.query import NoMatches
from textual.geometry import Size
from textual.timer import Timer
from textual.widgets import Static

from rmr_tui.brain.interface import BrainFace
from rmr_tui.brain.snapshot import SessionSnapshot
from rmr_tui.exits import install_stop_signals
from rmr_tui.ui.commands import ConsoleCommands
from rmr_tui.ui.encoding import prepare_terminal
from rmr_tui.ui.help import HelpScreen, help_text
from rmr_tui.ui.keybar import KeyBar
from rmr_tui.ui.keys import BINDINGS
from rmr_tui.ui.lidar_view import LidarView
from rmr_tui.ui.map_view import MapView
from rmr_tui.ui.message_log import MessageLog
from rmr_tui.ui.panels import LinkPanel, PosePanel, StatusLine, TelemetryPanel
from rmr_tui.ui.prompt import Prompt
from rmr_tui.ui.recording import RecordingActions
from rmr_tui.ui.scene import lidar_message, map_message, map_scene
from rmr_tui.ui.supervision import LINK_WORKER, SupervisedApp
from rmr_tui.ui.words import ViewState, key_words

if TYPE_CHECKING:
    from rmr_tui.record.control import RecordingControl

DEFAULT_FRAME_RATE_HZ = 10.0
TERMINAL_WATCH_S = 0.5  # how often the console checks that its terminal is still there
WIDE_COLUMNS = 140  # from this width the map and the lidar sweep are shown side by side
MAP, LIDAR = "map", "lidar"
MIN_SIZE = (80, 24)  # columns, rows: below this the console says so instead of drawing
INTENTS = frozenset({  # the session's intents a key may trigger with action_intent
    "drive", "stop", "faster", "slower", "toggle_teleop_mode", "acknowledge", "plan_and_go", "navigate",
    "cycle_navigator", "cancel", "toggle_mapping", "cycle_planner",
})


class RmrApp(RecordingActions, SupervisedApp):
    """Teleop and navigation console: map, lidar sweep, pose and navigation, telemetry, link
    health, status line, a prompt for goals and files, and the key bar."""

    CSS_PATH = "app.tcss"
    BINDINGS = BINDINGS
    ENABLE_COMMAND_PALETTE = True
    COMMANDS = {ConsoleCommands}
    AUTO_FOCUS = None  # nothing focused: the keys go to the app until the prompt opens
    TITLE = "rmr-tui"

    def __init__(
        self,
        session: BrainFace,
        runner: Callable[[], Awaitable[Any]] | None = None,
        frame_rate: float = DEFAULT_FRAME_RATE_HZ,
        robot_label: str = "built-in simulator",
        exit_deadline_s: float | None = None,
        keymap: dict[str, str] | None = None,
        prepare: Callable[[], None] | None = None,
        recording: RecordingControl | None = None,
    ) -> None:
        """``exit_deadline_s``: after a stop signal (``rmr_tui.exits``) the stop goes out at
        once; if the teardown then takes longer than this (a dead terminal can block it),
        SIGALRM ends the process, so it never lingers holding the robot's ports. Only the
        command sets it: in a test it would end the test runner. ``prepare`` runs once the
        first frame is on the screen and before the link opens (the planner's kernels: the
        operator sees the console at once, the robot never waits for a compile)."""
        super().__init__()
        if frame_rate <= 0:
            raise ValueError("frame_rate must be positive")
        self.session = session
        self.runner = runner
        self.frame_rate = frame_rate
        self.robot_label = robot_label
        self.sub_title = robot_label
        self.last_snapshot: SessionSnapshot | None = None
        self._remove_signals: Callable[[], None] | None = None
        self.exit_deadline_s = exit_deadline_s
        self.keymap = keymap or {}  # binding id -> keys (rmr_tui.ui.keymap)
        self.prepare = prepare
        self.recording = recording  # ^r; None: this console cannot record
        self._shut_down = False
        self._frame_timer: Timer | None = None
        self.left_view = MAP  # shown at narrow widths; the zoom target when both are shown
        self.map_path = ""  # the last map saved or opened: offered by the prompts
        self._map_reads = 0  # open requests made; only the latest one's map is taken

    # ---- layout ----

    def compose(self) -> ComposeResult:
        with Horizontal(id="main"):
            yield MapView(id="map")
            yield LidarView(id="lidar")
            with Vertical(id="side"):
                yield PosePanel(id="pose")
                yield TelemetryPanel(id="telemetry")
                yield LinkPanel(id="link", title=f"Link · {self.robot_label}")
        yield MessageLog(id="log")
        yield StatusLine(id="status")
        yield Static("", id="too-small")
        yield Prompt(id="prompt")
        yield KeyBar(id="keys")

    # ---- life cycle ----

    async def run_async(self, *args: Any, **kwargs: Any) -> None:
        """Run; on a terminal that cannot show braille and box lines (not UTF-8) everything is
        drawn in ASCII (``rmr_tui.ui.encoding``), chosen before anything is drawn."""
        if not kwargs.get("headless"):
            prepare_terminal(self, sys.__stderr__)
        return await super().run_async(*args, **kwargs)

    def on_mount(self) -> None:
        self._apply_layout()
        self._remove_signals = install_stop_signals(self._on_signal)
        if self.prepare is not None:
            self.call_after_refresh(self._prepare_then_link)
        else:
            self._open_link()
        if self.keymap:
            self.set_keymap(self.keymap)
        self.refresh_frame()
        self._frame_timer = self.set_interval(1.0 / self.frame_rate, self.refresh_frame)
        if not self.is_headless:
            self.set_interval(TERMINAL_WATCH_S, self._watch_terminal)
            self._stop_before_suspending()

    def _prepare_then_link(self) -> None:
        if self.prepare is not None:
            self.prepare()
        self._open_link()

    def _open_link(self) -> None:
        if self.runner is not None:
            self.run_worker(self.runner(), name=LINK_WORKER, group=LINK_WORKER, exit_on_error=False)

    def on_unmount(self) -> None:
        if self._frame_timer is not None:
            self._frame_timer.stop()
        self._shutdown_session()
        self.workers.cancel_group(self, LINK_WORKER)
        if self._remove_signals is not None:
            self._remove_signals()

    # ---- frames ----

    def refresh_frame(self) -> None:
        """Read one snapshot and let each widget redraw if its part changed."""
        try:
            lidar, map_view = self.query_one(LidarView), self.query_one(MapView)
            panels = (self.query_one(PosePanel), self.query_one(TelemetryPanel),
                      self.query_one(LinkPanel), self.query_one(StatusLine))
        except NoMatches:
            return  # a last timer tick while the screen is being torn down
        snap = self.session.snapshot()
        self.last_snapshot = snap
        lidar.show(snap.scan if snap.feedback is not None else None, lidar_message(snap))
        lidar.set_address(snap.link.lidar_address)
        map_view.show(map_scene(snap), map_message(snap))
        for panel in panels:
            panel.show(snap)
        self.show_recording(panels[2])
        log = self.query_one(MessageLog)
        if log.display:
            log.show(snap.log)
        self.query_one(KeyBar).set_words(key_words(snap, self.view_state))

    @property
    def view_state(self) -> ViewState:
        """What the view keys will do now (the key bar's and the help screen's words)."""
        try:
            follow = self.query_one(MapView).follow
        except NoMatches:
            follow = True
        return ViewState(follow=follow, left_view=self.left_view, wide=self.size.width >= WIDE_COLUMNS)

    # ---- layout ----

    def on_resize(self, event: events.Resize) -> None:
        self._apply_layout(event.size)

    def _apply_layout(self, size: Size | None = None) -> None:
        """Both views from ``WIDE_COLUMNS`` on, else the one ``v`` picked; below ``MIN_SIZE``
        only the line that says so (``size``: the new one, while a resize is under way)."""
        try:
            map_view, lidar = self.query_one(MapView), self.query_one(LidarView)
        except NoMatches:
            return
        width, height = size if size is not None else self.size
        small = width < MIN_SIZE[0] or height < MIN_SIZE[1]
        self.screen.set_class(small, "too-small")
        if small:
            self.query_one("#too-small", Static).update(
                f"terminal {width}x{height}: rmr-tui needs at least "
                f"{MIN_SIZE[0]}x{MIN_SIZE[1]} (space stops, q quits)")
        wide = width >= WIDE_COLUMNS
        map_view.display = wide or self.left_view == MAP
        lidar.display = wide or self.left_view == LIDAR
        map_view.set_class(wide and self.left_view == MAP, "zoom-target")
        lidar.set_class(wide and self.left_view == LIDAR, "zoom-target")

    def on_map_view_goal_picked(self, message: MapView.GoalPicked) -> None:
        """A click: the robot's pose while the pose prompt is open (``u``), else the goal."""
        if self.pose_picked(message.x, message.y):
            return
        self.session.set_goal(message.x, message.y)
        self.refresh_frame()

    # ---- intents ----

    def action_intent(self, name: str, *args: str) -> None:
        """One of the session's intents, as a binding or the palette names it; the status line
        says what became of it (the session logs every result)."""
        if name not in INTENTS:
            raise ValueError(f"not an intent: {name!r}")
        getattr(self.session, name)(*args)
        self.refresh_frame()

    def action_zoom(self, steps: int) -> None:
        if self.left_view == MAP:
            self.query_one(MapView).zoom(steps)
        else:
            self.query_one(LidarView).zoom(steps)

    def action_pan(self, right: int, up: int) -> None:
        self.query_one(MapView).pan(right, up)

    def action_toggle_follow(self) -> None:
        map_view = self.query_one(MapView)
        map_view.set_follow(not map_view.follow)

    def action_switch_view(self) -> None:
        self.left_view = LIDAR if self.left_view == MAP else MAP
        self._apply_layout()

    def action_toggle_log(self) -> None:
        log = self.query_one(MessageLog)
        log.display = not log.display
        self.refresh_frame()

    def action_help(self) -> None:
        """Every key with what it does now; the drive is let go, as for any screen that
        takes the keys."""
        self.session.release_drive()
        words = key_words(self.last_snapshot, self.view_state)
        self.push_screen(HelpScreen(help_text(words, self.keymap)))

    def on_key(self, event: events.Key) -> None:
        """Caps lock: an upper-case letter no binding took acts as its lower-case key."""
        key = event.key
        if len(key) == 1 and key.isascii() and key.isupper() and not self.prompt_open \
                and len(self.screen_stack) == 1:
            event.stop()
            self.simulate_key(key.lower())

    def action_command_palette(self) -> None:
        """The palette takes the keys, the stop key among them: let a latched drive go first."""
        self.session.release_drive()
        super().action_command_palette()
