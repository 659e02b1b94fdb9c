"""Where a planner navigation's time went: seconds per phase and per state of its bug fallbacks.

The report (``run --json``, trials) breaks a run's time down so that a slow run says why: path
following, backing off, or the bug (and within it, which of the bug's states).
"""

from __future__ import annotations

from collections import defaultdict

from rmr_tui.brain.bug_navigation import BugNavigation

__all__ = ["PhaseClock"]


class PhaseClock:
    """Seconds per phase ("follow path", "back off", "bug"), and per bug state of the fallbacks
    that ended (the one driving now is read when asked)."""

    def __init__(self) -> None:
        self._phases: dict[str, float] = defaultdict(float)
        self._ended_bug: dict[str, float] = {}

    def add(self, phase: str, dt: float) -> None:
        self._phases[phase] += dt

    def fallback_ended(self, fallback: BugNavigation) -> None:
        _add(self._ended_bug, fallback.time_in_states())

    def as_dict(self, fallback: BugNavigation | None) -> dict[str, float]:
        """Rounded to the millisecond; ``fallback`` is the bug driving now, if any."""
        seconds = {name: round(value, 3) for name, value in self._phases.items()}
        bug = dict(self._ended_bug)
        if fallback is not None:
            _add(bug, fallback.time_in_states())
        seconds.update({name: round(value, 3) for name, value in bug.items()})
        return seconds


def _add(into: dict[str, float], seconds: dict[str, float]) -> None:
    for name, value in seconds.items():
        into[name] = into.get(name, 0.0) + value
