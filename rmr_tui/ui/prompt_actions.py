"""The console's prompt: goals and tours typed, maps saved and opened (read on a thread).

The base of the console's App: it owns what the prompt asks for and what becomes of the
answer; ``RmrApp`` adds the panels, the frames and the life cycle. While the prompt is open
its keys are text, so nothing but quitting stays bound.

A goal typed and Enter goes there with the chosen navigator (``b`` chooses), so the keyboard
reaches a goal with either the planner or the bug and nothing more is asked. A save offers a
fresh timestamped name and asks before it overwrites a file (Enter again confirms).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from datetime import datetime
from pathlib import Path

from textual import work
from textual.app import App
from textual.css.query import NoMatches

from rmr_algos.mapio.formats import files_written
from rmr_tui.brain.interface import BrainFace
from rmr_tui.brain.known_map import KnownMap
from rmr_tui.clock import local_time
from rmr_tui.ui.keybar import KeyBar
from rmr_tui.ui.keys import PROMPT_SAFE_ACTIONS
from rmr_tui.ui.paths import default_map_name, existing_targets
from rmr_tui.ui.prompt import EntryError, Prompt, check_reach, parse_path, parse_points, parse_pose
from rmr_tui.ui.words import navigator_words

__all__ = ["PromptActions"]

GOAL_PROMPT = "goal x y (m):"
GOAL_HINT = "Enter goes there with the {navigator} (b switches) · x y; x y; ...: a mapping tour · Esc closes"
POSE_PROMPT = "robot at x y heading:"
POSE_HINT = ("where the robot is on the map: x y (m) and a heading (deg, 0 = +x, CCW), or click the map "
             "(the heading kept) · Enter sets it, the localiser starts there · Esc closes")
SAVE_PROMPT = "save map as:"
SAVE_HINT = "in {folder} · .yaml/.pgm: map_server · .txt: seed map · Tab completes · Esc closes"
OPEN_PROMPT = "open map:"
OPEN_HINT = "in {folder} · .yaml, .pgm, .txt (seed map or world) · Tab completes · Esc closes"
OVERWRITE = "{names} exists: Enter again to overwrite, or type another name"


class PromptActions(App[None]):
    """The prompt's half of the console App."""

    session: BrainFace
    map_path: str  # the last map saved or opened, offered by the prompts ("" before any)
    _map_reads: int  # open requests made; only the latest one's map is taken
    wall_clock: Callable[[], datetime] = staticmethod(local_time)  # names a new map file (tests fix it)
    _overwrite_ok = ""  # the save text the operator confirmed overwriting (Enter twice)
    _saved_path = ""  # the last save's text: saved again, it is offered again (never a world opened)

    def refresh_frame(self) -> None:
        """Redraw from a fresh snapshot (the console App draws)."""
        raise NotImplementedError

    @property
    def prompt(self) -> Prompt:
        return self.query_one(Prompt)

    @property
    def prompt_open(self) -> bool:
        try:
            return self.prompt.is_open
        except NoMatches:
            return False

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """While the prompt or another screen (the command palette) is open, its keys are
        text: only quitting stays bound, so typing "w" in a search never drives the robot."""
        typing = self.prompt_open or len(self.screen_stack) > 1
        return not (typing and action not in PROMPT_SAFE_ACTIONS)

    def _open_prompt(self, kind: str, label: str, value: str, hint: str, paths: bool = False) -> None:
        self.session.release_drive()  # its stop key is text from now on
        self.query_one(KeyBar).display = False
        self._overwrite_ok = ""
        self.prompt.open(kind, label, value, hint, paths=paths)
        self.refresh_bindings()

    def on_prompt_closed(self, _message: Prompt.Closed) -> None:
        self.query_one(KeyBar).display = True
        self.refresh_bindings()
        self.refresh_frame()

    def on_prompt_submitted(self, message: Prompt.Submitted) -> None:
        """Carry out what the prompt asked for; bad text keeps it open with the reason."""
        prompt = self.prompt
        try:
            if message.kind == "goal":
                points = parse_points(message.value)
                pose = self.session.snapshot().pose
                check_reach(points, (pose.x, pose.y))
                self._submit_goal(points)
                prompt.close()  # a refused goal is explained on the status line
            elif message.kind == "pose":
                x, y, heading = parse_pose(message.value)
                pose = self.session.snapshot().pose
                check_reach([(x, y)], (pose.x, pose.y))
                self._set_pose(x, y, None if heading is None else math.radians(heading))
            elif message.kind == "open":
                prompt.say("loading…")
                self._map_reads += 1
                self._read_map(parse_path(message.value), message.value.strip(), self._map_reads)
                return
            elif message.kind == "save":
                self._save(parse_path(message.value), message.value.strip())
            else:
                prompt.close()
        except EntryError as exc:
            prompt.say(str(exc), error=True)
            return
        self.refresh_frame()

    def _save(self, path: str, text: str) -> None:
        """Save, but first ask once when it would overwrite a file (the text must stay the same)."""
        prompt = self.prompt
        existing = existing_targets(files_written(path))
        if existing and self._overwrite_ok != text:
            self._overwrite_ok = text
            prompt.say(OVERWRITE.format(names=" and ".join(str(p) for p in existing)), error=True)
            return
        result = self.session.save_map(path)
        if result.accepted:
            self.map_path = self._saved_path = text
            prompt.close()
        else:
            self._overwrite_ok = ""
            prompt.say(result.message or "not saved", error=True)

    @work(thread=True, exclusive=True, group="map-files")
    def _read_map(self, path: str, text: str, request: int) -> None:
        """Read a map file off the event loop that carries the link (a big world takes a
        while to rasterise); the session takes it on the loop."""
        known = self.session.read_map(path)
        self.call_from_thread(self._map_read, known, path, text, request)

    def _map_read(self, known: KnownMap | str, path: str, text: str, request: int) -> None:
        if request != self._map_reads:
            return  # a newer open overtook this slow one: the newest wins
        result = self.session.adopt_map(known, path)
        if result.accepted:
            self.map_path = text
            self.prompt.close()
        else:
            self.prompt.say(result.message or "not opened", error=True)
        self.refresh_frame()

    def _set_pose(self, x: float, y: float, theta: float | None) -> None:
        """Set the pose; the prompt closes when it was set and says why not when refused."""
        result = self.session.set_pose(x, y, theta)
        if result.accepted:
            self.prompt.close()
        else:
            self.prompt.say(result.message or "pose not set", error=True)

    def pose_picked(self, x: float, y: float) -> bool:
        """A click on the map while the pose prompt is open sets the pose there, heading kept
        (True); otherwise the click is not for the pose (False)."""
        if not (self.prompt_open and self.prompt.kind == "pose"):
            return False
        self._set_pose(x, y, None)
        self.refresh_frame()
        return True

    def action_pose_prompt(self) -> None:
        pose = self.session.snapshot().pose
        value = f"{pose.x:.2f} {pose.y:.2f} {math.degrees(pose.theta):.0f}"
        self._open_prompt("pose", POSE_PROMPT, value, POSE_HINT)

    def _submit_goal(self, points: list[tuple[float, float]]) -> bool:
        """One point: go with the chosen navigator; several: a mapping tour (planned)."""
        if len(points) == 1:
            return self.session.navigate_to(*points[0]).accepted
        return self.session.start_tour(points).accepted

    def action_goal_prompt(self) -> None:
        nav = self.session.snapshot().nav
        goal = nav.goal
        value = f"{goal[0]:.2f} {goal[1]:.2f}" if goal is not None else ""
        self._open_prompt("goal", GOAL_PROMPT, value, GOAL_HINT.format(navigator=navigator_words(nav.chosen)))

    def action_save_prompt(self) -> None:
        value = self._saved_path or default_map_name(self.wall_clock())
        self._open_prompt("save", SAVE_PROMPT, value, SAVE_HINT.format(folder=Path.cwd()), paths=True)

    def action_open_prompt(self) -> None:
        self._open_prompt("open", OPEN_PROMPT, self.map_path, OPEN_HINT.format(folder=Path.cwd()), paths=True)
