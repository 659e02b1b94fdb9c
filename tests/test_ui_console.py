"""A first-time student's console (issue 10): goals with either navigator, the message log,
the help screen, words that say what keys do, caps lock, the start-up view, the mouse, file
prompts (a fresh name, asking before overwriting, Tab), typos in goals, and small terminals.

Every test drives the real app on the real session and simulator through Pilot, in virtual
time, with real files in tmp_path.
"""

from __future__ import annotations

import asyncio
import io
import signal
from datetime import datetime
from pathlib import Path

import pytest
from textual.geometry import Region

from rmr_algos.odometry import Pose
from rmr_tui.brain.interface import NavPhase
from rmr_tui.render.glyphs import ASCII, UNICODE
from rmr_tui.render.map_fit import follow_centre, known_extent
from rmr_tui.ui.app import RmrApp
from rmr_tui.ui.encoding import terminal_glyphs
from rmr_tui.ui.help import HelpScreen
from rmr_tui.ui.keybar import KeyBar
from rmr_tui.ui.keys import BINDINGS, GROUPS
from rmr_tui.ui.lidar_view import LidarView
from rmr_tui.ui.map_view import MapView
from rmr_tui.ui.message_log import MessageLog
from rmr_tui.ui.panels import STATUS_HOLD_S, PosePanel, StatusLine, TelemetryPanel
from rmr_tui.ui.prompt import Prompt
from rmr_tui.wiring import simulated_system
from tests.pty_run import on_terminal
from tests.screen_replay import replay
from tests.test_ui_map import settle, started

SIZE = (80, 24)


async def type_goal(pilot, text: str) -> None:
    """``g``, the text typed over the offer, Enter: nothing more."""
    await pilot.press("g")
    await pilot.press(*("space" if ch == " " else ch for ch in text), "enter")
    await pilot.pause()


async def paste(pilot, text: str) -> None:
    prompt = pilot.app.query_one(Prompt)
    prompt.input.value = text
    prompt.input.cursor_position = len(text)
    await pilot.pause()


def nav_line(app: RmrApp) -> str:
    return app.query_one(PosePanel).text.splitlines()[-2]


# ---- 13: goals with either navigator, the Nav line names the one running ----

def test_g_goes_with_the_chosen_navigator_and_the_nav_line_names_the_running_one():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            keys = app.query_one(KeyBar)
            assert "n Go: planner" in keys.text and "b Use bug" in keys.text
            assert nav_line(app) == "nav  next: planner A*"
            await pilot.press("b")
            await pilot.pause()
            assert "n Go: bug" in keys.text and "b Use planner" in keys.text
            await type_goal(pilot, "2 1")
            assert not app.query_one(Prompt).is_open  # asked nothing more
            await settle(pilot, system, 1.0)
            snap = system.session.snapshot()
            assert snap.nav.running and snap.nav.navigator == "bug" and snap.nav.path == ()
            assert nav_line(app).startswith("nav  bug") and "next" not in nav_line(app)
            await pilot.press("p")  # the planner, whatever is chosen: the line says so
            await pilot.pause()
            snap = system.session.snapshot()
            assert snap.nav.navigator == "planner" and snap.nav.path
            assert nav_line(app).startswith("nav  planner A*")
            assert "n Go: bug" in keys.text  # still the choice for g and n
            await pilot.press("escape")
            await pilot.pause()
            assert nav_line(app) == "nav  next: bug"
    asyncio.run(run())


# ---- 16: the message log, and a status line that is not stale during a tour ----

def test_the_log_keeps_a_navigations_end_with_its_time_after_other_messages():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            log = app.query_one(MessageLog)
            assert not log.display
            await type_goal(pilot, "1.2 0.5")
            for _ in range(10):
                await settle(pilot, system, 1.0)
                if not system.session.snapshot().nav.running:
                    break
            assert system.session.snapshot().nav.last.reached
            for _ in range(3):  # chatter after the end: the status line moves on
                await pilot.press("m")
            assert "reached" not in app.query_one(StatusLine).text
            await pilot.press("e")
            await pilot.pause()
            assert log.display
            ends = [line for line in log.text.splitlines() if "reached (1.20, 0.50)" in line]
            assert len(ends) == 1
            minutes, seconds = ends[0].split()[0].split(":")
            reached_at = next(e.time_s for e in system.session.snapshot().log if e.text.startswith("reached"))
            assert int(minutes) * 60 + float(seconds) == pytest.approx(reached_at, abs=0.06)
            assert 1.0 < reached_at < 12.0  # the session clock: seconds since it began
            await pilot.press("e")
            assert not log.display
    asyncio.run(run())


