"""`rmr-tui trials`: many virtual-time runs in parallel worker processes, summarised."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rmr_tui.cli import run

MAPS = Path(__file__).resolve().parents[1] / "maps"
ROOMS = str(MAPS / "worlds" / "door-open.txt")


def test_trials_on_a_small_world_in_two_processes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pairs = tmp_path / "pairs.txt"
    pairs.write_text("# two tasks through the door\n0.6,1.5,0 3.4,1.5\n3.4,0.6,90 0.6,2.4  # back again\n")
    code = run(["trials", "--world", ROOMS, "--map", ROOMS, "--pairs", str(pairs), "--seeds", "2",
                "--noise", "default", "--workers", "2", "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    summary = out["summary"]
    assert summary["runs"] == 4 and summary["reached"] == 4 and summary["success_rate"] == 1.0
    assert summary["error_median_m"] < 0.03 and summary["collisions"] == 0
    assert 1.0 < summary["time_ratio_median"] < 2.0  # slower than the bound, but not much
    assert [p["runs"] for p in out["pairs"]] == [2, 2]
    assert all(p["shortest_m"] > 2.5 for p in out["pairs"])  # round through the door, not through the wall
    assert {(r["pair"], r["seed"]) for r in out["runs"]} == {(0, 0), (0, 1), (1, 0), (1, 1)}
    seeds = [r for r in out["runs"] if r["pair"] == 0]
    assert seeds[0]["true_pose"] != seeds[1]["true_pose"]  # the seed changes the noise


def test_random_pairs_are_drawn_on_the_floor_and_reproducible(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["trials", "--world", ROOMS, "--random", "2", "--seeds", "1", "--noise", "none", "--workers", "1", "--json"]
    assert run(argv) == 0
    first = json.loads(capsys.readouterr().out)
    assert run(argv) == 0
    second = json.loads(capsys.readouterr().out)
    assert [p["pair"] for p in first["pairs"]] == [p["pair"] for p in second["pairs"]]
    assert first["runs"] == second["runs"]  # virtual time: the same runs, to the digit


@pytest.mark.parametrize("argv, words", [
    (["trials", "--random", "2", "--pairs", "x.txt"], "one of them"),
    (["trials"], "one of them"),
])
def test_trials_bad_input(argv: list[str], words: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert run(argv) == 2
    assert words in capsys.readouterr().err


def test_a_bad_pairs_line_names_the_file_and_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pairs = tmp_path / "pairs.txt"
    pairs.write_text("0.6,1.5 3.4,1.5\n0.6,1.5 nowhere\n")
    assert run(["trials", "--world", ROOMS, "--pairs", str(pairs)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{pairs}:2" in err[0]


@pytest.mark.parametrize("goal, why", [("1.0,-2.0", "outside"), ("99,99", "outside"), ("2.01,0.3", "inside")])
def test_a_goal_off_the_floor_is_bad_input_not_a_failed_trial(tmp_path: Path, goal: str, why: str,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    """Such pairs were run, printed 0/2 and exited 0."""
    pairs = tmp_path / "pairs.txt"
    pairs.write_text(f"0.6,0.6,0 1.5,1.0\n0.6,0.6,0 {goal}\n")
    assert run(["trials", "--world", ROOMS, "--pairs", str(pairs), "--seeds", "1", "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pair 2: the goal" in err[0] and why in err[0], err
