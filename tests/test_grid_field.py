"""The field of the robot's own map (``rmr_algos.grid_field``): kept in step with the grid
tile by tile, it equals a full rebuild of its confirmed cells, also after the grid grows;
the work per call is bounded, and a wall's edge does not flicker."""

from __future__ import annotations

import numpy as np
import pytest

from rmr_algos.grid import OccupancyGrid
from rmr_algos.grid_field import TILE_CELLS, GridField
from rmr_algos.likelihood_field import PAD_NODES, LikelihoodField, signed_distance

JOIN, KEEP = 2.0, 0.0


def rebuilt(grid_field: GridField) -> np.ndarray:
    """The field a full rebuild of ``grid_field``'s confirmed cells gives, on its lattice."""
    assert grid_field.field is not None
    mask = np.pad(grid_field.confirmed, PAD_NODES)
    full: np.ndarray = np.clip(signed_distance(mask, grid_field.field.resolution),
                               -grid_field.max_distance, grid_field.max_distance)
    return full


def walls(grid: OccupancyGrid, xs: np.ndarray, ys: np.ndarray, log_odds: float = 6.0) -> None:
    rows, cols = grid.world_to_cell(xs, ys)
    grid.set_flat(np.ravel_multi_index((rows, cols), grid.shape), log_odds)


def sync_all(grid_field: GridField, grid: OccupancyGrid) -> int:
    calls = 0
    while grid_field.sync(grid) > 0:
        calls += 1
    return calls


def room(grid: OccupancyGrid) -> None:
    """A 2.5 x 2 m box's walls."""
    t = np.linspace(0.0, 1.0, 200)
    walls(grid, np.concatenate([0.5 + 2.5 * t, 0.5 + 2.5 * t, np.full(200, 0.5), np.full(200, 3.0)]),
          np.concatenate([np.full(200, 0.5), np.full(200, 2.5), 0.5 + 2.0 * t, 0.5 + 2.0 * t]))


def test_the_field_is_the_grid_field_of_its_confirmed_cells() -> None:
    grid = OccupancyGrid.around(1.5, 1.5)
    room(grid)
    gf = GridField(JOIN, KEEP, tiles_per_sync=100)
    assert gf.sync(grid) > 0 and gf.field is not None
    assert np.array_equal(gf.confirmed, grid.log_odds >= JOIN)
    reference = LikelihoodField.from_grid(grid)  # every occupied cell is confirmed here
    assert gf.field.shape == reference.shape
    assert (gf.field.origin_x, gf.field.origin_y) == pytest.approx((reference.origin_x, reference.origin_y))
    inner = (slice(PAD_NODES, -PAD_NODES),) * 2  # the reference's pad is edge copies
    assert np.allclose(gf.field.distance[inner], reference.distance[inner])
    xs, ys = np.array([0.5, 1.0, 2.0]), np.array([1.0, 0.62, 2.3])
    assert np.allclose(gf.field.distance_at(xs, ys), reference.distance_at(xs, ys))


def test_random_changes_both_ways_keep_the_field_equal_to_a_full_rebuild() -> None:
    rng = np.random.default_rng(3)
    grid = OccupancyGrid.around(1.5, 1.5)
    room(grid)
    gf = GridField(JOIN, KEEP, tiles_per_sync=2)
    for _ in range(30):
        flat = rng.integers(0, grid.log_odds.size, 40)
        grid.set_flat(flat, rng.choice([-1.0, 1.0, 3.0], 40))
        sync_all(gf, grid)
        assert np.allclose(gf.field.distance if gf.field else 0.0, rebuilt(gf))
        held = gf.confirmed
        assert np.array_equal(held[grid.log_odds >= JOIN], np.ones(np.count_nonzero(grid.log_odds >= JOIN), bool))
        assert not held[grid.log_odds < KEEP].any()


def test_the_field_grows_with_the_grid_and_keeps_what_it_held() -> None:
    grid = OccupancyGrid.around(1.5, 1.5)
    room(grid)
    gf = GridField(JOIN, KEEP, tiles_per_sync=100)
    sync_all(gf, grid)
    before = gf.field
    assert before is not None
    probe_x, probe_y = np.array([0.55, 1.7, 2.9]), np.array([1.0, 0.55, 2.2])
    values = before.distance_at(probe_x, probe_y)
    assert grid.ensure_contains(-5.0, -4.0, 9.0, 3.0)  # grows left, down and right by tiles
    walls(grid, np.linspace(-4.0, 8.0, 400), np.full(400, -3.0))  # a wall in the new part
    sync_all(gf, grid)
    assert gf.field is not None and gf.field is not before
    assert gf.field.shape == (grid.shape[0] + 2 * PAD_NODES, grid.shape[1] + 2 * PAD_NODES)
    assert np.allclose(gf.field.distance_at(probe_x, probe_y), values)  # the room is where it was
    assert gf.field.distance_at(2.0, -3.0)[0] == pytest.approx(0.0, abs=0.03)  # the new wall
    assert np.allclose(gf.field.distance, rebuilt(gf))


def test_a_call_recomputes_at_most_its_tiles_and_the_rest_follow() -> None:
    grid = OccupancyGrid.around(3.0, 3.0, size_m=9.6)
    t = np.linspace(0.0, 9.0, 900)
    walls(grid, t - 1.5, np.full(900, 1.0))  # 9 m of wall: several tiles of changes at once
    gf = GridField(JOIN, KEEP, tiles_per_sync=2)
    tiles = 9.0 / (TILE_CELLS * grid.resolution)
    assert gf.sync(grid) == 2
    calls = 1 + sync_all(gf, grid)
    assert calls >= tiles / 2
    assert np.array_equal(gf.confirmed, grid.log_odds >= JOIN)
    assert gf.sync(grid) == 0  # nothing changed: nothing to do


def test_a_wall_edge_cell_does_not_flicker() -> None:
    grid = OccupancyGrid.around(1.5, 1.5)
    cell = np.ravel_multi_index(grid.world_to_cell(1.0, 1.0), grid.shape)
    gf = GridField(JOIN, KEEP)
    grid.set_flat(cell, 1.5)  # not sure yet
    gf.sync(grid)
    assert gf.count == 0
    grid.set_flat(cell, 2.2)  # sure: joins
    gf.sync(grid)
    assert gf.count == 1
    grid.set_flat(cell, 1.0)  # grazed by a ray or two: stays
    assert gf.sync(grid) == 0 and gf.count == 1
    grid.set_flat(cell, -0.4)  # the grid no longer believes it: leaves
    assert gf.sync(grid) == 1 and gf.count == 0
    assert gf.field is not None and np.all(gf.field.distance == gf.max_distance)
