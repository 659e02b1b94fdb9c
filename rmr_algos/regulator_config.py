"""The position regulator's settings and the numbers behind them, in one place: the brain's
settings, the bug and the regulator read them from here.

``clearance_cap`` is the speed limit by clearance that the regulator applies: a narrow passage
is driven slowly, where a tracking error costs a bump.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from rmr_algos.inflation import LETHAL_RADIUS_M
from rmr_algos.kinematics import MAX_ANGULAR_SPEED_RAD_S, MAX_LINEAR_SPEED_M_S

__all__ = ["RegulatorMode", "REGULATOR_MODES", "RegulatorConfig", "clearance_cap"]

RegulatorMode = Literal["separate", "arc"]
REGULATOR_MODES: tuple[str, ...] = ("separate", "arc")

# Seed gains: 6 (m/s per m) on distance, 2 (rad/s per rad) on heading.
SEED_KP_DISTANCE = 6.0
SEED_KP_HEADING = 2.0
# Hysteresis of the "separate" mode: start driving below 10 deg, turn again above 30 deg.
TURN_DONE_DEG = 10.0
TURN_AGAIN_DEG = 30.0
# "arc": with the target further off the heading than this, turn in place first.
ARC_TURN_LIMIT_DEG = 60.0
# Between ARC_TURN_LIMIT and NEAR_WALL_ARC_LIMIT off the target's bearing an arc starts only
# if the robot fits along its first ARC_HORIZON_S (``Surroundings.arc_fits``): a wide arc
# first runs on along the heading, off the line the planner checked (seen: 11 cm for 60 deg
# at 0.5 m/s, from a start 41 cm from a wall and facing it, into the wall in 1.4 s). Below
# 20 deg the sweep is a few cm. The horizon is the time to turn 60 deg at half the top rate.
NEAR_WALL_ARC_LIMIT_DEG = 20.0
ARC_HORIZON_S = 1.0
# Near a final goal: stop turning once the goal lies within this fraction of the goal
# tolerance of the heading line; start turning again only past the larger fraction.
NEAR_LATERAL_STOP = 0.5
NEAR_LATERAL_START = 0.75
# Hold the arc to the circle through the target once the heading line misses it by more than
# this fraction of the tolerance (goal or pass); let go below CIRCLE_RELEASE of that.
CIRCLE_ENGAGE = 0.5
CIRCLE_RELEASE = 0.5
TINY_DISTANCE_M = 1e-9  # below this there is no direction to the target
STILL_SPEED_M_S = 1e-3  # a commanded speed below this is the law no longer pushing
# The clearance cap: SLOW_SPEED at the planner's lethal radius (the closest a plan comes to a
# wall), rising linearly to full speed at FULL_SPEED_CLEARANCE. At 0.3 m/s the tightest arc
# (v / max_turn) has a 16 cm radius against 26 cm at 0.5 m/s, and the ramp's brake stops in
# 1 cm. A 0.60 m gap (the box and wall: 12.5 cm a side) and anything wider is driven
# at full speed, a 0.55 m passage (0.275 m) at 0.45 m/s. (0.2 m/s here cost 2 % of the time
# on the tuning arenas and changed no outcome.)
SLOW_SPEED_M_S = 0.3
MAX_TURN_RAD_S = 1.9  # the Kobuki's gyro is specified to 110 deg/s (1.92 rad/s): no faster
SLOW_CLEARANCE_M = LETHAL_RADIUS_M
FULL_SPEED_CLEARANCE_M = 0.30


@dataclass(frozen=True)
class RegulatorConfig:
    """Gains, limits and tolerances of the position regulator (SI units, radians).

    ``ramp_fraction``/``brake_fraction`` are per control step, as a fraction of the limit
    (``max_speed`` for v, ``max_turn`` for omega). ``i_clamp_fraction`` bounds the integral
    term alone to that fraction of the output limit (anti-windup). ``brake_decel`` (m/s²), when
    given, also caps v at sqrt(2 a d) near a final goal, for a caller that limits braking.
    With a clearance given to ``step``, |v| is capped from ``slow_speed`` at ``slow_clearance``
    to ``max_speed`` at ``full_speed_clearance`` (see ``clearance_cap``).
    """

    mode: RegulatorMode = "arc"
    kp_distance: float = SEED_KP_DISTANCE
    ki_distance: float = 0.0
    kd_distance: float = 0.0
    kp_heading: float = SEED_KP_HEADING
    ki_heading: float = 0.0
    kd_heading: float = 0.0
    max_speed: float = 0.5
    max_turn: float = MAX_TURN_RAD_S
    ramp_fraction: float = 0.05
    brake_fraction: float = 0.2
    goal_tolerance: float = 0.02
    settle_tolerance: float = 0.003
    pass_tolerance: float = 0.25
    near_radius: float = 0.05
    turn_in_place_threshold: float = math.radians(TURN_DONE_DEG)
    turn_again_threshold: float = math.radians(TURN_AGAIN_DEG)
    arc_turn_limit: float = math.radians(ARC_TURN_LIMIT_DEG)
    near_wall_arc_limit: float = math.radians(NEAR_WALL_ARC_LIMIT_DEG)
    arc_horizon: float = ARC_HORIZON_S
    i_clamp_fraction: float = 1.0
    brake_decel: float | None = None
    slow_speed: float = SLOW_SPEED_M_S
    slow_clearance: float = SLOW_CLEARANCE_M
    full_speed_clearance: float = FULL_SPEED_CLEARANCE_M

    def __post_init__(self) -> None:
        if self.mode not in REGULATOR_MODES:
            raise ValueError(f"mode must be one of {REGULATOR_MODES}, not {self.mode!r}")
        gains = (self.kp_distance, self.ki_distance, self.kd_distance,
                 self.kp_heading, self.ki_heading, self.kd_heading)
        if not all(math.isfinite(g) and g >= 0.0 for g in gains):
            raise ValueError("gains must be finite and non-negative")
        if self.kp_distance <= 0.0 or self.kp_heading <= 0.0:
            raise ValueError("the proportional gains must be positive")
        if not 0.0 < self.max_speed <= MAX_LINEAR_SPEED_M_S:
            raise ValueError(f"max_speed must be in (0, {MAX_LINEAR_SPEED_M_S}] m/s")
        if not 0.0 < self.max_turn <= MAX_ANGULAR_SPEED_RAD_S:
            raise ValueError(f"max_turn must be in (0, {MAX_ANGULAR_SPEED_RAD_S:.4f}] rad/s")
        for name in ("ramp_fraction", "brake_fraction", "i_clamp_fraction"):
            value = getattr(self, name)
            if not 0.0 < value <= 1.0:
                raise ValueError(f"{name} must be in (0, 1], got {value!r}")
        if not 0.0 < self.settle_tolerance <= self.goal_tolerance:
            raise ValueError("need 0 < settle_tolerance <= goal_tolerance")
        if not 0.0 < self.goal_tolerance <= self.pass_tolerance:
            raise ValueError("need 0 < goal_tolerance <= pass_tolerance")
        if self.near_radius < self.goal_tolerance:
            raise ValueError("near_radius must be at least goal_tolerance")
        if not 0.0 < self.turn_in_place_threshold <= self.turn_again_threshold < math.pi:
            raise ValueError("need 0 < turn_in_place_threshold <= turn_again_threshold < pi")
        if self.brake_decel is not None and not (math.isfinite(self.brake_decel)
                                                 and self.brake_decel > 0.0):
            raise ValueError("brake_decel must be positive")
        if not (math.isfinite(self.slow_speed) and self.slow_speed > 0.0):
            raise ValueError("slow_speed must be positive")
        if not 0.0 <= self.slow_clearance < self.full_speed_clearance < math.inf:
            raise ValueError("need 0 <= slow_clearance < full_speed_clearance")


def clearance_cap(config: RegulatorConfig, clearance: float | None) -> float:
    """The top speed (m/s) at ``clearance`` metres from the nearest obstacle: ``slow_speed``
    at ``slow_clearance`` or less, ``max_speed`` from ``full_speed_clearance`` on, linear in
    between; ``max_speed`` when the clearance is not known (None)."""
    top = config.max_speed
    if clearance is None or not clearance < config.full_speed_clearance:  # also inf and nan
        return top
    slow = min(config.slow_speed, top)
    share = (clearance - config.slow_clearance) / (config.full_speed_clearance - config.slow_clearance)
    return slow + (top - slow) * min(max(share, 0.0), 1.0)
