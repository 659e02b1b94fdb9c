"""The message log (``e``): the session's last messages with their times, newest at the bottom.

The status line shows one message and the next one replaces it; the log keeps them, so the
end of a navigation and its reason can be read after the link has said something else. The
times are the session clock's (minutes:seconds since it began), so they agree with the
simulator's virtual time in tests and with the run's elapsed time on a robot.
"""

from __future__ import annotations

from rich.text import Text
from textual.widgets import Static

from rmr_tui.brain.events import LogEntry

__all__ = ["MessageLog", "log_lines", "clock_label"]

NAV_ENDS = ("reached", "gave up", "no path", "navigation ")  # a navigation's end: shown bold
END_STYLE = "bold"
TIME_STYLE = "grey58"
SECONDS_PER_MINUTE = 60


def clock_label(seconds: float) -> str:
    """'03:07.5': minutes and seconds since the session began."""
    minutes, rest = divmod(max(0.0, seconds), SECONDS_PER_MINUTE)
    return f"{int(minutes):02d}:{rest:04.1f}"


def log_lines(entries: tuple[LogEntry, ...], rows: int) -> Text:
    """The newest ``rows`` entries, oldest first, one line each (cut with an ellipsis)."""
    t = Text(no_wrap=True, overflow="ellipsis")
    shown = entries[-rows:] if rows > 0 else ()
    for n, entry in enumerate(shown):
        if n:
            t.append("\n")
        t.append(clock_label(entry.time_s), TIME_STYLE).append("  ")
        t.append(entry.text, END_STYLE if entry.text.startswith(NAV_ENDS) else "")
    if not shown:
        t.append("no messages yet", TIME_STYLE)
    return t


class MessageLog(Static):
    """The log panel; hidden until ``e``. Redraws only when a message came or it resized."""

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__("", id=id)
        self.border_title = "Messages · e hides"
        self._key: tuple[int, int, int] | None = None
        self._entries: tuple[LogEntry, ...] | None = None
        self._plain = ""

    def show(self, entries: tuple[LogEntry, ...]) -> bool:
        self._entries = entries
        rows = max(1, self.content_size.height or self.size.height)
        last = id(entries[-1]) if entries else 0  # the log keeps its newest: a count alone stops growing
        key = (len(entries), last, rows)
        if key == self._key:
            return False
        self._key = key
        text = log_lines(entries, rows)
        self._plain = text.plain
        self.update(text)
        return True

    def on_resize(self) -> None:
        """Shown before its size was known (one row, the newest message): fill it now, not
        at the next frame."""
        self._key = None
        if self._entries is not None:
            self.show(self._entries)

    @property
    def text(self) -> str:
        return self._plain
