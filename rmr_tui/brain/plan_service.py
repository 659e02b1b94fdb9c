"""Where plans are computed: inline (virtual time) or on a worker thread (real time).

A plan on a 1 cm map takes 50 ms or more; on the event loop that carries the link it would
delay commands and the link-loss check. In real time the plan therefore runs on one worker
thread (numba's kernels and scipy's distance transform release the GIL) on a copy of the grid,
since mapping keeps writing the live one; the result comes back on the loop. In virtual time
the plan runs inline, at once, so a headless run stays exactly repeatable.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
from collections.abc import Callable
from typing import Protocol

from rmr_algos.grid import OccupancyGrid
from rmr_algos.planning import PlanConfig, PlanResult, plan

__all__ = ["PlanService", "InlinePlanner", "ThreadPlanner", "PlanRequests"]

Point = tuple[float, float]
PlanDone = Callable[[PlanResult], None]


class PlanService(Protocol):
    """Plans a path and hands the result to ``done`` (now, or later on the event loop)."""

    def request(self, grid: OccupancyGrid, start: Point, goal: Point, config: PlanConfig,
                done: PlanDone) -> None: ...

    def close(self) -> None: ...


class InlinePlanner:
    """Plans at once, on the caller's stack."""

    def request(self, grid: OccupancyGrid, start: Point, goal: Point, config: PlanConfig,
                done: PlanDone) -> None:
        done(plan(grid, start, goal, config))

    def close(self) -> None:
        pass


class ThreadPlanner:
    """Plans on one worker thread; ``done`` runs on the event loop that asked.

    Without a running event loop (a synchronous caller) it plans inline.
    """

    def __init__(self) -> None:
        self._pool = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="planner")

    def request(self, grid: OccupancyGrid, start: Point, goal: Point, config: PlanConfig,
                done: PlanDone) -> None:
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            done(plan(grid, start, goal, config))
            return
        future = loop.run_in_executor(self._pool, plan, grid.copy(), start, goal, config)
        future.add_done_callback(lambda f: done(_result(f, grid, config)))

    def close(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)


def _result(future: asyncio.Future[PlanResult], grid: OccupancyGrid, config: PlanConfig) -> PlanResult:
    """The plan, or a failed one that says why the worker could not make it."""
    if future.cancelled():
        return PlanResult.failed_on(grid, config, "error", "planning was cancelled")
    error = future.exception()
    if error is not None:
        return PlanResult.failed_on(grid, config, "error", f"the planner failed: {error!r}")
    return future.result()


class PlanRequests:
    """Plans asked of a service, of which only the newest counts: a result that a newer request
    overtook (a replan asked while the worker was busy) is dropped on arrival."""

    def __init__(self, service: PlanService) -> None:
        self.service = service
        self._awaited = 0  # the request whose result is awaited (0: none)
        self._count = 0

    @property
    def awaited(self) -> bool:
        """A plan has been asked for and its result has not arrived yet."""
        return self._awaited != 0

    def ask(self, grid: OccupancyGrid, start: Point, goal: Point, config: PlanConfig,
            on_result: Callable[[PlanResult], None]) -> None:
        self._count += 1
        request = self._count
        self._awaited = request
        self.service.request(grid, start, goal, config, lambda result: self._arrived(result, request, on_result))

    def _arrived(self, result: PlanResult, request: int, on_result: Callable[[PlanResult], None]) -> None:
        if request == self._awaited:
            self._awaited = 0
            on_result(result)
