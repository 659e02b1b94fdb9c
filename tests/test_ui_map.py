"""The map panel, the prompt and the navigation keys: the pure pieces on their own, then the
real app on the real session and simulator through Textual's Pilot, in virtual time.
"""

from __future__ import annotations

import asyncio
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from textual.strip import Strip

from rmr_algos.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from rmr_algos.odometry import Pose
from rmr_tui.brain.interface import MappingState, NavPhase
from rmr_tui.render.braille import DOTS_PER_CELL_X, DOTS_PER_CELL_Y
from rmr_tui.render.map_frame import (
    FOREGROUND,
    GOAL,
    GOAL_MARK,
    HIT,
    M_PER_DOT,
    PATH,
    ROBOT,
    WALL,
    WAYPOINT_MARK,
    MapFrame,
    MapScene,
    MapTransform,
    grid_layers,
    robot_arrow,
)
from rmr_tui.ui.app import WIDE_COLUMNS, RmrApp, map_scene
from rmr_tui.ui.keybar import KeyBar
from rmr_tui.ui.lidar_view import LidarView
from rmr_tui.ui.map_view import MapView
from rmr_tui.ui.panels import LinkPanel, PosePanel, StatusLine
from rmr_tui.ui.prompt import EntryError, Prompt, parse_points
from rmr_tui.ui.words import planner_words
from rmr_tui.wiring import System, simulated_system

SIZE = (80, 24)
RES = 0.05


# ---- pure pieces ----

def one_cell_grid(row: int, col: int, state: int = OCCUPIED) -> OccupancyGrid:
    states = np.full((64, 64), UNKNOWN, dtype=np.uint8)
    states[row, col] = state
    return OccupancyGrid.from_states(states, RES, (0.0, 0.0))


@settings(max_examples=60, deadline=None)
@given(row=st.integers(0, 63), col=st.integers(0, 63), zoom=st.sampled_from(M_PER_DOT),
       cx=st.floats(0.0, 3.2), cy=st.floats(0.0, 3.2))
def test_a_single_wall_cell_shows_as_dots_where_it_is(row, col, zoom, cx, cy):
    grid = one_cell_grid(row, col)
    view = MapTransform(cx, cy, zoom, 20, 10)
    walls, _ = grid_layers(grid, view, grid.occupied(), grid.free())
    x, y = grid.cell_to_world(row, col)
    px, py = view.to_dots(float(x), float(y))
    dots = np.argwhere(walls)
    half = RES / 2 / zoom + 1e-6  # the cell's half size, in dots
    if (px + half < 0 or px - half > view.dot_width
            or py + half < 0 or py - half > view.dot_height):
        assert len(dots) == 0  # a cell wholly off the view lights nothing
        return
    if not (0 <= px < view.dot_width and 0 <= py < view.dot_height):
        return  # a cell straddling the edge may light the edge dot, or not
    assert len(dots) >= 1  # max-pooling never loses a wall, however far out
    if zoom >= RES:
        assert len(dots) == 1  # a cell lies in exactly one dot
    # Zoomed out the cell's centre is in the dot; zoomed in the dot's centre is in the cell.
    wx, wy = view.to_world(dots[:, 1] + 0.5, dots[:, 0] + 0.5)
    reach = max(zoom, RES) / 2 + 1e-6
    assert np.all(abs(wx - x) <= reach) and np.all(abs(wy - y) <= reach)


def test_free_cells_get_the_free_background_and_unknown_does_not():
    states = np.full((64, 64), UNKNOWN, dtype=np.uint8)
    states[:, :32] = FREE  # x < 1.6 m is known free
    grid = OccupancyGrid.from_states(states, RES, (0.0, 0.0))
    view = MapTransform(1.6, 1.6, 0.05, 16, 8)  # 1.6 m wide, 1.6 m tall, centred on the edge
    _, background = grid_layers(grid, view, grid.occupied(), grid.free())
    assert background[:, :8].all()
    assert not background[:, 8:].any()


@settings(max_examples=50, deadline=None)
@given(cx=st.floats(-50, 50), cy=st.floats(-50, 50), zoom=st.sampled_from(M_PER_DOT),
       col=st.integers(0, 39), row=st.integers(0, 19))
