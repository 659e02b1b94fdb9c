"""Localisation with no map given, against the map being built (``rmr_algos.own_map``): on by
default in a session without a map and off with the setting; the first scans keep odometry;
and whole headless runs without a map end much closer to the goal in truth than odometry
alone does."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from rmr_algos.grid import OccupancyGrid
from rmr_algos.localisation import MapLocaliser
from rmr_algos.mapping import Mapper
from rmr_algos.own_map import OwnMapLocaliser
from rmr_algos.transform import Pose
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.known_map import load_known_map
from rmr_tui.brain.map_state import MapState
from rmr_tui.headless.run import RunPlan, RunReport, run_simulated
from sims.lidar import SimulatedLidar
from sims.world import SimWorld, load_world

WORLDS = Path(__file__).resolve().parents[1] / "maps" / "worlds"


def test_without_a_map_the_session_localises_on_its_own_map_unless_told_not_to() -> None:
    assert isinstance(MapState(BrainConfig(navigator="bug"), None, None).localiser, OwnMapLocaliser)
    assert MapState(BrainConfig(), None, None).localiser is None  # the planner: only when asked
    assert isinstance(MapState(BrainConfig(localise_own_map=True), None, None).localiser, OwnMapLocaliser)
    assert MapState(BrainConfig(navigator="bug", localise_own_map=False), None, None).localiser is None
    assert MapState(BrainConfig(localise=False), None, None).localiser is None
    given = load_known_map(WORLDS / "l-room.txt", 0.05)
    assert MapState(BrainConfig(), given.grid, None).localiser is None  # a map, localising off
    state = MapState(BrainConfig(navigator="bug"), None, None)
    state.adopt(given, "l-room.txt")  # a map loaded replaces the own map and its localiser
    assert type(state.localiser) is MapLocaliser


def noisy_scan(world: SimWorld, pose: Pose, rng: np.random.Generator) -> SimpleNamespace:
    """A scan from ``pose`` with the A1's range noise (5 mm + 0.5 %, one sigma)."""
    angles, ranges = SimulatedLidar().scan(world, pose.x, pose.y, pose.theta)
    valid = np.isfinite(ranges)
    ranges = np.where(valid, ranges, 0.0)
    ranges = ranges + rng.normal(0.0, 1.0, ranges.size) * (0.005 + 0.005 * ranges)
    return SimpleNamespace(angles=angles, ranges=ranges, valid=valid)


def test_the_first_scans_keep_odometry_then_odometry_drift_is_matched_away() -> None:
    world = load_world(WORLDS / "l-room.txt")
    rng = np.random.default_rng(1)
    truth = Pose(1.0, 4.0, 0.0)
    localiser = OwnMapLocaliser()
    mapper = Mapper(OccupancyGrid.around(truth.x, truth.y))
    assert not localiser.ready and not localiser.update(truth, noisy_scan(world, truth, rng))
    assert localiser.correct(truth) == truth  # an empty map: odometry
    for _ in range(4):  # standing still at the start: the grid becomes sure of the walls in view
        scan = noisy_scan(world, truth, rng)
        localiser.update(truth, scan)
        assert mapper.update(localiser.correct(truth), 0.0, scan)
        localiser.confirm_walls(mapper.grid)
    assert localiser.ready
    # Odometry now creeps away, 5 mm and 0.1 deg per scan, to 12 cm and 2.4 deg; the robot
    # stands still. The corrected pose stays on the map, within 3.5 cm and 0.75 deg:
    # the grid says only that a wall is somewhere in its 5 cm cell, and the range noise
    # confirms the cell in front of a wall lying near a cell edge as well, so the map's
    # surface (the first confirmed cell's centre) may sit half a cell or a bit more nearer
    # the robot than the wall (2.8 cm here, in y).
    for k in range(1, 25):
        drifted = Pose(truth.x + 0.004 * k, truth.y - 0.003 * k, truth.theta + math.radians(0.1 * k))
        scan = noisy_scan(world, truth, rng)
        localiser.update(drifted, scan)
        mapper.update(localiser.correct(drifted), 0.0, scan)
        localiser.confirm_walls(mapper.grid)
        corrected = localiser.correct(drifted)
        assert math.hypot(corrected.x - truth.x, corrected.y - truth.y) < 0.035
        assert abs(corrected.theta - truth.theta) < math.radians(0.75)
    assert localiser.rejected == 0 and localiser.accepted >= 24  # the empty map: not matched at all


def bug_run(own_map: bool) -> RunReport:
    """The tangent bug with no map in ``maps/worlds/u-pocket.txt``, default noise, seed 0:
    70 s and about 20 m of driving, most of it round the pocket's walls."""
    config = BrainConfig(navigator="bug", localise_own_map=own_map)
    return run_simulated(RunPlan(goals=((5.0, 2.0),), start=Pose(2.5, 2.0, 0.0), world_path=WORLDS / "u-pocket.txt",
                                 noise="default", seed=0, timeout_s=120.0), config)


def test_a_bug_run_without_a_map_ends_within_5cm_of_the_goal_in_truth() -> None:
    """Measured: 2.7 cm (the next test: 26 cm on odometry alone)."""
    report = bug_run(True)
    assert report.reached and report.collisions == 0, report.reason
    assert report.error_m is not None and report.error_m < 0.05


def test_on_odometry_alone_the_same_run_ends_far_off() -> None:
    """The gyro's drift over the long wall following: 26 cm measured; the bar is 3 times
    the own map's."""
    report = bug_run(False)
    assert report.error_m is not None and report.error_m > 0.15
