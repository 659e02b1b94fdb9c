"""Setting the robot's pose on a known map, as RViz's "2D Pose Estimate" does: ``i``, then the
pose typed (x y heading) or a click on the map; the localiser starts from there. Through the
console (Textual's Pilot) on the built-in simulator in virtual time."""

from __future__ import annotations

import asyncio
import math
from dataclasses import replace

from rmr_algos.localisation import MapLocaliser
from rmr_algos.odometry import Pose
from rmr_tui import wiring
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.interface import NavPhase, Refusal
from rmr_tui.brain.known_map import load_known_map
from rmr_tui.clock import VirtualClock
from rmr_tui.link.inproc import InProcessTransport
from rmr_tui.ui.app import RmrApp
from rmr_tui.ui.commands import COMMANDS
from rmr_tui.ui.help import HelpScreen
from rmr_tui.ui.map_view import MapView
from rmr_tui.ui.panels import StatusLine
from rmr_tui.ui.prompt import Prompt
from sims.noise import PRESETS
from sims.simulator import Simulator
from sims.world import DEFAULT_WORLD, load_sim_world
from tests.test_ui_map import SIZE, settle, started, type_in_prompt

RES = 0.05
BELIEF = Pose(0.5, 0.5, 0.0)  # where the console thinks the robot starts (its default --start)
TRUTH = Pose(1.5, 1.0, math.pi / 2)  # where the robot really stands: 1.1 m and 90 deg away


def misplaced() -> wiring.System:
    """The arena's map given, the robot put down somewhere else than the start pose said."""
    clock = VirtualClock()
    config = replace(BrainConfig(), start=BELIEF)
    known = load_known_map(DEFAULT_WORLD, RES)
    sim = Simulator(load_sim_world(DEFAULT_WORLD), start=TRUTH, seed=0, start_time=clock.now(),
                    noise=PRESETS["none"])
    system = wiring._assemble(InProcessTransport(sim), clock, config, sim, known.grid,
                              MapLocaliser(known.field, config.localiser))
    system.session.start()
    system.step_virtual(1.0)
    return system


def off_by(system: wiring.System) -> tuple[float, float]:
    """How far the pose estimate is from the truth: metres, degrees."""
    assert system.sim is not None
    pose, truth = system.session.snapshot().pose, system.sim.true_pose
    turned = math.degrees(abs(math.remainder(pose.theta - truth.theta, math.tau)))
    return math.hypot(pose.x - truth.x, pose.y - truth.y), turned


def test_a_pose_typed_after_u_puts_the_robot_where_it_is_and_the_localiser_holds_it_there():
    async def run() -> None:
        system = misplaced()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 2.0)
            assert off_by(system)[0] > 1.0  # the localiser cannot find a pose 1.1 m off by itself
            await pilot.press("u")
            prompt = app.query_one(Prompt)
            assert prompt.is_open and prompt.kind == "pose"
            assert prompt.input.value == "0.50 0.50 0"  # the pose now offered, to edit
            await type_in_prompt(pilot, "1.45 1.04 85")  # a few cm and degrees off, as a person clicks
            await pilot.press("enter")
            await pilot.pause()
            assert not prompt.is_open
            message = system.session.snapshot().events[-1]
            assert message.startswith("pose set: (1.45, 1.04) heading 85 deg")
            assert app.query_one(StatusLine).text.count("pose set") == 1
            assert any("pose set" in entry.text for entry in system.session.snapshot().log)
            await settle(pilot, system, 3.0)
            metres, degrees = off_by(system)
            assert metres < 0.02 and degrees < 1.0  # matched onto the walls from there
    asyncio.run(run())


def test_a_click_on_the_map_after_u_sets_the_position_and_keeps_the_heading():
    async def run() -> None:
        system = misplaced()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 0.5)
            heading = system.session.snapshot().pose.theta
            await pilot.press("u")
            view = app.query_one(MapView).transform
            col, row = view.to_cell(TRUTH.x, TRUTH.y)
            await pilot.click(MapView, offset=(col + 1, row + 1))
            await pilot.pause()
            assert not app.query_one(Prompt).is_open
            snap = system.session.snapshot()
            assert snap.nav.goal is None  # the click was the pose, not a goal
            x, y = view.cell_centre_world(col, row)
            assert math.hypot(snap.pose.x - x, snap.pose.y - y) < 0.01
            assert snap.pose.theta == heading
            assert snap.trail.shape == (1, 2)  # the trail starts afresh at the new pose
    asyncio.run(run())


def test_setting_the_pose_cancels_a_navigation_and_stops_the_robot():
    system = misplaced()
    session = system.session
    session.set_pose(TRUTH.x, TRUTH.y, TRUTH.theta)
    system.step_virtual(1.0)
    assert session.go_to(1.5, 3.0)
    system.step_virtual(1.5)
    assert session.snapshot().moving
    result = session.set_pose(TRUTH.x, TRUTH.y + 0.3, None)
    assert result.accepted
    snap = session.snapshot()
    assert snap.nav.phase is NavPhase.IDLE and snap.nav.last is not None
    assert snap.nav.last.reason == "navigation cancelled: the pose was set"
    system.step_virtual(1.0)
    assert not session.snapshot().moving


def test_with_no_map_the_pose_is_refused_and_says_why_and_the_prompt_stays_open():
    async def run() -> None:
        system = started()  # no map given: the map is being built in odometry's frame
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system, 0.2)
            before = system.session.snapshot().pose
            result = system.session.set_pose(2.0, 2.0, 0.0)
            assert not result.accepted and result.refusal is Refusal.NO_MAP
            assert "no map is open" in result.message and "o opens a map" in result.message
            await pilot.press("u")
            await type_in_prompt(pilot, "2 2 0")
            await pilot.press("enter")
            await pilot.pause()
            prompt = app.query_one(Prompt)
            assert prompt.is_open and "no map is open" in prompt.message
            assert system.session.snapshot().pose == before
    asyncio.run(run())


def test_bad_poses_are_refused_at_the_edge():
    system = misplaced()
    for args in ((math.nan, 1.0, 0.0), (1.0, 1.0, math.inf), (1e9, 1.0, 0.0)):
        result = system.session.set_pose(*args)
        assert not result.accepted and result.refusal is Refusal.BAD_INPUT

    async def run() -> None:
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("u")
            prompt = app.query_one(Prompt)
            for text, why in (("1 2 3 4", "got 4 numbers"), ("1 x", "not a number"),
                              ("150 100 0", "did you type centimetres")):
                await type_in_prompt(pilot, text)
                await pilot.press("enter")
                await pilot.pause()
                assert prompt.is_open and why in prompt.message, prompt.message
    asyncio.run(run())


def test_the_help_and_the_palette_name_the_pose_key():
    async def run() -> None:
        system = misplaced()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("question_mark")
            await pilot.pause()
            screen = app.screen
            assert isinstance(screen, HelpScreen)
            line = next(line for line in screen.text.splitlines() if "Set pose" in line)
            assert line.lstrip().startswith("u ") and "2D Pose Estimate" in line
    asyncio.run(run())
    assert any(action == "pose_prompt" and "2D Pose Estimate" in text for _, text, action in COMMANDS)