def test_the_status_line_follows_a_tour_instead_of_its_first_message():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await type_goal(pilot, "1.2 0.5; 1.2 1.2")
            status = app.query_one(StatusLine)
            assert status.text.startswith(" going")
            await settle(pilot, system, STATUS_HOLD_S + 0.5)
            snap = system.session.snapshot()
            if snap.nav.running:
                assert "leg" in status.text and "m to go" in status.text, status.text
                assert "going" not in status.text
    asyncio.run(run())


# ---- 15: never "ready" while nothing answers; the lidar's own port ----

def test_a_silent_robot_is_waited_for_by_address_and_the_lidar_panel_names_its_port():
    async def run() -> None:
        system = simulated_system()  # never started: nothing answers
        app = RmrApp(system.session)
        async with app.run_test(size=(120, 40)) as pilot:
            await settle(pilot, system, 0.5)
            snap = system.session.snapshot()
            status = app.query_one(StatusLine).text
            assert "ready" not in status
            assert status.startswith(f" waiting for the robot at {snap.link.base_address}")
            assert snap.link.lidar_address in status
            assert snap.link.lidar_address in app.query_one(LidarView).border_subtitle
    asyncio.run(run())


# ---- 19: words, labels, caps lock, c with nothing to clear ----

def test_labels_say_what_numbers_are_and_no_internal_names_show():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("w")
            await settle(pilot, system, 1.0)
            pose = app.query_one(PosePanel)
            assert "step 0.05 m/s 0.25 rad/s" in pose.text
            assert "gyro odometry" in pose.border_title
            assert "driven 0.0 m" in app.query_one(TelemetryPanel).text or \
                "driven 0.1 m" in app.query_one(TelemetryPanel).text
            await pilot.press("space", "b")
            await type_goal(pilot, "2 1.5")
            for _ in range(6):
                await settle(pilot, system, 0.5)
                text = pose.text + app.query_one(StatusLine).text
                assert "_" not in text, text  # go_to_goal, follow_wall: never on screen
            assert system.session.snapshot().nav.phase is NavPhase.BUG
            assert "bug: " in pose.text
    asyncio.run(run())


def test_upper_case_keys_work_as_lower_case_and_c_with_nothing_to_clear_says_so():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("W")
            assert system.session.snapshot().target[0] > 0.0
            await pilot.press("space", "M")
            assert "mapping off" in app.query_one(StatusLine).text
            await pilot.press("C")
            await pilot.pause()
            assert "nothing to acknowledge" in app.query_one(StatusLine).text
            await pilot.press("G")
            assert app.query_one(Prompt).is_open
            await pilot.press("A")  # typed text in the prompt stays upper case
            assert app.query_one(Prompt).input.value.endswith("A")
    asyncio.run(run())


@pytest.mark.parametrize("keys", [(), ("b",), ("b", "m"), ("b", "m", "f", "v"), ("m", "t", "r")])
def test_the_key_bar_fits_two_lines_at_80_columns_whatever_the_words(keys):
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press(*keys)
            await settle(pilot, system, 0.1)
            lines = app.query_one(KeyBar).text.splitlines()
            assert len(lines) <= 2 and all(len(line) <= SIZE[0] for line in lines), lines
            assert "? Help" in app.query_one(KeyBar).text
    asyncio.run(run())


# ---- the help screen ----

def test_help_lists_every_key_by_group_with_what_it_does_now():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session, keymap={"drive.forward": "i,up"})
        app.set_keymap(app.keymap)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("question_mark")
            await pilot.pause()
            assert isinstance(app.screen, HelpScreen)
            text = app.screen.text
            for title, _ids in GROUPS:
                assert title in text
            for binding in BINDINGS:
                assert binding.description in text or binding.id in ("nav.navigator", "nav.navigate")
            assert "i ↑" in text  # the user's keymap, not the default
            assert "Use bug" in text and "Go: planner" in text
            await pilot.press("i")  # the help has the keyboard: nothing drives
            assert system.session.snapshot().target == (0.0, 0.0)
            await pilot.press("escape")
            await pilot.pause()
            assert not isinstance(app.screen, HelpScreen)
            await pilot.press("b", "question_mark")
            await pilot.pause()
            assert "Use planner" in app.screen.text and "Go: bug" in app.screen.text
            await pilot.press("q")  # closes the help, does not quit
            await pilot.pause()
            assert app.is_running and not isinstance(app.screen, HelpScreen)
    asyncio.run(run())


