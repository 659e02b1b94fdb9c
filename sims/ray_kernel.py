"""The polygon world's lidar cast compiled: every ray against every wall segment, the nearest
crossing kept. The numpy version (``sims.world.cast_on_segments``, which runs without numba
and which the tests compare with) builds rays x segments arrays, about a tenth of a
full-stack run's time in virtual time; this loop does the same arithmetic in place."""

from __future__ import annotations

import math

import numpy as np

from rmr_algos._jit import jit

__all__ = ["cast_kernel"]


@jit
def cast_kernel(segments: np.ndarray, x: float, y: float, dx: np.ndarray, dy: np.ndarray,
                parallel_eps: float) -> np.ndarray:
    """Distance along each ray (unit vector ``dx``, ``dy``) from (x, y) to the first segment
    crossed, ``inf`` where none is: ``t = cross(p1 - o, e) / cross(d, e)`` with the crossing's
    ``u = cross(p1 - o, d) / cross(d, e)`` in [0, 1]."""
    out = np.full(dx.shape[0], math.inf)
    for k in range(segments.shape[0]):
        px, py = segments[k, 0] - x, segments[k, 1] - y
        ex, ey = segments[k, 2] - segments[k, 0], segments[k, 3] - segments[k, 1]
        cross_pe = px * ey - py * ex
        for i in range(dx.shape[0]):
            denom = dx[i] * ey - dy[i] * ex
            if abs(denom) <= parallel_eps:
                continue  # parallel: no crossing
            inv = 1.0 / denom
            u = (px * dy[i] - py * dx[i]) * inv
            t = cross_pe * inv
            if t > 0.0 and 0.0 <= u <= 1.0 and t < out[i]:
                out[i] = t
    return out
