"""Obstacle inflation as Nav2's inflation layer does it: a lethal disk and a decaying cost.

A planner that treats the robot as a point must keep its centre further than the robot's
radius (plus a small safety) from every obstacle: closer is *lethal*. Beyond that, a cost
that decays exponentially with the distance (Nav2's ``cost_scaling_factor``) and reaches
zero at the *inflation radius* makes a planner that minimises length plus cost keep to the
middle of corridors without closing the narrow ones. Both come from one Euclidean distance
transform (distance from every cell centre to the nearest obstacle cell centre), exact for
any radius.
"""

from __future__ import annotations

import numpy as np

from rmr_algos.kinematics import ROBOT_RADIUS_M

__all__ = ["LETHAL_SAFETY_M", "LETHAL_RADIUS_M", "distance_field", "lethal_mask", "decaying_cost"]

# Beyond the robot's radius: the localiser's 95th-percentile error (the target is <= 3 cm).
# The decaying cost, not this margin, keeps the path off the walls where there is room; a
# larger margin closes passages (2 x (0.175 + 0.03) = 0.41 m is the narrowest one threaded).
LETHAL_SAFETY_M = 0.03
LETHAL_RADIUS_M = ROBOT_RADIUS_M + LETHAL_SAFETY_M


def distance_field(obstacles: np.ndarray, resolution: float) -> np.ndarray:
    """Metres from every cell centre to the nearest obstacle cell centre (inf without any)."""
    obstacles = np.asarray(obstacles, dtype=bool)
    if not obstacles.any():
        return np.full(obstacles.shape, np.inf)
    from scipy import ndimage  # here, not at import: the console's start-up does not wait for it

    distance: np.ndarray = ndimage.distance_transform_edt(~obstacles) * resolution
    return distance


def lethal_mask(distance_m: np.ndarray, lethal_radius_m: float) -> np.ndarray:
    """Cells whose centre is closer than ``lethal_radius_m`` to an obstacle (obstacles too)."""
    lethal: np.ndarray = (distance_m < lethal_radius_m) | (distance_m == 0.0)
    return lethal


def decaying_cost(distance_m: np.ndarray, lethal_radius_m: float, inflation_radius_m: float,
                  scaling: float) -> np.ndarray:
    """Nav2's inflation cost, normalised to [0, 1]: 1 at the lethal radius, decaying as
    ``exp(-scaling * (d - lethal))``, shifted and rescaled to reach 0 at the inflation radius
    (Nav2 cuts it off there with a step; without the step a path gains nothing by sitting
    just outside the radius). Lethal cells get 1 too: callers mask them out.
    """
    span = max(inflation_radius_m - lethal_radius_m, 0.0)
    if span == 0.0:
        return np.where(distance_m < lethal_radius_m, 1.0, 0.0)
    floor = np.exp(-scaling * span)
    beyond = np.clip(distance_m - lethal_radius_m, 0.0, span)
    cost: np.ndarray = np.clip((np.exp(-scaling * beyond) - floor) / (1.0 - floor), 0.0, 1.0)
    return cost

