"""Screenshots of the console on the simulator, in virtual time (so they are repeatable).

Update after an intended change with ``pytest tests/test_ui_snapshots.py --snapshot-update``
and look at the SVGs in ``tests/__snapshots__/`` before committing them.
"""

from __future__ import annotations

import pytest

from rmr_algos.odometry import Pose
from rmr_tui.ui.app import RmrApp
from rmr_tui.ui.prompt import Prompt
from rmr_tui.wiring import System, simulated_system
from tests.test_ui_nav import BOX_GOAL, before_the_box

NEAR_WALL = Pose(2.7, 0.5, 0.0)  # 12.5 cm from the wall ahead


def driven(system: System, keys: tuple[str, ...], seconds: float):
    """A run_before that presses keys, advances virtual time and forces one frame."""

    async def run_before(pilot) -> None:
        await pilot.press(*keys)
        system.step_virtual(seconds)
        pilot.app.refresh_frame()
        await pilot.pause()

    return run_before


def started(start: Pose = Pose(0.5, 0.5, 0.0)) -> System:
    system = simulated_system(start=start)
    system.session.start()
    system.step_virtual(1.0)
    return system


@pytest.mark.parametrize("size", [(80, 24), (120, 40)], ids=["80x24", "120x40"])
def test_driving_forward(snap_compare, size):
    system = started()
    app = RmrApp(system.session)
    assert snap_compare(app, terminal_size=size,
                        run_before=driven(system, ("w", "w", "a"), 2.0))


def test_no_data_yet(snap_compare):
    system = simulated_system()  # never started: the simulator stays silent
    app = RmrApp(system.session)
    assert snap_compare(app, terminal_size=(80, 24), run_before=driven(system, (), 0.5))


def test_safety_stop(snap_compare):
    system = started(NEAR_WALL)
    app = RmrApp(system.session)
    assert snap_compare(app, terminal_size=(80, 24),
                        run_before=driven(system, ("plus", "plus", "w"), 3.0))


def going_to(system: System, goal: str, seconds: float):
    """A run_before that types a goal into the prompt, then lets the robot drive a while."""

    async def run_before(pilot) -> None:
        await pilot.press("g")
        pilot.app.query_one(Prompt).input.value = ""
        await pilot.press(*("space" if ch == " " else ch for ch in goal), "enter")
        system.step_virtual(seconds)
        pilot.app.refresh_frame()
        await pilot.pause()

    return run_before


@pytest.mark.parametrize("size", [(80, 24), (120, 40), (150, 40)],
                         ids=["80x24", "120x40", "150x40-wide"])
def test_map_with_a_path_and_a_goal(snap_compare, size):
    system = started()
    app = RmrApp(system.session)
    assert snap_compare(app, terminal_size=size, run_before=going_to(system, "2.2 1.6", 1.5))


def test_goal_prompt_with_a_refusal(snap_compare):
    system = started()
    app = RmrApp(system.session)

    async def run_before(pilot) -> None:
        await pilot.press("g", "1", "full_stop", "5", "space", "b", "enter")
        await pilot.pause()

    assert snap_compare(app, terminal_size=(80, 24), run_before=run_before)


@pytest.mark.parametrize("size", [(80, 24), (120, 40)], ids=["80x24", "120x40"])
def test_navigating_round_a_box_the_map_lacks(snap_compare, size):
    """``n`` on a plan through a box the map lacks; mapping on, the box is seen and the
    plan goes round it: the panel shows the navigator, its state, time, distance, replans."""
    system = before_the_box()
    system.session.set_goal(*BOX_GOAL)
    app = RmrApp(system.session)
    assert snap_compare(app, terminal_size=size, run_before=driven(system, ("n", "m"), 2.0))


def test_help_screen(snap_compare):
    """``?``: every key by group with what it does now, over the console."""
    system = started()
    app = RmrApp(system.session)
    assert snap_compare(app, terminal_size=(80, 24), run_before=driven(system, ("question_mark",), 0.2))


def test_message_log_after_a_goal(snap_compare):
    """``e``: the messages with their times, a navigation's end among them."""
    system = started()
    app = RmrApp(system.session)

    async def run_before(pilot) -> None:
        await going_to(system, "1.2 0.5", 6.0)(pilot)
        await pilot.press("m", "m", "e")
        pilot.app.refresh_frame()
        await pilot.pause()

    assert snap_compare(app, terminal_size=(120, 40), run_before=run_before)
