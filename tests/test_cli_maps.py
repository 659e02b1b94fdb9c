"""`rmr-tui map convert|show`, `rmr-tui plan` and `rmr-tui run` through the real command."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rmr_algos.grid import OCCUPIED
from rmr_algos.mapio import load_map
from rmr_algos.planning import path_clear
from rmr_tui.cli import run
from sims.world import DEFAULT_WORLD

ARENA = str(DEFAULT_WORLD)
BRAILLE = range(0x2800, 0x2900)


def test_convert_a_world_to_map_server_and_back_to_a_seed_map(tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    yaml_path = tmp_path / "arena.yaml"
    assert run(["map", "convert", ARENA, str(yaml_path), "--resolution", "0.05"]) == 0
    assert (tmp_path / "arena.pgm").exists() and "122 x 143 cells" in capsys.readouterr().out
    seed_path = tmp_path / "arena-seed.txt"
    assert run(["map", "convert", str(yaml_path), str(seed_path)]) == 0
    back = load_map(seed_path)
    original = load_map(yaml_path)
    assert (back.states() == OCCUPIED).sum() == (original.states() == OCCUPIED).sum()


def test_convert_to_an_unknown_extension_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["map", "convert", ARENA, str(tmp_path / "arena.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ".yaml" in err[0]
    assert not (tmp_path / "arena.png").exists()


def test_convert_never_overwrites_its_source_and_asks_before_another_file(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`map convert maps/arena.txt maps/arena.txt` once replaced the shipped world with a seed
    map; a pair's other half (.pgm beside the .yaml read) is the source too."""
    world = tmp_path / "arena.txt"
    world.write_bytes(Path(ARENA).read_bytes())
    assert run(["map", "convert", str(world), str(world)]) == 2
    assert "would overwrite the map it reads" in capsys.readouterr().err
    assert world.read_bytes() == Path(ARENA).read_bytes()
    pair = tmp_path / "arena.yaml"
    assert run(["map", "convert", str(world), str(pair)]) == 0
    assert run(["map", "convert", str(pair), str(tmp_path / "arena.pgm"), "--force"]) == 2  # its own image
    capsys.readouterr()
    seed = tmp_path / "seed.txt"
    seed.write_text("keep me\n")
    assert run(["map", "convert", str(world), str(seed)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--force" in err[0] and seed.read_text() == "keep me\n"
    assert run(["map", "convert", str(world), str(seed), "--force"]) == 0
    assert seed.read_text() != "keep me\n"


def test_show_prints_a_braille_picture_that_fits(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["map", "show", ARENA, "--width", "60"]) == 0
    header, *picture, legend = capsys.readouterr().out.splitlines()
    assert "122 x 143 cells of 0.05 m" in header and "wall" in legend
    assert 20 <= len(picture) <= 60
    assert max(len(line) for line in picture) <= 60
    assert sum(ord(ch) in BRAILLE and ch != "\u2800" for line in picture for ch in line) > 300


def test_plan_json_has_every_field_and_a_path_that_avoids_walls(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["plan", "--map", ARENA, "--start", "0.5,0.5", "--goal", "5.5,6.5", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result) >= {"reached", "length_m", "waypoints", "plan_ms", "grid", "resolution_m", "planner"}
    assert result["reached"] and result["planner"] == "astar"
    assert result["waypoints"][0] == [0.5, 0.5] and result["waypoints"][-1] == [5.5, 6.5]
    straight = ((5.5 - 0.5) ** 2 + (6.5 - 0.5) ** 2) ** 0.5
    assert result["length_m"] > straight + 0.2  # the arena's walls are in the way
    assert path_clear(load_map(ARENA), result["waypoints"])
    assert result["plan_ms"] < 100  # the search alone: the kernels are compiled before timing
    assert result["grid"] == [143, 122] and result["resolution_m"] == 0.05


def test_plan_floodfill_and_an_unreachable_goal(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["plan", "--map", ARENA, "--start", "0.5,0.5", "--goal", "5.5,6.5", "--planner", "floodfill"]) == 0
    assert "floodfill" in capsys.readouterr().out
    assert run(["plan", "--map", ARENA, "--start", "0.5,0.5", "--goal", "9,9", "--json"]) == 1
    result = json.loads(capsys.readouterr().out)
    assert result["reached"] is False and result["waypoints"] == [] and result["reason"]


def test_run_reaches_a_goal_in_virtual_time(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["run", "--goal", "2.0,1.5", "--map", ARENA, "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["reached"] and report["collisions"] == 0
    assert report["error_m"] < 0.02 and report["estimate_error_m"] < 0.02
    assert 2.0 < report["time_s"] < 15.0
    assert set(report) >= {"reached", "time_s", "final_pose", "true_pose", "error_m", "path_length_m",
                           "collisions", "replans"}


def test_run_to_an_unreachable_goal_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["run", "--goal", "9,9", "--map", ARENA, "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert not report["reached"] and "no path" in report["reason"]


def test_tour_builds_and_saves_a_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    saved = tmp_path / "tour.yaml"
    assert run(["run", "--tour", "2.0,0.6", "2.0,2.0", "--save-map", str(saved), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["reached"] and report["map_saved"]
    grid = load_map(saved)
    assert (grid.states() == OCCUPIED).sum() > 100  # walls seen on the way


def test_tour_reports_the_files_it_really_wrote(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    saved = tmp_path / "tour.yml"
    assert run(["run", "--tour", "1.5,0.5", "1.5,1.0", "--save-map", str(saved), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert sorted(report["map_saved"]) == sorted([str(tmp_path / "tour.pgm"), str(saved)])
    assert all(Path(p).exists() for p in report["map_saved"])


@pytest.mark.parametrize(("target", "why"), [
    ("map.bmp", "cannot save a map as '.bmp'"),
    ("no-such-dir/map.txt", "no directory"),
])
def test_a_save_map_that_cannot_work_is_refused_before_the_run(tmp_path: Path, target: str, why: str,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["run", "--goal", "1.5,0.5", "--save-map", str(tmp_path / target), "--json"]) == 2
    captured = capsys.readouterr()
    assert why in captured.err and captured.out == ""  # no run, no report


def test_a_map_save_that_fails_after_the_run_exits_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The goal was reached but the map the run was for is not on disk: not a success."""
    taken = tmp_path / "map.txt"
    taken.mkdir()  # a directory where the file should go: the rename fails
    assert run(["run", "--tour", "1.5,0.5", "1.5,1.0", "--save-map", str(taken), "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["reached"] and not report["map_saved"] and "map.txt" in report["map_not_saved"]


@pytest.mark.parametrize(("args", "why"), [
    (["--goal", "1e308,1"], "X,Y are metres"),
    (["--goal", "1,1", "--start", "0.5,0.5,1e300"], "the heading is in degrees"),
])
def test_numbers_no_map_can_hold_are_bad_input(args: list[str], why: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["run", *args]) == 2
    assert why in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["sim", "--seed", "-1"],
    ["run", "--sim", "--goal", "1,1", "--seed", "-1"],
    ["trials", "--random", "2", "--pair-seed", "-1"],
    ["--seed", "-1"],
])
def test_a_negative_seed_is_one_line(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    """It was a numpy traceback and exit 1."""
    assert run(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--" in err[0] and "seed" in err[0], err
