"""Going to a goal from the console: ``n`` with the chosen navigator, ``b`` to choose it, and
the Pose · Nav panel (navigator, state, elapsed time, distance, replans) and the map's path
following the navigation as it replans. The real app on the real session and simulator,
through Textual's Pilot, in virtual time.
"""

from __future__ import annotations

import asyncio
import math
from dataclasses import replace
from pathlib import Path

from rmr_algos.odometry import Pose
from rmr_tui.brain.interface import MappingState, NavPhase, NavProgress, NavStatus
from rmr_tui.brain.known_map import load_known_map
from rmr_tui.ui.app import RmrApp
from rmr_tui.ui.map_view import MapView
from rmr_tui.ui.panels import NAV_STATE_LEAD, PosePanel, StatusLine, nav_text
from rmr_tui.ui.words import planner_words
from rmr_tui.wiring import System, simulated_system
from sims.world import DEFAULT_WORLD

SIZE = (80, 24)
MAPS = Path(__file__).resolve().parent.parent / "maps"
INCOMPLETE_MAP = MAPS / "arena-incomplete.txt"  # the arena without the box at (4.6, 1.6) m
RES = 0.05
# From here the straight line to the goal crosses the box (4.3..4.9, 1.3..1.9) m the given
# map lacks; with mapping off while planning, the plan goes straight through it.
BOX_START = Pose(3.6, 0.6, math.radians(45.0))
BOX_GOAL = (5.5, 2.5)


def started(start: Pose = Pose(0.5, 0.5, 0.0)) -> System:
    system = simulated_system(start=start)
    system.session.start()
    system.step_virtual(1.0)
    return system


def before_the_box() -> System:
    """In the arena with the incomplete map, mapping off: the box is not on the map yet."""
    grid = load_known_map(INCOMPLETE_MAP, RES).grid
    system = simulated_system(world=DEFAULT_WORLD, start=BOX_START, grid=grid)
    system.session.toggle_mapping()
    system.session.start()
    system.step_virtual(1.0)
    return system


async def settle(pilot, system: System, seconds: float) -> None:
    system.step_virtual(seconds)
    pilot.app.refresh_frame()
    await pilot.pause()


def nav_lines(app: RmrApp) -> list[str]:
    """The panel's navigation lines (the last three)."""
    return app.query_one(PosePanel).text.splitlines()[-3:]


def test_n_goes_with_the_planner_and_the_panel_counts_time_and_distance_down():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            assert system.session.snapshot().nav.navigator == "planner"
            await pilot.press("n")  # no goal yet: refused, and said why
            assert not system.session.snapshot().nav.running
            assert "no goal" in app.query_one(StatusLine).text
            system.session.set_goal(2.2, 0.5)
            await pilot.press("n")
            await pilot.pause()
            snap = system.session.snapshot()
            assert snap.nav.phase is NavPhase.FOLLOWING
            goal_line, nav_line, state_line = nav_lines(app)
            assert "planner" in nav_line and planner_words(snap.nav.planner) in nav_line
            assert "0.0 s" in nav_line
            assert f"{snap.nav.goal_distance_m:.2f} m" in goal_line
            assert "following" in state_line and "0 replans" in state_line
            first_distance = snap.nav.goal_distance_m
            await settle(pilot, system, 2.0)
            snap = system.session.snapshot()
            assert snap.nav.elapsed_s is not None and 1.9 < snap.nav.elapsed_s < 2.1
            assert snap.nav.goal_distance_m < first_distance - 0.5  # most of a metre in 2 s
            goal_line, nav_line, _ = nav_lines(app)
            assert f"{snap.nav.elapsed_s:.1f} s" in nav_line
            assert f"{snap.nav.goal_distance_m:.2f} m" in goal_line
            await pilot.press("escape")
            await pilot.pause()
            snap = system.session.snapshot()
            assert snap.nav.phase is NavPhase.IDLE and snap.nav.elapsed_s is None
            assert nav_lines(app)[1] == "nav  next: planner A*"  # no navigation: no time
    asyncio.run(run())


