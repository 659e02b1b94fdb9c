"""Whether the terminal can show braille, arrows and box lines, and the console's answer when it
cannot: draw in ASCII.

Textual has no encoding setting: its driver writes the screen as text to ``sys.__stderr__``
and that stream encodes it. A stream that cannot encode a character (``PYTHONIOENCODING=ascii``,
a Latin-1 locale) writes it as escape text (``\\u28ff``, stderr's ``backslashreplace``): six
columns for one cell, all over the screen. So the console picks the ASCII glyph table
(``rmr_tui.render.glyphs``) for everything it draws, ASCII borders (the app's ``-ascii``
class, ``app.tcss``), and as a last resort has the stream write any character still left (a
brain's message, Textual's own ellipsis) as one ASCII stand-in per column, so the layout holds.
A locale that names no UTF-8 (``LANG=C``, ``en_GB.ISO-8859-1``) counts as such a terminal too,
as tmux counts it, although Python's own streams then say UTF-8.
"""

from __future__ import annotations

import codecs
import os
import unicodedata
from collections.abc import Mapping
from dataclasses import astuple
from typing import Any, TextIO

from textual.app import App

from rmr_tui.render.glyphs import ASCII, UNICODE, Glyphs, choose

__all__ = ["ASCII_CLASS", "STAND_IN_ERRORS", "can_carry", "locale_is_utf8", "terminal_glyphs", "use_glyphs",
           "prepare_terminal", "stand_in"]

ASCII_CLASS = "-ascii"  # on the app while it draws in ASCII: app.tcss gives ASCII borders
STAND_IN_ERRORS = "rmr-tui-ascii"  # the codec error handler that writes stand-ins
BRAILLE = range(0x2800, 0x2900)
BOX_DRAWING = range(0x2500, 0x2580)
BLOCK_ELEMENTS = range(0x2580, 0x25A0)  # Textual's scrollbars and tall borders: colour does the work
UNICODE_SAMPLE = UNICODE.characters + "".join(map(chr, BRAILLE)) + "╭╮╰╯─│"
# Stand-ins for characters the glyph tables do not pair one to one (the rest come from them).
EXTRA_STAND_INS = {"←": "<", "→": ">", "↑": "^", "↓": "v", "↗": "/", "↙": "/", "↖": "\\", "↘": "\\",
                   "–": "-", "…": ".", "±": "+", "␣": "_", "✓": "v", "✗": "x"}
UNKNOWN, UNKNOWN_WIDE = "?", "??"
LOCALE_VARIABLES = ("LC_ALL", "LC_CTYPE", "LANG")
UTF8_TAGS = ("utf-8", "utf8")


def _paired_stand_ins() -> dict[str, str]:
    """One-character Unicode glyphs whose ASCII glyph is one character too: same columns."""
    pairs = zip(astuple(UNICODE), astuple(ASCII))
    return {u: a for u, a in pairs if isinstance(u, str) and isinstance(a, str) and len(u) == len(a) == 1}


STAND_INS = {**_paired_stand_ins(), **EXTRA_STAND_INS}


def can_carry(encoding: str | None) -> bool:
    """Whether text in this encoding can hold every Unicode glyph the console draws."""
    try:
        UNICODE_SAMPLE.encode(encoding or "ascii")
    except (UnicodeEncodeError, LookupError):
        return False
    return True


def locale_is_utf8(environ: Mapping[str, str]) -> bool | None:
    """What the locale says of the terminal, as tmux reads it: the first of ``LC_ALL``,
    ``LC_CTYPE`` and ``LANG`` that is set names UTF-8 or not (None: none is set). Python runs
    a ``C`` locale in UTF-8 mode, so its streams would say UTF-8 for a terminal that is not."""
    for name in LOCALE_VARIABLES:
        value = environ.get(name, "")
        if value:
            return any(tag in value.lower() for tag in UTF8_TAGS)
    return None


def terminal_glyphs(stream: TextIO | None, environ: Mapping[str, str] | None = None) -> Glyphs:
    """The table for the stream Textual writes to (Unicode when there is none to ask): ASCII
    when the stream cannot encode the glyphs or the locale says the terminal is not UTF-8."""
    if stream is None:
        return UNICODE
    if not can_carry(getattr(stream, "encoding", None)):
        return ASCII
    return ASCII if locale_is_utf8(os.environ if environ is None else environ) is False else UNICODE


def stand_in(char: str) -> str:
    """An ASCII stand-in as many columns wide as ``char`` is on a terminal."""
    code = ord(char)
    if char in STAND_INS:
        return STAND_INS[char]
    if code in BRAILLE:
        return " " if code == BRAILLE.start else "#"
    if code in BOX_DRAWING:
        name = unicodedata.name(char, "")
        horizontal, vertical = "HORIZONTAL" in name, "VERTICAL" in name
        return "-" if horizontal and not vertical else "|" if vertical and not horizontal else "+"
    if code in BLOCK_ELEMENTS:
        return " "
    if unicodedata.combining(char):
        return ""
    return UNKNOWN_WIDE if unicodedata.east_asian_width(char) in "WF" else UNKNOWN


def _write_stand_ins(error: UnicodeError) -> tuple[str, int]:
    """The codec error handler: the unencodable run as stand-ins, then go on after it."""
    if not isinstance(error, UnicodeEncodeError):
        raise error
    return "".join(map(stand_in, error.object[error.start:error.end])), error.end


def use_glyphs(app: App[Any], glyphs: Glyphs) -> None:
    """Draw with ``glyphs`` from now on: the renderers' table and the app's borders."""
    choose(glyphs)
    app.set_class(glyphs is ASCII, ASCII_CLASS)


def prepare_terminal(app: App[Any], stream: TextIO | None) -> Glyphs:
    """Once at start, before anything is drawn: pick the glyphs for the stream, and where it
    cannot carry Unicode have it write ASCII, stand-ins instead of escape text."""
    glyphs = terminal_glyphs(stream)
    use_glyphs(app, glyphs)
    reconfigure = getattr(stream, "reconfigure", None)
    if glyphs is ASCII and reconfigure is not None:
        codecs.register_error(STAND_IN_ERRORS, _write_stand_ins)
        # ASCII itself, not the stream's own encoding: a C locale's stream says UTF-8, and a
        # "·" in a title would reach the terminal as two bytes it cannot show.
        reconfigure(encoding="ascii", errors=STAND_IN_ERRORS)
    return glyphs
