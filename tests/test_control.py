"""The position regulator and the waypoint follower, in closed loop.

Two plants: the exact unicycle (rmr_algos.kinematics.integrate_pose) and the real simulator
fed with the real command bytes, whose feedback is decoded and integrated by the real
odometry, so the rounding of mm/s and of the arc radius is in the loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rmr_algos.control import Pid, PositionRegulator, ramp_toward
from rmr_algos.follower import Command, WaypointFollower
from rmr_algos.geometry import wrap_angle
from rmr_algos.kinematics import integrate_pose
from rmr_algos.odometry import Odometry, Pose
from rmr_algos.regulator_config import RegulatorConfig, clearance_cap
from rmr_tui.link.kobuki import STOP, decode_feedback, encode_commands, velocity_to_base_control
from sims.simulator import Simulator
from sims.world import World

DT = 0.02  # 50 Hz, the real base's feedback rate
AFTER_DONE_S = 0.6  # keep stepping this long after arrival: it must stay stopped
APPROACH_M = 0.15  # the approach direction is taken from the last pose this far away
MAX_OVERSHOOT_M = 0.03
LAST_STRETCH_M = 0.5  # omega sign changes are counted within this distance of the goal
MAX_SIGN_CHANGES = 2
# Smaller turn rates do not count as a swing: the base's wheel speeds come in 1 mm/s steps,
# 2 mm/s / b = 0.0087 rad/s, and the gyro's 0.01 deg quantum makes omega hover around zero.
OMEGA_FLOOR = 0.005
EPS = 1e-9
MODES = ("arc", "separate")
OPEN_FIELD = World((np.array([[-20.0, -20.0], [20.0, -20.0], [20.0, 20.0], [-20.0, 20.0]]),))


@dataclass
class Trace:
    """One closed-loop run: the estimate, the commands and the follower's flags per step."""

    xy: np.ndarray  # (N, 2) estimate before each step
    theta: np.ndarray
    v: np.ndarray
    w: np.ndarray
    done: np.ndarray
    index: np.ndarray
    distance: np.ndarray  # distance_to_goal reported by the follower
    true_xy: np.ndarray  # (N, 2) true position (the same as xy for the unicycle)

    @property
    def done_step(self) -> int | None:
        hits = np.flatnonzero(self.done)
        return int(hits[0]) if hits.size else None


def _record(rows: list[tuple]) -> Trace:
    a = np.array(rows, dtype=float)
    return Trace(a[:, 0:2], a[:, 2], a[:, 3], a[:, 4], a[:, 5].astype(bool),
                 a[:, 6].astype(int), a[:, 7], a[:, 8:10])


def _time_limit(follower: WaypointFollower, start: Pose) -> float:
    pts = np.vstack([[start.x, start.y], follower.waypoints])
    length = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    return 2.0 * length / follower.config.max_speed + 8.0


def drive_unicycle(follower: WaypointFollower, start: Pose) -> Trace:
    """Close the loop around the exact unicycle at 50 Hz."""
    x, y, th = start.x, start.y, start.theta
    rows: list[tuple] = []
    stop_after: int | None = None
    for k in range(int(_time_limit(follower, start) / DT)):
        c = follower.step(Pose(x, y, wrap_angle(th)), DT)
        rows.append((x, y, th, c.v, c.omega, c.done, c.index, c.distance_to_goal, x, y))
        if c.done and stop_after is None:
            stop_after = k + int(AFTER_DONE_S / DT)
        if stop_after is not None and k >= stop_after:
            break
        x, y, th = integrate_pose(x, y, th, c.v, c.omega, DT)
    return _record(rows)


