"""Planner timings at 5, 2 and 1 cm: our kernels, their fallbacks, and scikit-image's MCP_Geometric.

Run: /work/main/.venv/bin/python bench/bench_planning.py [--no-fallback] [--no-mcp]
Prints figures only (no assertions). plan_ms is PlanResult.plan_ms: the search plus the
smoothing, without the cost field (cached per grid version and printed apart).

The comparison runs MCP_Geometric (a compiled Dijkstra; its steps cost length x the mean of
the two cells' costs, as ours do) on the same cost grid (the traversal factor, lethal cells
impassable) in the same process, interleaved with our plan() on the same pairs, for the
arena (maps/arena.txt), some worlds of maps/worlds/ and a few generated arenas (their own
pairs). Target: our time <= 0.25 x MCP's (find_costs + traceback; its constructor is printed
apart) at every resolution. MCP is a bench-only dependency: ``pip install scikit-image``
(the section is skipped without it).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from rmr_algos import _jit  # noqa: E402
from rmr_algos.floodfill import descend, wavefront  # noqa: E402
from rmr_algos.grid import OccupancyGrid  # noqa: E402
from rmr_algos.mapio import load_map  # noqa: E402
from rmr_algos.planning import PlanConfig, costs, plan  # noqa: E402
from sims.generate.arena import generate_arena  # noqa: E402
from sims.generate.spec import WorldSpec  # noqa: E402

RESOLUTIONS_M = (0.05, 0.02, 0.01)
REPEATS = 5
ARENA = ROOT / "maps" / "arena.txt"
# Long pairs across the arena (metres), through the corridors and round the walls.
ARENA_PAIRS = (
    ((0.5, 0.5), (5.5, 6.5)),
    ((0.5, 6.5), (5.5, 0.5)),
    ((5.5, 0.5), (0.5, 5.0)),
    ((2.5, 1.0), (4.5, 6.5)),
    ((0.5, 3.0), (5.5, 3.5)),
)
WORLDS = ("corridor.txt", "u-trap.txt", "wall.txt", "door-open.txt", "passage-55.txt")
PAIRS_PER_WORLD = 3
PAIR_SEED = 0  # drawn pairs for the other worlds: fixed, and not a report seed
GENERATED = 4  # generated arenas (6 x 8 m, walls joined to the outer wall, passages to 0.55 m)
GENERATED_SEED = 501  # not a seed any evaluation set was made with
MCP_HINT = "scikit-image is not installed: pip install scikit-image (a bench-only dependency)"

Pair = tuple[tuple[float, float], tuple[float, float]]


def median_ms(fn: Callable[[], object], repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def first_call_ms() -> None:
    """First kernel calls: a compile, or a load from numba's on-disk cache."""
    if not _jit.HAVE_NUMBA:
        print("numba: not installed -> numpy wavefront, heapq A* and interpreted smoothing")
        return
    import numba
    blocked = np.zeros((8, 8), bool)
    t0 = time.perf_counter()
    numbers = wavefront(blocked, (0, 0), (7, 7), use_jit=True)
    descend(numbers, (7, 7), use_jit=True)
    t1 = time.perf_counter()
    plan(OccupancyGrid(0.1, shape=(8, 8)), (0.15, 0.15), (0.65, 0.45))
    t2 = time.perf_counter()
    print(f"numba {numba.__version__}: first call flood fill {1e3 * (t1 - t0):.0f} ms, "
          f"A* + smoothing {1e3 * (t2 - t1):.0f} ms (compile on a cold cache, cache load after)")


def drawn_pairs(grid: OccupancyGrid, count: int, seed: int = PAIR_SEED) -> list[Pair]:
    """``count`` reachable pairs of free cell centres at least half the grid's diagonal apart."""
    rng = np.random.default_rng(seed)
    free = np.argwhere(~costs(grid).lethal)
    span = 0.5 * float(np.hypot(*grid.shape)) * grid.resolution
    pairs: list[Pair] = []
    for _ in range(1000):
        if len(pairs) == count:
            break
        a, b = (grid.cell_to_world(*free[k]) for k in rng.choice(len(free), 2))
        start, goal = (float(a[0]), float(a[1])), (float(b[0]), float(b[1]))
        if np.hypot(goal[0] - start[0], goal[1] - start[1]) >= span and plan(grid, start, goal).reached:
            pairs.append((start, goal))
    return pairs


