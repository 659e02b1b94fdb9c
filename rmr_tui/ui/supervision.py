"""The console's watch over the robot when it ends: every way out stops the robot first.

The base of the console's App below ``RmrApp`` (and above ``PromptActions``): a stop signal
(TERM, HUP when the SSH session drops, INT, QUIT), Ctrl-Z, a terminal that went away without a
SIGHUP, a link runner that died and ``q`` all shut the session down (the stops go out) before
anything else happens; ``exit_deadline_s`` arms a watchdog so a dead terminal cannot keep the
process, and the robot's ports, for long.
"""

from __future__ import annotations

import signal
from types import FrameType

from textual.css.query import NoMatches
from textual.worker import Worker, WorkerState

from rmr_tui.exits import arm_watchdog
from rmr_tui.ui.panels import StatusLine
from rmr_tui.ui.prompt_actions import PromptActions
from rmr_tui.ui.scene import terminal_gone

__all__ = ["SupervisedApp", "LINK_WORKER"]

LINK_WORKER = "link"  # the worker that pumps the link and ticks the session


class SupervisedApp(PromptActions):
    """The stopping half of the console App."""

    exit_deadline_s: float | None  # after a stop signal, SIGALRM ends a teardown this slow
    _shut_down: bool

    def _on_signal(self, signum: int) -> None:
        """A stop signal (TERM, HUP when the SSH session drops, INT, QUIT): stop the robot
        first, then exit 128 + N, the shell's convention (143 TERM, 129 HUP)."""
        self._shutdown_session()
        if self.exit_deadline_s is not None:
            arm_watchdog(self.exit_deadline_s)
        self.exit(return_code=128 + signum)

    def _stop_before_suspending(self) -> None:
        """Ctrl-Z (SIGTSTP) suspends the console, as Textual does, but the robot is stopped
        first: a suspended console supervises nothing. ``fg`` brings it back, still stopped."""
        suspend = signal.getsignal(signal.SIGTSTP)
        if not callable(suspend):
            return

        def stop_then_suspend(signum: int, frame: FrameType | None) -> None:
            self.session.stop()
            suspend(signum, frame)

        signal.signal(signal.SIGTSTP, stop_then_suspend)

    def _watch_terminal(self) -> None:
        """A terminal that went away without a SIGHUP (an SSH client killed, a pty closed by
        a process that was not our session leader) only shows as a hang-up on its file:
        stop the robot and exit as SIGHUP would."""
        if terminal_gone():
            self._shutdown_session()
            if self.exit_deadline_s is not None:
                arm_watchdog(self.exit_deadline_s)
            self.exit(return_code=128 + signal.SIGHUP)

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        """A link runner that dies leaves the robot unsupervised (no link-loss checks, no
        hails): stop it, and say so loudly."""
        worker = event.worker
        if worker.name != LINK_WORKER or event.state is not WorkerState.ERROR:
            return
        self._shutdown_session()
        error = worker.error
        try:
            status = self.query_one(StatusLine)
        except NoMatches:
            return  # the screen is already gone: we are exiting anyway
        status.error = f"LINK RUNNER STOPPED: {type(error).__name__}: {error} — stops were sent; restart"
        self.refresh_frame()

    def _shutdown_session(self) -> None:
        if not self._shut_down:
            self._shut_down = True
            self.session.shutdown()

    async def action_quit(self) -> None:
        self._shutdown_session()
        self.exit()
