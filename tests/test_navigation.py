"""The competition navigator on the simulator: replanning round what the map lacked, the
bug when the map has no way through, recovery when stuck, and clear failures."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from rmr_algos.grid import OccupancyGrid
from rmr_algos.odometry import Pose
from rmr_algos.planning import PlanConfig
from rmr_algos.regulator_config import RegulatorConfig
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.interface import NavPhase
from rmr_tui.brain.navigation import Navigation, RecoveryConfig
from rmr_tui.headless.run import RunPlan, run_simulated

MAPS = Path(__file__).resolve().parents[1] / "maps"
ARENA, ARENA_INCOMPLETE = MAPS / "arena.txt", MAPS / "arena-incomplete.txt"
DOOR_OPEN, DOOR_CLOSED = MAPS / "worlds" / "door-open.txt", MAPS / "worlds" / "door-closed.txt"
DOOR_55, PASSAGE_55 = MAPS / "worlds" / "door-55.txt", MAPS / "worlds" / "passage-55.txt"


def go(start: Pose, goal: tuple[float, float], world: Path = ARENA, known: Path | None = ARENA_INCOMPLETE,
       noise: str = "none", seed: int = 0, config: BrainConfig = BrainConfig(), timeout: float = 120.0):
    plan = RunPlan(goals=(goal,), start=start, map_path=known, world_path=world, noise=noise, seed=seed,
                   timeout_s=timeout)
    return run_simulated(plan, config)


def test_an_obstacle_missing_from_the_map_is_seen_and_planned_round() -> None:
    # The straight line from start to goal runs through the box that arena-incomplete lacks.
    report = go(Pose(5.5, 0.5, math.pi / 2), (0.7, 6.5))
    assert report.reached and report.collisions == 0
    assert report.replans >= 1
    assert report.error_m < 0.02


def test_without_replanning_the_same_run_stops_short_of_the_box() -> None:
    """The control experiment: it is the replanning that goes round the box at speed; without
    it the lidar's watch on the strip ahead (rmr_algos.collision) stops the robot before the
    box, and only the recovery's back-off and fresh plan get it round."""
    from dataclasses import replace

    report = go(Pose(5.5, 0.5, math.pi / 2), (0.7, 6.5), config=replace(BrainConfig(), replan=False))
    assert report.collisions == 0 and report.states.get("back off", 0.0) > 0.0, report


def test_with_no_way_through_on_the_map_the_bug_finds_the_door() -> None:
    report = go(Pose(0.6, 1.5, 0.0), (3.4, 1.5), world=DOOR_OPEN, known=DOOR_CLOSED)
    assert report.reached, report.reason
    assert report.collisions == 0
    assert any(name.startswith("go_to") or name == "follow_wall" for name, t in report.states.items() if t > 0)
    assert report.states.get("bug", 0.0) > 0.0  # the planner handed over to the bug


def test_a_goal_outside_the_map_fails_at_once_without_wandering() -> None:
    report = go(Pose(0.5, 0.5, 0.0), (9.0, 9.0))
    assert not report.reached and "outside the map" in report.reason
    assert report.time_s < 1.0 and report.path_length_m < 0.01


def test_a_timeout_is_reported_with_the_state_it_was_in() -> None:
    report = go(Pose(0.5, 0.5, 0.0), (5.5, 6.5), timeout=3.0)
    assert not report.reached and report.reason.startswith("timeout after 3 s (following")


def test_the_bug_alone_reaches_a_goal_behind_a_wall() -> None:
    from dataclasses import replace

    report = go(Pose(0.6, 1.5, 0.0), (3.4, 1.5), world=DOOR_OPEN, known=None,
                config=replace(BrainConfig(), navigator="bug"))
    assert report.reached and report.navigator == "bug" and report.collisions == 0
    assert report.states["go_to_goal"] > 0


