"""One rule for where the robot starts, with or without a map: its pose is --start
(default 0.5,0.5,0) in the map's frame, for the console on the simulator, the console on
--robot and `run --robot` alike, so a goal means the same place in all three."""

from __future__ import annotations

from collections.abc import Awaitable, Callable
from typing import Any

import pytest

from rmr_algos.odometry import Pose
from rmr_tui.cli import console, run
from rmr_tui.headless import run as headless_run

DEFAULT = Pose(0.5, 0.5, 0.0)
LOCAL_PORTS = ["--local-base-port", "0", "--local-lidar-port", "0"]


def console_start(argv: list[str], monkeypatch: pytest.MonkeyPatch) -> Pose:
    """The pose the console's session starts with (the TUI itself is not started)."""
    seen: list[Pose] = []

    async def no_tui(build: Callable[[], Awaitable[Any]], label: str, keys: dict[str, str], *_: Any, **__: Any) -> int:
        system = await build()
        seen.append(system.session.snapshot().pose)
        system.transport.close()
        return 0

    monkeypatch.setattr(console, "_run_tui", no_tui)
    assert run(argv) == 0
    return seen[0]


def run_robot_start(argv: list[str], monkeypatch: pytest.MonkeyPatch) -> Pose:
    """The start pose `run --robot` hands the brain (nothing is sent)."""
    seen: list[Pose] = []

    async def no_robot(plan: Any, config: Any, *_: Any) -> Any:
        seen.append(config.start)
        raise headless_run.NoAnswer("not here")

    monkeypatch.setattr(headless_run, "run_on_robot", no_robot)
    assert run(["run", "--goal", "1,1", "--robot", "127.0.0.1", *argv]) == 1
    return seen[0]


def test_without_a_map_every_face_starts_at_the_default(monkeypatch: pytest.MonkeyPatch) -> None:
    assert console_start([], monkeypatch) == DEFAULT
    assert console_start(["--robot", "127.0.0.1", *LOCAL_PORTS], monkeypatch) == DEFAULT
    assert run_robot_start([], monkeypatch) == DEFAULT


def test_a_given_start_is_the_same_everywhere(monkeypatch: pytest.MonkeyPatch) -> None:
    start = ["--start", "1,1,90"]
    wanted = console_start([*start], monkeypatch)
    assert (wanted.x, wanted.y) == (1.0, 1.0) and wanted.theta == pytest.approx(1.5707963)
    assert console_start(["--robot", "127.0.0.1", *start, *LOCAL_PORTS], monkeypatch) == wanted
    assert run_robot_start(start, monkeypatch) == wanted
