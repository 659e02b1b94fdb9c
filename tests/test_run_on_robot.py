"""`run --robot` against a robot behind a fake bridge (tests/fake_bridge.py) over loopback UDP:
it waits for the link, gives up with one clear line when nothing answers, survives a lost
greeting and a first start with an empty kernel cache, and stops the robot when it crashes.
"""

from __future__ import annotations

import asyncio
import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from rmr_algos.odometry import Pose
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.navigation import Navigation
from rmr_tui.headless.errors import BrainFault, NoAnswer
from rmr_tui.headless.run import RunPlan, run_on_robot
from rmr_tui.wiring import UdpPorts
from tests.fake_bridge import BridgeRobot, FakeBridge
from tests.test_link_faults import sim_server
from tests.udp_relay import Relay, start_sim_process, stop_process

START = Pose(0.5, 0.5, 0.0)
PLAN = RunPlan(goals=((1.3, 0.5),), start=START, timeout_s=20.0, connect_timeout_s=3.0)
CONFIG = replace(BrainConfig(), start=START)


def ports_of(bridge: FakeBridge) -> UdpPorts:
    return UdpPorts(bridge.base_port, bridge.lidar_port, 0, 0)


def test_it_waits_for_a_robot_switched_on_late() -> None:
    async def body() -> tuple[bool, str]:
        bridge = await FakeBridge.start()
        robot = BridgeRobot(bridge)
        loop = asyncio.get_running_loop()
        loop.call_later(1.5, robot.start)  # the bridge hears us at once, the base wakes later
        try:
            report = await run_on_robot(PLAN, CONFIG, "127.0.0.1", ports_of(bridge))
            return report.reached, report.reason
        finally:
            robot.stop()
            bridge.close()

    reached, reason = asyncio.run(body())
    assert reached, reason


def test_no_answer_is_one_line_naming_the_silent_streams() -> None:
    async def body() -> str:
        bridge = await FakeBridge.start()  # a bridge with no robot behind it: silence
        try:
            with pytest.raises(NoAnswer) as caught:
                await run_on_robot(replace(PLAN, connect_timeout_s=1.0), CONFIG, "127.0.0.1", ports_of(bridge))
            stops = [parts for parts in bridge.commands() if (0x01, bytes(4)) in parts]
            assert len(stops) >= 3, "it hails with stops while it waits"
            return str(caught.value)
        finally:
            bridge.close()

    message = asyncio.run(body())
    assert message.startswith("no answer from 127.0.0.1:") and "(base) and 127.0.0.1:" in message
    assert "(lidar) within 1 s, listening on UDP " in message  # the ports it tried, both ways
    for hint in ("robot and its bridge are on", "127.0.0.1 is its address", "--base-port", "firewall",
                 "rmr-tui probe --robot 127.0.0.1"):
        assert hint in message, hint


def test_the_command_says_no_answer_and_exits_1() -> None:
    async def body() -> subprocess.CompletedProcess[str]:
        bridge = await FakeBridge.start()
        try:
            process = await asyncio.create_subprocess_exec(
                sys.executable, "-m", "rmr_tui", "run", "--goal", "1,1", "--robot", "127.0.0.1",
                "--base-port", str(bridge.base_port), "--lidar-port", str(bridge.lidar_port),
                "--local-base-port", "0", "--local-lidar-port", "0", "--connect-timeout", "1",
                stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.PIPE)
            out, err = await asyncio.wait_for(process.communicate(), 30)
            return subprocess.CompletedProcess([], process.returncode or 0, out.decode(), err.decode())
        finally:
            bridge.close()

    done = asyncio.run(body())
    assert done.returncode == 1 and done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rmr-tui: no answer from 127.0.0.1:"), done.stderr


def test_a_lost_greeting_is_made_good() -> None:
    """Both ways dark for the first 0.6 s: the greeting and the first hails are lost."""
    async def body() -> tuple[bool, str]:
        server, serving = await sim_server()
        relay = await Relay.start(*server.ports)
        relay.blackout(0.6)
        try:
            ports = UdpPorts(relay.front_ports["base"], relay.front_ports["lidar"], 0, 0)
            report = await run_on_robot(PLAN, CONFIG, "127.0.0.1", ports)
            return report.reached, report.reason
        finally:
            relay.close()
            serving.cancel()
            server.close()

    reached, reason = asyncio.run(body())
    assert reached, reason


def test_a_crash_while_driving_stops_the_robot(monkeypatch: pytest.MonkeyPatch) -> None:
    """An uncaught error in the brain ends the run, and the robot's last commands are stops."""
    real_step = Navigation.step
    calls = {"n": 0}

    def failing_step(self, *args):  # type: ignore[no-untyped-def]
        calls["n"] += 1
        if calls["n"] > 50:  # one second into the drive
            raise RuntimeError("a bug in the navigator")
        return real_step(self, *args)

    monkeypatch.setattr(Navigation, "step", failing_step)

    async def body() -> list[tuple[int, int]]:
        bridge = await FakeBridge.start()
        robot = BridgeRobot(bridge).start()
        try:
            with pytest.raises(BrainFault, match="RuntimeError: a bug in the navigator; stops were sent"):
                await run_on_robot(replace(PLAN, goals=((2.5, 0.5),)), CONFIG, "127.0.0.1", ports_of(bridge))
            await asyncio.sleep(0.1)
            return robot.base_controls()
        finally:
            robot.stop()
            bridge.close()

    controls = asyncio.run(body())
    assert any(speed > 0 for speed, _ in controls)
    assert controls[-2:] == [(0, 0), (0, 0)]


def test_the_first_start_after_install_reports_no_link_loss(tmp_path: Path) -> None:
    """An empty kernel cache compiles for seconds, before the link opens, not while driving."""
    async def body() -> tuple[int, dict[str, object]]:
        process, base, lidar = await start_sim_process()
        try:
            env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
            run = await asyncio.create_subprocess_exec(
                sys.executable, "-m", "rmr_tui", "run", "--goal", "2.3,0.6", "--robot", "127.0.0.1",
                "--base-port", str(base), "--lidar-port", str(lidar), "--local-base-port", "0",
                "--local-lidar-port", "0", "--json", stdout=asyncio.subprocess.PIPE, env=env)
            out, _ = await asyncio.wait_for(run.communicate(), 90)
            return run.returncode or 0, json.loads(out)
        finally:
            await stop_process(process)

    code, report = asyncio.run(body())
    assert (tmp_path / "numba-cache").exists(), "the kernels were not compiled into the empty cache"
    assert code == 0 and report["reached"], report
    assert "link lost" not in report["reason"]
