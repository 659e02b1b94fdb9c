"""Event-loop lag and replanning time of the console while it drives a goal run with
replanning on a 1 cm map.

`rmr-tui sim` runs in its own process (the robot, over UDP on loopback); this process runs the
real `run --robot` code (rmr_tui.headless.run.run_on_robot) on the incomplete arena map at
1 cm, so that the obstacles the map lacks make it plan again, while a probe task measures how
late the event loop wakes it (asked for every 5 ms). With ``--inline`` the plans run on the
loop, as before they moved to a worker thread, for comparison.

Each plan is timed from its request to its result arriving on the event loop (the copy of the
grid, the cost field when the map changed, the search, the smoothing, the hand-back), and by
its own ``plan_ms`` (search and smoothing).

    .venv/bin/python bench/bench_loop_lag.py [--inline] [--runs 3] [--record]

With ``--record`` each run is also recorded as a ROS 2 bag (in a temporary directory): the
writes are synchronous on the event loop, and this shows what they cost it.

Targets: event-loop lag p99 <= 20 ms, max <= 50 ms, and no link loss (issue 7); a replan
within a scan period, 100 ms, at p99 (issue 11).
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rmr_algos.grid import OccupancyGrid  # noqa: E402
from rmr_algos.odometry import Pose  # noqa: E402
from rmr_algos.planning import PlanConfig, PlanResult  # noqa: E402
from rmr_tui import wiring  # noqa: E402
from rmr_tui.brain.config import BrainConfig  # noqa: E402
from rmr_tui.brain.plan_service import InlinePlanner, PlanDone, Point, ThreadPlanner  # noqa: E402
from rmr_tui.headless.run import RunPlan, run_on_robot  # noqa: E402
from tests.udp_relay import start_sim_process, stop_process  # noqa: E402

MAPS = Path(__file__).resolve().parent.parent / "maps"
PROBE_PERIOD_S = 0.005
GOALS = ((5.5, 6.5), (5.3, 1.0), (1.0, 6.0))  # long runs past the boxes the map lacks


PLAN_TIMES: list[tuple[float, float]] = []  # (request to result ms, plan_ms) of every plan
FIRST_PLANS: list[int] = []  # the index in PLAN_TIMES of each run's first plan (on a cold cost field)


class TimedPlanner(ThreadPlanner):
    """The console's planner, each plan timed from its request to its result on the loop."""

    def request(self, grid: OccupancyGrid, start: Point, goal: Point, config: PlanConfig,
                done: PlanDone) -> None:
        t0 = time.perf_counter()

        def timed(result: PlanResult) -> None:
            PLAN_TIMES.append((1000.0 * (time.perf_counter() - t0), result.plan_ms))
            done(result)

        super().request(grid, start, goal, config, timed)


async def lag_probe(lags: list[float], stop: asyncio.Event) -> None:
    while not stop.is_set():
        t0 = time.perf_counter()
        await asyncio.sleep(PROBE_PERIOD_S)
        lags.append(time.perf_counter() - t0 - PROBE_PERIOD_S)


async def one_run(goal: tuple[float, float], lags: list[float], record: Path | None = None) -> dict[str, object]:
    process, base, lidar = await start_sim_process()
    FIRST_PLANS.append(len(PLAN_TIMES))
    try:
        start = Pose(0.5, 0.5, 0.0)
        config = replace(BrainConfig(), start=start, map_resolution_m=0.01)
        plan = RunPlan(goals=(goal,), start=start, map_path=MAPS / "arena-incomplete.txt", timeout_s=60.0,
                       record=record)
        stop = asyncio.Event()
        probe = asyncio.ensure_future(lag_probe(lags, stop))
        report = await run_on_robot(plan, config, "127.0.0.1", wiring.UdpPorts(base, lidar, 0, 0))
        stop.set()
        await probe
        return {"reached": report.reached, "reason": report.reason, "replans": report.replans,
                "time_s": report.time_s}
    finally:
        await stop_process(process)


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inline", action="store_true", help="plan on the event loop (the old way)")
    parser.add_argument("--runs", type=int, default=len(GOALS))
    parser.add_argument("--record", action="store_true", help="record each run as a bag (in a temporary directory)")
    args = parser.parse_args()
    if args.inline:
        wiring.ThreadPlanner = InlinePlanner  # type: ignore[misc, assignment]
    else:
        wiring.ThreadPlanner = TimedPlanner  # type: ignore[misc]
    lags: list[float] = []
    scratch = tempfile.TemporaryDirectory()
    reports = [asyncio.run(one_run(GOALS[i % len(GOALS)], lags, Path(scratch.name) / f"run-{i}" if args.record
                                   else None)) for i in range(args.runs)]
    ms = [1000.0 * lag for lag in lags]
    where = ("on the event loop" if args.inline else "on a worker thread") + (", recording" if args.record else "")
    print(f"plans {where}; {len(reports)} goal runs on a 1 cm map over UDP, {len(ms)} lag samples")
    for report in reports:
        print(f"  reached={report['reached']} time {report['time_s']} s, replans {report['replans']}: "
              f"{report['reason']}")
    print(f"event-loop lag: p50 {statistics.median(ms):.1f} ms, p99 {percentile(ms, 0.99):.1f} ms, "
          f"max {max(ms):.1f} ms (target p99 <= 20, max <= 50)")
    losses = sum("link lost" in str(r["reason"]) for r in reports)
    print(f"runs that reported a link loss: {losses}")
    replans = [t for i, t in enumerate(PLAN_TIMES) if i not in FIRST_PLANS]
    if replans:
        wall = [w for w, _ in replans]
        own = [p for _, p in replans]
        print(f"replans: {len(replans)}; request to result p50 {statistics.median(wall):.1f} ms, "
              f"p99 {percentile(wall, 0.99):.1f} ms, max {max(wall):.1f} ms; plan_ms p50 {statistics.median(own):.1f}, "
              f"p99 {percentile(own, 0.99):.1f} (target p99 <= 100 ms)")
    firsts = [PLAN_TIMES[i][0] for i in FIRST_PLANS if i < len(PLAN_TIMES)]
    if firsts:
        print(f"first plans (the whole 1 cm cost field built): {', '.join(f'{w:.0f}' for w in firsts)} ms")

if __name__ == "__main__":
    main()