def test_a_cell_centre_maps_back_to_its_cell(cx, cy, zoom, col, row):
    view = MapTransform(cx, cy, zoom, 40, 20)
    x, y = view.cell_centre_world(col, row)
    assert view.to_cell(x, y) == (col, row)
    px, py = view.to_dots(x, y)
    assert px == pytest.approx((col + 0.5) * DOTS_PER_CELL_X)
    assert py == pytest.approx((row + 0.5) * DOTS_PER_CELL_Y)


def test_north_is_up_and_east_is_right():
    view = MapTransform(0.0, 0.0, 0.1, 40, 20)
    centre = view.to_cell(0.0, 0.0)
    east, north = view.to_cell(1.0, 0.0), view.to_cell(0.0, 1.0)
    assert east[0] > centre[0] and east[1] == centre[1]
    assert north[1] < centre[1] and north[0] == centre[0]


@pytest.mark.parametrize("theta, arrow", [(0.0, "→"), (math.pi / 2, "↑"), (math.pi, "←"),
                                          (-math.pi / 2, "↓"), (math.pi / 4, "↗"),
                                          (-3 * math.pi / 4, "↙"), (2 * math.pi + 0.1, "→")])
def test_robot_arrow_points_along_the_heading(theta, arrow):
    assert robot_arrow(theta) == arrow


def style_at(strip, col: int):
    x = 0
    for segment in strip:
        if x <= col < x + len(segment.text):
            return segment.text[col - x], segment.style
        x += len(segment.text)
    raise IndexError(col)


def test_frame_draws_robot_goal_path_and_hits_in_their_own_colours():
    grid = one_cell_grid(10, 10)  # a wall cell at (0.5, 0.5), away from everything else
    view = MapTransform(1.0, 1.0, 0.1, 30, 10)
    scene = MapScene(grid=grid, pose=Pose(1.0, 1.0, math.pi / 2),
                     hits=np.array([[2.0, 1.0], [2.0, 1.05]]),
                     path=((1.0, 1.0), (1.5, 1.0), (1.5, 1.5)), goal=(1.5, 1.5))
    strips = [Strip(line) for line in MapFrame(view).render(scene)]
    assert len(strips) == view.height and all(s.cell_length == view.width for s in strips)

    col, row = view.to_cell(1.0, 1.0)
    char, style = style_at(strips[row], col)
    assert char == "↑" and style.color == FOREGROUND[ROBOT].color  # heading north
    col, row = view.to_cell(1.5, 1.5)
    char, style = style_at(strips[row], col)
    assert char == GOAL_MARK and style.color == FOREGROUND[GOAL].color
    col, row = view.to_cell(1.5, 1.0)  # a waypoint, on the path line
    char, style = style_at(strips[row], col)
    assert char == WAYPOINT_MARK
    col, row = view.to_cell(1.5, 1.25)  # half-way up the last leg: path dots
    char, style = style_at(strips[row], col)
    assert ord(char) >= 0x2800 and style.color == FOREGROUND[PATH].color
    col, row = view.to_cell(2.0, 1.0)
    char, style = style_at(strips[row], col)
    assert ord(char) > 0x2800 and style.color == FOREGROUND[HIT].color
    col, row = view.to_cell(0.525, 0.525)
    char, style = style_at(strips[row], col)
    assert ord(char) > 0x2800 and style.color == FOREGROUND[WALL].color
    assert style.bgcolor is None  # unknown around it: no free background


def test_frame_fits_tiny_and_empty_views():
    grid = one_cell_grid(3, 3)
    for width, height in ((0, 0), (1, 1), (3, 0), (0, 3), (2, 1)):
        lines = MapFrame(MapTransform(0.0, 0.0, 0.1, width, height)).render(
            MapScene(grid=grid, pose=Pose(0.0, 0.0, 0.0), goal=(0.0, 0.0)), ("a long message",))
        strips = [Strip(line) for line in lines]
        assert len(strips) == height
        assert all(s.cell_length == width for s in strips)


