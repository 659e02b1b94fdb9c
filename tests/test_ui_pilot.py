"""The real app on the real session and simulator, driven by keys through Textual's Pilot.

Virtual time is stepped by the test between key presses (runner=None), so every assertion is
about session state after a known amount of simulated time, never about sleeps.
"""

from __future__ import annotations

import asyncio
import os
import signal

import pytest

from rmr_algos.odometry import Pose
from rmr_tui.link.kobuki import STOP, BaseControl, decode_commands
from rmr_tui.ui.app import RmrApp
from rmr_tui.ui.lidar_view import DEFAULT_RANGE_M, LidarView
from rmr_tui.ui.map_view import MapView
from rmr_tui.ui.panels import LinkPanel, PosePanel, StatusLine, TelemetryPanel, battery_percent
from rmr_tui.wiring import System, simulated_system

SIZE = (80, 24)
# Start 12.5 cm short of the wall at x = 3 m (robot radius 0.175 m): a bump comes soon.
NEAR_WALL = Pose(2.7, 0.5, 0.0)


class Recorder:
    """Keeps every base command datagram the simulator receives, decoded."""

    def __init__(self, system: System) -> None:
        self.commands: list = []
        sim = system.sim
        receive = sim.receive_base

        def recording(data: bytes) -> None:
            self.commands.extend(decode_commands(data))
            receive(data)

        sim.receive_base = recording  # the transport looks the method up on each send

    def base_controls(self) -> list[BaseControl]:
        return [c for c in self.commands if isinstance(c, BaseControl)]


class ShutdownSpy:
    """Counts shutdown() calls and forwards every intent to the real session."""

    def __init__(self, session) -> None:
        self._session = session
        self.shutdowns = 0

    def shutdown(self) -> None:
        self.shutdowns += 1
        self._session.shutdown()

    def __getattr__(self, name):
        return getattr(self._session, name)


def started(start: Pose = Pose(0.5, 0.5, 0.0)) -> tuple[System, Recorder]:
    system = simulated_system(start=start)
    recorder = Recorder(system)
    system.session.start()
    system.step_virtual(1.0)
    return system, recorder


async def settle(pilot, system: System, seconds: float = 1.0) -> None:
    system.step_virtual(seconds)
    pilot.app.refresh_frame()
    await pilot.pause()


def test_drive_keys_change_the_target_and_the_robot_moves():
    async def run() -> None:
        system, recorder = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            assert app.focused is None  # nothing can swallow the arrows or the space bar
            step = system.session.snapshot().linear_step
            await pilot.press("w")
            assert system.session.snapshot().target[0] == pytest.approx(step)
            await settle(pilot, system)
            snap = system.session.snapshot()
            assert snap.commanded[0] == pytest.approx(step)
            assert snap.pose.x > 0.5 + 0.5 * step  # about a second at one step
            assert "moving" in app.query_one(PosePanel).text
            await pilot.press("up")
            assert system.session.snapshot().target[0] == pytest.approx(2 * step)
            await pilot.press("space")
            assert system.session.snapshot().target == (0.0, 0.0)
            assert recorder.base_controls()[-1] == STOP
            await pilot.press("s", "x")
            assert system.session.snapshot().target == (0.0, 0.0)
            await pilot.press("a")
            assert system.session.snapshot().target[1] > 0  # left is counter-clockwise
            await pilot.press("right", "right")
            assert system.session.snapshot().target[1] < 0
            await pilot.press("space")
    asyncio.run(run())


def test_speed_step_mode_and_zoom_keys():
    async def run() -> None:
        system, _ = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            before = system.session.snapshot()
            await pilot.press("plus")
            assert system.session.snapshot().linear_step > before.linear_step
            await pilot.press("minus", "minus")
            assert system.session.snapshot().linear_step < before.linear_step
            await pilot.press("equals_sign")
            assert system.session.snapshot().linear_step == pytest.approx(before.linear_step)
            await pilot.press("t")
            mode = system.session.snapshot().teleop_mode
            assert mode != before.teleop_mode
            assert {"latched": "latched", "deadman": "hold"}[mode] in app.query_one(PosePanel).text
            await pilot.press("t")
            assert system.session.snapshot().teleop_mode == before.teleop_mode
            lidar = app.query_one(LidarView)
            assert not lidar.display  # the map is the default left panel at 80 columns
            await pilot.press("v")  # the sweep instead: [ and ] now zoom it
            assert lidar.display and not app.query_one(MapView).display
            assert lidar.range_m == DEFAULT_RANGE_M
            await pilot.press("right_square_bracket")
            assert lidar.range_m < DEFAULT_RANGE_M
            await pilot.press("left_square_bracket", "left_square_bracket")
            assert lidar.range_m > DEFAULT_RANGE_M
            assert f"{lidar.range_m:g} m" in lidar.border_title
    asyncio.run(run())