def drive_simulator(follower: WaypointFollower, start: Pose) -> Trace:
    """Close the loop through the simulator: command bytes in, feedback bytes out, odometry."""
    sim = Simulator(OPEN_FIELD, start=start, feedback_hz=1.0 / DT)
    odometry = Odometry("gyro", start=start)
    sim.receive_base(encode_commands(STOP))  # the bridge answers once it has heard us
    rows: list[tuple] = []
    stop_after: int | None = None
    steps = 0
    for k in range(1, int(_time_limit(follower, start) / DT)):
        for stream, data in sim.advance_to(k * DT):
            if stream != "base":
                continue
            fb = decode_feedback(data)
            assert fb.basic is not None and fb.inertial is not None
            pose = odometry.update(fb.basic.encoder_left, fb.basic.encoder_right,
                                   fb.inertial.heading_rad)
            c = follower.step(pose, DT)
            truth = sim.true_pose
            rows.append((pose.x, pose.y, pose.theta, c.v, c.omega, c.done, c.index,
                         c.distance_to_goal, truth.x, truth.y))
            sim.receive_base(encode_commands(velocity_to_base_control(c.v, c.omega)))
            if c.done and stop_after is None:
                stop_after = steps + int(AFTER_DONE_S / DT)
            steps += 1
        if stop_after is not None and steps >= stop_after:
            break
    return _record(rows)


def sign_changes(values: np.ndarray, floor: float = OMEGA_FLOOR) -> int:
    s = np.sign(values[np.abs(values) > floor])
    return int(np.count_nonzero(s[1:] != s[:-1]))


def overshoot(trace: Trace, start: Pose, goal: np.ndarray) -> float:
    """The farthest the estimate went past the goal along the final approach direction."""
    far = np.flatnonzero(np.hypot(*(trace.xy - goal).T) >= APPROACH_M)
    origin = trace.xy[far[-1]] if far.size else np.array([start.x, start.y])
    direction = goal - origin
    norm = float(np.hypot(*direction))
    if norm < 0.03:  # a goal this close has no approach direction to speak of
        return 0.0
    tail = trace.xy[far[-1]:] if far.size else trace.xy
    return float(((tail - goal) @ (direction / norm)).max())


def check_arrival(trace: Trace, start: Pose, goal: np.ndarray, cfg: RegulatorConfig) -> None:
    """Every requirement on a run that ends at ``goal``."""
    k = trace.done_step
    assert k is not None, f"never arrived; closest {np.hypot(*(trace.xy - goal).T).min():.3f} m"
    # Within the tolerance by the estimate, and it stays there, stopped, for good.
    assert trace.distance[k] < cfg.goal_tolerance
    assert np.hypot(*(trace.xy[k:] - goal).T).max() < cfg.goal_tolerance
    assert trace.done[k:].all(), "done flipped back to not done"
    assert not trace.done[:k].any()
    assert np.all(trace.v[k:] == 0.0) and np.all(trace.w[k:] == 0.0)
    assert overshoot(trace, start, goal) < MAX_OVERSHOOT_M
    near = np.hypot(*(trace.xy[:k] - goal).T) < LAST_STRETCH_M
    assert sign_changes(trace.w[:k][near]) <= MAX_SIGN_CHANGES
    # The ramp: |v| and |omega| grow by at most ramp_fraction of their limit per step.
    up_v = cfg.ramp_fraction * cfg.max_speed
    up_w = cfg.ramp_fraction * cfg.max_turn
    assert (np.diff(np.abs(np.r_[0.0, trace.v])) <= up_v + EPS).all()
    assert (np.diff(np.abs(np.r_[0.0, trace.w])) <= up_w + EPS).all()
    assert np.abs(trace.v).max() <= cfg.max_speed + EPS
    assert np.abs(trace.w).max() <= cfg.max_turn + EPS


def goal_at(start: Pose, distance: float, bearing: float) -> np.ndarray:
    """A goal at ``distance`` and ``bearing`` (relative to the start heading)."""
    a = start.theta + bearing
    return np.array([start.x + distance * math.cos(a), start.y + distance * math.sin(a)])


GOALS = [  # (distance m, bearing deg)
    (2.0, 0.0), (2.0, 90.0), (2.0, 180.0), (1.0, -135.0), (0.5, 45.0), (0.3, 170.0),
    (0.1, -60.0), (0.04, 90.0), (0.03, 180.0), (0.01, 0.0), (0.01, 120.0),
]


# ---- closed loop against the unicycle ----


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(("distance", "bearing_deg"), GOALS)
def test_unicycle_reaches_goal(mode: str, distance: float, bearing_deg: float) -> None:
    cfg = RegulatorConfig(mode=mode)  # type: ignore[arg-type]
    start = Pose(0.3, -0.2, 0.7)
    goal = goal_at(start, distance, math.radians(bearing_deg))
    trace = drive_unicycle(WaypointFollower([goal], cfg), start)
    check_arrival(trace, start, goal, cfg)