@pytest.mark.parametrize("text, points", [
    ("1.5 0.5", [(1.5, 0.5)]),
    ("  -1,2 ", [(-1.0, 2.0)]),
    ("1 2; 3 4;5 6;", [(1.0, 2.0), (3.0, 4.0), (5.0, 6.0)]),
    ("1e-1 2", [(0.1, 2.0)]),
])
def test_parse_points_takes_a_goal_or_a_tour(text, points):
    assert parse_points(text) == points


@pytest.mark.parametrize("text, why", [
    ("", "type x y"), ("1.5", "two numbers"), ("1.5 banana", "not a number"),
    ("1 2 3", "two numbers"), ("nan 1", "finite"), ("1 inf", "finite"),
    ("1 2; 3", "point 2"), (";", "type x y"),
])
def test_parse_points_refuses_bad_text_with_a_reason(text, why):
    with pytest.raises(EntryError, match=why):
        parse_points(text)


# ---- the app on the simulator ----

def started(start: Pose = Pose(0.5, 0.5, 0.0)) -> System:
    system = simulated_system(start=start)
    system.session.start()
    system.step_virtual(1.0)
    return system


async def settle(pilot, system: System, seconds: float = 1.0) -> None:
    system.step_virtual(seconds)
    pilot.app.refresh_frame()
    await pilot.pause()


async def type_in_prompt(pilot, text: str) -> None:
    """Key by key, as the operator types."""
    prompt = pilot.app.query_one(Prompt)
    prompt.input.value = ""
    await pilot.press(*("space" if ch == " " else ch for ch in text))


async def paste_in_prompt(pilot, text: str) -> None:
    """A long file name at once (typing it key by key only makes the test slow)."""
    pilot.app.query_one(Prompt).input.value = text
    await pilot.pause()


def test_typed_goal_sets_the_goal_and_the_robot_drives_towards_it():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("g")
            prompt = app.query_one(Prompt)
            assert prompt.is_open and app.focused is prompt.input
            assert not app.query_one(KeyBar).display  # the prompt takes the key bar's place
            await type_in_prompt(pilot, "1.5 0.5")
            await pilot.press("enter")
            await pilot.pause()
            assert not prompt.is_open and app.focused is None
            snap = system.session.snapshot()
            assert snap.nav.goal == (1.5, 0.5)
            assert snap.nav.phase is NavPhase.FOLLOWING
            assert "1.50" in app.query_one(PosePanel).text
            await settle(pilot, system, 0.2)
            assert app.query_one(MapView).scene.path  # the plan is drawn
            await settle(pilot, system, 3.0)
            pose = system.session.snapshot().pose
            assert pose.x > 0.9  # most of the metre, not a twitch
            assert abs(pose.y - 0.5) < 0.2
    asyncio.run(run())


def test_bad_goal_text_is_answered_in_the_prompt_which_stays_open():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("g")
            await type_in_prompt(pilot, "1.5 banana")
            await pilot.press("enter")
            await pilot.pause()
            prompt = app.query_one(Prompt)
            assert prompt.is_open
            assert "not a number" in prompt.message
            assert prompt.input.value == "1.5 banana"  # kept, to be fixed
            assert system.session.snapshot().nav.goal is None
            await pilot.press("escape")
            await pilot.pause()
            assert not prompt.is_open and app.focused is None
            assert app.query_one(KeyBar).display
            assert system.session.snapshot().nav.goal is None
            await pilot.press("w")  # the keys are the app's again
            assert system.session.snapshot().target[0] > 0
            await pilot.press("space")
    asyncio.run(run())


def test_drive_keys_typed_in_the_prompt_do_not_drive():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("g")
            await type_in_prompt(pilot, "w")
            await pilot.press("up", "a", "d", "space", "x", "plus", "m", "p", "q")
            snap = system.session.snapshot()
            assert snap.target == (0.0, 0.0)
            assert snap.mapping is not MappingState.OFF  # m went into the text too
            prompt = app.query_one(Prompt)
            assert prompt.is_open and prompt.input.value == "wad x+mpq"
            await settle(pilot, system, 0.5)
            assert system.session.snapshot().commanded == (0.0, 0.0)
            assert app.is_running  # q did not quit
    asyncio.run(run())


