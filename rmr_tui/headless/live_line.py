"""One status line that rewrites itself on a terminal (``run``'s progress, ``sim``'s clients
and pose), and writes nothing at all when the output is a file or a pipe, so logs and
``--json`` stay clean."""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable
from typing import TextIO

__all__ = ["LiveLine"]

CLEAR_TO_END = "\x1b[K"
ELLIPSIS = "..."  # ASCII: the line must not fail on an output without UTF-8


class LiveLine:
    """``show`` replaces the line (at most every ``every_s`` of wall time), ``close`` clears it."""

    def __init__(self, stream: TextIO, every_s: float = 0.0, clock: Callable[[], float] = time.monotonic) -> None:
        self.stream = stream
        self.live = _is_terminal(stream)
        self.every_s = every_s
        self._clock = clock
        self._last: float | None = None

    def show(self, text: str | Callable[[], str]) -> None:
        """Show ``text`` (or what it returns: made only when it is shown)."""
        if not self.live:
            return
        now = self._clock()
        if self._last is not None and now - self._last < self.every_s:
            return
        self._last = now
        line = text() if callable(text) else text
        width = shutil.get_terminal_size().columns - 1  # the last column would wrap on some terminals
        if len(line) > width:
            line = line[:max(0, width - len(ELLIPSIS))] + ELLIPSIS
        self._write("\r" + line + CLEAR_TO_END)

    def close(self) -> None:
        """Clear the line, so what follows starts on a clean one."""
        if self.live and self._last is not None:
            self._write("\r" + CLEAR_TO_END)
            self._last = None

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):  # the terminal went away: the line is not worth a failure
            self.live = False


def _is_terminal(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
