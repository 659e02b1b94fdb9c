"""`rmr-tui map show`: a map as a picture on stdout, with its size, resolution and a legend.

It draws with the map panel's own renderer, so the picture is the one the console shows:
walls as dots, free floor on a dark background (in a colour terminal), unknown blank. On a
terminal it fits the window (width and height); an output that cannot carry braille gets
the ASCII picture (``rmr_tui.headless.ascii_map``) instead of a UnicodeEncodeError.
"""

from __future__ import annotations

import shutil

from rich.console import Console
from rich.text import Text

from rmr_algos.grid import OccupancyGrid
from rmr_tui.headless.ascii_map import ascii_picture
from rmr_tui.headless.output_encoding import can_show
from rmr_tui.render.braille import DOTS_PER_CELL_X, DOTS_PER_CELL_Y
from rmr_tui.render.map_frame import ORIGIN_MARK, MapFrame, MapScene, MapTransform

DEFAULT_COLUMNS, DEFAULT_LINES = 80, 24
MAX_COLUMNS = 200
MAX_ROWS = 60  # a picture taller than this would scroll off a lab terminal (and is the size in a file)
TEXT_LINES = 3  # on a terminal the header, the legend and the next prompt stay in view
BRAILLE_WALL = "\u28ff"
BRAILLE_LEGEND = f"{BRAILLE_WALL} wall, dark background free floor, blank unknown, {ORIGIN_MARK} the origin (0, 0)"
COLOURLESS_LEGEND = f"{BRAILLE_WALL} wall, blank free floor or unknown (no colour), {ORIGIN_MARK} the origin (0, 0)"
ASCII_LEGEND = "# wall, . free floor, blank unknown"


def map_picture_size(grid: OccupancyGrid, columns: int, rows: int = MAX_ROWS) -> MapTransform:
    """The view that fits the whole map into ``columns`` x ``rows`` characters."""
    xmin, ymin, xmax, ymax = grid.bounds()
    width_m, height_m = xmax - xmin, ymax - ymin
    m_per_dot = max(width_m / (columns * DOTS_PER_CELL_X), height_m / (rows * DOTS_PER_CELL_Y))
    rows = max(1, round(height_m / (m_per_dot * DOTS_PER_CELL_Y)))
    cols = max(1, round(width_m / (m_per_dot * DOTS_PER_CELL_X)))
    return MapTransform((xmin + xmax) / 2, (ymin + ymax) / 2, m_per_dot, cols, rows)


def picture_area(console: Console, width: int | None, height: int | None) -> tuple[int, int]:
    """Columns and rows for the picture: as asked, else the terminal's window (less the
    lines of text), else 80 columns and MAX_ROWS in a file or a pipe."""
    terminal = console.is_terminal
    size = shutil.get_terminal_size((DEFAULT_COLUMNS, DEFAULT_LINES))
    columns = width or min(size.columns if terminal else DEFAULT_COLUMNS, MAX_COLUMNS)
    rows = height or (max(1, min(size.lines - TEXT_LINES, MAX_ROWS)) if terminal else MAX_ROWS)
    return columns, rows


def print_map(grid: OccupancyGrid, name: str, width: int | None, height: int | None = None,
              console: Console | None = None) -> None:
    console = console if console is not None else Console(highlight=False)
    columns, max_rows = picture_area(console, width, height)
    rows, cols = grid.shape
    xmin, ymin, xmax, ymax = grid.bounds()
    size = (f"{name}: {cols} x {rows} cells of {grid.resolution:g} m, "
            f"x {xmin:.2f}..{xmax:.2f} m, y {ymin:.2f}..{ymax:.2f} m")
    if not can_show(console.file, BRAILLE_WALL):
        picture, m_per_char = ascii_picture(grid, columns, max_rows)
        console.print(f"{size}, {m_per_char:.3f} m per character", markup=False, soft_wrap=True)
        for row in picture:
            console.print(row, markup=False, soft_wrap=True)
        console.print(ASCII_LEGEND, markup=False, soft_wrap=True)
        return
    view = map_picture_size(grid, columns, max_rows)
    console.print(f"{size}, {view.m_per_char:.3f} m per character", markup=False, soft_wrap=True)
    for segments in MapFrame(view).render(MapScene(grid=grid, pose=None)):
        line = Text(no_wrap=True, end="\n")
        for segment in segments:
            line.append(segment.text, segment.style)
        console.print(line, soft_wrap=True)
    console.print(BRAILLE_LEGEND if console.color_system else COLOURLESS_LEGEND, markup=False, soft_wrap=True)
