"""The help screen on ``?``: every key, grouped, with what it does now.

Built each time it opens from the bindings, the user's keymap and ``words.key_words``, so a
remapped key shows as remapped and a toggle says which way it will go. The screen takes the
keyboard only to scroll and close (Escape, ``?`` or ``q``); the robot keeps being supervised
underneath, and a latched drive is let go as for any screen that takes the keys.
"""

from __future__ import annotations

import io

from rich.console import Console
from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.keys import format_key
from textual.screen import ModalScreen
from textual.widgets import Static

from rmr_tui.render.glyphs import current
from rmr_tui.ui.keys import BINDINGS, GROUPS

__all__ = ["HelpScreen", "help_text", "plain", "EXPLAIN"]

# What each key does, in a sentence (the short word from ``key_words`` comes first).
EXPLAIN: dict[str, str] = {
    "drive.forward": "drive forward (latched: each press adds a step; hold: while held)",
    "drive.back": "drive backward",
    "drive.left": "turn left",
    "drive.right": "turn right",
    "drive.stop": "stop at once, and cancel any navigation: the brake",
    "drive.faster": "bigger speed steps for the drive keys",
    "drive.slower": "smaller speed steps",
    "teleop.mode": "switch the drive keys between latched (a press sets a speed that stays) and hold",
    "safety.acknowledge": "clear a safety stop (bumper, cliff, wheel drop) once the sensor is free",
    "nav.goal": "type a goal x y in metres, Enter goes there with the chosen navigator; "
                "x y; x y; ... is a mapping tour",
    "nav.navigate": "go to the goal already set (a click on the map sets one) with the chosen navigator",
    "nav.go": "plan a path on the map and follow it, whichever navigator is chosen",
    "nav.cancel": "cancel the navigation or tour and stop",
    "nav.navigator": "choose the navigator g and n use: the planner (needs the map) or the tangent bug",
    "nav.planner": "choose the planner's search: A* or the course's flood fill",
    "map.toggle": "build the map from the lidar, or stop adding to it",
    "map.save": "save the map (.yaml + .pgm for map_server, or a .txt seed map); asks before overwriting",
    "map.pose": "set the robot's pose on the map (RViz's 2D Pose Estimate): type x y heading (deg), "
                "or click the map (heading kept); the localiser starts there, a navigation is cancelled",
    "map.open": "open a map (.yaml, .pgm, a seed .txt map or a course world); Tab completes names",
    "view.pan_left": "move the map view left (so does dragging it with the mouse)",
    "view.pan_down": "move the map view down",
    "view.pan_up": "move the map view up",
    "view.pan_right": "move the map view right",
    "view.zoom_in": "zoom in (so does the mouse wheel on the map)",
    "view.zoom_out": "zoom out",
    "view.follow": "keep the robot in view, or leave the view where it is",
    "view.switch": "show the map or the lidar sweep (side by side when wide: which one zooms)",
    "view.log": "show or hide the message log: the last messages with their times",
    "app.record": "record everything as a ROS 2 bag in a new directory, or stop recording",
    "app.help": "this screen (Escape, ? or q closes it)",
    "app.quit": "stop the robot and quit",
    "app.quit_ctrl_c": "the same",
}
EXTRA = (
    "Mouse: click the map to set a goal (n goes), or the robot's pose after u; wheel zooms, drag pans.",
    "Ctrl-P: the command palette, every action by name.",
)
KEY_COLUMN = 12
PLAIN_WIDTH = 120
GROUP_STYLE = "bold underline"
KEY_STYLE = "bold"
WORD_STYLE = "bold cyan"
BY_ID = {b.id: b for b in BINDINGS if isinstance(b, Binding) and b.id}


def shown_keys(binding_id: str, keymap: dict[str, str]) -> str:
    """'w ↑': the keys bound now (the user's keymap wins), as a person types them."""
    keys = keymap.get(binding_id) or BY_ID[binding_id].key
    ascii_only = current().cells is not None  # an ASCII terminal: "up", not an arrow
    shown = (_typed(key, ascii_only) for key in keys.split(",") if key)
    return " ".join(shown)


def _typed(key: str, ascii_only: bool) -> str:
    """How a person types ``key``: Textual's form (an arrow for "up"), or, where the terminal
    cannot show that, the key's own name."""
    shown = format_key(key)
    return key if ascii_only and not shown.isascii() else shown


def help_text(words: dict[str, str], keymap: dict[str, str]) -> Table:
    """Every key by group: keys, what pressing it does now, and a sentence (which wraps
    under itself, not under the keys)."""
    table = Table.grid(padding=(0, 2), expand=True)
    table.add_column(width=KEY_COLUMN, no_wrap=True)
    table.add_column(ratio=1)
    for title, ids in GROUPS:
        table.add_row(Text(title, GROUP_STYLE), "")
        for binding_id in ids:
            binding = BY_ID[binding_id]
            line = Text(current().translate(words.get(binding_id, binding.description)), WORD_STYLE)
            line.append(current().translate(f": {EXPLAIN[binding_id]}"), "")
            table.add_row(Text(shown_keys(binding_id, keymap), KEY_STYLE), line)
        table.add_row("", "")
    for extra in EXTRA:
        table.add_row(Text(extra), "")
    return table


def plain(table: Table) -> str:
    """The table's text, for tests and the screen's ``text``."""
    console = Console(width=PLAIN_WIDTH, no_color=True, record=True, file=io.StringIO())
    console.print(table)
    return console.export_text()


class HelpScreen(ModalScreen[None]):
    """The keys, over the console; the console goes on underneath."""

    DEFAULT_CSS = """
    HelpScreen {
        align: center middle;
    }
    HelpScreen VerticalScroll {
        width: 96%;
        height: 94%;
        border: round $accent;
        background: $panel;
        padding: 0 1;
    }
    """

    BINDINGS = [
        Binding("escape,question_mark,q", "dismiss", "Close", show=False, id="help.close"),
    ]

    def __init__(self, table: Table) -> None:
        super().__init__()
        self._table = table

    def compose(self) -> ComposeResult:
        scroll = VerticalScroll()
        scroll.border_title = "Keys · Escape closes"
        with scroll:
            yield Static(self._table, id="help-text")

    @property
    def text(self) -> str:
        return plain(self._table)

    async def action_dismiss(self, result: None = None) -> None:
        self.dismiss(result)
