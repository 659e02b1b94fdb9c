"""Recording on and off while a console runs: ``--record DIR`` at start, ``^r`` any time.

The console's key starts a bag in a new directory named after the time
(``rmr-tui-YYYYMMDD-HHMMSS`` beside where the console was started, as saved maps are named)
and stops it; a recording that fails (a full disk) ends itself and says so once.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from rmr_tui.clock import local_time
from rmr_tui.record.bag import BagError
from rmr_tui.record.recorder import Recorder

__all__ = ["RecordingControl", "default_bag_name"]


def default_bag_name() -> str:
    return local_time().strftime("rmr-tui-%Y%m%d-%H%M%S")


class RecordingControl:
    """Starts and stops the recordings of one session; ``make`` opens a recorder on it."""

    def __init__(self, make: Callable[[Path], Recorder], folder: Path | None = None) -> None:
        self.make = make
        self.folder = folder if folder is not None else Path.cwd()
        self.recorder: Recorder | None = None
        self._failure_told = False

    @property
    def recording(self) -> bool:
        return self.recorder is not None and not self.recorder.failed

    def start(self, directory: Path | None = None) -> str:
        """Begin a bag (a new directory); what happened, in words."""
        if self.recorder is not None:
            return f"already recording to {self.recorder.directory}"
        target = directory if directory is not None else self.folder / default_bag_name()
        try:
            self.recorder = self.make(target)
        except BagError as error:
            return str(error)
        self._failure_told = False
        return f"recording to {target}"

    def stop(self) -> str:
        recorder, self.recorder = self.recorder, None
        if recorder is None:
            return "not recording: ^r starts a recording"
        recorder.stop()
        counts = recorder.bag.counts
        return recorder.failed or (f"recorded {sum(counts.values())} messages on {len(counts)} topics "
                                   f"to {recorder.directory}")

    def toggle(self) -> str:
        return self.stop() if self.recorder is not None else self.start()

    def failure(self) -> str:
        """Why the recording stopped by itself, once (then it is over), else ""."""
        recorder = self.recorder
        if recorder is None or not recorder.failed or self._failure_told:
            return ""
        self._failure_told = True
        self.recorder = None
        recorder.stop()
        return recorder.failed
