"""The cost field's clearance checks compiled: whether the robot's disc fits along a segment,
and along an arc as chords.

The regulator asks before each arc it drives (a few hundred chords a second) and the
follower before each shortcut; as numpy calls each chord cost a ``linspace`` and five array
operations, a tenth of a full-stack run's time. The kernels sample exactly as the numpy
version (``CostField.fits``) does, which runs where numba is missing, and the tests compare
the two.
"""

from __future__ import annotations

import math

import numpy as np

from rmr_algos._jit import jit

__all__ = ["segment_fits", "arc_fits", "strip_hits"]


@jit
def segment_fits(distance: np.ndarray, origin_x: float, origin_y: float, resolution: float,
                 ax: float, ay: float, bx: float, by: float, need: float) -> bool:
    """Every sample, each half cell from a to b (both ends included), at least ``need`` from
    the nearest obstacle; samples off the grid pass."""
    length = math.hypot(bx - ax, by - ay)
    if not math.isfinite(length):
        return False
    n = max(2, math.ceil(2.0 * length / resolution) + 1)
    step = 1.0 / (n - 1)
    rows, cols = distance.shape
    for i in range(n):
        k = 1.0 if i == n - 1 else i * step  # as numpy's linspace: the last sample is b exactly
        r = math.floor((ay + (by - ay) * k - origin_y) / resolution)
        c = math.floor((ax + (bx - ax) * k - origin_x) / resolution)
        if 0 <= r < rows and 0 <= c < cols and not distance[r, c] >= need:
            return False
    return True


@jit
def arc_fits(distance: np.ndarray, origin_x: float, origin_y: float, resolution: float,
             x: float, y: float, theta: float, v: float, omega: float, horizon_s: float,
             steps: int, need: float) -> bool:
    """The arc (v, omega) from (x, y, theta) for ``horizon_s`` as ``steps`` chords (midpoint
    heading), each of which must fit."""
    dt = horizon_s / steps
    for _ in range(steps):
        theta_mid = theta + 0.5 * omega * dt
        nx, ny = x + v * dt * math.cos(theta_mid), y + v * dt * math.sin(theta_mid)
        if not segment_fits(distance, origin_x, origin_y, resolution, x, y, nx, ny, need):
            return False
        x, y, theta = nx, ny, theta + omega * dt
    return True


@jit
def strip_hits(hits_xy: np.ndarray, x0: float, y0: float, c: float, s: float, half: float, reach: float,
               curvature: float, straight: bool, end_half: float) -> int:
    """``collision.hits_in_strip`` as one loop over the hits (same arithmetic, same count):
    each hit carried into the robot's frame (cos ``c``, sin ``s`` of its heading), counted when
    ahead of the centre and in the swept strip or the end disc."""
    count = 0
    r = 0.0 if straight else 1.0 / curvature
    sign_r = 1.0 if r > 0.0 else (-1.0 if r < 0.0 else 0.0)
    end_x, end_y = reach, 0.0
    if not straight:
        turned = reach * curvature
        end_x, end_y = r * math.sin(turned), r * (1.0 - math.cos(turned))
    for i in range(hits_xy.shape[0]):
        dx, dy = hits_xy[i, 0] - x0, hits_xy[i, 1] - y0
        x = c * dx + s * dy
        y = -s * dx + c * dy
        if not x > 0.0:
            continue
        if straight:
            along, across = x, abs(y)
        else:
            across = abs(math.hypot(x, y - r) - abs(r))
            along = abs(r) * (math.atan2(x, sign_r * (r - y)) % (2.0 * math.pi))
        if (along < reach and across <= half) or math.hypot(x - end_x, y - end_y) <= end_half:
            count += 1
    return count