@pytest.mark.parametrize("mode", MODES)
def test_two_metres_take_a_reasonable_time(mode: str) -> None:
    cfg = RegulatorConfig(mode=mode)  # type: ignore[arg-type]
    start = Pose(0.0, 0.0, 0.0)
    for bearing in (0.0, 90.0, 180.0):
        goal = goal_at(start, 2.0, math.radians(bearing))
        trace = drive_unicycle(WaypointFollower([goal], cfg), start)
        k = trace.done_step
        assert k is not None
        assert k * DT < 2.0 / cfg.max_speed * 1.6 + 2.0


@settings(max_examples=25, deadline=None)
@given(
    mode=st.sampled_from(MODES),
    distance=st.floats(0.005, 2.5),
    bearing=st.floats(-math.pi, math.pi),
    heading=st.floats(-math.pi, math.pi),
)
def test_unicycle_any_goal(mode: str, distance: float, bearing: float, heading: float) -> None:
    cfg = RegulatorConfig(mode=mode)  # type: ignore[arg-type]
    start = Pose(-0.4, 0.9, heading)
    goal = goal_at(start, distance, bearing)
    check_arrival(drive_unicycle(WaypointFollower([goal], cfg), start), start, goal, cfg)


@pytest.mark.parametrize("mode", MODES)
def test_goal_a_few_mm_off_axis_needs_no_turn_in_place(mode: str) -> None:
    cfg = RegulatorConfig(mode=mode)  # type: ignore[arg-type]
    start = Pose(0.0, 0.0, 0.0)
    goal = np.array([0.6, 0.006])
    trace = drive_unicycle(WaypointFollower([goal], cfg), start)
    check_arrival(trace, start, goal, cfg)
    assert np.all(np.abs(trace.theta) < math.radians(3.0))
    assert sign_changes(trace.w) <= 1


@pytest.mark.parametrize("mode", MODES)
def test_goal_just_behind_is_reached_by_reversing(mode: str) -> None:
    cfg = RegulatorConfig(mode=mode)  # type: ignore[arg-type]
    start = Pose(1.0, 1.0, 0.5)
    goal = goal_at(start, 0.035, math.pi + 0.1)
    trace = drive_unicycle(WaypointFollower([goal], cfg), start)
    check_arrival(trace, start, goal, cfg)
    assert trace.v.min() < 0.0
    assert np.abs(trace.theta - start.theta).max() < math.radians(10.0)  # no spin


@pytest.mark.parametrize("mode", MODES)
def test_near_goal_to_the_side_turns_no_more_than_needed(mode: str) -> None:
    cfg = RegulatorConfig(mode=mode)  # type: ignore[arg-type]
    start = Pose(0.0, 0.0, 0.0)
    goal = goal_at(start, 0.045, math.radians(100.0))
    trace = drive_unicycle(WaypointFollower([goal], cfg), start)
    check_arrival(trace, start, goal, cfg)
    # Facing the goal backwards (80 deg) is the smaller turn; never more than that.
    assert np.abs(trace.theta).max() < math.radians(85.0)
    assert trace.v.min() < 0.0


def test_goal_within_tolerance_is_done_at_once() -> None:
    follower = WaypointFollower([(0.01, 0.005)])
    c = follower.step(Pose(0.0, 0.0, 2.0), DT)
    assert c == Command(0.0, 0.0, True, 0, pytest.approx(math.hypot(0.01, 0.005)))
    assert follower.done and follower.remaining().shape == (0, 2)


# ---- waypoints ----


def _pass_speeds(trace: Trace) -> list[float]:
    """|v| at each step where the follower moved on to the next waypoint."""
    switches = np.flatnonzero(np.diff(trace.index) > 0) + 1
    return [float(abs(trace.v[s])) for s in switches]


