"""The console on a terminal without UTF-8: the map, the sweep, the panels and the borders are
drawn in ASCII (``rmr_tui.render.glyphs``), and what else is left reaches the terminal as one
ASCII stand-in per column (``rmr_tui.ui.encoding``). The Unicode drawing is kept byte for byte by
tests/test_ui_snapshots.py; the real process on a pty is tests/test_ascii_terminal.py."""

from __future__ import annotations

import asyncio
import io
import math
from collections.abc import Iterator

import numpy as np
import pytest
from rich.cells import cell_len
from textual.app import App
from textual.widget import Widget

from rmr_algos.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from rmr_algos.odometry import Pose
from rmr_tui.brain.snapshot import SessionSnapshot
from rmr_tui.link.lidar import Scan
from rmr_tui.render.glyphs import ASCII, UNICODE, current, using
from rmr_tui.render.map_frame import MapFrame, MapScene, MapTransform
from rmr_tui.ui.app import RmrApp
from rmr_tui.ui.encoding import ASCII_CLASS, can_carry, prepare_terminal, stand_in, terminal_glyphs, use_glyphs
from rmr_tui.ui.lidar_view import LidarFrame
from rmr_tui.ui.panels import link_subtitle, live_nav_line, pose_nav_text, pose_title, status_text, telemetry_text
from rmr_tui.wiring import simulated_system

RES = 0.05
ARROWS = set(ASCII.robot_arrows)


@pytest.fixture(autouse=True)
def unicode_afterwards() -> Iterator[None]:
    """Whatever a test chooses, the next test starts on the Unicode glyphs."""
    with using(UNICODE):
        yield


def stream(encoding: str) -> io.TextIOWrapper:
    return io.TextIOWrapper(io.BytesIO(), encoding=encoding, errors="backslashreplace")


def braille_in(text: str) -> bool:
    return any(0x2800 <= ord(c) <= 0x28FF for c in text)


# ---- choosing ----

@pytest.mark.parametrize("encoding, glyphs", [("utf-8", UNICODE), ("UTF8", UNICODE), ("gb18030", UNICODE),
                                              ("ascii", ASCII), ("latin-1", ASCII), ("cp1252", ASCII)])
def test_the_glyphs_follow_what_the_terminal_stream_can_encode(encoding, glyphs):
    """gb18030 carries every character, so it gets braille; Latin-1 has no braille."""
    assert terminal_glyphs(stream(encoding), environ={}) is glyphs


@pytest.mark.parametrize("environ, glyphs", [
    ({"LANG": "C"}, ASCII), ({"LANG": "en_GB.ISO-8859-1"}, ASCII), ({"LANG": "C.UTF-8"}, UNICODE),
    ({"LC_ALL": "C", "LANG": "en_GB.UTF-8"}, ASCII), ({"LC_CTYPE": "de_DE.utf8", "LANG": "C"}, UNICODE),
    ({}, UNICODE),
])
def test_a_locale_that_names_no_utf8_gets_ascii_as_tmux_reads_it(environ, glyphs):
    """Python runs LANG=C in UTF-8 mode, so its stream says utf-8: the locale decides."""
    assert terminal_glyphs(stream("utf-8"), environ=environ) is glyphs


def test_an_encoding_python_does_not_know_gets_ascii():
    assert not can_carry("no-such-codec") and not can_carry(None) and can_carry("utf-8")


def test_the_ascii_table_is_ascii_and_the_unicode_one_is_not():
    assert ASCII.characters.isascii()
    assert not UNICODE.characters.isascii()


@pytest.mark.parametrize("char", list("╭─╮│╰╯┼├⠿⠀→←↑↓↳·…✕•×°±␣θ界"))
def test_a_stand_in_is_ascii_and_as_wide_as_what_it_replaces(char):
    assert stand_in(char).isascii() and len(stand_in(char)) == cell_len(char)


