"""The simulator's compiled lidar cast gives the numpy version's ranges, bit for bit, on the
shipped worlds and on random segment soups (so that a run is the same with or without numba)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rmr_algos._jit import HAVE_NUMBA
from sims.world import cast_on_segments, load_world

pytestmark = pytest.mark.skipif(not HAVE_NUMBA, reason="the kernel needs numba")

MAPS = Path(__file__).resolve().parents[1] / "maps"
DIRECTIONS = np.linspace(-math.pi, math.pi, 360, endpoint=False)


@pytest.mark.parametrize("name", ["arena.txt", "worlds/u-trap.txt", "worlds/passage-55.txt"])
def test_the_cast_on_a_shipped_world_matches_the_numpy_version(name) -> None:
    world = load_world(MAPS / name)
    segments = world._segments
    for x, y in ((0.5, 0.5), (2.0, 3.0), (5.5, 6.5), (1.01, 1.0)):
        compiled = cast_on_segments(segments, x, y, DIRECTIONS + 0.3, use_jit=True)
        reference = cast_on_segments(segments, x, y, DIRECTIONS + 0.3, use_jit=False)
        assert np.array_equal(compiled, reference)
        assert np.isfinite(compiled).any()


@settings(max_examples=150, deadline=None)
@given(seed=st.integers(0, 100_000), x=st.floats(-2.0, 2.0), y=st.floats(-2.0, 2.0))
def test_the_cast_on_random_segments_matches_the_numpy_version(seed, x, y) -> None:
    rng = np.random.default_rng(seed)
    segments = rng.uniform(-3.0, 3.0, size=(int(rng.integers(1, 40)), 4))
    segments[: len(segments) // 4, 3] = segments[: len(segments) // 4, 1]  # some level walls
    directions = rng.uniform(-4.0, 4.0, int(rng.integers(1, 100)))
    directions[:3] = (0.0, math.pi / 2, math.pi)[: len(directions[:3])]
    compiled = cast_on_segments(segments, x, y, directions, use_jit=True)
    assert np.array_equal(compiled, cast_on_segments(segments, x, y, directions, use_jit=False))
