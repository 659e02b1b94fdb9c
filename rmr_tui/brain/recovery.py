"""When the planner navigator counts as stuck, and what it does about it (``RecoveryConfig``),
the watch that tells (``ProgressWatch``) and the back-offs it makes (``BackOff``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["RecoveryConfig", "ProgressWatch", "BackOff"]


@dataclass(frozen=True)
class RecoveryConfig:
    """When the planner navigator counts as stuck, and what it does about it."""

    progress_window_s: float = 4.0  # no progress over this long ...
    progress_m: float = 0.05  # ... of at least this much towards the goal = stuck
    back_off_speed: float = 0.1  # m/s, reversing
    back_off_s: float = 1.0
    max_recoveries: int = 3
    fallback_to_bug: bool = True
    blind_m: float = 0.3  # the replanning check ignores the path's first this much (see path_clear)
    lookahead_m: float = 2.5  # ... and what lies further on than this (checked when nearer)
    check_every_scans: int = 2  # 5 Hz on a 10 Hz lidar: 10 cm of travel at 0.5 m/s between checks


class ProgressWatch:
    """No progress by ``progress_m`` within ``progress_window_s``, measured along the path
    still to drive (a path may lead away from the goal for a while): stuck."""

    def __init__(self, config: RecoveryConfig) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        """Start watching afresh (a new plan, a new leg)."""
        self._since: float | None = None
        self._best = math.inf

    def stuck(self, remaining_m: float, t: float) -> bool:
        if self._since is None or remaining_m < self._best - self.config.progress_m:
            self._best = min(remaining_m, self._best)
            self._since = t
            return False
        return t - self._since > self.config.progress_window_s


class BackOff:
    """Reversing for ``back_off_s`` at ``back_off_speed``, at most ``max_recoveries`` times;
    a reason to start one at the next step may wait in ``pending`` (blocked wheels)."""

    def __init__(self, config: RecoveryConfig) -> None:
        self.config = config
        self.count = 0
        self.pending = ""
        self._until: float | None = None

    @property
    def active(self) -> bool:
        return self._until is not None

    def start(self, t: float) -> bool:
        """Begin one if any are left (False: they are used up)."""
        self.pending = ""
        if self.count >= self.config.max_recoveries:
            return False
        self.count += 1
        self._until = t + self.config.back_off_s
        return True

    def command(self) -> tuple[float, float]:
        return -self.config.back_off_speed, 0.0

    def over(self, t: float) -> bool:
        """Whether the active back-off has ended at ``t`` (then it is no longer active)."""
        if self._until is not None and t < self._until:
            return False
        self._until = None
        return True
