"""Replay what a Textual program wrote to its terminal into the screen a person would see: just
enough of a terminal for Textual's output (cursor moves by ``ESC [ row ; col H``, ``\\r``,
``\\n``); colours, modes and other sequences are dropped."""

from __future__ import annotations

import re

SEQUENCE = re.compile(r"\x1b\[([0-9;?<>=$]*)([A-Za-z@`~])|\x1b\][^\x07\x1b]*(?:\x07|\x1b\\)|\x1b[()][0-9A-Za-z]|\x1b.")


def replay(output: str, columns: int, lines: int) -> list[str]:
    """The screen's rows (``columns`` wide) after ``output``; an alternate screen counts as the
    screen, so the console's last frame is what is left."""
    screen = [[" "] * columns for _ in range(lines)]
    row = col = 0
    pos = 0
    for match in [*SEQUENCE.finditer(output), None]:
        end = match.start() if match else len(output)
        for char in output[pos:end]:
            if char == "\r":
                col = 0
            elif char == "\n":
                row = min(lines - 1, row + 1)
            elif char >= " " and col < columns:
                screen[row][col] = char
                col += 1
        if match is None:
            break
        pos = match.end()
        params, final = match.group(1), match.group(2)
        if final == "H" and params is not None and "?" not in params:
            parts = [int(p) if p else 1 for p in params.split(";")] if params else [1, 1]
            row, col = min(lines, parts[0]) - 1, min(columns, parts[1] if len(parts) > 1 else 1) - 1
    return ["".join(r) for r in screen]