def test_q_shuts_the_session_down_with_a_stop_and_exits():
    async def run() -> tuple[ShutdownSpy, Recorder]:
        system, recorder = started()
        spy = ShutdownSpy(system.session)
        app = RmrApp(spy)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("w")
            await settle(pilot, system)
            assert recorder.base_controls()[-1] != STOP
            await pilot.press("q")
            await pilot.pause()
            assert spy.shutdowns == 1
            assert recorder.base_controls()[-1] == STOP
        assert app.return_code == 0
        return spy, recorder
    spy, _ = asyncio.run(run())
    assert spy.shutdowns == 1  # on_unmount did not shut down a second time


def test_ctrl_c_quits_instead_of_textual_default():
    async def run() -> ShutdownSpy:
        system, _ = started()
        spy = ShutdownSpy(system.session)
        app = RmrApp(spy)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("ctrl+c")
            await pilot.pause()
            assert spy.shutdowns == 1
        return spy
    spy = asyncio.run(run())
    assert spy.shutdowns == 1


def test_unmount_alone_shuts_the_session_down():
    async def run() -> ShutdownSpy:
        system, _ = started()
        spy = ShutdownSpy(system.session)
        async with RmrApp(spy).run_test(size=SIZE) as pilot:
            await pilot.pause()
            assert spy.shutdowns == 0
        return spy
    assert asyncio.run(run()).shutdowns == 1


def test_sigterm_stops_the_robot_and_exits():
    async def run() -> tuple[ShutdownSpy, Recorder, bool]:
        system, recorder = started()
        spy = ShutdownSpy(system.session)
        app = RmrApp(spy)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("w")
            await settle(pilot, system)
            installed = signal.getsignal(signal.SIGTERM) not in (signal.SIG_DFL, signal.SIG_IGN, None)
            if not installed:
                return spy, recorder, False  # not the main thread: nothing to test here
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(20):
                await pilot.pause()
                if spy.shutdowns:
                    break
            assert spy.shutdowns == 1
            assert recorder.base_controls()[-1] == STOP
        return spy, recorder, True
    spy, _, installed = asyncio.run(run())
    if not installed:
        pytest.skip("signal handlers cannot be installed here")
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL  # handler removed on exit


def test_no_data_yet_names_the_address_then_data_fills_the_panels():
    async def run() -> None:
        system = simulated_system()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause()
            address = system.session.snapshot().link.base_address
            lidar = app.query_one(LidarView)
            assert lidar.scan is None
            assert any(f"no data from {address} yet" in line for line in lidar.message)
            assert "LOST" in app.query_one(LinkPanel).text
            assert "no feedback yet" in app.query_one(TelemetryPanel).text
            system.session.start()
            await settle(pilot, system)
            assert lidar.message == ()
            assert lidar.scan is not None and len(lidar.scan) > 0
            assert app.query_one(LinkPanel).text.count("ALIVE") == 2
            basic = system.session.snapshot().feedback.basic
            telemetry = app.query_one(TelemetryPanel).text
            assert f"{basic.battery_v:5.2f} V" in telemetry
            assert f"{battery_percent(basic.battery_v):3.0f}%" in telemetry
    asyncio.run(run())


def test_bump_latches_a_loud_safety_stop_until_acknowledged_with_c():
    async def run() -> None:
        system, recorder = started(NEAR_WALL)
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("plus", "plus", "w")
            await settle(pilot, system, 3.0)
            snap = system.session.snapshot()
            assert snap.safety_latched
            assert "bumper" in snap.safety_reason
            status = app.query_one(StatusLine)
            assert status.has_class("alarm")
            assert status.text.startswith(" SAFETY STOP: bumper")
            assert "press c" in status.text
            assert "ACTIVE" not in status.text
            assert recorder.base_controls()[-1] == STOP
            await pilot.press("w")  # refused while latched
            assert system.session.snapshot().target == (0.0, 0.0)
            await pilot.press("c")  # the bumper is released once stopped: the latch clears
            snap = system.session.snapshot()
            assert not snap.safety_latched
            assert not status.has_class("alarm")
            assert status.text == f" {snap.events[-1]}"
            await pilot.press("s")  # backing off is allowed again
            assert system.session.snapshot().target[0] < 0
    asyncio.run(run())


