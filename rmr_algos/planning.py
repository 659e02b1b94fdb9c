"""Path planning on the occupancy grid: the front door (config, result, cost field).

Obstacles cost as in Nav2's inflation layer (rmr_algos.costmap, .inflation): cells closer
than the robot's radius plus a small safety are lethal, and beyond that a cost decays with
the distance. Two planners:

- ``"floodfill"``: the course's wavefront (rmr_algos.floodfill) on the lethal mask,
  4-connected, waypoints at the turns, the number grid returned for display and checking.
- ``"astar"`` (default): cost-aware 8-connected A* (rmr_algos.astar), the path of least
  length times traversal factor, so it keeps to the middle of corridors and still threads a
  passage the lethal band leaves open; then shortened (rmr_algos.lineofsight) by chords that
  cost no more than the path they replace, when ``smooth``.

Everything metric is in the world frame (metres); cells are (row, col) with row 0 at the
bottom, as in rmr_algos.grid.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np

from rmr_algos.collision import hits_in_strip
from rmr_algos.costmap import (
    COST_SCALING,
    COST_WEIGHT,
    FIT_MARGIN_M,
    INFLATION_RADIUS_M,
    CostField,
    CostParams,
    RobotInField,
    cost_field,
)
from rmr_algos.grid import FREE_L, OCCUPIED_L, OccupancyGrid
from rmr_algos.inflation import LETHAL_SAFETY_M
from rmr_algos.kinematics import ROBOT_RADIUS_M
from rmr_algos.transform import Pose

__all__ = ["PlanConfig", "PlanResult", "plan", "inflate", "costs", "path_clear", "plan_ahead_clear", "Planner",
           "PLANNERS"]

Planner = Literal["floodfill", "astar"]
PLANNERS: tuple[str, ...] = ("floodfill", "astar")
START_SNAP_M = 0.3  # a robot that drifted into the lethal band may still leave it
GOAL_SNAP_M = 0.15  # a clicked goal near a wall moves a little, never through the wall (see docs)
_MS_PER_S = 1000.0


# Why a plan failed. "unreachable" and "start blocked" may be the map's fault (a closed door,
# an obstacle it lacks), so a navigator may try without it; the goal's own faults are final.
PlanFailure = Literal["start outside", "goal outside", "start blocked", "goal blocked", "unreachable", "error"]
MAP_MAY_BE_WRONG: frozenset[str] = frozenset({"unreachable", "start blocked"})


@dataclass(frozen=True)
class PlanConfig:
    """How to plan; hashable. ``robot_radius + margin`` is the lethal radius (``clearance_m``);
    the decaying cost reaches ``inflation_radius`` (see rmr_algos.costmap for the numbers)."""

    planner: Planner = "astar"
    robot_radius: float = ROBOT_RADIUS_M
    margin: float = LETHAL_SAFETY_M
    unknown_is_free: bool = True  # partially known maps: plan through the unexplored
    start_snap_m: float = START_SNAP_M
    goal_snap_m: float = GOAL_SNAP_M
    smooth: bool = True  # A* only: cost-checked shortcuts; the flood fill keeps the seed's turns
    inflation_radius: float = INFLATION_RADIUS_M
    cost_scaling: float = COST_SCALING  # 1/m, Nav2's cost_scaling_factor
    cost_weight: float = COST_WEIGHT  # 0: the shortest path that keeps the lethal clearance

    def __post_init__(self) -> None:
        if self.planner not in PLANNERS:
            raise ValueError(f"planner must be one of {PLANNERS}, got {self.planner!r}")
        for name in ("robot_radius", "margin", "start_snap_m", "goal_snap_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a non-negative number, got {value!r}")
        self.costs  # noqa: B018 - CostParams checks the cost numbers

    @property
    def clearance_m(self) -> float:
        """The lethal radius: the robot's centre keeps at least this far from obstacles."""
        return self.robot_radius + self.margin

    @property
    def costs(self) -> CostParams:
        return CostParams(self.clearance_m, self.inflation_radius, self.cost_scaling, self.cost_weight,
                          self.unknown_is_free)


