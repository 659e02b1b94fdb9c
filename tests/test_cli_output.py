"""What the headless commands print, as a person's terminal or a pipe receives it: without
UTF-8 an ASCII rendering (never a UnicodeEncodeError), the trials table readable at 80
columns, `map show` within the window and with a legend, `sim`'s status line on a terminal
only, whole `--help` summaries and a `--version`."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from rmr_tui import __version__
from rmr_tui.cli import run
from tests.pty_run import on_pipes, on_terminal, screen_lines

MAPS = Path(__file__).resolve().parents[1] / "maps"
ARENA = str(MAPS / "arena.txt")
ROOMS = str(MAPS / "worlds" / "door-open.txt")
NO_UTF8 = {"PYTHONIOENCODING": "ascii", "LANG": "C", "LC_ALL": "C"}
BRAILLE = range(0x2800, 0x2900)


def pairs_file(tmp_path: Path) -> str:
    pairs = tmp_path / "pairs.txt"
    pairs.write_text("0.6,1.5,-90 3.4,1.5\n3.4,0.6,90 0.6,2.4\n")
    return str(pairs)


def trials_args(tmp_path: Path) -> list[str]:
    return ["trials", "--world", ROOMS, "--pairs", pairs_file(tmp_path), "--seeds", "1", "--workers", "1",
            "--noise", "none"]


def test_map_show_without_utf8_draws_in_ascii() -> None:
    done = on_pipes(["map", "show", ARENA, "--width", "40"], env=NO_UTF8)
    assert done.returncode == 0 and "UnicodeEncodeError" not in done.stderr, done.stderr
    header, *picture, legend = done.stdout.splitlines()
    assert "122 x 143 cells" in header and legend.startswith("# wall, . free")
    assert done.stdout.isascii() and 10 <= len(picture) <= 60
    assert picture[0].strip("#") == "" and sum(line.count(".") for line in picture) > 200
    assert max(len(line) for line in picture) <= 40


def test_trials_without_utf8_print_an_ascii_table(tmp_path: Path) -> None:
    done = on_pipes(trials_args(tmp_path), env=NO_UTF8)
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    assert done.stdout.isascii() and "0.6,1.5,-90 -> 3.4,1.5" in done.stdout and "reached 2/2" in done.stdout


def test_text_beyond_the_encoding_is_one_line_and_exit_2(tmp_path: Path) -> None:
    """A file name the output cannot carry: one line that says what to set, not a traceback."""
    named = tmp_path / "ar\u00e8ne.txt"
    named.write_text(Path(ARENA).read_text())
    done = on_pipes(["map", "show", str(named)], env=NO_UTF8)
    err = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(err) == 1 and err[0].isascii(), done.stderr
    assert "encoding (ascii) cannot show" in err[0] and "PYTHONIOENCODING=utf-8" in err[0]


def test_the_trials_table_is_readable_at_80_columns(tmp_path: Path) -> None:
    ran = on_terminal(trials_args(tmp_path), columns=80)
    assert ran.code == 0, ran.output
    lines = screen_lines(ran.output)
    assert max(len(line) for line in lines) <= 80
    text = "\n".join(lines)
    assert "\u2026" not in text  # nothing cut to an ellipsis
    for word in ("pair", "path", "bound", "ok", "runs", "time s", "err cm", "median", "worst", "bumps"):
        assert re.search(rf"(^|\s){re.escape(word)}(\s|$)", text, re.M), word
    assert re.search(r"\s1/1\s", text)  # the success column shows its value
    assert "0.6,1.5,-90 \u2192" in text and "3.4,1.5" in text


def test_the_trials_table_in_a_file_keeps_each_pair_on_a_line(tmp_path: Path) -> None:
    done = on_pipes(trials_args(tmp_path))
    assert done.returncode == 0, done.stderr
    assert "0.6,1.5,-90 \u2192 3.4,1.5" in done.stdout
    assert max(len(line) for line in done.stdout.splitlines()) <= 120  # TABLE_WIDTH


def test_map_show_fits_the_window_and_has_a_legend() -> None:
    ran = on_terminal(["map", "show", ARENA], columns=100, lines=24)
    assert ran.code == 0, ran.output
    lines = [line for line in screen_lines(ran.output) if line]
    picture = [line for line in lines if any(ord(ch) in BRAILLE for ch in line) and "wall" not in line]
    assert len(lines) <= 24 - 1 and len(picture) >= 10  # header, picture, legend and the next prompt
    assert "wall" in lines[-1] and "unknown" in lines[-1] and "free" in lines[-1]


def test_map_show_height_option(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["map", "show", ARENA, "--height", "12"]) == 0
    header, *picture, legend = capsys.readouterr().out.splitlines()
    assert len(picture) <= 12 and "wall" in legend


def test_sim_shows_its_clients_and_the_pose_on_a_terminal() -> None:
    ran = on_terminal(["sim", "--robot-port", "0", "--lidar-port", "0"], seconds=3.5)
    assert "clients: base none yet, lidar none yet | robot 0.50, 0.50 m, 0 deg" in ran.output, ran.output


def test_sim_prints_only_its_listening_line_in_a_pipe() -> None:
    done = on_pipes(["sim", "--robot-port", "0", "--lidar-port", "0"], seconds=3.5)
    assert done.stdout.count("\n") == 1 and "listening on 127.0.0.1:" in done.stdout, done.stdout
    assert "clients" not in done.stdout and "\r" not in done.stdout


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["--version"]) == 0
    assert capsys.readouterr().out == f"rmr-tui {__version__}\n"


@pytest.mark.parametrize("command", [[], ["map"], ["world"]])
def test_help_summaries_are_whole_at_80_columns(command: list[str]) -> None:
    done = on_pipes([*command, "--help"], env={"COLUMNS": "80"})
    assert done.returncode == 0
    commands = done.stdout.split("Commands:", 1)[1].strip().splitlines()
    assert commands and not any(line.rstrip().endswith("...") for line in commands), commands


@pytest.mark.parametrize("command", [[], ["run"], ["trials"], ["plan"], ["sim"], ["map", "show"], ["map", "export"]])
def test_help_breaks_no_word_at_a_hyphen(command: list[str]) -> None:
    done = on_pipes([*command, "--help"], env={"COLUMNS": "80"})
    assert done.returncode == 0
    assert not re.search(r"[a-z]-\n", done.stdout), done.stdout