@pytest.mark.parametrize("opener", ["g", "ctrl+p"])
def test_opening_a_prompt_or_the_palette_lets_a_latched_drive_go(opener: str):
    """Once the keys are text the stop key is text too, so a latched drive must not carry on."""
    async def run() -> tuple[float, float]:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 0.2)
            await pilot.press("w")
            await settle(pilot, system, 1.0)
            moving = system.session.snapshot().commanded[0]
            await pilot.press(opener)
            await settle(pilot, system, 1.5)
            return moving, system.session.snapshot().commanded[0]
    moving, after = asyncio.run(run())
    assert moving > 0.0
    assert after == 0.0


def test_a_click_on_the_map_sets_the_goal_under_the_pointer_then_p_goes_and_escape_cancels():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 0.2)
            map_view = app.query_one(MapView)
            view = map_view.transform
            pose = system.session.snapshot().pose
            s = view.m_per_dot
            # Aim 1 m east of the robot: the content cell there, then the widget offset (+ border).
            col, row = view.to_cell(pose.x + 1.0, pose.y)
            await pilot.click(MapView, offset=(col + 1, row + 1))
            await pilot.pause()
            goal = system.session.snapshot().nav.goal
            assert goal is not None
            expected_x, expected_y = view.cell_centre_world(col, row)
            assert abs(goal[0] - expected_x) <= s and abs(goal[1] - expected_y) <= s
            assert abs(goal[0] - (pose.x + 1.0)) <= DOTS_PER_CELL_X * s  # within the clicked cell
            assert system.session.snapshot().nav.phase is NavPhase.IDLE  # a click only sets it
            await pilot.press("p")
            assert system.session.snapshot().nav.phase is NavPhase.FOLLOWING
            await settle(pilot, system, 1.0)
            assert system.session.snapshot().moving
            await pilot.press("escape")
            await settle(pilot, system, 0.5)
            snap = system.session.snapshot()
            assert snap.nav.phase is not NavPhase.FOLLOWING
            assert snap.commanded == (0.0, 0.0)
    asyncio.run(run())


def test_a_click_on_the_border_sets_nothing():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.click(MapView, offset=(0, 3))
            await pilot.pause()
            assert system.session.snapshot().nav.goal is None
    asyncio.run(run())


def test_m_toggles_mapping_and_r_cycles_the_planner():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            assert system.session.snapshot().mapping is not MappingState.OFF
            await pilot.press("m")
            await pilot.pause()
            assert not system.session.snapshot().mapping is not MappingState.OFF
            assert "map off" in app.query_one(PosePanel).text
            assert "mapping off" in app.query_one(MapView).border_title
            await pilot.press("m")
            assert system.session.snapshot().mapping is not MappingState.OFF
            before = system.session.snapshot().nav.planner
            await pilot.press("r")
            after = system.session.snapshot().nav.planner
            assert after != before and planner_words(after) in app.query_one(PosePanel).text
            await pilot.press("r")
            assert system.session.snapshot().nav.planner == before
    asyncio.run(run())


def test_ctrl_s_saves_the_map_where_typed_and_o_opens_it_again(tmp_path):
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        target = tmp_path / "lab.yaml"
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 0.5)  # a few scans mapped
            await pilot.press("ctrl+s")
            prompt = app.query_one(Prompt)
            assert prompt.is_open and prompt.input.value.startswith("map-")  # a fresh name offered
            await paste_in_prompt(pilot, str(target))
            await pilot.press("enter")
            await pilot.pause()
            assert not prompt.is_open
            assert target.exists() and target.with_suffix(".pgm").exists()
            assert "saved" in app.query_one(StatusLine).text
            saved = system.session.snapshot().grid.states()

            await pilot.press("m")  # no more mapping: the loaded map must stay as loaded
            system.session.snapshot().grid.add(np.array([0]), np.array([0]), 100.0)  # scribble on it
            await pilot.press("o")
            assert prompt.is_open and prompt.input.value == str(target)  # the last file
            await pilot.press("enter")
            await app.workers.wait_for_complete()  # the file is read off the event loop
            await pilot.pause()
            assert not prompt.is_open
            assert "loaded" in app.query_one(StatusLine).text
            loaded = system.session.snapshot().grid
            occupied = np.count_nonzero(loaded.states() == OCCUPIED)
            assert occupied == np.count_nonzero(saved == OCCUPIED)
    asyncio.run(run())


