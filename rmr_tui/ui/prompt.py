"""A one-line prompt at the bottom of the screen (goal, tour, file names), and its parsers.

While it is open the typed keys belong to it: the app disables its own letter keys (see
``RmrApp.check_action``), so typing "w" in a goal never drives the robot. Bad text is
answered in the prompt itself, which stays open with the text kept; Escape closes it.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.widgets import Input, Label, Static
from textual.widgets.input import Selection

from rmr_tui.ui.paths import complete_path

POINT_SEPARATOR = ";"
PROMPT_REACH_M = 100.0  # a typed goal farther from the robot than this is a typo, not a goal
CM_PER_M = 100.0
COORDINATE_SPLIT = re.compile(r"[\s,]+")
HINT_STYLE = "grey58"
ERROR_STYLE = "bold red"


class EntryError(ValueError):
    """Text the operator typed that cannot be used; the message says why, in their terms."""


def parse_points(text: str) -> list[tuple[float, float]]:
    """``"x y"`` or ``"x y; x y; ..."`` (metres; a comma may separate x and y) into points."""
    parts = [p.strip() for p in text.split(POINT_SEPARATOR)]
    parts = [p for p in parts if p]  # a trailing or doubled ';' is harmless
    if not parts:
        raise EntryError("type x y in metres, e.g. 1.5 0.5")
    points = []
    for n, part in enumerate(parts, start=1):
        where = f"point {n}: " if len(parts) > 1 else ""
        fields = [f for f in COORDINATE_SPLIT.split(part) if f]
        if len(fields) != 2:
            raise EntryError(f"{where}need two numbers (x y), got {len(fields)}: {part!r}")
        try:
            x, y = float(fields[0]), float(fields[1])
        except ValueError:
            raise EntryError(f"{where}not a number in {part!r}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise EntryError(f"{where}coordinates must be finite, got {part!r}")
        points.append((x, y))
    return points


def parse_pose(text: str) -> tuple[float, float, float | None]:
    """``"x y"`` or ``"x y heading"`` (metres, degrees CCW from +x; a comma may separate them)
    into x, y and the heading in degrees (None: keep the robot's)."""
    fields = [f for f in COORDINATE_SPLIT.split(text.strip()) if f]
    if len(fields) not in (2, 3):
        raise EntryError(f"type x y (m) and optionally the heading (deg), got {len(fields)} numbers: {text.strip()!r}")
    try:
        numbers = [float(f) for f in fields]
    except ValueError:
        raise EntryError(f"not a number in {text.strip()!r}") from None
    if not all(math.isfinite(n) for n in numbers):
        raise EntryError(f"the numbers must be finite, got {text.strip()!r}")
    return numbers[0], numbers[1], numbers[2] if len(numbers) == 3 else None


def check_reach(points: list[tuple[float, float]], here: tuple[float, float],
                reach_m: float = PROMPT_REACH_M) -> None:
    """Refuse a goal no indoor robot is sent to: it is almost always centimetres typed for
    metres (``550 650``), so say what the metres would be."""
    for n, (x, y) in enumerate(points, start=1):
        distance = math.hypot(x - here[0], y - here[1])
        if distance > reach_m:
            where = f"point {n}: " if len(points) > 1 else ""
            raise EntryError(f"{where}({x:g}, {y:g}) is {distance:,.0f} m away: did you type centimetres? "
                             f"In metres: {x / CM_PER_M:.2f} {y / CM_PER_M:.2f}")


def parse_path(text: str) -> str:
    """A file name as typed, with ``~`` expanded as a shell would."""
    path = text.strip()
    if not path:
        raise EntryError("type a file name")
    return os.path.expanduser(path)


class Prompt(Vertical):
    """Label, input and a message line; hidden until ``open``."""

    DEFAULT_CSS = """
    Prompt {
        height: auto;
        display: none;
        background: $panel;
    }
    Prompt Horizontal {
        height: 1;
    }
    Prompt Label {
        width: auto;
        padding: 0 1;
        text-style: bold;
    }
    Prompt Input {
        width: 1fr;
    }
    Prompt #prompt-message {
        height: auto;
        max-height: 3;  /* a long reason wraps; past three lines it ends in an ellipsis */
        padding: 0 1;
    }
    """

    BINDINGS = [
        Binding("escape", "close", "Close", show=False, id="prompt.close"),
        Binding("tab", "complete", "Complete", show=False, id="prompt.complete"),
    ]

    class Closed(Message):
        """The prompt was closed (Escape or done): the app takes the keys back."""

    class Submitted(Message):
        """Enter in the prompt: what it was asking for and the text typed."""

        def __init__(self, kind: str, value: str) -> None:
            super().__init__()
            self.kind = kind
            self.value = value

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.kind = ""
        self._message = ""
        self.completes_paths = False  # Tab completes file names (the save and open prompts)
        self._hint = ""
        self._error = False  # the message is a refusal: editing the text brings the hint back

    def compose(self) -> ComposeResult:
        with Horizontal():
            yield Label("", id="prompt-label")
            yield Input(compact=True, id="prompt-input", select_on_focus=False)
        yield Static("", id="prompt-message")

    @property
    def is_open(self) -> bool:
        return bool(self.display)

    @property
    def input(self) -> Input:
        return self.query_one(Input)

    @property
    def message(self) -> str:
        """The line under the input as plain text (for tests and the app)."""
        return self._message

    def open(self, kind: str, label: str, value: str = "", hint: str = "", paths: bool = False) -> None:
        """Show the prompt with ``value`` offered and take the keyboard. The offer is selected,
        as an address bar's is: typing replaces it, an arrow key keeps it to edit (``g``,
        ``1 1``, Enter must mean (1, 1), not the last goal with "1 1" appended)."""
        self.kind = kind
        self.completes_paths = paths
        self.query_one("#prompt-label", Label).update(label)
        self.input.value = value
        self._hint = hint or "Enter to confirm, Escape to close"
        self.say(self._hint)
        self.display = True
        self.input.focus()
        self.input.selection = Selection(0, len(value))

    def say(self, text: str, error: bool = False) -> None:
        """A line under the input: a hint, or why the text was refused."""
        self._message = text
        self._error = error
        self.query_one("#prompt-message", Static).update(
            Text(text, style=ERROR_STYLE if error else HINT_STYLE, overflow="ellipsis"))

    def action_complete(self) -> None:
        """Tab: complete the file name as a shell would (nothing in the goal prompt)."""
        if not self.completes_paths:
            return
        completion = complete_path(self.input.value, Path.cwd())
        self.input.value = completion.text
        self.input.cursor_position = len(completion.text)
        if completion.choices:
            self.say(completion.choices_line())

    def action_close(self) -> None:
        self.close()

    def close(self) -> None:
        """Hide and give the keyboard back to the app (nothing focused)."""
        if not self.display:
            return
        self.display = False
        self.kind = ""
        self.screen.set_focus(None)
        self.post_message(self.Closed())

    def on_input_changed(self, _event: Input.Changed) -> None:
        if self._error:
            self.say(self._hint)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        self.post_message(self.Submitted(self.kind, event.value))