@dataclass(frozen=True, eq=False)
class PlanResult:
    """A plan in world coordinates, with what a caller or the CLI's JSON needs."""

    reached: bool
    waypoints: tuple[tuple[float, float], ...]  # first = start (snapped), last = goal (see approach)
    length_m: float
    plan_ms: float  # search (and smoothing) time, without the cost field
    grid_shape: tuple[int, int]
    resolution_m: float
    planner: str
    reason: str = ""  # "" when reached, else a sentence for the user
    failure: PlanFailure | None = None  # why not, for a program: see PlanFailure
    cells: np.ndarray = field(default_factory=lambda: np.empty((0, 2), dtype=np.int64))
    numbers: np.ndarray | None = None  # the flood fill's number grid (floodfill only)
    cost_m: float = 0.0  # the waypoints' length weighted by the traversal factor (metres at factor 1)
    field: CostField | None = None  # the cost field planned on: the follower's clearance comes from it
    approach: bool = False  # the last segment runs inside the safety margin to a goal the robot fits at

    @classmethod
    def failed_on(cls, grid: OccupancyGrid, config: PlanConfig, failure: PlanFailure, reason: str) -> PlanResult:
        """A plan that could not be made on ``grid`` (for callers that plan elsewhere)."""
        return cls(False, (), 0.0, 0.0, grid.shape, grid.resolution, config.planner, reason=reason,
                   failure=failure)

    def to_json(self) -> dict[str, Any]:
        """The fields of ``rmr-tui plan --json`` (``reason`` only when it failed)."""
        fields = {
            "reached": self.reached,
            "length_m": round(self.length_m, 4),
            "waypoints": [[round(x, 4), round(y, 4)] for x, y in self.waypoints],
            "plan_ms": round(self.plan_ms, 3),
            "grid": list(self.grid_shape),
            "resolution_m": self.resolution_m,
            "planner": self.planner,
        }
        return fields if self.reached else {**fields, "reason": self.reason}


def costs(grid: OccupancyGrid, config: PlanConfig = PlanConfig()) -> CostField:
    """The cost field ``plan`` uses on ``grid`` (cached per grid contents)."""
    return cost_field(grid, config.costs)


def inflate(grid: OccupancyGrid, config: PlanConfig = PlanConfig()) -> np.ndarray:
    """Read-only mask of the lethal cells, where the robot's centre may not be (cached)."""
    return costs(grid, config).lethal


# ---- planning ----

def plan(
    grid: OccupancyGrid,
    start: tuple[float, float],
    goal: tuple[float, float],
    config: PlanConfig = PlanConfig(),
) -> PlanResult:
    """Plan from ``start`` to ``goal`` (world metres) on the grid's cost field."""
    field = costs(grid, config)
    blocked = field.lethal
    t0 = time.perf_counter()

    def failed(failure: PlanFailure, reason: str, numbers: np.ndarray | None = None) -> PlanResult:
        return PlanResult(False, (), 0.0, (time.perf_counter() - t0) * _MS_PER_S, grid.shape, grid.resolution,
                          config.planner, reason=reason, failure=failure, numbers=numbers, field=field)

    sx, sy = float(start[0]), float(start[1])
    gx, gy = float(goal[0]), float(goal[1])
    start_cell, goal_cell = _cells_of(grid, (sx, gx), (sy, gy))
    if start_cell is None:
        return failed("start outside", f"start {_fmt(sx, sy)} is outside the map")
    if goal_cell is None:
        return failed("goal outside", f"goal {_fmt(gx, gy)} is outside the map")
    start_point: tuple[float, float] = (sx, sy)
    goal_point: tuple[float, float] = (gx, gy)
    if blocked[start_cell]:
        start_cell = nearest_free(grid, blocked, sx, sy, config.start_snap_m)
        if start_cell is None:
            return failed("start blocked", f"start {_fmt(sx, sy)} is inside an inflated obstacle and no free cell "
                          f"lies within {config.start_snap_m:.2f} m")
        start_point = _centre(grid, start_cell)
    if blocked[goal_cell]:
        goal_cell = nearest_free(grid, blocked, gx, gy, config.goal_snap_m)
        if goal_cell is None:
            return failed("goal blocked", f"goal {_fmt(gx, gy)} is inside an inflated obstacle (closer than "
                          f"{config.clearance_m:.3f} m to a wall) and no free cell lies within "
                          f"{config.goal_snap_m:.2f} m")
        goal_point = _centre(grid, goal_cell)

    from rmr_algos import astar, floodfill, lineofsight  # the kernels (and numba) when first planned with

    numbers = None
    if config.planner == "floodfill":
        numbers = floodfill.wavefront(blocked, goal_cell, start_cell)
        cells = floodfill.descend(numbers, start_cell)
    else:
        cells = astar.astar(field.steps, field.shape, start_cell, goal_cell, step_range=field.step_range)
    if len(cells) == 0:
        return failed("unreachable", f"goal {_fmt(gx, gy)} is unreachable from {_fmt(sx, sy)}", numbers)

    # Continuous cell coordinates (row, col): exact ends, cell centres in between.
    points = cells.astype(np.float64) + 0.5 if len(cells) > 1 else np.zeros((2, 2))
    points[0] = _continuous(grid, *start_point)
    points[-1] = _continuous(grid, *goal_point)
    if config.planner == "astar" and config.smooth:
        keep, cost, length = lineofsight.smooth_path(blocked, field.factor, points)
        kept = points[keep]
    else:
        turns = config.planner == "floodfill" and len(cells) > 1
        keep = floodfill.turn_points(cells) if turns else np.arange(len(points))
        cost = lineofsight.stepwise_cost(field.factor, points)
        kept = points[keep]
        length = lineofsight.polyline_length(kept)
    xs = grid.origin_x + kept[1:-1, 1] * grid.resolution
    ys = grid.origin_y + kept[1:-1, 0] * grid.resolution
    waypoints = (start_point, *zip(xs.tolist(), ys.tolist(), strict=True), goal_point)
    length_m = length * grid.resolution
    approach = goal_point != (gx, gy) and field.fits(goal_point, (gx, gy), config.robot_radius, face_slack=False)
    if approach:
        # The goal is inside the safety margin but the robot fits there (a goal 25 cm from a
        # wall, say): the last few cm are driven as one straight segment, not given up.
        waypoints = (*waypoints, (gx, gy))
        length_m += math.hypot(gx - goal_point[0], gy - goal_point[1])
    return PlanResult(True, waypoints, length_m, (time.perf_counter() - t0) * _MS_PER_S, grid.shape,
                      grid.resolution, config.planner, cells=cells, numbers=numbers,
                      cost_m=cost * grid.resolution, field=field, approach=approach)


