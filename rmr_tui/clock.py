"""Clocks: the one place that may read the wall time.

The brain, the link and the simulator take a clock instead of calling ``time``
so that a headless run or a test can drive them in virtual time, exactly
repeatably and much faster than real time.
"""

from __future__ import annotations

import time
from datetime import datetime
from typing import Protocol


class Clock(Protocol):
    """A monotonic source of seconds."""

    def now(self) -> float: ...


class MonotonicClock:
    """Real time, from the operating system's monotonic clock."""

    def now(self) -> float:
        return time.monotonic()


class VirtualClock:
    """Time that moves only when told to."""

    def __init__(self, start: float = 0.0) -> None:
        self._now = start

    def now(self) -> float:
        return self._now

    def advance(self, seconds: float) -> float:
        """Move forward by ``seconds`` (never backwards) and return the new time."""
        if seconds < 0:
            raise ValueError("a clock cannot go backwards")
        self._now += seconds
        return self._now

    def set(self, t: float) -> None:
        if t < self._now:
            raise ValueError("a clock cannot go backwards")
        self._now = t


def local_time() -> datetime:
    """The calendar time here, for names a person reads (a map saved at 14:03), never for
    timing: that is what the clocks above are for."""
    return datetime.now()