def test_a_failed_save_or_open_keeps_the_prompt_open_with_the_reason(tmp_path):
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("o")
            await paste_in_prompt(pilot, str(tmp_path / "nowhere.yaml"))
            await pilot.press("enter")
            await app.workers.wait_for_complete()
            await pilot.pause()
            prompt = app.query_one(Prompt)
            assert prompt.is_open and "not loaded" in prompt.message
            await pilot.press("escape")
            await pilot.press("ctrl+s")
            await paste_in_prompt(pilot, str(tmp_path / "map.bmp"))
            await pilot.press("enter")
            await pilot.pause()
            assert prompt.is_open and "not saved" in prompt.message
            assert not (tmp_path / "map.bmp").exists()
            await paste_in_prompt(pilot, "   ")
            await pilot.press("enter")
            assert "file name" in prompt.message
    asyncio.run(run())


def test_opening_a_map_while_navigating_is_refused_and_the_robot_goes_on(tmp_path):
    """The path and the pose belong to the map in use: swapping it under a navigation drove
    the robot on a map it was not in."""
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        other = tmp_path / "other.txt"
        other.write_text((Path(__file__).resolve().parent.parent / "maps" / "worlds" / "u-trap.txt").read_text())
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 0.3)
            assert system.session.go_to(4.0, 0.6)
            before = system.session.snapshot().grid
            await pilot.press("o")
            await paste_in_prompt(pilot, str(other))
            await pilot.press("enter")
            await app.workers.wait_for_complete()
            await pilot.pause()
            prompt = app.query_one(Prompt)
            assert prompt.is_open and "cancel the navigation first" in prompt.message
            snap = system.session.snapshot()
            assert snap.grid is before and snap.nav.phase is not NavPhase.IDLE
    asyncio.run(run())


def test_pan_zoom_and_follow_keys_move_the_map_view():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            map_view = app.query_one(MapView)
            assert map_view.follow
            start = map_view.centre  # following: the whole map, the robot in it
            scale = map_view.m_per_dot
            await pilot.press("l")
            assert not map_view.follow
            assert map_view.centre[0] > start[0] and map_view.centre[1] == start[1]
            await pilot.press("k", "k")
            assert map_view.centre[1] > start[1]
            assert "centre" in map_view.border_subtitle
            await pilot.press("h", "j", "j")
            assert map_view.centre == pytest.approx(start)
            await pilot.press("right_square_bracket")
            assert map_view.m_per_dot < scale
            await pilot.press("left_square_bracket", "left_square_bracket")
            assert map_view.m_per_dot > scale
            assert f"{map_view.m_per_dot * DOTS_PER_CELL_X:g} m/char" in map_view.border_title
            await pilot.press("right_square_bracket", "right_square_bracket", "right_square_bracket")
            await pilot.press("f")
            assert map_view.follow
            await pilot.press("w")
            for _ in range(4):
                await settle(pilot, system, 1.0)
                pose = system.session.snapshot().pose
                assert map_view.transform.to_cell(pose.x, pose.y) is not None  # the robot stays in view
            await pilot.press("space")
    asyncio.run(run())


def test_wide_terminals_show_map_and_sweep_side_by_side_and_v_picks_the_zoom_target():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=(WIDE_COLUMNS + 10, 40)) as pilot:
            map_view, lidar = app.query_one(MapView), app.query_one(LidarView)
            assert map_view.display and lidar.display
            assert map_view.size.width > lidar.size.width  # the map is the larger
            scale, range_m = map_view.m_per_dot, lidar.range_m
            await pilot.press("right_square_bracket")
            assert map_view.m_per_dot < scale and lidar.range_m == range_m
            await pilot.press("v")
            assert map_view.display and lidar.display
            await pilot.press("right_square_bracket")
            assert lidar.range_m < range_m
            assert "zoom-target" in lidar.classes
    asyncio.run(run())


