"""The console's prompt: goals and tours typed, maps saved and opened (read on a thread).

The base of the console's App: it owns what the prompt asks for and what becomes of the
answer; ``RmrApp`` adds the panels, the frames and the life cycle. While the prompt is open
its keys are text, so nothing but quitting stays bound.
"""

from __future__ import annotations

from textual import work
from textual.app import App
from textual.css.query import NoMatches

from rmr_tui.brain.interface import BrainFace
from rmr_tui.brain.known_map import KnownMap
from rmr_tui.ui.keybar import KeyBar
from rmr_tui.ui.keys import PROMPT_SAFE_ACTIONS
from rmr_tui.ui.prompt import EntryError, Prompt, parse_path, parse_points

__all__ = ["PromptActions", "DEFAULT_MAP_FILE"]

DEFAULT_MAP_FILE = "map.yaml"
GOAL_PROMPT = "goal x y (m), or a tour x y; x y; ...:"
GOAL_HINT = "one point: go there · several (;): a mapping tour · Esc closes"
SAVE_PROMPT = "save map as:"
SAVE_HINT = ".yaml/.pgm: map_server · .txt: seed map · Esc closes"
OPEN_PROMPT = "open map:"
OPEN_HINT = ".yaml, .pgm, .txt (seed map or world) · Esc closes"


class PromptActions(App[None]):
    """The prompt's half of the console App."""

    session: BrainFace
    map_path: str  # offered by the save and open prompts
    _map_reads: int  # open requests made; only the latest one's map is taken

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

    def _open_prompt(self, kind: str, label: str, value: str, hint: str) -> None:
        self.session.release_drive()  # its stop key is text from now on
        self.query_one(KeyBar).display = False
        self.prompt.open(kind, label, value, hint)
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
                self._submit_goal(parse_points(message.value))
                prompt.close()  # a refused goal is explained on the status line
            elif message.kind == "open":
                prompt.say("loading…")
                self._map_reads += 1
                self._read_map(parse_path(message.value), message.value.strip(), self._map_reads)
                return
            elif message.kind == "save":
                result = self.session.save_map(parse_path(message.value))
                if result.accepted:
                    self.map_path = message.value.strip()
                    prompt.close()
                else:
                    prompt.say(result.message or "not saved", error=True)
            else:
                prompt.close()
        except EntryError as exc:
            prompt.say(str(exc), error=True)
            return
        self.refresh_frame()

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

    def _submit_goal(self, points: list[tuple[float, float]]) -> bool:
        if len(points) == 1:
            return self.session.go_to(*points[0]).accepted
        return self.session.start_tour(points).accepted

    def action_goal_prompt(self) -> None:
        goal = self.session.snapshot().nav.goal
        value = f"{goal[0]:.2f} {goal[1]:.2f}" if goal is not None else ""
        self._open_prompt("goal", GOAL_PROMPT, value, GOAL_HINT)

    def action_save_prompt(self) -> None:
        self._open_prompt("save", SAVE_PROMPT, self.map_path, SAVE_HINT)

    def action_open_prompt(self) -> None:
        self._open_prompt("open", OPEN_PROMPT, self.map_path, OPEN_HINT)