def nearest_free(
    grid: OccupancyGrid, blocked: np.ndarray, x: float, y: float, radius_m: float
) -> tuple[int, int] | None:
    """The free cell whose centre is nearest (x, y), if one lies within ``radius_m``."""
    reach = int(math.ceil(radius_m / grid.resolution)) + 1
    r0, c0 = (int(v) for v in grid.world_to_cell(x, y))
    rows, cols = blocked.shape
    r_lo, r_hi = max(r0 - reach, 0), min(r0 + reach + 1, rows)
    c_lo, c_hi = max(c0 - reach, 0), min(c0 + reach + 1, cols)
    if r_lo >= r_hi or c_lo >= c_hi:
        return None
    rr, cc = np.mgrid[r_lo:r_hi, c_lo:c_hi]
    cx, cy = grid.cell_to_world(rr, cc)
    dist = np.hypot(cx - x, cy - y)
    dist[blocked[r_lo:r_hi, c_lo:c_hi] | (dist > radius_m)] = np.inf
    k = int(np.argmin(dist))
    if not np.isfinite(dist.flat[k]):
        return None
    return int(rr.flat[k]), int(cc.flat[k])


def _cells_of(grid: OccupancyGrid, xs: tuple[float, ...], ys: tuple[float, ...]) -> list[tuple[int, int] | None]:
    """The cells holding the points, None for a point off the grid (or not finite)."""
    finite = [math.isfinite(x) and math.isfinite(y) for x, y in zip(xs, ys, strict=True)]
    rows, cols = grid.world_to_cell(np.where(finite, xs, 0.0), np.where(finite, ys, 0.0))
    n_rows, n_cols = grid.shape
    return [(int(r), int(c)) if ok and 0 <= r < n_rows and 0 <= c < n_cols else None
            for r, c, ok in zip(rows.tolist(), cols.tolist(), finite, strict=True)]


def _centre(grid: OccupancyGrid, cell: tuple[int, int]) -> tuple[float, float]:
    x, y = grid.cell_to_world(cell[0], cell[1])
    return float(x), float(y)


def _continuous(grid: OccupancyGrid, x: float, y: float) -> tuple[float, float]:
    return (y - grid.origin_y) / grid.resolution, (x - grid.origin_x) / grid.resolution


def _fmt(x: float, y: float) -> str:
    return f"({x:.2f}, {y:.2f})"


