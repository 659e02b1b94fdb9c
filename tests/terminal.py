"""Run the real `rmr-tui` in a pseudo-terminal, as a person's terminal would (tests, benches)."""

from __future__ import annotations

import asyncio
import fcntl
import os
import pty
import struct
import sys
import termios
from collections.abc import Callable

COLUMNS, LINES = 80, 24


def open_terminal(columns: int = COLUMNS, lines: int = LINES) -> tuple[int, int]:
    """A pty pair (master, slave) with the window size set."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", lines, columns, 0, 0))
    return master, slave


class Terminal:
    """`rmr-tui ARGS` on a pty; everything the program writes is passed to ``on_output``."""

    def __init__(self, args: list[str], on_output: Callable[[bytes], None] | None = None,
                 columns: int = COLUMNS, lines: int = LINES) -> None:
        self.args = args
        self.on_output = on_output
        self.columns, self.lines = columns, lines
        self.process: asyncio.subprocess.Process | None = None
        self._master = -1

    async def __aenter__(self) -> Terminal:
        master, slave = open_terminal(self.columns, self.lines)
        env = dict(os.environ, TERM="xterm-256color", COLUMNS=str(self.columns), LINES=str(self.lines))
        self.process = await asyncio.create_subprocess_exec(
            sys.executable, "-m", "rmr_tui", *self.args,
            stdin=slave, stdout=slave, stderr=slave, env=env, start_new_session=True,
        )
        os.close(slave)
        self._master = master
        asyncio.get_running_loop().add_reader(master, self._read)
        return self

    async def __aexit__(self, *exc: object) -> None:
        self.close_terminal()
        if self.process is not None and self.process.returncode is None:
            self.process.kill()
            await self.process.wait()

    def close_terminal(self) -> None:
        """The terminal goes away (the SSH client's window closed): the program's reads and
        writes on it fail from now on."""
        if self._master < 0:
            return
        asyncio.get_running_loop().remove_reader(self._master)
        os.close(self._master)
        self._master = -1

    def type(self, keys: bytes) -> None:
        os.write(self._master, keys)

    def _read(self) -> None:
        try:
            data = os.read(self._master, 65536)
        except OSError:
            return
        if self.on_output is not None:
            self.on_output(data)
