"""The `rmr-tui` command: the TUI (default), `sim`, `probe`, `run`, `trials`, `plan` and `map`.

Every failure a user can cause (a bad address, a port in use, a broken world file, a
malformed option) ends in one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import sys

import typer

from rmr_algos.mapio import MapFormatError
from rmr_tui.cli import competition, console, maps, replay, robot, worlds  # noqa: F401 - they register the commands
from rmr_tui.cli.app import app
from rmr_tui.cli.options import BadInput
from rmr_tui.exits import Interrupted
from rmr_tui.headless.errors import BrainFault, NoAnswer
from rmr_tui.headless.stopping import UNCONFIRMED_STOP
from rmr_tui.link.errors import LinkError

__all__ = ["app", "run", "main", "EXIT_BAD_INPUT", "EXIT_FAILED", "EXIT_INTERRUPTED"]

EXIT_BAD_INPUT = 2
EXIT_FAILED = 1
EXIT_INTERRUPTED = 130


def run(argv: list[str] | None = None) -> int:
    """Run the command and return its exit code; user mistakes become one line and code 2."""
    command = typer.main.get_command(app)
    try:
        result = command.main(args=argv, prog_name="rmr-tui", standalone_mode=False)
    except typer.Exit as done:
        return done.exit_code
    except typer.TyperException as error:  # usage errors: unknown option, bad value
        print(f"rmr-tui: {error.format_message()}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (typer.Abort, KeyboardInterrupt):
        return EXIT_INTERRUPTED
    except Interrupted as stopped:  # the robot has been sent its stops (the watchdog stays armed)
        seen = "and seen to stand still" if stopped.stop_confirmed else f"but {UNCONFIRMED_STOP}"
        print(f"rmr-tui: {stopped}: the robot was sent a stop {seen}", file=sys.stderr)
        return stopped.exit_code
    except (NoAnswer, BrainFault) as failed:  # a fault's traceback has been logged above it
        print(f"rmr-tui: {failed}", file=sys.stderr)
        return EXIT_FAILED
    except (BadInput, MapFormatError, OSError) as error:  # WorldFormatError is a MapFormatError
        print(f"rmr-tui: {_one_line(error)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except UnicodeEncodeError as error:  # an output without UTF-8 (LANG=C) and text beyond it
        print(f"rmr-tui: this output's encoding ({error.encoding}) cannot show {error.object[error.start:error.end]!a}:"
              " set a UTF-8 locale (LANG=C.UTF-8) or PYTHONIOENCODING=utf-8", file=sys.stderr)
        return EXIT_BAD_INPUT
    return result if isinstance(result, int) else 0


def _one_line(error: BaseException) -> str:
    if isinstance(error, OSError) and not isinstance(error, LinkError) and error.filename:
        return f"{error.filename}: {error.strerror}"
    return str(error)


def main() -> None:
    """Console-script entry point."""
    sys.exit(run())
