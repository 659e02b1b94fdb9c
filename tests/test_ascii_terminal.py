"""The real `rmr-tui --robot 127.0.0.1` on a pseudo-terminal whose encoding is ASCII
(``LANG=C LC_ALL=C PYTHONIOENCODING=ascii``), against the fake bridge: it starts, draws the map
in ASCII (every byte it writes is 7-bit, no ``\\u`` escape text), drives, and ``q`` quits with
exit 0 after the stops went out."""

from __future__ import annotations

import asyncio

import pytest

from tests.fake_bridge import BridgeRobot, FakeBridge
from tests.screen_replay import replay
from tests.terminal import COLUMNS, LINES, Terminal
from tests.test_process_exit import TIMEOUT_S, check_ends_with_stops, moving, robot_args, until

ASCII_TERMINAL = {"LANG": "C", "LC_ALL": "C", "PYTHONIOENCODING": "ascii"}
MAP_COLUMNS = COLUMNS - 40  # the side column is 40 wide at 80x24; the map has the rest
MAPPED_S = 1.5  # the app mounts and a few scans of the fake bridge's round room are mapped


async def ascii_console() -> tuple[BridgeRobot, int, int, bytes]:
    """Drive with w, quit with q: (robot, commands before q, exit code, what the terminal got)."""
    written = bytearray()
    bridge = await FakeBridge.start()
    robot = BridgeRobot(bridge).start()
    try:
        async with Terminal(robot_args(bridge), on_output=written.extend) as terminal:
            process = terminal.process
            assert process is not None
            await until(lambda: bridge.peer["base"] is not None)
            await asyncio.sleep(MAPPED_S)
            terminal.type(b"w")
            await until(lambda: moving(robot))
            await asyncio.sleep(0.5)
            mark = len(robot.base_controls())
            terminal.type(b"q")
            code = await asyncio.wait_for(process.wait(), TIMEOUT_S)
            await asyncio.sleep(0.2)  # the last output and datagrams in flight
        return robot, mark, code, bytes(written)
    finally:
        robot.stop()
        bridge.close()


def test_an_ascii_terminal_gets_an_ascii_console_that_drives_and_quits(monkeypatch: pytest.MonkeyPatch) -> None:
    for name, value in ASCII_TERMINAL.items():
        monkeypatch.setenv(name, value)
    robot, mark, code, written = asyncio.run(ascii_console())
    assert code == 0, written[-400:]
    check_ends_with_stops(robot, mark, "q")
    assert written and max(written) < 0x80, sorted({b for b in written if b >= 0x80})
    assert b"\\u" not in written and b"\\x" not in written  # no escape text for a character
    screen = replay(written.decode("ascii"), COLUMNS, LINES)
    mapped = "".join(row[1:MAP_COLUMNS - 1] for row in screen[1:LINES - 5])
    assert "#" in mapped, "\n".join(screen)  # the round room's wall, mapped from the scans
    assert set(mapped) & set(">^<v"), "\n".join(screen)  # the robot with its heading
    assert screen[0].startswith("+- Map"), "\n".join(screen)  # ASCII borders