# ---- 20: the start-up view, follow, small terminals ----

@pytest.mark.parametrize("size", [(80, 24), (120, 40), (200, 60)])
def test_the_whole_known_map_fits_at_start_up_and_follow_keeps_the_robot_in_view(size):
    async def run() -> None:
        system = started(Pose(0.3, 0.3, 0.0))
        app = RmrApp(system.session)
        async with app.run_test(size=size) as pilot:
            await settle(pilot, system, 0.5)
            map_view = app.query_one(MapView)
            view = map_view.transform
            xmin, ymin, xmax, ymax = known_extent(system.session.snapshot().grid)
            for corner in ((xmin, ymin), (xmin, ymax), (xmax, ymin), (xmax, ymax)):
                assert view.to_cell(*corner) is not None, corner  # nothing of the map is cut off
            cx = view.centre_x
            assert cx == pytest.approx((xmin + xmax) / 2, abs=0.3)  # the map, not the robot, centred
            for _ in range(3):
                await pilot.press("right_square_bracket")  # zoomed in: the map no longer fits
            view = map_view.transform
            pose = system.session.snapshot().pose
            assert view.to_cell(pose.x, pose.y) is not None
            left = view.centre_x - view.dot_width / 2 * view.m_per_dot
            assert left >= xmin - 0.3  # the view stops at the map's edge: no blank half panel
    asyncio.run(run())


def test_follow_centre_slides_no_further_than_the_map():
    extent = (0.0, 0.0, 10.0, 4.0)
    assert follow_centre((0.5, 2.0), extent, (4.0, 8.0)) == (2.0, 2.0)  # x clamped; y fits: middle
    assert follow_centre((5.0, 2.0), extent, (4.0, 8.0)) == (5.0, 2.0)
    assert follow_centre((9.9, 2.0), extent, (4.0, 8.0)) == (8.0, 2.0)


def test_below_80x24_one_line_says_the_minimum_and_space_still_stops():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=(70, 20)) as pilot:
            await pilot.press("w")
            await settle(pilot, system, 0.5)
            notice = app.query_one("#too-small")
            assert notice.display and notice.region.height == 1
            assert "needs at least 80x24" in str(notice.render())
            assert not app.query_one("#main").display
            await pilot.press("space")
            await settle(pilot, system, 0.5)
            assert system.session.snapshot().commanded == (0.0, 0.0)
            await pilot.resize_terminal(80, 24)
            await pilot.pause()
            assert not notice.display and app.query_one("#main").display
    asyncio.run(run())


# ---- the mouse ----

def test_the_wheel_zooms_the_map_and_a_drag_pans_it_without_setting_a_goal():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 0.2)
            map_view = app.query_one(MapView)
            scale = map_view.m_per_dot
            await pilot.mouse_down(MapView, offset=(10, 10))  # warm up the pointer position
            await pilot.mouse_up(MapView, offset=(10, 10))
            system.session.cancel()
            map_view.post_message(_scroll(map_view, up=True))
            await pilot.pause()
            assert map_view.m_per_dot < scale
            map_view.post_message(_scroll(map_view, up=False))
            await pilot.pause()
            assert map_view.m_per_dot == scale
            goal_before = system.session.snapshot().nav.goal
            start = map_view.centre
            await pilot.mouse_down(MapView, offset=(10, 10))
            await pilot.hover(MapView, offset=(14, 12))
            await pilot.mouse_up(MapView, offset=(14, 12))
            await pilot.pause()
            assert not map_view.follow
            dx, dy = map_view.centre[0] - start[0], map_view.centre[1] - start[1]
            assert dx < 0 < dy  # dragged right and down: the map moved with the pointer
            assert system.session.snapshot().nav.goal == goal_before
    asyncio.run(run())


def _scroll(widget, up: bool):
    from textual import events
    cls = events.MouseScrollUp if up else events.MouseScrollDown
    return cls(widget, 5, 5, 0, 0, 0, False, False, False, screen_x=5, screen_y=5)


# ---- 6: saving: a fresh name, and asking before overwriting ----

