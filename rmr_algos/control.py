"""Going to a point: a PID position regulator.

The regulator turns a pose estimate and a target point into a body velocity (v, omega):
P, PI or PID on the distance (-> v) and on the heading error (-> omega), either turning in
place first ("separate", as the course seed does) or driving an arc ("arc"), with the seed's
speed ramp. Near a final goal it stops turning and creeps straight (forwards or backwards),
so a goal a few millimetres off-axis never starts a turn-in-place dance. Pure and
step-based: one ``step`` per control period, no clock, no I/O.

It takes an optional clearance (metres from the robot's centre to the nearest obstacle, from
the planner's distance field) and caps the speed where it is small (``clearance_cap``), and
optional ``Surroundings`` it asks before a wide arc. Its settings are in
``rmr_algos.regulator_config``; the waypoint follower on top of it is ``rmr_algos.follower``.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple, Protocol

from rmr_algos.geometry import wrap_angle
from rmr_algos.odometry import Pose
from rmr_algos.regulator_config import (
    CIRCLE_ENGAGE,
    CIRCLE_RELEASE,
    NEAR_LATERAL_START,
    NEAR_LATERAL_STOP,
    STILL_SPEED_M_S,
    TINY_DISTANCE_M,
    RegulatorConfig,
    RegulatorMode,
    clearance_cap,
)

__all__ = ["RegulatorMode", "RegulatorConfig", "Pid", "PositionRegulator", "Surroundings", "ramp_toward",
           "clearance_cap"]


def ramp_toward(current: float, target: float, up: float, down: float) -> float:
    """Move ``current`` towards ``target``: |value| grows by at most ``up`` per call and
    shrinks by at most ``down`` (braking may be quicker than speeding up).

    Crossing zero counts as braking to zero first, then speeding up from zero.
    """
    if current == 0.0 or current * target > 0.0:
        if abs(target) >= abs(current):  # speeding up (or holding)
            return current + max(-up, min(up, target - current))
        return current + max(-down, min(down, target - current))  # slowing, same sign
    # Opposite sign (or target zero): brake towards zero; if zero is reached, go on.
    if abs(current) > down:
        return current - math.copysign(down, current)
    if target == 0.0:
        return 0.0
    return math.copysign(min(abs(target), up), target)


class Surroundings(Protocol):
    """What the follower may ask of the map round the robot (a planner's cost field)."""

    def fits(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Whether the robot fits all along the straight line a-b."""
        ...

    def arc_fits(self, pose: Pose, v: float, omega: float, horizon_s: float) -> bool:
        """Whether the robot fits all along the arc (v, omega) from ``pose`` for ``horizon_s``."""
        ...


class Pid:
    """One PID channel with a clamped, conditionally integrated integral (anti-windup).

    The derivative is taken on the measurement: the caller passes the rate at which the
    error changes because the robot moved (the setpoint held still), so a new target makes
    no derivative kick.
    """

    def __init__(self, kp: float, ki: float, kd: float, limit: float,
                 i_clamp_fraction: float = 1.0) -> None:
        self.kp, self.ki, self.kd, self.limit = kp, ki, kd, limit
        self.i_limit = i_clamp_fraction * limit / ki if ki > 0.0 else 0.0
        self.integral = 0.0

    def reset(self) -> None:
        self.integral = 0.0

    def step(self, error: float, error_rate: float, dt: float) -> float:
        """The output, clamped to ±limit, for ``error`` and its plant-driven ``error_rate``."""
        pd = self.kp * error + self.kd * error_rate
        if self.ki > 0.0:
            unclamped = pd + self.ki * self.integral
            # Integrate only while that does not push a saturated output further out.
            if abs(unclamped) < self.limit or error * unclamped < 0.0:
                self.integral = max(-self.i_limit,
                                    min(self.i_limit, self.integral + error * dt))
        out = pd + self.ki * self.integral
        return max(-self.limit, min(self.limit, out))


class _Geometry(NamedTuple):
    """The target seen from the robot: distance, heading error, and its rates."""

    distance: float
    heading_error: float  # bearing of the target minus heading, in [-pi, pi)
    closing_speed: float  # how fast the robot approaches the target (m/s), from the poses
    forward_speed: float  # speed along the heading (m/s), from the poses
    turn_rate: float  # heading rate (rad/s), from the poses


def _tight_enough(v: float, omega: float, geo: _Geometry,
                  max_turn: float) -> tuple[float, float]:
    """Make the arc driven (curvature omega / v) at least as tight as the circle through the
    target tangent to the heading (curvature 2 sin(e) / d): turn harder, or if even
    ``max_turn`` is not enough, drive slower.

    Without this the seed's gains orbit the goal: inside v / kp_heading of it (25 cm at
    0.5 m/s) the bearing swings faster than the P law turns. On that circle the heading
    error shrinks at half the turn rate.
    """
    lateral = geo.distance * abs(math.sin(geo.heading_error))
    if lateral <= TINY_DISTANCE_M or v <= 0.0:
        return v, omega
    curvature = 2.0 * lateral / (geo.distance * geo.distance)
    needed = curvature * v
    if omega * math.copysign(1.0, geo.heading_error) >= needed:  # turning enough, that way
        return v, omega
    if needed <= max_turn:
        return v, math.copysign(needed, geo.heading_error)
    return max_turn / curvature, math.copysign(max_turn, geo.heading_error)


class PositionRegulator:
    """Drives towards one target point at a time; ``step`` once per control period."""

    def __init__(self, config: RegulatorConfig = RegulatorConfig(), surroundings: Surroundings | None = None) -> None:
        self.config = config
        self.surroundings = surroundings
        c = config
        self.distance_pid = Pid(c.kp_distance, c.ki_distance, c.kd_distance, c.max_speed,
                                c.i_clamp_fraction)
        self.heading_pid = Pid(c.kp_heading, c.ki_heading, c.kd_heading, c.max_turn,
                               c.i_clamp_fraction)
        self.reset()

    def reset(self) -> None:
        """Forget the integrals, the last pose, the state machine and the ramp (stopped)."""
        self.distance_pid.reset()
        self.heading_pid.reset()
        self.v = 0.0
        self.omega = 0.0
        self._last_pose: Pose | None = None
        self._target: tuple[float, float] | None = None
        self._turning: bool | None = None  # "separate" mode: turning in place?
        self._aligning: bool | None = None  # near a final goal: turning to face it?
        self._circling = False  # holding the arc at least as tight as the circle to the target?
        self.arrived = False  # stopped at a final goal

    # ---- one control step ----

    def step(self, pose: Pose, target_xy: tuple[float, float] | Sequence[float],
             dt: float, final: bool, clearance: float | None = None,
             forward_blocked: bool = False) -> tuple[float, float]:
        """(v m/s, omega rad/s) towards ``target_xy`` from the estimate ``pose``.

        ``final`` marks the goal: the robot stops within ``goal_tolerance`` of it, and
        creeps rather than turns inside ``near_radius``. A non-final target is driven
        through at speed. ``dt`` (s, > 0) feeds the integral and derivative terms only;
        the ramp counts control steps, as the seed's does. ``clearance`` (metres to the
        nearest obstacle, None if unknown) caps the speed (``clearance_cap``);
        ``forward_blocked`` (something is in the way ahead) allows no forward motion.
        """
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be positive and finite, got {dt!r}")
        target = (float(target_xy[0]), float(target_xy[1]))
        if target != self._target:  # a new target: its integrals start from zero
            self.distance_pid.reset()
            self.heading_pid.reset()
            self._target = target
            self.arrived = False
            self._turning = None
            self._aligning = None
            self._circling = False
        geo = self._geometry(pose, target, dt)
        self._last_pose = pose
        c = self.config
        if final and self._arrived(geo):
            self.arrived = True
            self.v = self.omega = 0.0
            return 0.0, 0.0
        if final and geo.distance < c.near_radius:
            v, omega = self._near_goal(geo, dt)
        else:
            self._aligning = None
            if c.mode == "separate":
                v, omega = self._separate(geo, dt)
            else:
                v, omega = self._arc(pose, geo, dt)
            if self._circling_needed(geo, c.goal_tolerance if final else c.pass_tolerance):
                v, omega = _tight_enough(v, omega, geo, c.max_turn)
        if final and c.brake_decel is not None:
            cap = math.sqrt(2.0 * c.brake_decel * geo.distance)
            v = max(-cap, min(cap, v))
        cap = clearance_cap(c, clearance)
        return self._ramp(max(-cap, min(0.0 if forward_blocked else cap, v)), omega)

    def _arrived(self, geo: _Geometry) -> bool:
        """Inside ``goal_tolerance``, keep closing in until within ``settle_tolerance``, until
        driving on along the line could gain less than that (the goal abeam, behind, or only
        off to the side), or once the law itself stops pushing: the competition scores how
        close the robot stops, so stopping at the tolerance's edge wastes it. The closing
        speed is the command's, not the poses': the localiser's millimetre corrections
        between scans made a measured speed flicker below zero anywhere inside the tolerance."""
        c = self.config
        if geo.distance >= c.goal_tolerance:
            return False
        if geo.distance < c.settle_tolerance or abs(self.v) < STILL_SPEED_M_S:
            return True
        ahead = geo.distance * math.cos(geo.heading_error) * math.copysign(1.0, self.v)
        return ahead < c.settle_tolerance  # what driving on along this line could still gain

    # ---- laws ----

    def _geometry(self, pose: Pose, target: tuple[float, float], dt: float) -> _Geometry:
        dx, dy = target[0] - pose.x, target[1] - pose.y
        distance = math.hypot(dx, dy)
        heading_error = 0.0
        if distance > TINY_DISTANCE_M:
            heading_error = wrap_angle(math.atan2(dy, dx) - pose.theta)
        closing = forward = turn_rate = 0.0
        last = self._last_pose
        if last is not None:
            mx, my = pose.x - last.x, pose.y - last.y
            if distance > TINY_DISTANCE_M:
                closing = (mx * dx + my * dy) / distance / dt
            forward = (mx * math.cos(pose.theta) + my * math.sin(pose.theta)) / dt
            turn_rate = wrap_angle(pose.theta - last.theta) / dt
        return _Geometry(distance, heading_error, closing, forward, turn_rate)

    def _circling_needed(self, geo: _Geometry, tolerance: float) -> bool:
        """Whether the heading line misses the target by more than the slack, with hysteresis.

        A target that the heading line passes within the slack needs no tighter arc: while
        the robot drives and turns towards the target (``_turn`` never turns away), that
        offset only shrinks. The hysteresis keeps noise in the estimate from toggling the
        circle on and off every step.
        """
        lateral = geo.distance * abs(math.sin(geo.heading_error))
        slack = CIRCLE_ENGAGE * tolerance
        self._circling = lateral > (CIRCLE_RELEASE * slack if self._circling else slack)
        return self._circling

    def _speed(self, distance_error: float, geo: _Geometry, dt: float) -> float:
        return self.distance_pid.step(distance_error, -geo.closing_speed, dt)

    def _turn(self, heading_error: float, geo: _Geometry, dt: float) -> float:
        """The heading PID, never turning away from the target: an integral left over from
        an earlier turn may hold the turn back, but never reverse it (that would swing the
        heading line away from the goal and back)."""
        omega = self.heading_pid.step(heading_error, -geo.turn_rate, dt)
        return 0.0 if omega * heading_error < 0.0 else omega

    def _arc(self, pose: Pose, geo: _Geometry, dt: float) -> tuple[float, float]:
        """v and omega together, v scaled by cos(heading error); beyond ``arc_turn_limit`` it
        turns in place first: a wide arc towards a target far off the heading would leave the
        straight line the planner checked for obstacles. Beyond ``near_wall_arc_limit`` it
        arcs only where the surroundings say the robot fits along the arc."""
        c = self.config
        error = abs(geo.heading_error)
        omega = self._turn(geo.heading_error, geo, dt)
        if error > c.arc_turn_limit:
            return 0.0, omega
        v = self._speed(geo.distance, geo, dt) * max(0.0, math.cos(geo.heading_error))
        if error > c.near_wall_arc_limit and self.surroundings is not None \
                and not self.surroundings.arc_fits(pose, v, omega, c.arc_horizon):
            return 0.0, omega
        return v, omega

    def _separate(self, geo: _Geometry, dt: float) -> tuple[float, float]:
        """Turn in place until the heading error is small, then drive while correcting."""
        c = self.config
        err = abs(geo.heading_error)
        if self._turning is None:
            self._turning = err >= c.turn_in_place_threshold
        elif self._turning and err < c.turn_in_place_threshold:
            self._turning = False
        elif not self._turning and err > c.turn_again_threshold:
            self._turning = True
        omega = self._turn(geo.heading_error, geo, dt)
        if self._turning:
            return 0.0, omega
        return self._speed(geo.distance, geo, dt), omega

    def _near_goal(self, geo: _Geometry, dt: float) -> tuple[float, float]:
        """Inside ``near_radius`` of the goal: face it (forwards or backwards, whichever is the
        smaller turn) only if the heading line misses it, then creep straight along that line."""
        c = self.config
        along = geo.distance * math.cos(geo.heading_error)  # signed: negative = behind
        lateral = abs(geo.distance * math.sin(geo.heading_error))
        if self._aligning is None:
            self._aligning = lateral > NEAR_LATERAL_STOP * c.goal_tolerance
        elif self._aligning and lateral < NEAR_LATERAL_STOP * c.goal_tolerance:
            self._aligning = False
        elif not self._aligning and lateral > NEAR_LATERAL_START * c.goal_tolerance:
            self._aligning = True
        if self._aligning:
            facing = geo.heading_error if along >= 0.0 else wrap_angle(geo.heading_error + math.pi)
            return 0.0, self._turn(facing, geo, dt)
        return self.distance_pid.step(along, -geo.forward_speed, dt), 0.0

    def _ramp(self, v: float, omega: float) -> tuple[float, float]:
        c = self.config
        v = max(-c.max_speed, min(c.max_speed, v))
        omega = max(-c.max_turn, min(c.max_turn, omega))
        self.v = ramp_toward(self.v, v, c.ramp_fraction * c.max_speed,
                             c.brake_fraction * c.max_speed)
        self.omega = ramp_toward(self.omega, omega, c.ramp_fraction * c.max_turn,
                                 c.brake_fraction * c.max_turn)
        return self.v, self.omega
