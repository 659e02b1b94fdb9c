"""Run `python -m rmr_tui ARGS` as a subprocess on a pseudo-terminal of a given size (or on
pipes), and collect what it wrote: for what a command prints only on a terminal."""

from __future__ import annotations

import fcntl
import os
import pty
import re
import select
import signal
import struct
import subprocess
import sys
import termios
import time
from dataclasses import dataclass

ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


@dataclass
class Ran:
    code: int
    output: str  # everything the terminal received (stdout and stderr), ANSI codes kept


def screen_lines(text: str) -> list[str]:
    """The lines as a terminal leaves them: ANSI codes dropped, each \\r-rewritten line as its last state."""
    lines = []
    for raw in ANSI.sub("", text).replace("\r\n", "\n").split("\n"):
        lines.append(raw.split("\r")[-1])
    return lines


def on_terminal(args: list[str], columns: int = 80, lines: int = 24, seconds: float | None = None,
                env: dict[str, str] | None = None, timeout: float = 60.0) -> Ran:
    """Run on a pty; after ``seconds`` (if given) send SIGINT, else wait for the exit."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", lines, columns, 0, 0))
    environ = dict(os.environ, TERM="xterm-256color", **(env or {}))
    environ.pop("COLUMNS", None)
    environ.pop("LINES", None)
    process = subprocess.Popen([sys.executable, "-m", "rmr_tui", *args], stdin=slave, stdout=slave, stderr=slave,
                               env=environ, start_new_session=True)
    os.close(slave)
    data = bytearray()
    stop_at = time.monotonic() + (seconds if seconds is not None else timeout)
    try:
        while True:
            if time.monotonic() >= stop_at:
                if seconds is None:
                    raise TimeoutError(f"rmr-tui {args} did not end in {timeout} s")
                process.send_signal(signal.SIGINT)
                process.wait(timeout=10)
                seconds = None
                stop_at = time.monotonic() + 1.0
            ready, _, _ = select.select([master], [], [], 0.05)
            if ready:
                try:
                    chunk = os.read(master, 65536)
                except OSError:  # the other end closed: the process is gone
                    break
                if not chunk:
                    break
                data.extend(chunk)
            elif process.poll() is not None and seconds is None:
                break
    finally:
        os.close(master)
        if process.poll() is None:
            process.kill()
        process.wait(timeout=10)
    return Ran(process.returncode, data.decode("utf-8", "replace"))


def on_pipes(args: list[str], env: dict[str, str] | None = None, seconds: float | None = None,
             timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    """Run with stdout and stderr on pipes (not a terminal); SIGINT after ``seconds`` if given."""
    environ = dict(os.environ, **(env or {}))
    process = subprocess.Popen([sys.executable, "-m", "rmr_tui", *args], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, env=environ)
    if seconds is not None:
        time.sleep(seconds)
        process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=timeout)
    return subprocess.CompletedProcess(args, process.returncode, out.decode("utf-8", "replace"),
                                       err.decode("utf-8", "replace"))
