"""The console's recording key (``^r``): a bag started and stopped, said in the log, and the
Link panel's title saying ``REC`` and where while it runs (``rmr_tui.record``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from textual.app import App

from rmr_tui.brain.interface import BrainFace
from rmr_tui.render.glyphs import current
from rmr_tui.ui.panels import LinkPanel
from rmr_tui.ui.repaint import set_border

if TYPE_CHECKING:
    from rmr_tui.record.control import RecordingControl

__all__ = ["RecordingActions", "NO_RECORDER"]

NO_RECORDER = "this console cannot record (rmr-tui records with ^r or --record DIR)"


class RecordingActions(App[None]):
    """The App's recording half; ``recording`` is given by the command that built the session."""

    session: BrainFace
    recording: RecordingControl | None = None

    def action_toggle_recording(self) -> None:
        self.session.note(self.recording.toggle() if self.recording is not None else NO_RECORDER)

    def show_recording(self, link: LinkPanel) -> None:
        """Each frame: a recording that failed by itself says so once; the title says REC."""
        control = self.recording
        if control is None:
            return
        failure = control.failure()
        if failure:
            self.session.note(failure)
        recorder = control.recorder
        title = link.base_title  # "Link · 192.168.1.11"
        if recorder is not None:
            title = f"{title} {current().sep} REC {recorder.directory.name}"
        set_border(link, title=title)
