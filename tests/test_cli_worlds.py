"""`rmr-tui world generate`: a set in a directory, and one line with exit code 2 for a mistake."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rmr_tui.cli import EXIT_BAD_INPUT, run
from rmr_tui.headless.trials import parse_pairs
from sims.world import load_world


def test_generate_writes_a_set(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "set"
    argv = ["world", "generate", str(out), "--count", "2", "--seed", "31", "--size", "7,6", "--min-passage", "0.6",
            "--missing", "2", "--pairs", "3"]
    assert run(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("000: ") and lines[1].startswith("001: ") and lines[-1].startswith("wrote 2 arenas")
    index = json.loads((out / "worlds.json").read_text())
    assert (index["seed"], index["count"], index["size_m"], index["min_passage_m"], index["missing"]) == (
        31, 2, [7.0, 6.0], 0.6, 2)
    for name in ("000", "001"):
        world, given = load_world(out / name / "world.txt"), load_world(out / name / "map.txt")
        assert world.bounds() == pytest.approx((0.0, 0.0, 7.0, 6.0))
        assert len(world.polygons) - len(given.polygons) == 2
        assert len(parse_pairs(out / name / "pairs.txt")) == 3
    again = tmp_path / "again"
    assert run([*argv[:2], str(again), *argv[3:]]) == 0
    assert (again / "001" / "pairs.txt").read_bytes() == (out / "001" / "pairs.txt").read_bytes()


@pytest.mark.parametrize("options", [
    ["--count", "0", "--seed", "1"],
    ["--count", "1"],
    ["--count", "1", "--seed", "1", "--size", "6"],
    ["--count", "1", "--seed", "1", "--size", "6,x"],
    ["--count", "1", "--seed", "1", "--size", "2,7"],
    ["--count", "1", "--seed", "1", "--size", "6,inf"],
    ["--count", "1", "--seed", "1", "--min-passage", "0.3"],
    ["--count", "1", "--seed", "1", "--missing", "-1"],
    ["--count", "1", "--seed", "1", "--pairs", "0"],
    ["--count", "1", "--seed", "1", "--colour", "red"],
    ["--count", "1", "--seed", "-3"],
])
def test_bad_options_are_one_line(tmp_path: Path, options: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["world", "generate", str(tmp_path / "out"), *options]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("rmr-tui: "), err
    assert not (tmp_path / "out").exists()


def test_a_directory_in_use_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "old.txt").write_text("a set of someone else's\n")
    assert run(["world", "generate", str(tmp_path), "--count", "1", "--seed", "1"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not an empty directory" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.txt"]