def test_runner_is_started_on_mount_and_cancelled_on_exit():
    async def run() -> dict:
        system, _ = started()
        seen = {"started": False, "cancelled": False}

        async def runner() -> None:
            seen["started"] = True
            try:
                await asyncio.Event().wait()
            except asyncio.CancelledError:
                seen["cancelled"] = True
                raise

        async with RmrApp(system.session, runner=runner).run_test(size=SIZE) as pilot:
            await pilot.pause()
            assert seen["started"]
        await asyncio.sleep(0)
        return seen
    seen = asyncio.run(run())
    assert seen["cancelled"]


def test_a_crashed_runner_is_shown_loudly():
    async def run() -> None:
        system, _ = started()

        async def runner() -> None:
            raise OSError("network is unreachable")

        app = RmrApp(system.session, runner=runner)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause()
            await pilot.pause()
            status = app.query_one(StatusLine)
            assert status.has_class("alarm")
            assert "network is unreachable" in status.text
    asyncio.run(run())


def test_frame_refresh_redraws_only_what_changed():
    async def run() -> None:
        system, _ = started()
        app = RmrApp(system.session)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot, system)
            snap = system.session.snapshot()
            pose, lidar = app.query_one(PosePanel), app.query_one(LidarView)
            assert not pose.show(snap) and not lidar.show(snap.scan, ())
            old_scan = snap.scan
            await settle(pilot, system, 0.2)  # new scans, same (stopped) pose
            snap = system.session.snapshot()
            assert snap.scan is not old_scan and lidar.scan is snap.scan
            assert not pose.show(snap)
    asyncio.run(run())


def test_silent_robot_over_real_udp_names_its_address_and_the_runner_keeps_trying():
    """A real UDP link to a port where nobody answers: the sweep says whom it is waiting for."""
    import socket

    from rmr_tui.wiring import UdpPorts, udp_system

    async def run() -> None:
        silent = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2)]
        try:
            for s in silent:
                s.bind(("127.0.0.1", 0))
            base_port, lidar_port = (s.getsockname()[1] for s in silent)
            ports = UdpPorts(base_remote=base_port, lidar_remote=lidar_port,
                             base_local=0, lidar_local=0)
            system = await udp_system("127.0.0.1", ports)
            try:
                system.session.start()
                app = RmrApp(system.session, runner=system.run, robot_label="127.0.0.1")
                async with app.run_test(size=SIZE) as pilot:
                    await pilot.pause()
                    app.refresh_frame()
                    message = app.query_one(LidarView).message
                    assert message[0] == f"no data from 127.0.0.1:{base_port} yet"
                    assert "still trying" in message[1]
                    assert f"127.0.0.1:{lidar_port}" in message[1]  # the lidar's own port too
                    assert f"127.0.0.1:{lidar_port}" in app.query_one(LidarView).border_subtitle
                    assert f"127.0.0.1:{lidar_port}" in app.query_one(LinkPanel).text
                    status = app.query_one(StatusLine).text
                    assert "ready" not in status and f"waiting for the robot at 127.0.0.1:{base_port}" in status
                    await pilot.press("q")
                # The robot's port got the greeting and, on quit, the final stops.
                silent[0].settimeout(0.2)
                datagrams = []
                while True:
                    try:
                        datagrams.append(silent[0].recv(4096))
                    except TimeoutError:
                        break
                commands = [c for d in datagrams for c in decode_commands(d)]
                assert [c for c in commands if isinstance(c, BaseControl)][-1] == STOP
            finally:
                system.transport.close()
        finally:
            for s in silent:
                s.close()
    asyncio.run(run())


class FailingSnapshots(ShutdownSpy):
    """A session whose snapshot() breaks after a few frames: an uncaught error in the UI."""

    def __init__(self, session, good_frames: int) -> None:
        super().__init__(session)
        self.good_frames = good_frames

    def snapshot(self):
        if self.good_frames <= 0:
            raise RuntimeError("boom: a bug in a frame")
        self.good_frames -= 1
        return self._session.snapshot()


def test_an_uncaught_error_in_the_ui_still_stops_the_robot():
    async def run() -> None:
        system, recorder = started()
        session = FailingSnapshots(system.session, good_frames=3)
        app = RmrApp(session)
        with pytest.raises(RuntimeError, match="boom"):
            async with app.run_test(size=SIZE) as pilot:
                await pilot.press("w")
                system.step_virtual(0.5)
                assert recorder.base_controls()[-1].speed_mm_s > 0  # it is driving
                for _ in range(20):  # the app's own frame timer meets the error
                    await pilot.pause(0.1)
        assert session.shutdowns >= 1
        assert recorder.base_controls()[-1] == STOP
    asyncio.run(run())
