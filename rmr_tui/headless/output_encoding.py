"""What the output can carry: a terminal or a pipe without UTF-8 (``LANG=C``,
``PYTHONIOENCODING=ascii``) gets ASCII stand-ins instead of a UnicodeEncodeError."""

from __future__ import annotations

import codecs
from typing import TextIO

__all__ = ["can_show", "encoding_of", "ARROW", "ASCII_ARROW"]

ARROW = "→"
ASCII_ARROW = "->"
PROBE = "→⣿"  # an arrow and a braille cell: what the headless commands print beyond ASCII


def encoding_of(stream: TextIO | object) -> str:
    """The stream's encoding, as Python will write it (UTF-8 when it does not say)."""
    return getattr(stream, "encoding", None) or "utf-8"


def can_show(stream: TextIO | object, text: str = PROBE) -> bool:
    """Whether ``text`` can be written to ``stream`` without an encoding error."""
    try:
        codecs.encode(text, encoding_of(stream), "strict")
    except (UnicodeEncodeError, LookupError):
        return False
    return True