def bench_resolution(res: float, backends: list[bool]) -> None:
    grid = load_map(ARENA, resolution=res)
    t0 = time.perf_counter()
    field = costs(grid)
    t_field = (time.perf_counter() - t0) * 1e3
    t_cached = median_ms(lambda: costs(grid)) * 1e3
    print(f"\n== arena {res * 100:.0f} cm: grid {grid.shape[0]}x{grid.shape[1]} = {grid.log_odds.size} cells; "
          f"cost field {t_field:.1f} ms (cached: {t_cached:.1f} us); free {np.count_nonzero(~field.lethal)}")
    for jit in backends:
        _jit_forced(jit)
        label = "numba" if jit else "fallback"
        for planner, smooth in (("floodfill", False), ("astar", False), ("astar", True)):
            config = PlanConfig(planner=planner, smooth=smooth)
            per_pair, lengths, n_wp = [], [], []
            for start, goal in ARENA_PAIRS:
                result = plan(grid, start, goal, config)
                if not result.reached:
                    print(f"   {start}->{goal}: {result.reason}")
                    continue
                repeats = REPEATS if jit else 1
                per_pair.append(statistics.median(plan(grid, start, goal, config).plan_ms for _ in range(repeats)))
                lengths.append(result.length_m)
                n_wp.append(len(result.waypoints))
            name = planner + ("+smooth" if smooth else "")
            print(f"  {label:8s} {name:15s} median {statistics.median(per_pair):7.2f} ms  "
                  f"[{' '.join(f'{t:.1f}' for t in per_pair)}]  "
                  f"length m [{' '.join(f'{v:.2f}' for v in lengths)}]  waypoints {n_wp}")
    _jit_forced(None)


_ORIGINAL_USE_JIT = _jit.use_jit


def _jit_forced(value: bool | None) -> None:
    """Make plan() use one backend (plan() asks for the default, None)."""
    import rmr_algos.astar as a
    import rmr_algos.floodfill as f
    import rmr_algos.lineofsight as s

    def forced(requested: bool | None) -> bool:
        return _ORIGINAL_USE_JIT(value if requested is None else requested)

    a._use_jit = f._use_jit = s._use_jit = forced if value is not None else _ORIGINAL_USE_JIT


def mcp_plan(mcp_class: Any, cost_grid: np.ndarray, start: tuple[int, int],
             goal: tuple[int, int]) -> tuple[float, float, float]:
    """(constructor ms, find_costs + traceback ms, path cost in cells) of one MCP_Geometric plan."""
    t0 = time.perf_counter()
    mcp = mcp_class(cost_grid, fully_connected=True)
    t1 = time.perf_counter()
    cumulative, _ = mcp.find_costs([start], [goal])
    mcp.traceback(goal)
    t2 = time.perf_counter()
    return (t1 - t0) * 1e3, (t2 - t1) * 1e3, float(cumulative[goal])


def generated_worlds(folder: Path) -> list[tuple[str, Path, list[Pair] | None]]:
    """``GENERATED`` arenas of ``rmr-tui world generate`` (seed ``GENERATED_SEED``, none of the
    evaluation seeds), each with its own reachable pairs (the first ``PAIRS_PER_WORLD``)."""
    spec = WorldSpec(seed=GENERATED_SEED, count=GENERATED, missing=0)
    worlds: list[tuple[str, Path, list[Pair] | None]] = []
    for index in range(GENERATED):
        arena = generate_arena(spec, index)
        path = folder / f"{arena.name}.txt"
        path.write_text(arena.world_text())
        pairs = [((p.start[0], p.start[1]), p.goal) for p in arena.pairs[:PAIRS_PER_WORLD]]
        worlds.append((f"gen-{arena.name}", path, pairs))
    return worlds