def test_arc_passes_intermediate_waypoints_without_stopping() -> None:
    cfg = RegulatorConfig(mode="arc")
    start = Pose(0.0, 0.0, 0.0)
    path = np.array([[1.0, 0.0], [1.8, 0.5], [2.8, 0.4], [3.5, 0.9]])  # bends under 45 deg
    trace = drive_unicycle(WaypointFollower(path, cfg), start)
    check_arrival(trace, start, path[-1], cfg)
    speeds = _pass_speeds(trace)
    assert len(speeds) == len(path) - 1
    assert min(speeds) > 0.5 * cfg.max_speed
    # Between the start-up and the final approach it never slows to a crawl.
    k = trace.done_step
    moving = np.flatnonzero(trace.v >= 0.5 * cfg.max_speed)
    far = np.hypot(*(trace.xy - path[-1]).T) > 0.3
    assert (trace.v[moving[0]:k][far[moving[0]:k]] > 0.3 * cfg.max_speed).all()


def test_arc_turns_in_place_at_a_sharp_bend_instead_of_swinging_wide() -> None:
    """A planned path bends sharply round obstacles; a wide arc there would leave the
    corridor the planner checked, so beyond 60 deg off the heading the robot turns first."""
    cfg = RegulatorConfig(mode="arc")
    start = Pose(0.0, 0.0, 0.0)
    path = np.array([[1.0, 0.0], [1.0, 1.0]])  # a right-angle corner
    trace = drive_unicycle(WaypointFollower(path, cfg), start)
    check_arrival(trace, start, path[-1], cfg)
    corner = np.array([1.0, 0.0])
    # The robot never strays more than the pass tolerance outside the corner's two legs.
    outside = np.maximum(trace.xy[:, 0] - 1.0, 0.0) + np.maximum(-trace.xy[:, 1], 0.0)
    assert outside.max() < cfg.pass_tolerance
    inside_cut = np.hypot(*(trace.xy - corner).T).min()
    assert inside_cut < cfg.pass_tolerance + 0.02  # it went (nearly) round the corner point itself


def test_separate_passes_gentle_bends_without_stopping() -> None:
    cfg = RegulatorConfig(mode="separate")
    start = Pose(0.0, 0.0, 0.0)
    path = np.array([[1.0, 0.1], [2.0, 0.4], [3.0, 0.3]])  # bends under 30 deg
    trace = drive_unicycle(WaypointFollower(path, cfg), start)
    check_arrival(trace, start, path[-1], cfg)
    assert min(_pass_speeds(trace)) > 0.5 * cfg.max_speed


def test_separate_turns_in_place_at_a_sharp_corner() -> None:
    cfg = RegulatorConfig(mode="separate")
    start = Pose(0.0, 0.0, 0.0)
    path = np.array([[1.0, 0.0], [1.0, 1.0]])
    trace = drive_unicycle(WaypointFollower(path, cfg), start)
    check_arrival(trace, start, path[-1], cfg)
    after = np.flatnonzero(trace.index == 1)
    assert np.any((trace.v[after] == 0.0) & (np.abs(trace.w[after]) > 0.5))


def test_follower_skips_waypoints_already_within_pass_tolerance() -> None:
    follower = WaypointFollower([(0.05, 0.0), (0.08, 0.02), (1.0, 0.0)])
    c = follower.step(Pose(0.0, 0.0, 0.0), DT)
    assert c.index == 2 and not c.done
    assert follower.remaining().tolist() == [[1.0, 0.0]]
    assert c.distance_to_goal == pytest.approx(1.0)


def test_follower_rejects_bad_waypoints() -> None:
    for bad in ([], [(1.0,)], [(0.0, math.nan)], [[(0.0, 1.0)]]):
        with pytest.raises(ValueError):
            WaypointFollower(bad)


# ---- the real command bytes through the simulator ----

SIM_GOALS = [(2.0, 0.0), (1.5, 180.0), (0.6, -120.0), (0.04, 90.0), (0.03, 180.0), (0.01, 45.0)]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(("distance", "bearing_deg"), SIM_GOALS)
def test_simulator_reaches_goal(mode: str, distance: float, bearing_deg: float) -> None:
    cfg = RegulatorConfig(mode=mode)  # type: ignore[arg-type]
    start = Pose(0.5, 0.5, 0.3)
    goal = goal_at(start, distance, math.radians(bearing_deg))
    trace = drive_simulator(WaypointFollower([goal], cfg), start)
    check_arrival(trace, start, goal, cfg)
    # The estimate is the simulator's odometry; the truth agrees to the mm here.
    assert np.hypot(*(trace.true_xy[-1] - goal)) < cfg.goal_tolerance + 0.002
    if distance >= 1.0:
        assert trace.done_step * DT < distance / cfg.max_speed * 1.6 + 2.0 + abs(bearing_deg) / 60


