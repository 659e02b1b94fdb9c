"""The characters the console draws with: Unicode (braille, arrows, box lines) where the terminal
speaks UTF-8, plain ASCII where it does not.

One ``Glyphs`` table is chosen once at start from the terminal's encoding
(``rmr_tui.ui.encoding``) and everything that draws reads its characters from it, so no
renderer asks the terminal itself. The choice is process-wide (``current``, ``choose``): the
terminal is one per process, and the map panel builds its frames deep inside a widget that is
handed no arguments. Renderers also take a table explicitly, for tests and for ``map show``.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import astuple, dataclass, fields

__all__ = ["Glyphs", "CellChars", "UNICODE", "ASCII", "current", "choose", "using"]


@dataclass(frozen=True)
class CellChars:
    """One character per character cell for what the cell shows, where braille dots cannot be
    drawn: the cell's most important layer picks it (the same layer that picks its colour)."""

    wall: str = "#"
    hit: str = "#"
    path: str = "*"
    trail: str = ":"
    free: str = "."
    robot: str = "o"  # the footprint's outline (the heading mark sits at its centre)
    ring: str = "."  # the sweep's range rings
    sweep_robot: str = "^"  # the robot at the sweep's centre: forward is up


@dataclass(frozen=True)
class Glyphs:
    """Every character the console draws that ASCII lacks, and its stand-in."""

    name: str
    cells: CellChars | None  # None: braille dots, 2 x 4 per character cell
    robot_arrows: str  # headings counter-clockwise from east (+x), evenly spaced
    goal: str
    waypoint: str
    origin: str
    to: str  # "commanded -> target"
    branch: str  # a line that hangs off the one above it
    theta: str
    degree: str
    sep: str  # between the parts of a title
    dash: str  # a value not known yet; between the clauses of a sentence
    times: str  # "resubscribed 2x"
    ellipsis: str
    axes: str  # the map's axes: x to the right, y up
    arrow_keys: str  # the drive keys' other names
    space_key: str

    def translate(self, text: str) -> str:
        """``text`` written with the Unicode table's glyphs, in this table's: for words made
        before the table was chosen (binding descriptions, titles)."""
        for unicode, own in _pairs(self):
            text = text.replace(unicode, own)
        return text

    @property
    def characters(self) -> str:
        """Every character of the table's words and marks (what the terminal must carry)."""
        values = (getattr(self, f.name) for f in fields(self) if f.name != "name")
        words = "".join(value for value in values if isinstance(value, str))
        return words + ("".join(astuple(self.cells)) if self.cells is not None else "")


UNICODE = Glyphs(
    name="unicode", cells=None, robot_arrows="→↗↑↖←↙↓↘", goal="✕", waypoint="•", origin="+",
    to="→", branch="↳", theta="θ", degree="°", sep="·", dash="—", times="×", ellipsis="…",
    axes="x→ y↑", arrow_keys="↑↓←→", space_key="␣",
)
ASCII = Glyphs(
    name="ascii", cells=CellChars(), robot_arrows=">^<v", goal="x", waypoint="o", origin="+",
    to="->", branch=">", theta="th", degree="d", sep="-", dash="-", times="x", ellipsis="...",
    axes="x> y^", arrow_keys="arrows", space_key="space",
)

_current = UNICODE


def _pairs(glyphs: Glyphs) -> list[tuple[str, str]]:
    """(Unicode glyph, this table's) where they differ, longest first (``axes`` before ``to``)."""
    pairs = [(getattr(UNICODE, f.name), getattr(glyphs, f.name)) for f in fields(Glyphs) if f.name != "name"]
    differ = [(u, own) for u, own in pairs if isinstance(u, str) and isinstance(own, str) and u != own]
    return sorted(differ, key=lambda pair: -len(pair[0]))


def current() -> Glyphs:
    """The table chosen for this process's terminal (Unicode until ``choose`` says otherwise)."""
    return _current


def choose(glyphs: Glyphs) -> None:
    """Set the table once at start, before anything is drawn."""
    global _current
    _current = glyphs


@contextmanager
def using(glyphs: Glyphs) -> Iterator[Glyphs]:
    """``choose`` for a while, then put the previous table back (tests)."""
    before = current()
    choose(glyphs)
    try:
        yield glyphs
    finally:
        choose(before)
