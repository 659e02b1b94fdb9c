"""Walls the map lacks, confirmed by the lidar, join the localiser's field: the rules for a
confirmation, the incremental patch against a full rebuild, the feedback loop of a
mis-localised start, and a whole run to a goal 20 cm from a radiator the map lacks.

The world is ``maps/worlds/radiator.txt``: a 5 x 4 m room with a radiator 7.5 cm deep along
the top wall; ``radiator-incomplete.txt`` is the same room without it. Near the goal the
radiator fills 150 deg of the view and looks like the wall moved 7.5 cm.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from rmr_algos.added_walls import AddedWalls, WallConfig
from rmr_algos.grid import OccupancyGrid
from rmr_algos.likelihood_field import LikelihoodField, signed_distance
from rmr_algos.localisation import MapLocaliser
from rmr_algos.mapio import parse_polygon_world, read_text_file
from rmr_algos.mapping import Mapper
from rmr_algos.transform import Pose
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.known_map import load_known_map
from rmr_tui.headless.run import RunPlan, run_simulated
from sims.lidar import SimulatedLidar
from sims.world import load_world

WORLDS = Path(__file__).resolve().parents[1] / "maps" / "worlds"
WORLD, INCOMPLETE = WORLDS / "radiator.txt", WORLDS / "radiator-incomplete.txt"
KNOWN = LikelihoodField.from_polygons(parse_polygon_world(read_text_file(INCOMPLETE)))
TRUTH = LikelihoodField.from_polygons(parse_polygon_world(read_text_file(WORLD)))
FACE_Y = 3.925  # the radiator's face, x from 3.2 to 4.8
FACE = (np.arange(3.2, 4.8, 0.01), np.full(160, FACE_Y))
FACE_NODES = round(1.6 / KNOWN.resolution)  # the face is one row of this many nodes
GATE = np.full(160, 0.03)  # about the matcher's gate at 1 m
VIEWS = [Pose(3.0 + 0.2 * k, 3.0, 0.5) for k in range(WallConfig().min_scans)]  # 20 cm apart
GOAL = (4.0, 3.725)  # 20 cm below the radiator's face
START = Pose(0.6, 0.6, 0.0)


def sure_grid(log_odds: float = 6.0) -> OccupancyGrid:
    """A grid over the room whose every cell holds ``log_odds``."""
    return OccupancyGrid(0.05, origin=(-0.5, -0.5), shape=(110, 130), log_odds=np.full((110, 130), log_odds))


def confirm_all(walls: AddedWalls, grid: OccupancyGrid) -> int:
    joined = 0
    while (n := walls.confirm(grid)) > 0:  # one tile per call
        joined += n
    return joined


def seen_from_the_views(walls: AddedWalls, points: tuple[np.ndarray, np.ndarray] = FACE) -> None:
    for pose in VIEWS:
        assert walls.observe(pose, *points, GATE[: points[0].size])


def test_the_patched_field_equals_a_full_rebuild() -> None:
    walls = AddedWalls(KNOWN)
    seen_from_the_views(walls)
    assert confirm_all(walls, sure_grid()) == walls.count >= FACE_NODES
    x, y = KNOWN.node_position(np.flatnonzero(walls.confirmed))
    assert np.all(np.abs(y - FACE_Y) <= KNOWN.resolution)  # on the face, to a node
    rebuilt = np.minimum(KNOWN.distance, np.clip(signed_distance(walls.confirmed, KNOWN.resolution),
                                                 -KNOWN.max_distance, KNOWN.max_distance))
    np.testing.assert_allclose(walls.field.distance, rebuilt, rtol=0, atol=1e-12)
    assert np.all(KNOWN.distance <= KNOWN.max_distance)  # the given field is untouched
    assert KNOWN.distance_at(4.0, FACE_Y)[0] == pytest.approx(0.075, abs=1e-9)


def test_hits_near_a_given_wall_are_that_wall_not_a_new_one() -> None:
    walls = AddedWalls(KNOWN)
    seen_from_the_views(walls, (FACE[0], np.full(160, 3.98)))  # 2 cm from the top wall
    assert confirm_all(walls, sure_grid()) == 0


def test_standing_still_confirms_nothing() -> None:
    walls = AddedWalls(KNOWN)
    assert walls.observe(VIEWS[0], *FACE, GATE)
    turned_a_little = Pose(VIEWS[0].x + 0.01, VIEWS[0].y, VIEWS[0].theta + math.radians(2.0))
    assert not any(walls.observe(turned_a_little, *FACE, GATE) for _ in range(5))
    assert confirm_all(walls, sure_grid()) == 0


def test_the_grid_must_be_sure_of_the_cell() -> None:
    walls = AddedWalls(KNOWN)
    seen_from_the_views(walls)
    assert confirm_all(walls, sure_grid(WallConfig().min_log_odds - 0.5)) == 0  # occupied, not sure
    assert walls.observe(Pose(4.4, 3.0, 0.5), *FACE, GATE)  # the next good scan looks again
    assert confirm_all(walls, sure_grid()) >= FACE_NODES  # they waited, and now it is


def test_nothing_joins_where_the_robot_has_been() -> None:
    walls = AddedWalls(KNOWN)
    near = (np.array([3.5, 3.6]), np.array([3.1, 3.0]))  # 14 cm and 0 from a view: under the robot
    seen_from_the_views(walls, near)
    assert confirm_all(walls, sure_grid()) == 0


def test_a_disabled_localiser_adds_no_walls() -> None:
    from rmr_algos.localisation import LocaliserConfig

    localiser = MapLocaliser(KNOWN, LocaliserConfig(walls=WallConfig(enabled=False)))
    assert localiser.walls is None and localiser.field is KNOWN
    assert localiser.confirm_walls(sure_grid()) == 0


def test_a_mis_localised_start_places_no_phantom_walls() -> None:
    """The localiser starts 10 cm and 3 deg off while the mapper maps at its pose: the first
    scans smear the given walls into the grid, but only good matches place walls, so every
    confirmed node lies on the radiator, and the localiser ends on the truth."""
    world = load_world(WORLD)
    lidar = SimulatedLidar()
    known = load_known_map(INCOMPLETE, 0.05)
    localiser = MapLocaliser(known.field, correction=Pose(0.08, -0.06, math.radians(3.0)))
    mapper = Mapper(known.grid)
    for x in np.arange(2.6, 4.0, 0.05):  # drive along under the radiator, odometry = truth
        truth = Pose(float(x), 3.3, 0.2)
        angles, ranges = lidar.scan(world, truth.x, truth.y, truth.theta)
        valid = np.isfinite(ranges)
        scan = SimpleNamespace(angles=angles, ranges=np.where(valid, ranges, 0.0), valid=valid)
        localiser.update(truth, scan)
        mapper.update(localiser.correct(truth), 0.0, scan)
        localiser.confirm_walls(mapper.grid)
    assert localiser.walls is not None and localiser.walls.count > 50
    x, y = localiser.field.node_position(np.flatnonzero(localiser.walls.confirmed))
    assert np.abs(TRUTH.distance_at(x, y)).max() <= KNOWN.resolution + 0.005
    end = localiser.correct(truth)
    assert math.hypot(end.x - truth.x, end.y - truth.y) < 0.005


def run_to_the_radiator(start: Pose, goal: tuple[float, float], seed: int) -> tuple[float, float]:
    """A whole run on the simulator, default noise: (true distance to the goal, distance
    from the estimate to the truth) at the stop."""
    # The goal is 20 cm from the radiator, inside the planner's lethal band (the robot's
    # 17.5 cm plus a safety): the plan ends with a straight approach where the robot fits.
    config = BrainConfig()
    report = run_simulated(RunPlan(goals=(goal,), start=start, map_path=INCOMPLETE, world_path=WORLD,
                                   noise="default", seed=seed, timeout_s=60.0), config)
    assert report.reached and report.collisions == 0, report.reason
    assert report.true_pose is not None and report.error_m is not None
    true_x, true_y, _ = report.true_pose
    return report.error_m, math.hypot(report.final_pose[0] - true_x, report.final_pose[1] - true_y)


@pytest.mark.parametrize("seed", range(4))
def test_a_goal_20cm_from_a_radiator_the_map_lacks_ends_within_2cm_in_truth(seed: int) -> None:
    """Before the gate and the added walls the matcher slid the radiator onto the wall and
    these runs ended 6 cm off in truth, "reached" by the estimate; now the estimate is within
    5 mm of the truth, and the rest is where the regulator stops inside its tolerance."""
    to_goal, estimate_error = run_to_the_radiator(START, GOAL, seed)
    assert to_goal < 0.02 and estimate_error < 0.01


@pytest.mark.parametrize("seed", range(4))
def test_driving_along_the_radiator_the_robot_localises_on_it(seed: int) -> None:
    """The last 1.4 m run along the radiator, with the wall behind it out of sight: with the
    gate alone, half the seeds ended 6 cm off (the tracking slid onto the radiator); with
    the radiator confirmed into the field the estimate stays within 1 cm. (Where the robot
    stops within the regulator's 2 cm goal tolerance is the regulator's.)"""
    _, estimate_error = run_to_the_radiator(Pose(0.6, 3.6, 0.0), (4.6, GOAL[1]), seed)
    assert estimate_error < 0.01