def test_simulator_follows_a_path() -> None:
    cfg = RegulatorConfig(mode="arc", max_speed=0.3)
    start = Pose(0.5, 0.5, 0.0)
    path = np.array([[1.5, 0.5], [2.2, 1.0], [2.2, 2.0], [1.5, 2.4]])
    trace = drive_simulator(WaypointFollower(path, cfg), start)
    check_arrival(trace, start, path[-1], cfg)
    assert min(_pass_speeds(trace)) > 0.3 * cfg.max_speed


# ---- PID: integral clamp, derivative on measurement ----


def test_integral_is_clamped_and_unwinds_fast() -> None:
    pid = Pid(kp=0.1, ki=1.0, kd=0.0, limit=0.5)
    for _ in range(2000):  # 40 s of a saturating error
        out = pid.step(1.0, 0.0, DT)
    assert out == 0.5
    assert pid.ki * pid.integral <= 0.5 + EPS  # the I term alone cannot exceed the limit
    steps = 0
    while pid.step(-1.0, 0.0, DT) >= 0.0:
        steps += 1
    assert steps < 30  # a wound-up integrator would need about 40 s / 2 = 1000 steps


def test_integral_clamp_fraction() -> None:
    pid = Pid(kp=1e-6, ki=2.0, kd=0.0, limit=1.0, i_clamp_fraction=0.25)
    for _ in range(500):
        pid.step(0.3, 0.0, DT)
    assert pid.ki * pid.integral == pytest.approx(0.25)
    for _ in range(500):
        pid.step(-0.3, 0.0, DT)
    assert pid.ki * pid.integral == pytest.approx(-0.25)


def test_integral_removes_a_steady_error() -> None:
    # A plant that loses 30% of the commanded speed: P alone settles short, PI does not.
    def settle(ki: float) -> float:
        pid, x = Pid(kp=2.0, ki=ki, kd=0.0, limit=1.0), 0.0
        for _ in range(3000):
            x += (0.7 * pid.step(1.0 - x, 0.0, DT) - 0.1) * DT  # with a constant drag
        return x
    assert abs(1.0 - settle(0.0)) > 0.05
    assert abs(1.0 - settle(1.0)) < 1e-3


def test_no_derivative_kick_on_a_new_target() -> None:
    cfg = RegulatorConfig(kd_heading=1.0, kd_distance=1.0, ramp_fraction=1.0, brake_fraction=1.0,
                          max_turn=3.0)
    reg = PositionRegulator(cfg)
    pose = Pose(0.0, 0.0, 0.0)
    reg.step(pose, (1.0, 0.0), DT, final=False)
    v, w = reg.step(pose, (1.0, 1.0), DT, final=False)  # the bearing jumps by 45 deg
    assert w == pytest.approx(cfg.kp_heading * math.pi / 4)


def test_derivative_damps_the_measured_turn() -> None:
    def omega(kd: float) -> float:
        reg = PositionRegulator(RegulatorConfig(kd_heading=kd, ramp_fraction=1.0,
                                                brake_fraction=1.0, mode="separate"))
        reg.step(Pose(0.0, 0.0, 0.0), (1.0, 0.2), DT, final=True)
        return reg.step(Pose(0.0, 0.0, 0.02), (1.0, 0.2), DT, final=True)[1]  # turning left
    assert 0.0 < omega(0.2) < omega(0.0)


@pytest.mark.parametrize("mode", MODES)
def test_pid_gains_still_arrive(mode: str) -> None:
    cfg = RegulatorConfig(mode=mode, ki_distance=0.5, kd_distance=0.1,  # type: ignore[arg-type]
                          ki_heading=0.3, kd_heading=0.05)
    start = Pose(0.0, 0.0, 0.0)
    for distance, bearing in ((2.0, 30.0), (0.4, -150.0), (0.04, 80.0)):
        goal = goal_at(start, distance, math.radians(bearing))
        check_arrival(drive_unicycle(WaypointFollower([goal], cfg), start), start, goal, cfg)


