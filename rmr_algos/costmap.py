"""The planners' cost field of a grid: distance, lethal mask and traversal factor, cached.

One distance transform per grid version gives everything a plan and its navigator need:
the lethal mask (flood fill, A*, snapping), the factor ``1 + weight * cost`` that A* and the
smoothing multiply lengths by, the same factor quantised for A*'s integer kernel, and the
clearance at the robot for the regulator (a lookup per control step). A navigator replanning
at the scan rate pays the transform only when the map changed: the cache keys on the grid's
contents stamp, which every change renews and a copy shares, so the worker thread's copy of
an unchanged map costs a lookup.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from rmr_algos._jit import use_jit as _use_jit
from rmr_algos.grid import OccupancyGrid
from rmr_algos.inflation import LETHAL_RADIUS_M, decaying_cost, distance_field, lethal_mask
from rmr_algos.odometry import Pose

__all__ = ["CostParams", "CostField", "RobotInField", "cost_field", "FACTOR_QUANTUM", "INFLATION_RADIUS_M",
           "COST_SCALING", "COST_WEIGHT"]

# Nav2's inflation layer (inflation_radius, cost_scaling_factor) and Smac's
# cost_travel_multiplier, chosen for this robot in docs/algorithms.md ("The cost field").
INFLATION_RADIUS_M = 1.0  # the field spans a 2 m wide space: its middle still costs least
COST_SCALING = 5.0  # 1/m: the cost halves every 14 cm, 5 % of its peak in a 1.5 m corridor's middle
COST_WEIGHT = 1.0  # a step beside the lethal band costs two free steps (Smac's default is 2)
# A* runs on integers: the factor in units of 1/64 (1.6 %), so a straight free step is 128.
FACTOR_QUANTUM = 64
_CACHE_SIZE = 4
ARC_CHORD_RAD = 0.2  # an arc is checked as chords of at most this much turn
FIT_MARGIN_M = 0.01  # what ``fits`` keeps beyond the robot's radius: the map's and the pose's error


@dataclass(frozen=True)
class CostParams:
    """How obstacles cost: the lethal radius, then Nav2's decay out to the inflation radius."""

    lethal_radius_m: float = LETHAL_RADIUS_M
    inflation_radius_m: float = INFLATION_RADIUS_M
    scaling: float = COST_SCALING
    weight: float = COST_WEIGHT
    unknown_is_free: bool = True

    def __post_init__(self) -> None:
        for name in ("lethal_radius_m", "inflation_radius_m", "weight"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be a non-negative number, got {value!r}")
        if not (math.isfinite(self.scaling) and self.scaling > 0.0):
            raise ValueError(f"scaling must be positive, got {self.scaling!r}")


@dataclass(frozen=True, eq=False)
class CostField:
    """One grid version's costs; every array read-only, rows and columns as in the grid."""

    distance_m: np.ndarray  # cell centre to the nearest obstacle cell centre (inf: none)
    lethal: np.ndarray  # bool: the robot's centre may not be here
    factor: np.ndarray  # 1 + weight * cost (1 far from obstacles, 1 + weight at the lethal band)
    steps: np.ndarray  # flat int32 of the grid padded by one cell: factor * FACTOR_QUANTUM, 0 = lethal
    step_range: tuple[int, int]  # the least and most a free cell's step costs: A*'s heuristic and queue
    resolution: float
    origin_x: float
    origin_y: float
    params: CostParams

    @property
    def shape(self) -> tuple[int, int]:
        rows, cols = self.lethal.shape
        return int(rows), int(cols)

    def clearance_at(self, x: float, y: float) -> float:
        """Metres from (x, y)'s cell to the nearest obstacle of this field; inf off the grid,
        where the field knows no obstacle. A constant-time lookup, for every control step."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return math.inf
        r = math.floor((y - self.origin_y) / self.resolution)
        c = math.floor((x - self.origin_x) / self.resolution)
        rows, cols = self.shape
        if not (0 <= r < rows and 0 <= c < cols):
            return math.inf
        return float(self.distance_m[r, c])

    def fits(self, a: tuple[float, float], b: tuple[float, float], radius: float, face_slack: bool = True,
             *, use_jit: bool | None = None) -> bool:
        """Whether a disc of ``radius`` keeps ``FIT_MARGIN_M`` from every obstacle of this
        field all along the segment a-b, sampled every half cell. A cell's distance is to
        the obstacle cell's centre, and the face may lie up to half a cell nearer: with
        ``face_slack`` that half cell is taken off (certain, for shortcuts and arcs); without
        it the check trusts the centres (for a goal's last approach, which the lidar's watch
        on the way ahead guards). Off the grid the field knows no obstacle. ``use_jit``: the
        compiled kernel (``fit_kernels``) or these numpy lines; None, the kernel if numba is there."""
        need = radius + FIT_MARGIN_M + (self.resolution / 2.0 if face_slack else 0.0)
        if _use_jit(use_jit):
            from rmr_algos import fit_kernels  # numba when first asked, not at import

            return bool(fit_kernels.segment_fits(self.distance_m, self.origin_x, self.origin_y, self.resolution,
                                                 float(a[0]), float(a[1]), float(b[0]), float(b[1]), need))
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        if not math.isfinite(length):
            return False
        k = np.linspace(0.0, 1.0, max(2, math.ceil(2.0 * length / self.resolution) + 1))
        rows = np.floor((a[1] + (b[1] - a[1]) * k - self.origin_y) / self.resolution).astype(np.int64)
        cols = np.floor((a[0] + (b[0] - a[0]) * k - self.origin_x) / self.resolution).astype(np.int64)
        inside = (rows >= 0) & (rows < self.shape[0]) & (cols >= 0) & (cols < self.shape[1])
        return bool((self.distance_m[rows[inside], cols[inside]] >= need).all())


def build_cost_field(grid: OccupancyGrid, params: CostParams) -> CostField:
    """The cost field of ``grid`` now (uncached; see ``cost_field``)."""
    obstacles = grid.occupied()
    if not params.unknown_is_free:
        obstacles |= grid.unknown()
    distance = distance_field(obstacles, grid.resolution)
    lethal = lethal_mask(distance, params.lethal_radius_m)
    cost = decaying_cost(distance, params.lethal_radius_m, params.inflation_radius_m, params.scaling)
    factor = 1.0 + params.weight * cost
    steps = np.zeros((lethal.shape[0] + 2, lethal.shape[1] + 2), dtype=np.int32)
    steps[1:-1, 1:-1] = np.where(lethal, 0, np.rint(factor * FACTOR_QUANTUM)).astype(np.int32)
    for array in (distance, lethal, factor, steps):
        array.setflags(write=False)
    free = steps[steps > 0]
    step_range = (int(free.min()), int(free.max())) if free.size else (FACTOR_QUANTUM, FACTOR_QUANTUM)
    return CostField(distance, lethal, factor, steps.reshape(-1), step_range, grid.resolution,
                     grid.origin_x, grid.origin_y, params)


@dataclass(frozen=True)
class RobotInField:
    """The robot's disc in a cost field: the ``Surroundings`` a waypoint follower asks."""

    field: CostField
    radius: float

    def fits(self, a: tuple[float, float], b: tuple[float, float], *, use_jit: bool | None = None) -> bool:
        return self.field.fits(a, b, self.radius, use_jit=use_jit)

    def arc_fits(self, pose: Pose, v: float, omega: float, horizon_s: float, *, use_jit: bool | None = None) -> bool:
        """The arc (v, omega) from ``pose`` for ``horizon_s``, as chords of at most half a
        cell, each of which must fit (``use_jit`` as in ``CostField.fits``)."""
        x, y, theta = pose.x, pose.y, pose.theta
        steps = max(1, math.ceil(2.0 * abs(v) * horizon_s / self.field.resolution),
                    math.ceil(abs(omega) * horizon_s / ARC_CHORD_RAD))
        if _use_jit(use_jit):
            from rmr_algos import fit_kernels  # numba when first asked, not at import

            f = self.field
            need = self.radius + FIT_MARGIN_M + f.resolution / 2.0
            return bool(fit_kernels.arc_fits(f.distance_m, f.origin_x, f.origin_y, f.resolution, float(x), float(y),
                                             float(theta), float(v), float(omega), float(horizon_s), int(steps), need))
        dt = horizon_s / steps
        for _ in range(steps):
            theta_mid = theta + 0.5 * omega * dt
            nx, ny = x + v * dt * math.cos(theta_mid), y + v * dt * math.sin(theta_mid)
            if not self.fits((x, y), (nx, ny), use_jit=False):
                return False
            x, y, theta = nx, ny, theta + omega * dt
        return True


_cache: OrderedDict[tuple[object, ...], CostField] = OrderedDict()
_cache_lock = threading.Lock()  # the planner's worker thread and the event loop both ask


def cost_field(grid: OccupancyGrid, params: CostParams = CostParams()) -> CostField:
    """The cost field of ``grid``, cached on its contents stamp and ``params``: a copy of an
    unchanged grid (what the planner's worker thread plans on) hits the original's field."""
    key = (grid.contents, params)
    with _cache_lock:
        hit = _cache.get(key)
        if hit is not None:
            _cache.move_to_end(key)
            return hit
    field = build_cost_field(grid, params)
    with _cache_lock:
        _cache[key] = field
        while len(_cache) > _CACHE_SIZE:
            _cache.popitem(last=False)
    return field
