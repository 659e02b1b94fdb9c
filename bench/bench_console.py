"""Console figures: feedback-to-screen latency; start-up, CPU and bytes per second at 80x24,
120x40 and 200x60, idle and driving.

Run: .venv/bin/python bench/bench_console.py [--seconds 10] [--no-latency]

Setup: `rmr-tui sim` serves the simulator over loopback UDP (50 Hz feedback, 360-record scans
at 10 Hz); `rmr-tui --robot 127.0.0.1` runs in a pseudo-terminal of each size against it, and
the bench reads what the console writes to its terminal. CPU is the process's user + system
time from /proc over the wall time of the measurement. Start-up is from starting the command
to the first whole frame (the key bar's last word written), warm: the median of the runs after
the first. Targets (issue 11): 80x24 <= 8 % and <= 60 KiB/s, 200x60 <= 12 % and <= 200 KiB/s,
start-up <= 0.8 s.

Latency: a fake bridge (tests/fake_bridge.py) replaces the simulator and at random moments
sends feedback with new encoder readings; the time from sending that datagram until the new
value appears in the bytes the console writes to the terminal is the feedback-to-screen
latency (it includes the 10 Hz frame timer, so its median is about half a frame).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import random
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.fake_bridge import FakeBridge  # noqa: E402
from tests.terminal import Terminal  # noqa: E402
from tests.udp_relay import start_sim_process, stop_process  # noqa: E402

CLOCK_TICKS = os.sysconf("SC_CLK_TCK")
LATENCY_SAMPLES = 40


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS  # utime + stime


SIZES = ((80, 24), (120, 40), (200, 60))
FIRST_FRAME_MARK = b" Quit"  # the key bar's last word: the first frame is drawn whole
START_RUNS = 3  # start-up is timed this many times per size; the first (cold caches) is dropped


async def serve_simulator() -> tuple[asyncio.subprocess.Process, list[str]]:
    """`rmr-tui sim` on free ports, and the console's arguments to reach it."""
    sim, base, lidar = await start_sim_process()
    return sim, ["--robot", "127.0.0.1", "--base-port", str(base), "--lidar-port", str(lidar),
                 "--local-base-port", "0", "--local-lidar-port", "0"]


async def start_up(args: list[str], columns: int, lines: int) -> float:
    """Seconds from starting the command to its first complete frame on the terminal."""
    written = bytearray()
    t0 = time.perf_counter()
    async with Terminal(args, written.extend, columns, lines) as console:
        while FIRST_FRAME_MARK not in written:
            await asyncio.sleep(0.002)
            if time.perf_counter() - t0 > 30.0:
                raise RuntimeError("no frame within 30 s")
        elapsed = time.perf_counter() - t0
        console.type(b"q")
        assert console.process is not None
        await asyncio.wait_for(console.process.wait(), 10)
    return elapsed


async def phase(console: Terminal, sim_pid: int, written: bytearray, seconds: float) -> tuple[float, float, float]:
    """(console CPU share of one core, KiB/s to the terminal, simulator CPU share) over ``seconds``."""
    assert console.process is not None
    t0 = time.monotonic()
    c0, s0, n0 = cpu_seconds(console.process.pid), cpu_seconds(sim_pid), len(written)
    await asyncio.sleep(seconds)
    wall = time.monotonic() - t0
    c1, s1, n1 = cpu_seconds(console.process.pid), cpu_seconds(sim_pid), len(written)
    return (c1 - c0) / wall, (n1 - n0) / wall / 1024, (s1 - s0) / wall


async def measure_size(columns: int, lines: int, seconds: float) -> None:
    sim, args = await serve_simulator()
    starts = [await start_up(args, columns, lines) for _ in range(START_RUNS)]
    written = bytearray()
    async with Terminal(args, written.extend, columns, lines) as console:
        await asyncio.sleep(2.0)  # start-up, the first scans
        idle = await phase(console, sim.pid, written, seconds)
        console.type(b"w")  # drive, so that the pose, the scan and the map change every frame
        await asyncio.sleep(0.5)
        driving = await phase(console, sim.pid, written, seconds)
        console.type(b" q")
        assert console.process is not None
        await asyncio.wait_for(console.process.wait(), 10)
    await stop_process(sim)
    warm = statistics.median(starts[1:])
    print(f"  {columns:>3}x{lines:<3} start-up {1000 * warm:4.0f} ms ({1000 * starts[0]:.0f} cold)"
          f"  idle {100 * idle[0]:5.1f}% {idle[1]:6.1f} KiB/s"
          f"  driving {100 * driving[0]:5.1f}% {driving[1]:6.1f} KiB/s"
          f"  (simulator {100 * driving[2]:.1f}%)")


async def measure_cpu(seconds: float, sizes: tuple[tuple[int, int], ...] = SIZES) -> None:
    print(f"TUI on `rmr-tui sim` over UDP (50 Hz feedback, 10 Hz scans of 360 records, mapping on), "
          f"CPU as a share of one core and bytes written to the terminal over {seconds:g} s:")
    print("  start-up: warm, to the first whole frame (cold: the first run)")
    for columns, lines in sizes:
        await measure_size(columns, lines, seconds)


async def measure_latency() -> None:
    bridge = await FakeBridge.start()
    args = ["--robot", "127.0.0.1", "--base-port", str(bridge.base_port), "--lidar-port", str(bridge.lidar_port),
            "--local-base-port", "0", "--local-lidar-port", "0"]
    written = bytearray()
    encoders = {"value": 1000}
    rng = random.Random(7)

    async def feed() -> None:
        stamp = 0
        while True:
            if bridge.peer["base"] is not None:
                bridge.send_feedback(timestamp_ms=stamp & 0xFFFF, encoder_left=encoders["value"],
                                     encoder_right=encoders["value"])
                stamp += 20
            await asyncio.sleep(0.02)

    feeder = asyncio.ensure_future(feed())
    samples: list[float] = []
    async with Terminal(args, written.extend) as console:
        await asyncio.sleep(2.0)
        for i in range(LATENCY_SAMPLES):
            await asyncio.sleep(rng.uniform(0.15, 0.35))
            value = 20000 + 1000 * i + rng.randrange(1000)
            needle = str(value).encode()
            del written[:]
            encoders["value"] = value
            sent = time.perf_counter()
            bridge.send_feedback(encoder_left=value, encoder_right=value)
            while needle not in written:
                await asyncio.sleep(0.0005)
                if time.perf_counter() - sent > 2.0:
                    break
            else:
                samples.append(1000 * (time.perf_counter() - sent))
        console.type(b"q")
    feeder.cancel()
    bridge.close()
    samples.sort()
    p95 = samples[int(0.95 * (len(samples) - 1))]
    print(f"feedback-to-screen latency over {len(samples)} samples: median {statistics.median(samples):.1f} ms, "
          f"p95 {p95:.1f} ms, max {samples[-1]:.1f} ms (frame timer 10 Hz)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="each phase (idle, driving) per size")
    parser.add_argument("--no-latency", action="store_true", help="skip the feedback-to-screen latency")
    options = parser.parse_args()
    if not options.no_latency:
        asyncio.run(measure_latency())
    asyncio.run(measure_cpu(options.seconds))


if __name__ == "__main__":
    main()