def path_clear(grid: OccupancyGrid, points: np.ndarray | list[tuple[float, float]],
               config: PlanConfig = PlanConfig(), skip_m: float = 0.0,
               lookahead_m: float = math.inf) -> bool:
    """Whether the polyline through ``points`` (metres) keeps the clearance from every
    obstacle, as the planner's inflation would.

    A navigator checks the rest of its path after every mapped scan, and the map changes
    with every scan, so inflating the whole grid each time would be wasted: this looks only
    at the cells within the clearance of points sampled along the path. The first
    ``skip_m`` of the path are not checked: a robot passing a wall at the clearance's edge
    must not find its own position blocked; nor is anything beyond ``lookahead_m`` (it will
    be, as the robot comes nearer).
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 2:
        return True
    rows, cols = _path_samples(grid, pts, skip_m, lookahead_m)
    if rows.size == 0:
        return True
    # Only the window round the samples matters: on a 1 cm map the whole grid is 400 000
    # cells and a disk of offsets per sample 2 400 more, which once stalled the event loop
    # for 100 ms. The nearest obstacle cell of each sample, from a k-d tree of the window's
    # obstacle cells, answers the same question (cell centres closer than the clearance).
    radius = config.clearance_m / grid.resolution
    reach = int(math.ceil(radius))
    n_rows, n_cols = grid.shape
    r0, r1 = max(int(rows.min()) - reach, 0), min(int(rows.max()) + reach + 1, n_rows)
    c0, c1 = max(int(cols.min()) - reach, 0), min(int(cols.max()) + reach + 1, n_cols)
    if r0 >= r1 or c0 >= c1:
        return True
    window = grid.log_odds[r0:r1, c0:c1]
    obstacles = window >= OCCUPIED_L
    if not config.unknown_is_free:
        obstacles |= window > FREE_L
    cells = np.argwhere(obstacles)
    if cells.size == 0:
        return True
    from scipy.spatial import cKDTree  # here, not at import: the console's start-up does not wait for it

    samples = np.column_stack((rows - r0, cols - c0)).astype(np.float64)
    distance, _ = cKDTree(cells).query(samples, distance_upper_bound=radius + 1.0)
    return not bool((distance < radius).any())


def plan_ahead_clear(grid: OccupancyGrid, ahead: np.ndarray, config: PlanConfig, approach: bool,
                     skip_m: float, lookahead_m: float) -> bool:
    """``path_clear`` for the rest of a plan (the robot's position first). A plan's last
    approach inside the margin (``PlanResult.approach``) need only keep the robot's radius
    and ``FIT_MARGIN_M``, as when it was planned."""
    if not approach:
        return path_clear(grid, ahead, config, skip_m, lookahead_m)
    before = ahead[:-1]
    if len(before) > 1 and not path_clear(grid, before, config, skip_m, lookahead_m):
        return False
    skipped = skip_m - float(np.hypot(*np.diff(before, axis=0).T).sum()) if len(before) > 1 else skip_m
    return path_clear(grid, ahead[-2:], replace(config, margin=FIT_MARGIN_M), max(0.0, skipped), lookahead_m)


def _path_samples(grid: OccupancyGrid, pts: np.ndarray, skip_m: float = 0.0,
                  lookahead_m: float = math.inf) -> tuple[np.ndarray, np.ndarray]:
    """Cells of points every half cell along the polyline, from ``skip_m`` to ``lookahead_m``."""
    seg = np.diff(pts, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    counts = np.maximum(1, np.ceil(lengths / (grid.resolution / 2.0)).astype(np.int64))
    which = np.repeat(np.arange(len(seg)), counts)
    t = (np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)) / np.repeat(counts, counts)
    samples = np.vstack([pts[which] + seg[which] * t[:, None], pts[-1:]])
    if skip_m > 0.0 or math.isfinite(lookahead_m):
        along = np.concatenate([[0.0], np.cumsum(lengths)])
        at = np.append(along[which] + lengths[which] * t, along[-1])
        samples = samples[(at >= skip_m) & (at <= lookahead_m)]
    return grid.world_to_cell(samples[:, 0], samples[:, 1])


def warm_up() -> None:
    """Compile (or load from numba's cache) every planner kernel on a tiny grid, so that the
    first real plan's ``plan_ms`` measures the search, not the compiler."""
    grid = OccupancyGrid(0.1, shape=(8, 8))
    for planner in ("astar", "floodfill"):
        plan(grid, (0.15, 0.15), (0.65, 0.45), PlanConfig(planner=planner, robot_radius=0.01, margin=0.0))
    # The regulator's and the strip watch's clearance kernels, first called while driving.
    robot = RobotInField(cost_field(grid), 0.01)
    robot.arc_fits(Pose(0.15, 0.15, 0.0), 0.1, 0.1, 0.5)
    robot.fits((0.15, 0.15), (0.6, 0.4))  # its own entry: loading arc_fits from the cache does not load it
    hits_in_strip(Pose(0.15, 0.15, 0.0), np.array([[0.3, 0.15], [0.3, 0.5]]), 0.01, 0.2, 0.5)
    hits_in_strip(Pose(0.15, 0.15, 0.0), np.array([[0.3, 0.15]]), 0.01, 0.2)