# ---- limits, ramp, configuration ----


@settings(max_examples=60, deadline=None)
@given(
    mode=st.sampled_from(MODES),
    poses=st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-4, 4)),
                   min_size=1, max_size=20),
    target=st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
    final=st.booleans(),
    ki=st.floats(0.0, 5.0),
    kd=st.floats(0.0, 1.0),
)
def test_output_within_limits_and_ramp(mode: str, poses: list, target: tuple, final: bool,
                                       ki: float, kd: float) -> None:
    cfg = RegulatorConfig(mode=mode, ki_distance=ki, ki_heading=ki,  # type: ignore[arg-type]
                          kd_distance=kd, kd_heading=kd, max_speed=0.4)
    reg = PositionRegulator(cfg)
    last_v = last_w = 0.0
    for x, y, th in poses:
        v, w = reg.step(Pose(x, y, th), target, DT, final)
        assert abs(v) <= cfg.max_speed + EPS and abs(w) <= cfg.max_turn + EPS
        assert abs(v) - abs(last_v) <= cfg.ramp_fraction * cfg.max_speed + EPS
        assert abs(w) - abs(last_w) <= cfg.ramp_fraction * cfg.max_turn + EPS
        assert abs(v - last_v) <= (cfg.ramp_fraction + cfg.brake_fraction) * cfg.max_speed + EPS
        last_v, last_w = v, w


@settings(max_examples=100, deadline=None)
@given(current=st.floats(-1, 1), target=st.floats(-1, 1))
def test_ramp_toward_bounds(current: float, target: float) -> None:
    up, down = 0.05, 0.2
    out = ramp_toward(current, target, up, down)
    assert abs(out) - abs(current) <= up + EPS
    assert abs(out - current) <= up + down + EPS
    assert abs(out - target) <= abs(current - target) + EPS  # never moves away
    if abs(target - current) <= min(up, down) and current * target >= 0:
        assert out == pytest.approx(target)


def test_braking_is_quicker_than_speeding_up() -> None:
    assert ramp_toward(0.5, 0.0, 0.025, 0.1) == pytest.approx(0.4)
    assert ramp_toward(0.0, 0.5, 0.025, 0.1) == pytest.approx(0.025)
    assert ramp_toward(0.05, -0.5, 0.025, 0.1) == pytest.approx(-0.025)  # through zero


def test_brake_decel_caps_the_approach_speed() -> None:
    cfg = RegulatorConfig(brake_decel=0.5, ramp_fraction=1.0)
    reg = PositionRegulator(cfg)
    v, _ = reg.step(Pose(0.0, 0.0, 0.0), (0.16, 0.0), DT, final=True)
    assert v == pytest.approx(math.sqrt(2 * 0.5 * 0.16))
    v, _ = reg.step(Pose(0.0, 0.0, 0.0), (0.16, 0.0), DT, final=False)
    assert v == pytest.approx(cfg.max_speed)


def test_dt_must_be_positive() -> None:
    reg = PositionRegulator()
    for dt in (0.0, -0.02, math.nan):
        with pytest.raises(ValueError):
            reg.step(Pose(), (1.0, 0.0), dt, final=True)


@pytest.mark.parametrize("kwargs", [
    {"mode": "spin"}, {"kp_distance": 0.0}, {"ki_heading": -1.0}, {"max_speed": 0.8},
    {"max_turn": 4.0}, {"ramp_fraction": 0.0}, {"brake_fraction": 1.5},
    {"goal_tolerance": 0.2}, {"near_radius": 0.01}, {"turn_in_place_threshold": 1.0},
    {"brake_decel": 0.0}, {"kd_distance": math.inf}, {"slow_speed": 0.0},
    {"slow_clearance": 0.4, "full_speed_clearance": 0.3}, {"full_speed_clearance": math.inf},
])
def test_config_rejects_nonsense(kwargs: dict) -> None:
    with pytest.raises(ValueError):
        RegulatorConfig(**kwargs)