def test_save_offers_a_timestamped_name_and_asks_before_overwriting(tmp_path: Path, monkeypatch):
    monkeypatch.chdir(tmp_path)

    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        app.wall_clock = lambda: datetime(2025, 1, 31, 14, 25, 2)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 0.5)
            await pilot.press("ctrl+s")
            prompt = app.query_one(Prompt)
            assert prompt.input.value == "map-20250131-142502.yaml"
            assert str(tmp_path) in prompt.message  # where it lands, absolute
            await pilot.press("enter")
            await pilot.pause()
            assert not prompt.is_open and (tmp_path / "map-20250131-142502.yaml").exists()
            first = (tmp_path / "map-20250131-142502.pgm").read_bytes()
            await pilot.press("w")
            await settle(pilot, system, 2.0)  # the map changes as the robot drives
            await pilot.press("space", "ctrl+s")
            assert prompt.input.value == "map-20250131-142502.yaml"  # the same map, saved again
            await pilot.press("enter")
            await pilot.pause()
            assert prompt.is_open
            assert "exists: Enter again to overwrite" in prompt.message
            assert (tmp_path / "map-20250131-142502.pgm").read_bytes() == first  # nothing written yet
            await pilot.press("enter")
            await pilot.pause()
            assert not prompt.is_open
            assert (tmp_path / "map-20250131-142502.pgm").read_bytes() != first
    asyncio.run(run())


def test_tab_completes_file_names_in_the_open_prompt(tmp_path: Path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "maps").mkdir()
    for name in ("arena_one.txt", "arena_two.yaml", "other.pgm"):
        (tmp_path / "maps" / name).write_text("x")

    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("o")
            prompt = app.query_one(Prompt)
            await paste(pilot, "ma")
            await pilot.press("tab")
            assert prompt.input.value == "maps/"
            await pilot.press("a", "tab")
            assert prompt.input.value == "maps/arena_"
            assert "2 match: arena_one.txt  arena_two.yaml" in prompt.message
            await pilot.press("t", "tab")
            assert prompt.input.value == "maps/arena_two.yaml"
            assert app.focused is prompt.input  # Tab did not move the focus away
            await pilot.press("escape", "g", "1", "tab")
            assert app.query_one(Prompt).input.value == "1"  # no completion for goals
    asyncio.run(run())


# ---- bad numbers in the goal prompt ----

@pytest.mark.parametrize("text, why", [
    ("550 650", "did you type centimetres? In metres: 5.50 6.50"),
    ("nan 1", "finite"),
    ("1 1e308", "did you type centimetres?"),
])
def test_absurd_goals_are_refused_in_the_prompt_with_one_clear_line(text, why):
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await type_goal(pilot, text)
            prompt = app.query_one(Prompt)
            assert prompt.is_open and why in prompt.message
            assert system.session.snapshot().nav.goal is None and not system.session.snapshot().nav.running
            await pilot.press("backspace")
            assert why not in prompt.message  # editing brings the hint back
    asyncio.run(run())


# ---- 11: cut lines say so ----

def test_a_status_line_cut_at_the_screen_width_ends_with_an_ellipsis():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            status = app.query_one(StatusLine)
            status.error = "map not saved: " + "very/" * 30 + "long.yaml"
            app.refresh_frame()
            await pilot.pause()
            line = status.render_lines(Region(0, 0, status.size.width, 1))[0].text
            assert line.startswith(" map not saved:") and line.rstrip().endswith("…")
    asyncio.run(run())


# ---- 9: a terminal that is not UTF-8 ----

def test_a_non_utf8_terminal_gets_the_console_in_ascii_not_escape_text():
    """Latin-1 has no braille, arrows or box lines: the console runs and draws in ASCII."""
    ran = on_terminal([], seconds=3.0, env={"PYTHONIOENCODING": "latin-1"})
    assert ran.code == 128 + signal.SIGINT, ran.output[-400:]
    assert "\\u" not in ran.output and not any(0x2500 <= ord(c) < 0x2900 for c in ran.output)
    screen = replay(ran.output, *SIZE)
    assert screen[0].startswith("+- Map"), "\n".join(screen)
    assert any(set(row[1:39]) & set(">^<v") for row in screen[1:19]), "\n".join(screen)


def test_a_utf8_terminal_keeps_braille():
    assert terminal_glyphs(io.TextIOWrapper(io.BytesIO(), encoding="UTF-8")) is UNICODE
    assert terminal_glyphs(io.TextIOWrapper(io.BytesIO(), encoding="ascii")) is ASCII