def test_b_switches_to_the_bug_which_n_then_uses_and_p_still_plans():
    async def run() -> None:
        system = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            system.session.set_goal(1.5, 0.5)
            await pilot.press("n")
            assert system.session.snapshot().nav.phase is NavPhase.FOLLOWING
            await pilot.press("escape")
            await pilot.press("b")
            await pilot.pause()
            assert system.session.snapshot().nav.navigator == "bug"
            assert "bug" in nav_lines(app)[1]
            system.session.set_goal(2.0, 1.0)
            await pilot.press("n")
            await settle(pilot, system, 1.0)
            snap = system.session.snapshot()
            assert snap.nav.phase is NavPhase.BUG
            assert snap.nav.path == ()  # the bug plans nothing
            assert nav_lines(app)[2].startswith(NAV_STATE_LEAD + "bug")
            assert snap.nav.goal_distance_m < math.hypot(2.0 - 0.5, 1.0 - 0.5)  # on its way
            await pilot.press("escape", "p")  # p is the planner whatever n would use
            assert system.session.snapshot().nav.phase is NavPhase.FOLLOWING
            assert system.session.snapshot().nav.navigator == "planner"  # the one that runs
            assert "planner" in nav_lines(app)[1]
            await pilot.press("escape")
            assert system.session.snapshot().nav.navigator == "bug"  # idle: the one n would use
            await pilot.press("escape", "b")
            assert system.session.snapshot().nav.navigator == "planner"
    asyncio.run(run())


def test_a_box_the_map_lacks_makes_a_replan_which_the_panel_and_the_map_show():
    async def run() -> None:
        system = before_the_box()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            system.session.set_goal(*BOX_GOAL)
            await pilot.press("n")
            await pilot.pause()
            map_view = app.query_one(MapView)
            first = system.session.snapshot().nav.path
            assert len(first) == 2  # straight through the box the map does not have
            assert map_view.scene.path == first
            drawn_before = [map_view.render_line(y).text for y in range(map_view.size.height)]
            await pilot.press("m")  # mapping on: the lidar puts the box on the map
            await settle(pilot, system, 0.5)
            snap = system.session.snapshot()
            assert snap.nav.phase is NavPhase.FOLLOWING
            assert snap.nav.replans >= 1
            assert snap.nav.path != first
            assert map_view.scene.path == snap.nav.path  # the map shows the new plan
            drawn_after = [map_view.render_line(y).text for y in range(map_view.size.height)]
            assert drawn_after != drawn_before
            word = "replan" if snap.nav.replans == 1 else "replans"
            assert f"{snap.nav.replans} {word}" in nav_lines(app)[2]
            for _ in range(10):
                await settle(pilot, system, 1.0)
                if not system.session.snapshot().nav.running:
                    break
            assert "reached" in system.session.snapshot().events[-1]  # around the box
    asyncio.run(run())


# ---- the panel's text on its own ----

def test_nav_text_when_idle_with_no_goal_shows_dashes_and_no_replans():
    system = started()
    snap = system.session.snapshot()
    goal, nav, state = nav_text(snap).plain.splitlines()
    assert goal.startswith("goal —") and " m " not in goal
    assert nav == "nav  next: planner A*"
    assert state == NAV_STATE_LEAD + "idle"  # no replan count without a navigation


def test_nav_text_fits_the_side_column_for_long_states():
    system = started()
    nav = NavStatus(NavProgress(NavPhase.BUG, bug_state="turn_along_wall"), "planner", "floodfill",
                    goal=(5.55, 2.45), goal_distance_m=4.2, elapsed_s=123.4, replans=12)
    snap = replace(system.session.snapshot(), nav=nav, mapping=MappingState.PAUSED_TURNING)
    lines = nav_text(snap).plain.splitlines()
    content_width = 36  # the side column is 40 wide, less the border and the padding
    assert all(len(line) <= content_width for line in lines), lines
    assert "12 replans" in lines[2] and "123.4 s" in lines[1] and "4.20 m" in lines[0]
