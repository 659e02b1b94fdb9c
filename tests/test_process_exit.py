"""Every way a driving command ends leaves a stop as the last command on the wire, more than once.

The real `rmr-tui --robot 127.0.0.1` (in a pseudo-terminal, as Textual needs one) and the real
`rmr-tui run --robot 127.0.0.1` run against an independent fake bridge with a robot behind it
(tests/fake_bridge.py: it drives the commands it receives and streams feedback and scans).
Each test gets the robot moving, ends the process one way, and reads what the bridge received.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
import signal
import sys
import time
from collections.abc import AsyncIterator, Callable
from pathlib import Path
from typing import Any

import pytest

from tests.fake_bridge import BridgeRobot, FakeBridge
from tests.terminal import Terminal
from tests.udp_relay import Relay

TIMEOUT_S = 20.0
STOPS_AT_THE_END = 2  # "sent more than once"


async def until(predicate, timeout: float = TIMEOUT_S) -> None:  # type: ignore[no-untyped-def]
    async def poll() -> None:
        while not predicate():
            await asyncio.sleep(0.02)

    await asyncio.wait_for(poll(), timeout)


def robot_args(bridge: FakeBridge) -> list[str]:
    return ["--robot", "127.0.0.1", "--base-port", str(bridge.base_port), "--lidar-port", str(bridge.lidar_port),
            "--local-base-port", "0", "--local-lidar-port", "0"]


def moving(robot: BridgeRobot) -> bool:
    return any(speed != 0 for speed, _ in robot.base_controls())


def check_ends_with_stops(robot: BridgeRobot, mark: int, how: str) -> None:
    before, after = robot.base_controls(0)[:mark], robot.base_controls(mark)
    assert any(speed != 0 for speed, _ in before), "the robot was never driven"
    tail = 0
    for command in reversed(after):
        if command != (0, 0):
            break
        tail += 1
    assert tail >= STOPS_AT_THE_END, f"after {how} the last commands were {after[-6:]}"


@contextlib.asynccontextmanager
async def driving_console() -> AsyncIterator[tuple[BridgeRobot, Terminal, asyncio.subprocess.Process]]:
    """The console on a fake bridge, driving forward after a w: (robot, terminal, process)."""
    bridge = await FakeBridge.start()
    robot = BridgeRobot(bridge).start()
    try:
        async with Terminal(robot_args(bridge)) as terminal:
            process = terminal.process
            assert process is not None
            await until(lambda: bridge.peer["base"] is not None)
            await asyncio.sleep(1.0)  # the app mounts, feedback flows, the robot is identified
            terminal.type(b"w")
            await until(lambda: moving(robot))
            yield robot, terminal, process
    finally:
        robot.stop()
        bridge.close()


async def console_ending(ending: str) -> tuple[BridgeRobot, int, int]:
    """The console: drive forward with w, then end it by ``ending``; (robot, mark, exit code)."""
    async with driving_console() as (robot, terminal, process):
        await asyncio.sleep(0.2)
        mark = len(robot.base_controls())
        if ending == "q":
            terminal.type(b"q")
        elif ending == "ctrl-c":
            terminal.type(b"\x03")
        elif ending == "terminal closed":
            terminal.close_terminal()
        else:
            process.send_signal(getattr(signal, ending))
        code = await asyncio.wait_for(process.wait(), TIMEOUT_S)
        await asyncio.sleep(0.2)  # datagrams still in flight on loopback
        return robot, mark, code


CONSOLE_CODES = {"q": 0, "ctrl-c": 0, "SIGTERM": 143, "SIGHUP": 129, "SIGINT": 130, "SIGQUIT": 131}


@pytest.mark.parametrize("ending", ["q", "ctrl-c", "SIGTERM", "SIGHUP", "SIGINT", "SIGQUIT", "terminal closed"])
def test_every_ending_of_the_console_stops_the_robot(ending: str) -> None:
    robot, mark, code = asyncio.run(console_ending(ending))
    check_ends_with_stops(robot, mark, ending)
    if ending in CONSOLE_CODES:
        assert code == CONSOLE_CODES[ending]


async def run_ending(ending: str) -> tuple[BridgeRobot, int, int, bytes]:
    """`run --robot`: let it drive towards a goal 3 m ahead, then signal it."""
    bridge = await FakeBridge.start()
    robot = BridgeRobot(bridge).start()
    try:
        process = await asyncio.create_subprocess_exec(
            sys.executable, "-m", "rmr_tui", "run", "--goal", "2.3,0.5", *robot_args(bridge),
            stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.PIPE, start_new_session=True)
        try:
            await until(lambda: moving(robot))
            await asyncio.sleep(0.3)
            mark = len(robot.base_controls())
            process.send_signal(getattr(signal, ending))
            _, err = await asyncio.wait_for(process.communicate(), TIMEOUT_S)
        finally:
            if process.returncode is None:
                process.kill()
                await process.wait()
        await asyncio.sleep(0.2)
        assert process.returncode is not None
        return robot, mark, process.returncode, err
    finally:
        robot.stop()
        bridge.close()


@pytest.mark.parametrize("ending", ["SIGTERM", "SIGHUP", "SIGINT", "SIGQUIT", "SIGTSTP"])
def test_every_signal_to_run_on_a_robot_stops_it(ending: str) -> None:
    """Ctrl-Z (SIGTSTP) too: a suspended run would leave the robot driving unsupervised."""
    robot, mark, code, err = asyncio.run(run_ending(ending))
    check_ends_with_stops(robot, mark, ending)
    assert code == 128 + getattr(signal, ending)
    assert err.decode().strip().splitlines() == [
        f"rmr-tui: stopped by {ending}: the robot was sent a stop and seen to stand still"]


def _stopped(pid: int) -> bool:
    """Whether the process is stopped (state T), from /proc: SIGCONT sent before the console
    has suspended itself would be followed by its own stop, for good."""
    stat = Path(f"/proc/{pid}/stat").read_text()
    return stat.rsplit(")", 1)[1].split()[0] == "T"


def test_ctrl_z_stops_the_robot_before_the_console_suspends() -> None:
    async def body() -> tuple[int, float]:
        async with driving_console() as (robot, terminal, process):
            process.send_signal(signal.SIGTSTP)
            await until(lambda: _stopped(process.pid))  # a loaded machine may take a while
            await asyncio.sleep(1.0)
            suspended_at = time.monotonic()
            await asyncio.sleep(1.0)
            rolled = robot.travel_since(suspended_at)
            process.send_signal(signal.SIGCONT)
            await asyncio.sleep(1.0)
            terminal.type(b"q")
            code = await asyncio.wait_for(process.wait(), TIMEOUT_S)
        return code, rolled

    code, rolled = asyncio.run(body())
    assert rolled < 1.0, "the robot drove on while the console was suspended"
    assert code == 0


def test_a_new_console_stops_a_robot_left_driving() -> None:
    """After SIGKILL nothing could stop the robot; the next console's first datagram does."""
    async def body() -> list[tuple[int, int]]:
        bridge = await FakeBridge.start()
        robot = BridgeRobot(bridge).start()
        try:
            process = await asyncio.create_subprocess_exec(
                sys.executable, "-m", "rmr_tui", "run", "--goal", "2.3,0.5", *robot_args(bridge),
                stdout=asyncio.subprocess.DEVNULL, stderr=asyncio.subprocess.DEVNULL)
            await until(lambda: moving(robot))
            process.kill()  # SIGKILL: no stop can be sent
            await process.wait()
            left = robot.base_controls()
            assert left[-1][0] > 0, "the killed run should have left the robot driving"
            mark = len(left)
            again = await asyncio.create_subprocess_exec(
                sys.executable, "-m", "rmr_tui", "probe", *robot_args(bridge), "--seconds", "0.1",
                stdout=asyncio.subprocess.DEVNULL, stderr=asyncio.subprocess.DEVNULL)
            await again.wait()
            assert robot.base_controls(mark) == [], "probe must never send a base command"
            console = await asyncio.create_subprocess_exec(
                sys.executable, "-m", "rmr_tui", "run", "--goal", "0.5,0.5", "--connect-timeout", "2",
                *robot_args(bridge), stdout=asyncio.subprocess.DEVNULL, stderr=asyncio.subprocess.DEVNULL)
            await until(lambda: len(robot.base_controls()) > mark)
            first = robot.base_controls(mark)[0]
            await asyncio.wait_for(console.wait(), TIMEOUT_S)
            return [first]
        finally:
            robot.stop()
            bridge.close()

    assert asyncio.run(body()) == [(0, 0)]


