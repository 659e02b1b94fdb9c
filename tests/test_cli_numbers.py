"""Numbers refused at the edge: huge or non-finite values are one line and exit 2, with no
overflow warning (as a subprocess, so a warning on stderr would show); `plan --start` takes
X,Y,DEG as `run` and the pairs file do."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rmr_tui.cli import run
from tests.pty_run import on_pipes

ARENA = str(Path(__file__).resolve().parents[1] / "maps" / "arena.txt")


@pytest.mark.parametrize("argv, words", [
    (["run", "--goal", "1e308,1"], "--goal: X,Y are metres"),
    (["run", "--goal", "1,1", "--start", "nan,1"], "--start: expected X,Y,DEG"),
    (["run", "--goal", "1,1", "--max-speed", "inf"], "'--max-speed'"),
    (["run", "--goal", "1,1", "--timeout", "nan"], "'--timeout'"),
    (["run", "--goal", "1,1", "--start", "0.5,0.5,inf"], "--start"),
    (["plan", "--map", ARENA, "--start", "0.5,0.5", "--goal", "1e308,1"], "--goal: X,Y are metres"),
    (["plan", "--map", ARENA, "--start", "0.5,0.5,1e300", "--goal", "1,1"], "the heading is in degrees"),
    (["--start", "1e308,1"], "--start: X,Y are metres"),
    (["trials", "--random", "1", "--max-speed", "inf"], "'--max-speed'"),
])
def test_absurd_numbers_are_one_line_without_warnings(argv: list[str], words: str) -> None:
    done = on_pipes(argv, env={"PYTHONWARNINGS": "always"})
    err = done.stderr.strip().splitlines()
    assert done.returncode == 2 and done.stdout == "", done
    assert len(err) == 1 and words in err[0] and "Warning" not in err[0], err


@pytest.mark.parametrize("line, words", [
    ("0.5,0.5 1e308,1", "X,Y are metres"),
    ("0.5,0.5,1e300 1,1", "the heading is in degrees"),
])
def test_absurd_numbers_in_a_pairs_file_name_the_line(line: str, words: str, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    """1e308 was printed back as a 300-digit number."""
    pairs = tmp_path / "pairs.txt"
    pairs.write_text(f"0.5,0.5 1.5,1\n{line}\n")
    assert run(["trials", "--pairs", str(pairs)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{pairs}:2: {words}" in err[0] and len(err[0]) < 200, err


def test_plan_takes_a_start_with_a_heading(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["plan", "--map", ARENA, "--start", "0.5,0.5,90", "--goal", "2,1", "--json"]) == 0
    with_heading = json.loads(capsys.readouterr().out)
    assert run(["plan", "--map", ARENA, "--start", "0.5,0.5", "--goal", "2,1", "--json"]) == 0
    without = json.loads(capsys.readouterr().out)
    assert with_heading["reached"] and with_heading["waypoints"] == without["waypoints"]