def test_reset_stops_the_ramp() -> None:
    reg = PositionRegulator(RegulatorConfig(ramp_fraction=1.0))
    assert reg.step(Pose(), (1.0, 0.0), DT, final=True)[0] == pytest.approx(0.5)
    reg.reset()
    assert reg.v == 0.0 and reg.omega == 0.0


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("distance, bearing_deg", [(2.0, 0.0), (1.0, 60.0), (0.5, -120.0)])
def test_stops_much_closer_than_the_tolerance(mode: str, distance: float, bearing_deg: float) -> None:
    """The competition scores the final distance: inside the 2 cm tolerance the robot keeps
    closing in until it stops getting closer, so it ends within a few millimetres."""
    cfg = RegulatorConfig(mode=mode)  # type: ignore[arg-type]
    start = Pose(0.0, 0.0, 0.0)
    goal = goal_at(start, distance, math.radians(bearing_deg))
    trace = drive_unicycle(WaypointFollower([goal], cfg), start)
    check_arrival(trace, start, goal, cfg)
    assert np.hypot(*(trace.xy[-1] - goal)) < 0.006


def test_remaining_length_follows_the_path_not_the_straight_line() -> None:
    follower = WaypointFollower([(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)])
    pose = Pose(0.0, 0.0, 0.0)
    assert follower.remaining_length(pose) == pytest.approx(4.0)
    follower.step(pose, DT)  # passes the start waypoint: the target is now (2, 0)
    assert follower.remaining_length(Pose(1.0, 0.0, 0.0)) == pytest.approx(3.0)


def test_the_speed_cap_rises_linearly_with_the_clearance() -> None:
    cfg = RegulatorConfig()  # 0.3 m/s at the lethal radius 0.205 m, 0.5 m/s from 0.30 m on
    assert clearance_cap(cfg, None) == cfg.max_speed
    assert clearance_cap(cfg, math.inf) == cfg.max_speed and clearance_cap(cfg, math.nan) == cfg.max_speed
    assert clearance_cap(cfg, 0.0) == cfg.slow_speed == clearance_cap(cfg, cfg.slow_clearance)
    assert clearance_cap(cfg, cfg.full_speed_clearance) == cfg.max_speed == clearance_cap(cfg, 2.0)
    middle = (cfg.slow_clearance + cfg.full_speed_clearance) / 2
    assert clearance_cap(cfg, middle) == pytest.approx((cfg.slow_speed + cfg.max_speed) / 2)
    assert clearance_cap(cfg, 0.275) == pytest.approx(0.45, abs=0.01)  # the middle of a 0.55 m passage
    slow_robot = RegulatorConfig(max_speed=0.15)
    assert clearance_cap(slow_robot, 0.0) == clearance_cap(slow_robot, 1.0) == 0.15


@pytest.mark.parametrize("clearance", [0.1, 0.22, 0.26, 0.29, 0.4, None])
def test_the_regulator_and_the_follower_never_drive_faster_than_the_cap(clearance: float | None) -> None:
    cfg = RegulatorConfig()
    follower = WaypointFollower([(1.0, 0.0), (5.0, 0.0)], cfg)
    regulator = PositionRegulator(cfg)
    speeds, direct = [], []
    for _ in range(200):  # 4 s standing still: the ramp reaches whatever the cap allows
        speeds.append(follower.step(Pose(), DT, clearance).v)
        direct.append(regulator.step(Pose(), (5.0, 0.0), DT, False, clearance)[0])
    cap = clearance_cap(cfg, clearance)
    assert max(speeds) <= cap + EPS and speeds[-1] == pytest.approx(cap)
    assert max(direct) <= cap + EPS and direct[-1] == pytest.approx(cap)


def test_a_narrowing_clearance_brakes_within_the_ramp() -> None:
    cfg = RegulatorConfig()
    regulator = PositionRegulator(cfg)
    for _ in range(100):
        regulator.step(Pose(), (5.0, 0.0), DT, False, None)
    assert regulator.v == pytest.approx(cfg.max_speed)
    v, _ = regulator.step(Pose(), (5.0, 0.0), DT, False, cfg.slow_clearance)
    assert v == pytest.approx(cfg.max_speed * (1 - cfg.brake_fraction))
    for _ in range(10):
        v, _ = regulator.step(Pose(), (5.0, 0.0), DT, False, cfg.slow_clearance)
    assert v == pytest.approx(cfg.slow_speed)