@pytest.mark.parametrize("size", [(80, 24), (100, 30), (WIDE_COLUMNS, 45)])
def test_every_panel_and_every_key_fit_on_screen(size):
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=size) as pilot:
            await settle(pilot, system, 0.2)
            status = app.query_one(StatusLine).region
            for panel in (PosePanel, LinkPanel):
                region = app.query_one(panel).region
                assert region.bottom <= status.y  # the whole side column is above the status
            keys = app.query_one(KeyBar)
            assert keys.region.bottom <= size[1]
            for word in ("Drive", "Stop", "Speed", "Go to", "Go: planner", "Plan+go", "Use bug", "Mapping off",
                         "Save", "Open", "Free view", "Log", "Help", "Quit"):
                assert word in keys.text
            assert all(len(line) <= size[0] for line in keys.text.splitlines())
            assert "nav" in app.query_one(PosePanel).text
    asyncio.run(run())


def test_several_points_start_a_mapping_tour_numbered_on_the_map():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("m")  # mapping off: a tour turns it back on
            await pilot.press("g")
            await type_in_prompt(pilot, "1.2 0.5; 1.2 1.2")
            await pilot.press("enter")
            await pilot.pause()
            snap = system.session.snapshot()
            assert snap.mapping is not MappingState.OFF
            assert snap.nav.goal == (1.2, 1.2)
            assert (snap.nav.progress.leg, snap.nav.progress.legs) == (1, 2)
            map_view = app.query_one(MapView)
            assert map_view.scene.tour == ((1.2, 0.5), (1.2, 1.2))
            view = map_view.transform
            col, row = view.to_cell(1.2, 0.5)
            assert map_view.render_line(row).text[col] == "1"
            for _ in range(20):
                await settle(pilot, system, 1.0)
                if system.session.snapshot().nav.phase is not NavPhase.FOLLOWING:
                    break
            snap = system.session.snapshot()
            assert "reached" in snap.events[-1]
            assert abs(snap.pose.x - 1.2) < 0.15 and abs(snap.pose.y - 1.2) < 0.15
            assert map_view.scene.tour == ()  # done: the numbers go
    asyncio.run(run())


@pytest.mark.parametrize("size", [(20, 6), (45, 12), (230, 70)])
def test_the_app_draws_at_any_terminal_size(size):
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=size) as pilot:
            await pilot.press("g")
            await type_in_prompt(pilot, "1.5 0.5")
            await pilot.press("enter")
            await settle(pilot, system, 0.5)
            await pilot.press("v")
            await settle(pilot, system, 0.2)
            await pilot.press("v", "right_square_bracket", "l")
            await settle(pilot, system, 0.2)
            map_view = app.query_one(MapView)
            for y in range(map_view.size.height):
                assert map_view.render_line(y).cell_length == map_view.size.width
    asyncio.run(run())


def test_the_map_redraws_only_when_something_it_shows_changed():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            system.session.toggle_mapping()  # a still robot with no mapping: nothing changes
            await settle(pilot, system, 0.3)
            map_view = app.query_one(MapView)
            snap = system.session.snapshot()
            scene = map_scene(snap)
            map_view.show(scene)
            first = map_view.render_line(3)
            assert not map_view.show(scene)
            assert map_view.render_line(3) is first  # the cached strip, not a new one
            grid = snap.grid
            grid.add(np.array([0]), np.array([0]), 1.0)  # the live map changed in place
            assert map_view.show(map_scene(snap))
            assert map_view.render_line(3) is not first
    asyncio.run(run())


def test_typing_over_the_offered_last_goal_replaces_it():
    """The goal prompt offers the last goal, selected: "g", "1 1", Enter is the goal (1, 1),
    not "5.50 6.501 1"; an arrow key keeps the offer to edit it."""
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            system.session.set_goal(2.5, 0.5)
            await pilot.press("g")
            prompt = app.query_one(Prompt)
            assert prompt.input.value == "2.50 0.50"
            await pilot.press("1", "space", "1", "enter")
            await pilot.pause()
            assert not prompt.is_open, prompt.message
            assert system.session.snapshot().nav.goal == (1.0, 1.0)
            system.session.cancel()
            await pilot.press("g", "end", "5")
            assert prompt.input.value == "1.00 1.005"  # kept and edited
    asyncio.run(run())
