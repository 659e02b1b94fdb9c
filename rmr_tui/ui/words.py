"""Words for people on the console: what each key does now, and the brain's internal names
said plainly.

The key bar and the help screen both read ``key_words``, so a key's label always says what
pressing it will do next ("Use bug" while the planner is chosen, "Use planner" after), never
a bare mode name. ``bug_state_words`` and ``planner_words`` keep identifiers such as
``go_to_goal`` or ``astar`` off the screen.
"""

from __future__ import annotations

from dataclasses import dataclass

from rmr_tui.brain.interface import MappingState, NavPhase, NavStatus
from rmr_tui.brain.snapshot import SessionSnapshot
from rmr_tui.text import nav_state_text

__all__ = ["ViewState", "key_words", "bug_state_words", "planner_words", "nav_words", "navigator_words"]

BUG_STATE_WORDS = {
    "go_to_goal": "heading for the goal",
    "go_to_endpoint": "heading round an obstacle",
    "follow_wall": "following a wall",
    "leave_wall": "leaving the wall",
    "reached": "reached",
    "failed": "gave up",
}
PLANNER_WORDS = {"astar": "A*", "floodfill": "flood fill"}
NAVIGATOR_WORDS = {"planner": "planner", "bug": "bug"}


@dataclass(frozen=True)
class ViewState:
    """The console's own state that changes what a view key does."""

    follow: bool = True
    left_view: str = "map"  # "map" or "lidar": shown at narrow widths, the zoom target when wide
    wide: bool = False  # map and lidar side by side


def bug_state_words(state: str) -> str:
    """The tangent bug's state in words ('following a wall'), never its identifier."""
    return BUG_STATE_WORDS.get(state, state.replace("_", " "))


def planner_words(name: str) -> str:
    return PLANNER_WORDS.get(name, name)


def navigator_words(name: str) -> str:
    return NAVIGATOR_WORDS.get(name, name)


def nav_words(nav: NavStatus) -> str:
    """The navigation's state as the panel says it: 'bug: following a wall', 'following 2/5'."""
    if nav.phase is NavPhase.BUG:
        return f"bug: {bug_state_words(nav.progress.bug_state)}"
    return nav_state_text(nav)


def key_words(snap: SessionSnapshot | None, view: ViewState) -> dict[str, str]:
    """Binding id -> the short label of what the key does now (the key bar's words)."""
    words: dict[str, str] = {}
    if snap is not None:
        chosen = snap.nav.chosen
        other = "bug" if chosen == "planner" else "planner"
        words["nav.navigate"] = f"Go: {chosen}"
        words["nav.navigator"] = f"Use {other}"
        words["nav.planner"] = "Use flood fill" if snap.nav.planner == "astar" else "Use A*"
        words["map.toggle"] = "Mapping on" if snap.mapping is MappingState.OFF else "Mapping off"
        words["teleop.mode"] = "Hold-to-drive" if snap.teleop_mode == "latched" else "Latched drive"
        words["nav.cancel"] = "Cancel nav" if snap.nav.running else "Cancel"
    words["view.follow"] = "Free view" if view.follow else "Follow"
    other_view = "lidar" if view.left_view == "map" else "map"
    words["view.switch"] = f"Zoom {other_view}" if view.wide else other_view.capitalize()
    return words

