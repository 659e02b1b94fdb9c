"""`rmr-tui run` on a terminal: the navigation's state, its distance to the goal and the
time since it started, on one line that rewrites itself (``LiveLine``)."""

from __future__ import annotations

from rmr_tui.brain.snapshot import SessionSnapshot
from rmr_tui.text import nav_state_text

__all__ = ["progress_text", "PROGRESS_EVERY_S"]

PROGRESS_EVERY_S = 0.1  # wall time between redraws: lively, and cheap in virtual time


def progress_text(snap: SessionSnapshot) -> str:
    """``following 3/5, 2.41 m to the goal, 6.2 s``."""
    nav = snap.nav
    parts = [nav_state_text(nav)]
    if nav.goal_distance_m is not None:
        parts.append(f"{nav.goal_distance_m:.2f} m to the goal")
    if nav.elapsed_s is not None:
        parts.append(f"{nav.elapsed_s:.1f} s")
    return ", ".join(parts)
