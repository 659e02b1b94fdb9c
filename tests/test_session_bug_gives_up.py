"""The bug in the console gives up on an unreachable goal in the time of one lap of the
boundary, unless that lap passed a mouth only the second, tighter lap may take. Through the
Session on the built-in simulator in virtual time, with no timeout, as the console runs it."""

from __future__ import annotations

from pathlib import Path

import pytest

from rmr_algos.odometry import Pose
from rmr_tui.brain.interface import Outcome
from rmr_tui.wiring import System, simulated_system
from sims.world import DEFAULT_WORLD

WORLDS = Path(__file__).resolve().parent.parent / "maps" / "worlds"
ARENA_START = Pose(0.5, 0.5, 0.0)  # the console's default start


def bug_to(world: Path, start: Pose, goal: tuple[float, float], limit_s: float) -> tuple[System, Outcome, float]:
    """Press b (the bug) and go to ``goal``; step until the navigation ends or ``limit_s``."""
    system = simulated_system(world=world, start=start)
    session = system.session
    session.start()
    system.step_virtual(1.0)
    session.cycle_navigator()
    assert session.navigate_to(*goal)
    elapsed = 0.0
    while session.snapshot().nav.running and elapsed < limit_s:
        system.step_virtual(1.0)
        elapsed += 1.0
    last = session.snapshot().nav.last
    assert not session.snapshot().nav.running and last is not None, f"still going after {elapsed:.0f} s"
    return system, last, elapsed


@pytest.mark.parametrize(("world", "start", "goal", "within_s"), [
    (DEFAULT_WORLD, ARENA_START, (7.0, 3.0), 130.0),  # outside the arena's outer wall: 290 s before
    (WORLDS / "closed-room.txt", Pose(1.5, 2.0, 0.0), (4.0, 2.0), 25.0),  # out of a closed room: 40 s
])
def test_an_unreachable_goal_is_given_up_after_one_lap_with_the_reason(world, start, goal, within_s):
    system, last, elapsed = bug_to(world, start, goal, within_s)
    assert not last.reached and last.navigator == "bug"
    assert "cannot be reached" in last.reason and "no opening narrower than 0.60 m" in last.reason
    assert any(last.reason in entry.text for entry in system.session.snapshot().log)  # kept in the log
    system.step_virtual(1.0)
    assert not system.session.snapshot().moving


def test_a_lap_past_a_narrow_mouth_still_goes_round_again_nearer_the_wall():
    """Round the closed room from outside: the room stands 0.5 m off the outer wall, a mouth the
    first lap (0.30 m from the wall) may take for wall: the second lap (0.25 m) looks there."""
    _system, last, _elapsed = bug_to(WORLDS / "closed-room.txt", Pose(4.0, 2.0, 0.0), (1.5, 2.0), 120.0)
    assert not last.reached
    assert "twice (the second time at 0.25 m)" in last.reason and "cannot be reached" in last.reason
