"""The brain's messages for people: what happened and when, newest last, for the status line
and the console's message log.

Two views of one stream: ``recent()``, the last few texts (the status line, the headless
faces), and ``log()``, a longer history with the session clock's time of each message, so a
navigation's end and its reason are still there after the link has chattered on.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["EventLog", "LogEntry", "EVENT_HISTORY", "LOG_HISTORY"]

EVENT_HISTORY = 5  # texts in ``recent()``
LOG_HISTORY = 500  # entries in ``log()``: a long session's worth of navigations and refusals


@dataclass(frozen=True)
class LogEntry:
    """One message and when it was said, in seconds since the log began (the session's clock)."""

    time_s: float
    text: str


class EventLog:
    """The messages said so far; a repeat of the newest one is not stacked."""

    def __init__(self, size: int = EVENT_HISTORY, now: Callable[[], float] | None = None,
                 history: int = LOG_HISTORY) -> None:
        """``now`` is the session clock's reader (``Clock.now``); without one every entry is
        at 0 s."""
        self._now = now
        self._start = now() if now is not None else 0.0
        self._events: deque[str] = deque(maxlen=size)
        self._log: deque[LogEntry] = deque(maxlen=history)

    def say(self, message: str) -> None:
        if not self._events or self._events[-1] != message:
            self._events.append(message)
            self._log.append(LogEntry(self.uptime(), message))

    def recent(self) -> tuple[str, ...]:
        return tuple(self._events)

    def log(self) -> tuple[LogEntry, ...]:
        """Every entry kept, oldest first."""
        return tuple(self._log)

    def uptime(self) -> float:
        """Seconds since the log began, on the clock its entries are stamped with."""
        return self._now() - self._start if self._now is not None else 0.0

    @property
    def last(self) -> str:
        return self._events[-1] if self._events else ""
