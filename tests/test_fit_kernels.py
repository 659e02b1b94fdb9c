"""The compiled clearance checks give the numpy versions' answers, on real worlds and on
random ones: the disc along a segment and an arc (``CostField.fits``, ``RobotInField.arc_fits``)
and the lidar's strip ahead (``collision.hits_in_strip``)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rmr_algos._jit import HAVE_NUMBA
from rmr_algos.collision import hits_in_strip
from rmr_algos.costmap import RobotInField, cost_field
from rmr_algos.grid import FREE, OCCUPIED, OccupancyGrid
from rmr_algos.kinematics import ROBOT_RADIUS_M
from rmr_algos.mapio import load_map
from rmr_algos.transform import Pose

pytestmark = pytest.mark.skipif(not HAVE_NUMBA, reason="the kernels need numba")

ARENA = Path(__file__).resolve().parents[1] / "maps" / "arena.txt"
coord = st.floats(-1.0, 7.5, allow_nan=False)


@pytest.fixture(scope="module")
def arena_field():
    return cost_field(load_map(ARENA, resolution=0.05))


def _random_grid(seed: int, resolution: float) -> OccupancyGrid:
    rng = np.random.default_rng(seed)
    states = np.where(rng.random((40, 50)) < 0.02, OCCUPIED, FREE)
    return OccupancyGrid.from_states(states, resolution, (-0.3, 0.2))


@settings(max_examples=300, deadline=None)
@given(ax=coord, ay=coord, bx=coord, by=coord, radius=st.floats(0.0, 0.4), slack=st.booleans())
def test_a_segment_fits_exactly_when_the_numpy_version_says_so(arena_field, ax, ay, bx, by, radius, slack) -> None:
    a, b = (ax, ay), (bx, by)
    assert arena_field.fits(a, b, radius, slack, use_jit=True) == arena_field.fits(a, b, radius, slack, use_jit=False)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 10_000), resolution=st.sampled_from((0.01, 0.02, 0.05, 0.1)),
       x=st.floats(-0.5, 2.5), y=st.floats(0.0, 2.5), theta=st.floats(-4.0, 4.0),
       v=st.floats(-0.6, 0.6), omega=st.floats(-2.0, 2.0), horizon=st.floats(0.05, 2.0))
def test_an_arc_fits_exactly_when_the_numpy_version_says_so(seed, resolution, x, y, theta, v, omega, horizon) -> None:
    robot = RobotInField(cost_field(_random_grid(seed, resolution)), ROBOT_RADIUS_M)
    pose = Pose(x, y, theta)
    assert robot.arc_fits(pose, v, omega, horizon, use_jit=True) == robot.arc_fits(pose, v, omega, horizon,
                                                                                   use_jit=False)


def test_the_kernels_find_walls_on_the_arena(arena_field) -> None:
    """Both answers occur: the comparison above is not between two versions that always agree
    on True."""
    robot = RobotInField(arena_field, ROBOT_RADIUS_M)
    free, into_wall = Pose(0.5, 0.5, 0.0), Pose(0.5, 0.5, math.pi)  # the outer wall is behind
    for use_jit in (True, False):
        assert robot.arc_fits(free, 0.3, 0.0, 1.0, use_jit=use_jit)
        assert not robot.arc_fits(into_wall, 0.3, 0.0, 1.0, use_jit=use_jit)
        assert not arena_field.fits((0.5, 0.5), (-0.5, 0.5), ROBOT_RADIUS_M, use_jit=use_jit)


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 10_000), theta=st.floats(-4.0, 4.0), radius=st.floats(0.0, 0.3),
       reach=st.floats(0.0, 1.5), curvature=st.one_of(st.just(0.0), st.floats(-5.0, 5.0)),
       at_goal=st.booleans())
def test_the_strip_counts_the_hits_the_numpy_version_counts(seed, theta, radius, reach, curvature, at_goal) -> None:
    rng = np.random.default_rng(seed)
    hits = rng.uniform(-1.5, 1.5, size=(int(rng.integers(0, 200)), 2))
    pose = Pose(float(rng.uniform(-0.2, 0.2)), float(rng.uniform(-0.2, 0.2)), theta)
    compiled = hits_in_strip(pose, hits, radius, reach, curvature, at_goal, use_jit=True)
    assert compiled == hits_in_strip(pose, hits, radius, reach, curvature, at_goal, use_jit=False)


def test_warm_up_loads_every_kernel_a_run_calls() -> None:
    """After the warm-ups nothing compiles (or loads) while a robot drives: the kernels' compiled
    signatures are the same before and after a run."""
    from rmr_algos import fit_kernels
    from rmr_algos.odometry import Pose as StartPose
    from rmr_algos.planning import warm_up
    from rmr_tui.brain.config import BrainConfig
    from rmr_tui.headless.run import RunPlan, run_simulated
    from sims import ray_kernel
    from sims.world import warm_up as warm_up_simulator

    warm_up()
    warm_up_simulator()
    kernels = (fit_kernels.segment_fits, fit_kernels.arc_fits, fit_kernels.strip_hits, ray_kernel.cast_kernel)
    before = [len(k.signatures) for k in kernels]
    assert all(before)
    run_simulated(RunPlan(goals=((2.5, 0.6),), start=StartPose(0.5, 0.5, 0.0)), BrainConfig())
    assert [len(k.signatures) for k in kernels] == before
