"""What `rmr-tui run` says and refuses: a goal the planner moved is reported as moved, a
--save-map that cannot work stops it before it drives, simulator-only options with --robot
are one line, and the live progress line appears on a terminal only."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rmr_tui.cli import run
from rmr_tui.headless import run as headless_run
from tests.pty_run import on_pipes, on_terminal, screen_lines

GOAL_TOLERANCE_M = 0.02  # the regulator's: what the README promises by the estimate


def report_of(argv: list[str], capsys: pytest.CaptureFixture[str]) -> dict:
    assert run(["run", *argv, "--json"]) == 0, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


def test_a_goal_where_the_robot_fits_is_reached_there(capsys: pytest.CaptureFixture[str]) -> None:
    """5.5,6.5 lies inside the safety margin, but the robot fits: the plan ends with a
    straight approach to the goal itself, and the report may say `reached (5.50, 6.50)`."""
    report = report_of(["--goal", "5.5,6.5"], capsys)
    assert report["reason"] == "reached (5.50, 6.50)" and "goal_moved_to" not in report
    assert report["estimate_error_m"] < GOAL_TOLERANCE_M


def test_a_goal_too_near_a_wall_is_reported_as_moved(capsys: pytest.CaptureFixture[str]) -> None:
    """15 cm from the top wall the robot (17.5 cm radius) cannot stand: the plan ends at the
    nearest free cell, and the report says so instead of `reached (5.50, 6.85)`."""
    report = report_of(["--goal", "5.5,6.85"], capsys)
    moved = report["goal_moved_to"]
    assert report["reached"] and "reached (5.50, 6.85)" not in report["reason"]
    assert "closer to a wall than the robot fits" in report["reason"]
    assert 0.03 < ((moved[0] - 5.5) ** 2 + (moved[1] - 6.85) ** 2) ** 0.5 < 0.15
    pose = report["final_pose"]
    assert ((pose[0] - moved[0]) ** 2 + (pose[1] - moved[1]) ** 2) ** 0.5 < GOAL_TOLERANCE_M  # it got there


def test_the_text_report_says_moved_too(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["run", "--goal", "5.5,6.85"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("reached: reached (") and "the goal (5.50, 6.85) is closer to a wall" in first


@pytest.mark.parametrize("target", ["/no/such/dir/x.yaml", "x.png", "DIR"])
def test_a_save_map_that_cannot_work_stops_before_driving(target: str, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str],
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    def no_run(*_: object, **__: object) -> None:
        raise AssertionError("the run started")

    monkeypatch.setattr(headless_run, "run_simulated", no_run)
    path = str(tmp_path) if target == "DIR" else target if target.startswith("/") else str(tmp_path / target)
    assert run(["run", "--goal", "1.5,0.5", "--save-map", path]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert captured.out == "" and len(err) == 1 and "cannot save a map" in err[0], err


@pytest.mark.parametrize("extra, named", [
    (["--world", "maps/arena.txt"], "--world"),
    (["--noise", "heavy", "--seed", "3"], "--noise, --seed"),
    (["--sim-like", "course"], "--sim-like"),
    (["--realtime"], "--realtime"),
])
def test_simulator_options_with_a_robot_are_one_line(extra: list[str], named: str,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    """They were ignored in silence; now nothing is sent to the robot at all."""
    assert run(["run", "--goal", "1,1", "--robot", "127.0.0.1", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"rmr-tui: {named}: only for the built-in simulator"), err


def test_the_console_refuses_them_too(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(["--robot", "127.0.0.1", "--noise", "default"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--noise: only for the built-in simulator" in err[0], err


def test_progress_shows_on_a_terminal() -> None:
    ran = on_terminal(["run", "--goal", "2.5,1.5"])
    assert ran.code == 0, ran.output
    assert "m to the goal, " in ran.output and "following " in ran.output
    assert "\r\x1b[K" in ran.output  # cleared before the report
    lines = [line for line in screen_lines(ran.output) if line.strip()]
    assert lines[0].startswith("reached: "), lines  # the report starts on a clean line


def test_no_progress_in_a_pipe() -> None:
    done = on_pipes(["run", "--goal", "2.5,1.5", "--json"])
    assert done.returncode == 0 and done.stderr == ""
    assert json.loads(done.stdout)["reached"]


def test_the_console_says_a_moved_goal_as_run_does() -> None:
    """The brain's own outcome (the console's status line and log) names where the robot went
    when the goal lay closer to a wall than it fits, not "reached (5.50, 6.85)"."""
    from rmr_tui.wiring import simulated_system

    system = simulated_system()
    system.session.start()
    system.step_virtual(1.0)
    assert system.session.go_to(5.5, 6.85).accepted
    for _ in range(90):
        system.step_virtual(1.0)
        last = system.session.snapshot().nav.last
        if last is not None:
            break
    assert last is not None and last.reached, last
    assert last.reason.startswith("reached (") and "the goal (5.50, 6.85) is closer to a wall" in last.reason
    assert "the goal (5.50, 6.85) is closer to a wall" in " ".join(system.session.snapshot().events)
