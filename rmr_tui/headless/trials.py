"""`rmr-tui trials`: many headless runs in virtual time, in parallel, summarised.

Each trial is one start/goal pair under one seed, run by ``run_simulated`` in a worker
process (virtual time costs CPU only, so the machine's cores run trials side by side), or on
a Dask cluster (``--scheduler``: a room of lab PCs). The table compares navigators and
settings on what the competition scores: how often the robot arrives, how fast (against the
shortest-path bound: the shortest path on the true world divided by the top speed) and how
close it stops in truth. ``--worlds DIR`` runs a whole set of arenas (``rmr-tui world
generate`` writes them: ``DIR/NNN/world.txt``, ``map.txt``, ``pairs.txt``) and reports per
arena and overall.
"""

from __future__ import annotations

import math
import os
import random
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, replace
from pathlib import Path

from rmr_algos.grid import OccupancyGrid
from rmr_algos.kinematics import ROBOT_RADIUS_M
from rmr_algos.mapio import MapFormatError, load_map, read_text_file
from rmr_algos.odometry import Pose
from rmr_algos.planning import PlanConfig, plan
from rmr_tui.brain.config import BrainConfig
from rmr_tui.headless.limits import heading_problem, point_problem
from rmr_tui.headless.run import RunPlan, RunReport, run_simulated
from sims.world import SimWorld, start_problem

MIN_PAIR_DISTANCE_M = 2.0  # random pairs closer than this say little about a navigator
PAIR_CLEARANCE_M = ROBOT_RADIUS_M + 0.1  # random starts and goals keep off the walls
BOUND_RESOLUTION_M = 0.02  # the shortest-path bound is planned on the true world at this
MAX_BOUND_CELLS = 4_000_000  # ... unless that takes more cells than this (an 80 x 50 m world at 2 cm)
MAX_DRAWS = 10000


def short_number(value: float) -> str:
    """A coordinate as briefly as it reads: 1.5, not 1.50."""
    return f"{value:.2f}".rstrip("0").rstrip(".")


@dataclass(frozen=True)
class Pair:
    """One competition task: start pose and goal, in the world's frame."""

    start: Pose
    goal: tuple[float, float]

    def label(self) -> str:
        return (f"{short_number(self.start.x)},{short_number(self.start.y)},{math.degrees(self.start.theta):.0f}"
                f"→{short_number(self.goal[0])},{short_number(self.goal[1])}")


@dataclass(frozen=True)
class Arena:
    """One world of a set: the truth, the map the robot is given (None: no map) and its pairs."""

    name: str
    world_path: Path
    map_path: Path | None
    pairs: list[Pair]


@dataclass(frozen=True)
class Trial:
    pair_index: int  # over all the arenas' pairs, in order
    seed: int
    plan: RunPlan
    config: BrainConfig


