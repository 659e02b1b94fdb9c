"""Benchmark of the position regulator: how it drives, and what one control step costs.

Run: /work/main/.venv/bin/python bench/bench_control.py

For goals at several distances and bearings, in both modes, through the real simulator (the
real command bytes, the decoded feedback, the real odometry) at 50 Hz: the time to arrive,
the final error by the estimate and by the truth, the overshoot along the final approach,
the path length and the total turn. Then the cost of one ``WaypointFollower.step``.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rmr_algos.follower import WaypointFollower
from rmr_algos.odometry import Pose  # noqa: E402
from rmr_algos.regulator_config import RegulatorConfig  # noqa: E402
from tests.test_control import DT, drive_simulator, goal_at, overshoot  # noqa: E402

GOALS = [(2.0, 0.0), (2.0, 90.0), (2.0, 180.0), (1.0, -135.0), (0.5, 45.0), (0.2, 150.0),
         (0.04, 90.0), (0.03, 180.0), (0.006, 0.0)]
STEP_REPEATS = 20000


def drive_figures() -> None:
    start = Pose(0.5, 0.5, 0.0)
    print(f"{'mode':9}{'goal m':>7}{'deg':>6}{'time s':>8}{'est mm':>8}{'true mm':>8}"
          f"{'over mm':>8}{'path m':>8}{'turn deg':>9}")
    for mode in ("arc", "separate"):
        cfg = RegulatorConfig(mode=mode)  # type: ignore[arg-type]
        for distance, bearing in GOALS:
            goal = goal_at(start, distance, math.radians(bearing))
            trace = drive_simulator(WaypointFollower([goal], cfg), start)
            k = trace.done_step
            arrived = f"{k * DT:8.2f}" if k is not None else f"{'never':>8}"
            est = 1000 * float(np.hypot(*(trace.xy[-1] - goal)))
            true = 1000 * float(np.hypot(*(trace.true_xy[-1] - goal)))
            path = float(np.hypot(*np.diff(trace.true_xy, axis=0).T).sum())
            turn = math.degrees(float(np.abs(np.diff(np.unwrap(trace.theta))).sum()))
            print(f"{mode:9}{distance:7.3f}{bearing:6.0f}{arrived}{est:8.1f}{true:8.1f}"
                  f"{1000 * max(0.0, overshoot(trace, start, goal)):8.1f}{path:8.2f}{turn:9.1f}")


def step_cost() -> None:
    follower = WaypointFollower([(1e6, 1e6)])  # never arrives
    poses = [Pose(0.001 * i, 0.0005 * i, 0.001 * i) for i in range(STEP_REPEATS)]
    t0 = time.perf_counter()
    for pose in poses:
        follower.step(pose, DT)
    elapsed = time.perf_counter() - t0
    print(f"\nWaypointFollower.step: {1e6 * elapsed / STEP_REPEATS:.1f} us per step "
          f"({STEP_REPEATS} steps)")


if __name__ == "__main__":
    drive_figures()
    step_cost()