class Stuck:
    """A robot that does not move whatever it is told: the navigator must back off, then
    give up after its recoveries."""

    def __init__(self) -> None:
        self.grid = OccupancyGrid(0.05, origin=(0.0, 0.0), shape=(64, 64))
        self.pose = Pose(0.5, 0.5, 0.0)


def test_no_progress_backs_off_then_gives_up() -> None:
    world = Stuck()
    recovery = RecoveryConfig(progress_window_s=1.0, back_off_s=0.5, max_recoveries=2)
    navigation = Navigation([(2.5, 0.5)], PlanConfig(), RegulatorConfig(), recovery=recovery)
    t, dt = 0.0, 0.02
    commands, states = [], set()
    while not navigation.finished and t < 30.0:
        commands.append(navigation.step(world.grid, world.pose, t, dt))
        states.add(navigation.progress().phase)
        t += dt
    assert navigation.finished and not navigation.reached
    assert navigation.recoveries == 2 and "stuck" in navigation.failure
    assert NavPhase.BACKING_OFF in states
    assert any(v < 0 for v, _ in commands)  # it did reverse
    assert t < 10.0


def test_blocked_wheels_make_the_planner_navigator_back_off_then_give_up() -> None:
    """Like a bump the bumper missed: back off and plan again; blocked while backing off, it
    gives up with the reason."""
    from rmr_algos.grid import OccupancyGrid
    from rmr_algos.odometry import Pose
    from rmr_algos.planning import PlanConfig
    from rmr_algos.regulator_config import RegulatorConfig
    from rmr_tui.brain.navigation import Navigation

    grid = OccupancyGrid.around(0.0, 0.0, resolution=0.05)
    navigation = Navigation([(2.0, 0.0)], PlanConfig(), RegulatorConfig())
    pose = Pose(0.0, 0.0, 0.0)
    navigation.plan_leg(grid, pose)
    v, _ = navigation.step(grid, pose, 0.0, 0.02)
    assert v > 0
    navigation.on_blocked("blocked: commanded +0.10 m/s, wheels still")
    v, _ = navigation.step(grid, pose, 0.02, 0.02)
    assert v < 0 and navigation.progress().phase is NavPhase.BACKING_OFF
    navigation.on_blocked("blocked: commanded -0.10 m/s, wheels still")
    assert navigation.finished and not navigation.reached
    assert navigation.failure == "blocked: commanded -0.10 m/s, wheels still"


def test_the_planner_navigator_threads_a_55_cm_door_and_a_55_cm_gap() -> None:
    for world in (DOOR_55, PASSAGE_55):
        report = go(Pose(1.0, 1.5, 0.0), (3.0, 1.5), world=world, known=world, noise="default")
        assert report.reached, report.reason
        assert report.collisions == 0 and report.error_m < 0.02
        assert report.states.get("bug", 0.0) == 0.0  # planned through, no hand-over to the bug


def test_the_follower_gets_the_clearance_of_the_plans_distance_field() -> None:
    """In the 55 cm door the speed is capped by the clearance there; in the open room it is not."""
    from rmr_algos.mapio import load_map
    from rmr_algos.regulator_config import clearance_cap

    grid = load_map(DOOR_55, resolution=0.05)
    regulator = RegulatorConfig()
    for pose, capped in ((Pose(2.0, 1.5, 0.0), True), (Pose(0.8, 1.5, 0.0), False)):
        navigation = Navigation([(3.5, 1.5)], PlanConfig(), regulator)
        navigation.plan_leg(grid, pose)
        assert navigation.last_plan is not None and navigation.last_plan.field is not None
        clearance = navigation.last_plan.field.clearance_at(pose.x, pose.y)
        speeds = [navigation.step(grid, pose, k * 0.02, 0.02)[0] for k in range(100)]
        assert max(speeds) == pytest.approx(clearance_cap(regulator, clearance))
        assert (max(speeds) < regulator.max_speed) is capped