def parse_pairs(path: Path) -> list[Pair]:
    """A pairs file: one ``SX,SY[,DEG] GX,GY`` per line; ``#`` starts a comment."""
    pairs = []
    for number, raw in enumerate(read_text_file(path).splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        try:
            start_text, goal_text = line.split()
            start = [float(v) for v in start_text.split(",")]
            gx, gy = (float(v) for v in goal_text.split(","))
            if len(start) not in (2, 3) or not all(math.isfinite(v) for v in (*start, gx, gy)):
                raise ValueError
        except ValueError:
            raise MapFormatError(f"{path}:{number}: expected 'SX,SY[,DEG] GX,GY', got {raw.strip()!r}") from None
        problem = point_problem(start[0], start[1]) or point_problem(gx, gy)
        problem = problem or (heading_problem(start[2]) if len(start) == 3 else None)
        if problem is not None:
            raise MapFormatError(f"{path}:{number}: {problem}; got {raw.strip()!r}")
        heading = math.radians(start[2]) if len(start) == 3 else 0.0
        pairs.append(Pair(Pose(start[0], start[1], heading), (gx, gy)))
    if not pairs:
        raise MapFormatError(f"{path}: no pairs")
    return pairs


class NoPairs(ValueError):
    """The world has no room for the pairs asked for."""


def random_pairs(world: SimWorld, count: int, seed: int) -> list[Pair]:
    """``count`` seeded pairs on the floor, clear of walls, reachable, far enough apart;
    NoPairs when the world has no room for them."""
    rng = random.Random(seed)
    truth = load_truth(world)
    xmin, ymin, xmax, ymax = world.bounds()
    pairs: list[Pair] = []
    for _ in range(MAX_DRAWS):
        if len(pairs) == count:
            return pairs
        sx, sy, gx, gy = (rng.uniform(lo, hi) for lo, hi in ((xmin, xmax), (ymin, ymax)) * 2)
        if math.hypot(gx - sx, gy - sy) < MIN_PAIR_DISTANCE_M:
            continue
        if any(start_problem(world, x, y, PAIR_CLEARANCE_M) for x, y in ((sx, sy), (gx, gy))):
            continue
        if not plan(truth, (sx, sy), (gx, gy), PlanConfig()).reached:
            continue
        pairs.append(Pair(Pose(sx, sy, rng.uniform(-math.pi, math.pi)), (gx, gy)))
    raise NoPairs(f"could not draw {count} pairs in this world (found {len(pairs)}): is its floor big enough?")


def load_truth(world: SimWorld) -> OccupancyGrid:
    """The true world as a grid, for random pairs and the shortest-path bound (coarser than
    ``BOUND_RESOLUTION_M`` for a world too big for ``MAX_BOUND_CELLS`` at that)."""
    xmin, ymin, xmax, ymax = world.bounds()
    resolution = max(BOUND_RESOLUTION_M, math.sqrt((xmax - xmin) * (ymax - ymin) / MAX_BOUND_CELLS))
    return world.known_map(resolution)


def shortest_paths(world: SimWorld, pairs: list[Pair]) -> list[float | None]:
    """Length of the shortest path for each pair on the true world that keeps the lethal
    clearance (no cost weight: the bound is the shortest way, not the safest)."""
    truth = load_truth(world)
    shortest = PlanConfig(cost_weight=0.0)
    lengths: list[float | None] = []
    for pair in pairs:
        result = plan(truth, (pair.start.x, pair.start.y), pair.goal, shortest)
        lengths.append(result.length_m if result.reached else None)
    return lengths


class NoArenas(ValueError):
    """A --worlds directory without a world set in it."""


ARENA_WORLD, ARENA_MAP, ARENA_PAIRS = "world.txt", "map.txt", "pairs.txt"


def load_arenas(directory: Path, with_maps: bool = True) -> list[Arena]:
    """The arenas under ``directory`` (one sub-directory each, in name order); without
    ``with_maps`` the robot is given no map (the bug's way)."""
    if not directory.is_dir():
        raise NoArenas(f"{directory}: not a directory of worlds")
    arenas = []
    for sub in sorted(p for p in directory.iterdir() if (p / ARENA_WORLD).is_file()):
        given = sub / ARENA_MAP
        arenas.append(Arena(sub.name, sub / ARENA_WORLD, given if with_maps and given.is_file() else None,
                            parse_pairs(sub / ARENA_PAIRS)))
    if not arenas:
        raise NoArenas(f"{directory}: no NNN/{ARENA_WORLD} with {ARENA_PAIRS} in it (see rmr-tui world generate)")
    return arenas


def make_trials(pairs: list[Pair], seeds: int, base: RunPlan, config: BrainConfig, first_index: int = 0) -> list[Trial]:
    return [
        Trial(first_index + i, seed, replace(base, goals=(pair.goal,), start=pair.start, seed=seed), config)
        for i, pair in enumerate(pairs) for seed in range(seeds)
    ]


def arena_trials(arenas: list[Arena], seeds: int, base: RunPlan, config: BrainConfig) -> list[Trial]:
    """Every pair of every arena under every seed; pair indices run on across arenas."""
    trials: list[Trial] = []
    first = 0
    for arena in arenas:
        arena_base = replace(base, world_path=arena.world_path, map_path=arena.map_path)
        trials += make_trials(arena.pairs, seeds, arena_base, config, first)
        first += len(arena.pairs)
    return trials


def recorded(trials: list[Trial], folder: Path) -> list[Trial]:
    """The same trials, each recorded as a bag ``folder/pair-NNN-seed-S`` (``--record``)."""
    return [replace(trial, plan=replace(trial.plan, record=folder / f"pair-{trial.pair_index:03d}-seed-{trial.seed}"))
            for trial in trials]


def _run_trial(trial: Trial) -> tuple[int, int, RunReport]:
    return trial.pair_index, trial.seed, run_simulated(trial.plan, trial.config)


Results = list[tuple[int, int, RunReport]]


def run_trials(trials: list[Trial], workers: int | None = None, progress: Callable[[int], None] | None = None,
               scheduler: str | None = None) -> Results:
    """Run every trial: on a Dask cluster at ``scheduler`` (``tcp://HOST:PORT``), else in
    parallel local processes when ``workers`` > 1; results in trial order."""
    if scheduler is not None:
        from rmr_tui.headless.cluster import run_on_cluster

        done = run_on_cluster(scheduler, _run_trial, trials, progress)
    else:
        done = _run_locally(trials, workers or os.cpu_count() or 1, progress)
    return sorted(done, key=lambda item: (item[0], item[1]))


def _run_locally(trials: list[Trial], workers: int, progress: Callable[[int], None] | None) -> Results:
    done: Results = []
    if workers == 1:
        for trial in trials:
            done.append(_run_trial(trial))
            if progress:
                progress(1)
        return done
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for future in as_completed([pool.submit(_run_trial, t) for t in trials]):
            done.append(future.result())
            if progress:
                progress(1)
    return done


def known_map_check(path: Path | None, resolution: float) -> None:
    """Fail early (one line) on a map that does not load, before spawning workers."""
    if path is not None:
        load_map(path, resolution=resolution)
