"""Whether the terminal can show the console: it draws braille, arrows and box lines, which a
non-UTF-8 terminal would receive as escape text (``\\u28ff``) all over the screen.

Textual writes the screen to ``sys.__stderr__``; when that stream's encoding is not UTF-8
the console refuses to start with one line that says how to fix it, and exits 2 (a usage
error), instead of drawing garbage. (An ASCII rendering would be the better answer.)
"""

from __future__ import annotations

import codecs
from typing import TextIO

__all__ = ["encoding_refusal", "BAD_TERMINAL_EXIT"]

BAD_TERMINAL_EXIT = 2
UTF8 = codecs.lookup("utf-8").name


def encoding_refusal(stream: TextIO | None) -> str | None:
    """The line to print instead of starting, or None when the terminal speaks UTF-8."""
    if stream is None:
        return None
    name = getattr(stream, "encoding", None) or ""
    try:
        if codecs.lookup(name).name == UTF8:
            return None
    except LookupError:
        pass
    return (f"rmr-tui: the terminal's encoding is {name or 'unknown'}, not UTF-8: the console cannot draw "
            "its map; set a UTF-8 locale (e.g. LANG=C.UTF-8) or use the headless commands (run, map show)")