@pytest.mark.skipif(not hasattr(os, "setsid"), reason="needs POSIX sessions")
def test_run_with_stdout_closed_still_stops_the_robot() -> None:
    """A pipe that is gone (the SSH client vanished) breaks only the report, not the stop."""
    async def body() -> tuple[BridgeRobot, int]:
        bridge = await FakeBridge.start()
        robot = BridgeRobot(bridge).start()
        read, write = os.pipe()
        try:
            os.close(read)  # whatever it prints will fail
            process = await asyncio.create_subprocess_exec(
                sys.executable, "-m", "rmr_tui", "run", "--goal", "2.3,0.5", "--timeout", "2", *robot_args(bridge),
                stdout=write, stderr=asyncio.subprocess.DEVNULL)
            os.close(write)
            await until(lambda: moving(robot))
            mark = len(robot.base_controls())
            await asyncio.wait_for(process.wait(), TIMEOUT_S)
            await asyncio.sleep(0.2)
            return robot, mark
        finally:
            robot.stop()
            bridge.close()

    robot, mark = asyncio.run(body())
    check_ends_with_stops(robot, mark, "a timeout with stdout closed")


async def through_a_blackout(command: list[str], end_during_outage: Callable[[Any], None] | None,
                             terminal: bool) -> tuple[BridgeRobot, float, int, bytes]:
    """The real program drives the robot through a relay that goes dark both ways for 1 s;
    ``end_during_outage`` (if any) ends the program in the dark. Returns the robot, when the
    link came back (monotonic), the exit code and stdout."""
    bridge = await FakeBridge.start()
    robot = BridgeRobot(bridge).start()
    relay = await Relay.start(bridge.base_port, bridge.lidar_port)
    args = ["--robot", "127.0.0.1", "--base-port", str(relay.front_ports["base"]),
            "--lidar-port", str(relay.front_ports["lidar"]), "--local-base-port", "0", "--local-lidar-port", "0"]
    try:
        if terminal:
            async with Terminal(args) as term:
                process = term.process
                assert process is not None
                await until(lambda: bridge.peer["base"] is not None)
                await asyncio.sleep(1.0)
                term.type(b"w")
                await until(lambda: moving(robot))
                relay.blackout(1.0)
                back = time.monotonic() + 1.0
                await asyncio.sleep(0.5)
                if end_during_outage is not None:
                    end_during_outage(term)
                code = await asyncio.wait_for(process.wait(), TIMEOUT_S)
                out = b""
        else:
            process = await asyncio.create_subprocess_exec(
                sys.executable, "-m", "rmr_tui", *command, *args, stdout=asyncio.subprocess.PIPE,
                stderr=asyncio.subprocess.DEVNULL)
            await until(lambda: moving(robot))
            await asyncio.sleep(0.5)
            relay.blackout(1.0)
            back = time.monotonic() + 1.0
            out, _ = await asyncio.wait_for(process.communicate(), TIMEOUT_S)
            code = process.returncode or 0
        await asyncio.sleep(1.0)  # the robot as the program left it
        return robot, back, code, out
    finally:
        robot.stop()
        relay.close()
        bridge.close()


def travel_after(robot: BridgeRobot, back: float) -> float:
    """How far the wheels rolled from 0.3 s after the link came back until now (mm)."""
    return robot.travel_since(back + 0.3)


def test_run_that_loses_the_link_stops_the_robot_when_it_returns() -> None:
    robot, back, code, out = asyncio.run(through_a_blackout(["run", "--goal", "2.3,0.5", "--json"], None, False))
    report = json.loads(out)
    assert code == 1 and report["reason"].startswith("navigation stopped: link lost")
    assert report["stop_confirmed"] is True
    assert travel_after(robot, back) < 2.0, "the robot drove on after the link came back"


def test_quitting_the_console_during_an_outage_stops_the_robot_when_the_link_returns() -> None:
    robot, back, code, _ = asyncio.run(through_a_blackout([], lambda term: term.type(b"q"), True))
    assert code == 0
    assert travel_after(robot, back) < 2.0, "the robot drove on after the link came back"