def test_an_ascii_stream_writes_stand_ins_not_escape_text():
    """What Textual would write to a PYTHONIOENCODING=ascii stderr keeps its columns."""
    out = stream("ascii")
    app: App[None] = App()
    assert prepare_terminal(app, out) is ASCII
    assert current() is ASCII and app.has_class(ASCII_CLASS)
    line = "╭─ Map · 0.1 m/char ─╮ ⠿⠀→ Go to… ␣"
    out.write(line)
    out.flush()
    written = out.buffer.getvalue()  # type: ignore[attr-defined]
    assert max(written) < 0x80 and b"\\u" not in written
    assert written == b"+- Map - 0.1 m/char -+ # > Go to. _"
    assert len(written) == cell_len(line)


def test_a_utf8_stream_is_left_as_it_is():
    out = stream("utf-8")
    app: App[None] = App()
    assert prepare_terminal(app, out) is UNICODE
    assert not app.has_class(ASCII_CLASS) and out.errors == "backslashreplace"


# ---- drawing ----

def room() -> OccupancyGrid:
    """A 2 m square room of free floor with walls round it, corner at (0, 0)."""
    states = np.full((40, 40), FREE, dtype=np.uint8)
    states[[0, -1], :] = OCCUPIED
    states[:, [0, -1]] = OCCUPIED
    padded = np.full((48, 48), UNKNOWN, dtype=np.uint8)
    padded[4:44, 4:44] = states
    return OccupancyGrid.from_states(padded, RES, (-0.2, -0.2))


def plain(lines) -> list[str]:  # type: ignore[no-untyped-def]
    return ["".join(seg.text for seg in line) for line in lines]


def test_the_map_in_ascii_has_walls_floor_robot_path_and_goal():
    view = MapTransform(1.0, 1.0, 0.025, 40, 20)  # 2 m x 2 m: the room fills the view
    scene = MapScene(grid=room(), pose=Pose(0.5, 1.0, 0.0), path=((0.5, 1.0), (1.0, 1.2), (1.5, 1.5)),
                     goal=(1.5, 1.5))
    rows = plain(MapFrame(view, ASCII).render(scene))
    text = "".join(rows)
    assert text.isascii() and len(rows) == 20 and all(len(r) == 40 for r in rows)
    assert text.count("#") >= 2 * 40 and "." in text and "*" in text
    col, row = view.to_cell(0.5, 1.0)  # type: ignore[misc]
    assert rows[row][col] == ">"
    col, row = view.to_cell(1.5, 1.5)  # type: ignore[misc]
    assert rows[row][col] == "x"
    assert braille_in("".join(plain(MapFrame(view, UNICODE).render(scene))))  # the same scene, in braille


@pytest.mark.parametrize("theta, arrow", [(0.0, ">"), (math.pi / 2, "^"), (math.pi, "<"), (-math.pi / 2, "v"),
                                          (math.radians(50), "^"), (math.radians(-140), "<")])
def test_the_ascii_robot_points_along_its_heading(theta, arrow):
    view = MapTransform(1.0, 1.0, 0.025, 40, 20)
    rows = plain(MapFrame(view, ASCII).render(MapScene(grid=room(), pose=Pose(1.0, 1.0, theta))))
    col, row = view.to_cell(1.0, 1.0)  # type: ignore[misc]
    assert rows[row][col] == arrow


def test_the_frame_takes_the_glyphs_chosen_for_the_terminal():
    """The map panel builds its frames with no glyphs given: they follow the choice."""
    with using(ASCII):
        assert MapFrame(MapTransform(0.0, 0.0, 0.05, 10, 5)).glyphs is ASCII
        assert LidarFrame(10, 5, 4.0).glyphs is ASCII


