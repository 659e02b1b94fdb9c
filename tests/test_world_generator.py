"""The world generator keeps its promises (docs/map-formats.md, "Generated worlds").

Seeds 2026 and 2027 are held-out report sets: no test here uses them.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from rmr_algos.kinematics import ROBOT_RADIUS_M
from rmr_algos.mapio import parse_polygon_world, rasterise_world
from rmr_algos.planning import PlanConfig, inflate, plan
from rmr_tui.headless.trials import parse_pairs
from sims.generate.arena import generate_arena, write_world_set
from sims.generate.spec import WorldSpec
from sims.world import load_sim_world, load_world, start_problem
from tests.test_course_world_reader import course_read

EXAMPLE = Path(__file__).resolve().parent.parent / "maps" / "generated-example"
HELD_OUT_SEEDS = (2026, 2027)
SETS = {  # (seed, count, options): two kinds of set, small enough to make in a few seconds
    "default": WorldSpec(seed=11, count=3),
    "tight": WorldSpec(seed=12, count=2, size=(8.0, 5.0), min_passage=0.6, missing=2, pairs=4),
}
REACH_M = 0.02
LETHAL = PlanConfig(robot_radius=ROBOT_RADIUS_M, margin=0.03, start_snap_m=0.0, goal_snap_m=0.0)
EIGHT = np.ones((3, 3), dtype=bool)


@pytest.fixture(scope="module", params=sorted(SETS))
def generated(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> tuple[WorldSpec, Path]:
    spec = SETS[request.param]
    assert spec.seed not in HELD_OUT_SEEDS
    out = tmp_path_factory.mktemp(request.param)
    write_world_set(out, spec)
    return spec, out


def folders(out: Path) -> list[Path]:
    return sorted(p for p in out.iterdir() if p.is_dir())


def robot(radius: float) -> PlanConfig:
    return PlanConfig(robot_radius=radius, margin=0.0, start_snap_m=0.0, goal_snap_m=0.0)


def test_the_layout_and_the_index(generated: tuple[WorldSpec, Path]) -> None:
    spec, out = generated
    assert [p.name for p in folders(out)] == [f"{i:03d}" for i in range(spec.count)]
    for folder in folders(out):
        assert sorted(p.name for p in folder.iterdir()) == ["map.txt", "pairs.txt", "world.txt"]
    index = json.loads((out / "worlds.json").read_text())
    assert index["seed"] == spec.seed and index["count"] == spec.count
    assert index["size_m"] == list(spec.size) and index["min_passage_m"] == spec.min_passage
    assert index["missing"] == spec.missing and index["pairs_per_world"] == spec.pairs
    assert f"--seed {spec.seed}" in index["command"]
    assert [w["name"] for w in index["worlds"]] == [p.name for p in folders(out)]


def test_every_world_loads_here_and_in_the_course_simulator(generated: tuple[WorldSpec, Path]) -> None:
    spec, out = generated
    for folder in folders(out):
        for name in ("world.txt", "map.txt"):
            path = folder / name
            data = path.read_bytes()
            ours = parse_polygon_world(data.decode("utf-8"), str(path))
            theirs = course_read(data)
            assert len(theirs) == len(ours) >= 2
            for polygon_cm, polygon_m in zip(theirs, ours):
                np.testing.assert_allclose(np.array(polygon_cm) / 100.0, polygon_m, rtol=0, atol=1e-9)
            lines = data.decode("utf-8").split("\n")
            assert lines[-1] == "" and all(line.strip() and not line.startswith("//") for line in lines[:-1])
            assert all(len(line) < 549 for line in lines)
            wall, everything = ours[0], np.concatenate(ours)
            assert (everything.min(axis=0) >= wall.min(axis=0)).all()  # the outer wall comes first
            assert (everything.max(axis=0) <= wall.max(axis=0)).all()
            assert wall.max(axis=0) == pytest.approx(spec.size)
            load_world(path)
            load_sim_world(path)


def test_the_map_lacks_exactly_the_missing_obstacles(generated: tuple[WorldSpec, Path]) -> None:
    spec, out = generated
    index = json.loads((out / "worlds.json").read_text())
    for folder, entry in zip(folders(out), index["worlds"]):
        world = [p.tolist() for p in load_world(folder / "world.txt").polygons]
        given = [p.tolist() for p in load_world(folder / "map.txt").polygons]
        assert given[0] == world[0]
        missing = [line - 1 for line in (m["line"] for m in entry["missing"])]  # line 1 is the outer wall
        assert len(missing) == spec.missing == len(world) - len(given)
        assert given == [p for k, p in enumerate(world) if k not in missing]


def test_pairs_are_reachable_clear_and_apart(generated: tuple[WorldSpec, Path]) -> None:
    spec, out = generated
    for folder in folders(out):
        world = load_world(folder / "world.txt")
        truth = rasterise_world(list(world.polygons), REACH_M)
        pairs = parse_pairs(folder / "pairs.txt")
        assert len(pairs) == spec.pairs
        for pair in pairs:
            start = (pair.start.x, pair.start.y)
            assert start_problem(world, *start, 0.30) is None
            assert start_problem(world, *pair.goal, 0.25) is None
            assert math.dist(start, pair.goal) >= 2.0
            assert plan(truth, start, pair.goal, LETHAL).reached, (folder, pair)


def test_some_pairs_need_a_passage_as_narrow_as_asked(generated: tuple[WorldSpec, Path]) -> None:
    """A robot a little narrower than the passage does them; one 8 cm wider cannot."""
    spec, out = generated
    index = json.loads((out / "worlds.json").read_text())
    for folder, entry in zip(folders(out), index["worlds"]):
        truth = rasterise_world(list(load_world(folder / "world.txt").polygons), REACH_M)
        pairs = parse_pairs(folder / "pairs.txt")
        narrow = entry["narrow_pairs"]
        assert len(narrow) >= spec.narrow_pairs >= 1
        for number in narrow:
            pair = pairs[number - 1]
            ends = ((pair.start.x, pair.start.y), pair.goal)
            slim = PlanConfig(robot_radius=spec.min_passage / 2 - 0.03, margin=0.0, start_snap_m=0.05,
                              goal_snap_m=0.05)
            assert plan(truth, *ends, slim).reached
            wide = spec.min_passage / 2 + 0.04  # snapped to where it fits, but never across a wall
            snap = wide - 0.25 + 2 * REACH_M
            assert not plan(truth, *ends, PlanConfig(robot_radius=wide, margin=0.0, start_snap_m=snap,
                                                     goal_snap_m=snap)).reached


def test_no_passage_is_narrower_than_asked(generated: tuple[WorldSpec, Path]) -> None:
    """Where the robot can go at all, a robot 8 cm narrower than the passage asked for can go
    everywhere it fits: no open gap lies between the two widths."""
    spec, out = generated
    for folder in folders(out):
        truth = rasterise_world(list(load_world(folder / "world.txt").polygons), REACH_M)
        lethal, _ = ndimage.label(~inflate(truth, robot(ROBOT_RADIUS_M + 0.03)), EIGHT)
        snug, _ = ndimage.label(~inflate(truth, robot(spec.min_passage / 2 - 0.04)), EIGHT)
        for region in np.unique(lethal[lethal > 0]):
            parts = np.unique(snug[(lethal == region) & (snug > 0)])
            assert len(parts) <= 1, f"{folder}: a gap narrower than {spec.min_passage} m"


def test_a_seed_makes_the_same_arenas_whatever_the_count(tmp_path: Path) -> None:
    one, two = tmp_path / "one", tmp_path / "two"
    write_world_set(one, WorldSpec(seed=13, count=1))
    write_world_set(two, WorldSpec(seed=13, count=2))
    for name in ("world.txt", "map.txt", "pairs.txt"):
        assert (one / "000" / name).read_bytes() == (two / "000" / name).read_bytes()
    assert (two / "001" / "world.txt").read_bytes() != (two / "000" / "world.txt").read_bytes()
    again = generate_arena(WorldSpec(seed=13, count=2), 1)
    assert again.world_text() == (two / "001" / "world.txt").read_text()
    assert generate_arena(WorldSpec(seed=14), 0).world_text() != (one / "000" / "world.txt").read_text()


def test_the_example_set_is_what_the_generator_makes(tmp_path: Path) -> None:
    index = json.loads((EXAMPLE / "worlds.json").read_text())
    assert index["seed"] == 7 and index["count"] <= 3
    write_world_set(tmp_path, WorldSpec(seed=7, count=index["count"]))
    made = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file())
    assert made == sorted(p.relative_to(EXAMPLE) for p in EXAMPLE.rglob("*") if p.is_file())
    for name in made:
        assert (tmp_path / name).read_bytes() == (EXAMPLE / name).read_bytes(), name


@pytest.mark.parametrize(("options", "what"), [
    ({"count": 0}, "--count"), ({"size": (2.0, 7.0)}, "--size"), ({"size": (6.0, math.nan)}, "--size"),
    ({"min_passage": 0.40}, "--min-passage"), ({"missing": 9}, "--missing"), ({"pairs": 0}, "--pairs"),
])
def test_bad_options_name_themselves(options: dict[str, object], what: str) -> None:
    with pytest.raises(ValueError, match=f"^{what}: "):
        WorldSpec(seed=1, **options)  # type: ignore[arg-type]


def test_a_passage_is_never_narrower_than_asked() -> None:
    assert WorldSpec(seed=1, min_passage=0.5512).min_passage == 0.552
    assert WorldSpec(seed=1, min_passage=0.55).min_passage == 0.55