def versus_mcp() -> None:
    try:
        from skimage.graph import MCP_Geometric
    except ImportError:
        print(f"\n== MCP_Geometric comparison skipped: {MCP_HINT}")
        return
    import skimage
    print(f"\n== plan() (A* + smoothing, numba) against scikit-image {skimage.__version__} MCP_Geometric, "
          f"same cost grid, same pairs, medians of {REPEATS} interleaved runs ==")
    print(f"  {'world':16s}{'res':>5s}{'pairs':>6s}{'ours ms':>9s}{'MCP ms':>9s}{'+init':>7s}"
          f"{'ratio':>7s}{'worst':>7s}{'cost ours/MCP':>15s}")
    overall: dict[float, list[float]] = {res: [] for res in RESOLUTIONS_M}
    worlds: list[tuple[str, Path, list[Pair] | None]] = [("arena.txt", ARENA, list(ARENA_PAIRS))]
    worlds += [(name, ROOT / "maps" / "worlds" / name, None) for name in WORLDS]
    scratch = tempfile.TemporaryDirectory()
    worlds += generated_worlds(Path(scratch.name))
    for name, path, given_pairs in worlds:
        for res in RESOLUTIONS_M:
            grid = load_map(path, resolution=res)
            field = costs(grid)
            cost_grid = np.where(field.lethal, -1.0, field.factor)  # negative: impassable
            pairs = given_pairs if given_pairs is not None else drawn_pairs(grid, PAIRS_PER_WORLD)
            ours, theirs, init, ratios, cost_ratios = [], [], [], [], []
            for start, goal in pairs:
                cells = [tuple(int(v) for v in grid.world_to_cell(*p)) for p in (start, goal)]
                plan(grid, start, goal)
                ours_runs, mcp_runs, init_runs = [], [], []
                for _ in range(REPEATS):
                    t0 = time.perf_counter()
                    plan(grid, start, goal)
                    ours_runs.append((time.perf_counter() - t0) * 1e3)
                    t_init, t_find, mcp_cost = mcp_plan(MCP_Geometric, cost_grid, cells[0], cells[1])
                    mcp_runs.append(t_find)
                    init_runs.append(t_init)
                ours.append(statistics.median(ours_runs))
                theirs.append(statistics.median(mcp_runs))
                init.append(statistics.median(init_runs))
                ratios.append(ours[-1] / theirs[-1])
                raw = plan(grid, start, goal, PlanConfig(smooth=False))
                cost_ratios.append(raw.cost_m / (mcp_cost * grid.resolution))
            overall[res].extend(ratios)
            print(f"  {name:16s}{res * 100:4.0f}cm{len(pairs):6d}{statistics.median(ours):9.2f}"
                  f"{statistics.median(theirs):9.2f}{statistics.median(init):7.2f}"
                  f"{statistics.median(ratios):7.3f}{max(ratios):7.3f}"
                  f"{min(cost_ratios):8.3f}-{max(cost_ratios):.3f}")
    print("  ratio = our plan() wall time / MCP's find_costs + traceback (median over pairs; worst pair);"
          " cost: our unsmoothed A* path / MCP's")
    for res in RESOLUTIONS_M:
        values = overall[res]
        print(f"  {res * 100:.0f} cm: ratio median {statistics.median(values):.3f}, worst {max(values):.3f} "
              f"over {len(values)} pairs (target <= 0.25)")


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--no-fallback", action="store_true", help="time the numba kernels only")
    parser.add_argument("--no-mcp", action="store_true", help="skip the MCP_Geometric comparison")
    args = parser.parse_args()
    first_call_ms()
    backends = [True] if args.no_fallback or not _jit.HAVE_NUMBA else [True, False]
    if not _jit.HAVE_NUMBA:
        backends = [False]
    for res in RESOLUTIONS_M:
        bench_resolution(res, backends)
    if not args.no_mcp:
        versus_mcp()


if __name__ == "__main__":
    main()