def test_the_sweep_in_ascii_has_rings_hits_and_the_robot_pointing_up():
    frame = LidarFrame(40, 20, 4.0, ASCII)  # 80 x 80 dots, the robot at cell (10, 20)
    scan = Scan(np.array([0.0]), np.array([2.0]), np.array([True]), np.zeros(1, np.int32))
    rows = ["".join(seg.text for seg in strip) for strip in frame.render(scan)]
    text = "".join(rows)
    assert text.isascii() and "." in text and "4m" in text
    assert rows[10][20] == "^"
    (hit,) = [(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch == "#"]
    assert hit[0] < 10 - 2 and abs(hit[1] - 20) <= 1  # ahead is up
    assert braille_in("".join("".join(s.text for s in strip) for strip in LidarFrame(40, 20, 4.0).render(scan)))


def snapshot() -> SessionSnapshot:
    system = simulated_system(start=Pose(0.5, 0.5, math.radians(30)))
    system.session.start()
    system.step_virtual(1.0)
    system.session.set_goal(2.0, 1.5)
    system.step_virtual(0.2)
    return system.session.snapshot()


def test_the_panels_in_ascii_say_the_same_in_ascii_words():
    snap = snapshot()
    ascii_pose, unicode_pose = pose_nav_text(snap, ASCII).plain, pose_nav_text(snap, UNICODE).plain
    assert not unicode_pose.isascii()
    assert ascii_pose.isascii() and "th  +30.0d" in ascii_pose and "->" in ascii_pose and "  > " in ascii_pose
    for text in (telemetry_text(snap, ASCII).plain, pose_title(snap, ASCII), link_subtitle(snap.link, ASCII),
                 live_nav_line(snap, ASCII), status_text(snap, None, ASCII)[0].plain):
        assert text.isascii(), text


# ---- the console, through Pilot ----

def cells(screen: list[str], widget: Widget, content_only: bool = False) -> str:
    region = widget.content_region if content_only else widget.region
    return "".join(line[region.x:region.right] for line in screen[region.y:region.bottom])


@pytest.mark.parametrize("size", [(80, 24), (150, 40)], ids=["80x24", "150x40-wide"])
def test_the_console_with_ascii_glyphs_draws_ascii_map_sweep_panels_and_borders(size):
    """The map panel's own title and subtitle, the key bar and the Link title are another
    module's words: they are checked on the real terminal, where the stand-ins reach them."""
    system = simulated_system(start=Pose(0.5, 0.5, 0.0))
    system.session.start()
    system.step_virtual(1.0)
    app = RmrApp(system.session)
    use_glyphs(app, ASCII)

    async def run() -> None:
        async with app.run_test(size=size) as pilot:
            await pilot.press("w")
            system.step_virtual(1.5)
            app.refresh_frame()
            await pilot.pause()
            screen = [strip.text for strip in app.screen._compositor.render_strips()]
            mapped = cells(screen, app.query_one("#map"), content_only=True)
            assert mapped.isascii() and "#" in mapped and ARROWS & set(mapped)
            for name in ("#pose", "#telemetry"):
                assert cells(screen, app.query_one(name)).isascii(), name
            assert cells(screen, app.query_one("#link"), content_only=True).isascii()
            for name in ("#map", "#pose", "#telemetry", "#link"):
                region = app.query_one(name).region
                assert screen[region.y][region.x] == "+" and screen[region.bottom - 1][region.right - 1] == "+"
            if size[0] < 140:
                await pilot.press("v")  # one view at a time: show the sweep
                app.refresh_frame()
                await pilot.pause()
                screen = [strip.text for strip in app.screen._compositor.render_strips()]
            swept = cells(screen, app.query_one("#lidar"))
            assert swept.isascii() and "^" in swept and "#" in swept and swept.startswith("+-")
            await pilot.press("q")

    asyncio.run(run())


def test_words_made_with_unicode_glyphs_translate_to_the_chosen_ones():
    """For words fixed before the choice (binding key displays, titles in other modules)."""
    assert ASCII.translate("wasd/↑↓←→ Drive ␣ Stop g Go to…") == "wasd/arrows Drive space Stop g Go to..."
    assert ASCII.translate("x→ y↑ +=0,0 · follow") == "x> y^ +=0,0 - follow"
    assert UNICODE.translate("x→ y↑ · ␣") == "x→ y↑ · ␣"
