"""The tangent bug in closed loop through the real simulator: command bytes in, feedback and
scan bytes out, odometry from the encoders, in virtual time, in the worlds of maps/worlds/.

Every run that should arrive must stop within 10 cm of the goal in truth without a bumper
press; the closed worlds must end "cannot be reached" after a loop, in bounded time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from rmr_algos.bug import BugConfig, BugState, TangentBug
from rmr_algos.odometry import Odometry, Pose
from rmr_tui.link.kobuki import decode_feedback, encode_commands, velocity_to_base_control
from rmr_tui.link.lidar import decode_scan
from sims.noise import PRESETS
from sims.persona import PersonaName
from sims.simulator import Simulator
from sims.world import load_world

WORLDS = Path(__file__).resolve().parent.parent / "maps" / "worlds"
DT = 0.02  # the brain's 50 Hz control period
REACHED_M = 0.10  # the bar: within 10 cm of the goal in truth
S = BugState


@dataclass(frozen=True)
class Case:
    """A start and goal in a world, and how long the run may take (virtual s)."""

    world: str
    start: Pose
    goal: tuple[float, float]
    limit_s: float = 120.0


# The test worlds; bench/bench_bug.py measures the same ones.
CASES = {
    "wall": Case("wall.txt", Pose(1.0, 2.0, 0.0), (4.0, 2.0)),
    "u-trap": Case("u-trap.txt", Pose(0.8, 2.0, 0.0), (4.8, 2.0)),
    "corridor": Case("corridor.txt", Pose(0.5, 0.5, 0.0), (3.5, 3.5)),
    "door-open": Case("door-open.txt", Pose(0.6, 1.5, 0.0), (3.4, 1.5)),
    "long-walls": Case("long-walls.txt", Pose(1.0, 1.0, 0.0), (5.0, 3.0)),
    "l-room": Case("l-room.txt", Pose(1.0, 4.0, 0.0), (3.0, 4.0)),
    "u-pocket": Case("u-pocket.txt", Pose(2.5, 2.0, 0.0), (5.0, 2.0)),
    "dead-end": Case("dead-end.txt", Pose(1.2, 2.0, 0.0), (5.0, 2.0)),
    "maze": Case("maze.txt", Pose(0.75, 0.75, math.pi / 2), (5.25, 0.75)),
    "narrow-door": Case("narrow-door.txt", Pose(1.5, 2.5, 0.0), (2.5, 2.5), 150.0),
    "closed-box": Case("closed-box.txt", Pose(1.0, 2.0, 0.0), (3.5, 2.0), 90.0),
    "closed-room": Case("closed-room.txt", Pose(1.5, 2.0, 0.0), (4.0, 2.0), 90.0),
}
UNREACHABLE = ("closed-box", "closed-room")
REACHABLE = tuple(name for name in CASES if name not in UNREACHABLE)


@dataclass
class Run:
    bug: TangentBug
    sim: Simulator
    odometry: Odometry
    bumper_bits: int = 0
    min_clearance: float = math.inf  # the body's least distance to a wall, in truth
    path_length: float = 0.0  # m, in truth
    poses_at_transitions: list[Pose] = field(default_factory=list)
    commands_after: list[tuple[float, float]] = field(default_factory=list)
    t_end: float = 0.0

    @property
    def true_error(self) -> float:
        true = self.sim.true_pose
        return math.hypot(true.x - self.bug.goal[0], true.y - self.bug.goal[1])


def drive(world: str, start: Pose, goal: tuple[float, float], limit_s: float = 120.0,
          after_s: float = 0.5, noise: str = "none", seed: int = 0,
          persona: PersonaName = "robot", config: BugConfig | None = None) -> Run:
    """Run the navigator against the simulator in virtual time until it finishes (or the
    caller's timeout ``limit_s``), then ``after_s`` more to see that it stays stopped."""
    sim = Simulator(load_world(WORLDS / world), start=start, noise=PRESETS[noise], seed=seed,
                    persona=persona)
    run = Run(TangentBug(goal, config or BugConfig()), sim, Odometry(start=start))
    sim.receive_lidar(b"\x00")  # subscribe, as the console does
    sim.receive_base(encode_commands(velocity_to_base_control(0.0, 0.0, sim.arc_formula)))
    radius = sim.robot.radius
    t, end = 0.0, limit_s
    last = sim.true_pose
    while t < end:
        t += DT
        for stream, data in sim.advance_to(t):
            if stream == "base":
                fb = decode_feedback(data)
                run.bumper_bits |= fb.basic.bumper
                run.odometry.update(fb.basic.encoder_left, fb.basic.encoder_right,
                                    fb.inertial.heading_rad)
            else:
                scan = decode_scan(data)
                run.bug.update_scan(run.odometry.pose, scan.angles, scan.ranges, scan.valid)
        seen = len(run.bug.transitions)
        v, omega = run.bug.step(run.odometry.pose, t, DT)
        true = sim.true_pose
        run.poses_at_transitions += [true] * (len(run.bug.transitions) - seen)
        run.min_clearance = min(run.min_clearance, sim.world.nearest_wall(true.x, true.y)[0] - radius)
        run.path_length += math.hypot(true.x - last.x, true.y - last.y)
        last = true
        sim.receive_base(encode_commands(velocity_to_base_control(v, omega, sim.arc_formula)))
        if run.bug.finished:
            if not run.commands_after:
                end = t + after_s
            run.commands_after.append((v, omega))
    run.t_end = t
    return run


def visited(run: Run) -> list[BugState]:
    return [run.bug.transitions[0].from_state] + [tr.to_state for tr in run.bug.transitions]


def check_log(run: Run) -> None:
    """Every transition has a reason, chains from the last, and time runs forward."""
    log = run.bug.transitions
    assert log, "no transition at all"
    assert all(tr.reason.strip() for tr in log)
    assert all(a.to_state == b.from_state for a, b in zip(log, log[1:]))
    assert all(a.time_s <= b.time_s for a, b in zip(log, log[1:]))


def check_reached(run: Run) -> None:
    bug = run.bug
    assert bug.done and not bug.failed, bug.transitions[-3:]
    assert run.true_error < REACHED_M
    assert run.bumper_bits == 0, "the robot touched a wall"
    assert run.min_clearance > 0.0
    assert run.commands_after and all(c == (0.0, 0.0) for c in run.commands_after[1:])
    assert sum(bug.time_in_state.values()) == pytest.approx(run.t_end)
    check_log(run)


def run_case(name: str, **kwargs: object) -> Run:
    case = CASES[name]
    return drive(case.world, case.start, case.goal, case.limit_s, **kwargs)  # type: ignore[arg-type]


# ---- every reachable world, no noise ----

@pytest.mark.parametrize("name", REACHABLE)
def test_every_reachable_goal_is_reached(name: str) -> None:
    run = run_case(name)
    check_reached(run)
    assert run.true_error < 0.01  # without noise the regulator settles to millimetres
    assert run.min_clearance > 0.03  # the body kept a few cm off every wall


def test_a_wall_across_the_way_is_passed_by_its_endpoint() -> None:
    run = run_case("wall")
    check_reached(run)
    states = visited(run)
    assert states[:2] == [S.GO_TO_GOAL, S.GO_TO_ENDPOINT]
    assert states[-2:] == [S.GO_TO_GOAL, S.REACHED]
    assert run.bug.time_in_state[S.FOLLOW_WALL.value] < 2.0  # motion to goal did the work
    assert run.path_length < 1.1 * 4.0  # about the tangent path round the wall's end


def test_a_pocket_is_left_by_following_its_boundary_until_d_reach_beats_d_followed() -> None:
    run = run_case("u-pocket")  # starts inside a U whose bottom joins the outer wall
    check_reached(run)
    log = run.bug.transitions
    assert log[0].to_state is S.FOLLOW_WALL and "no endpoint nearer" in log[0].reason
    leave = [i for i, tr in enumerate(log) if tr.from_state is S.FOLLOW_WALL and tr.to_state is S.LEAVE_WALL]
    assert leave and all("nearer than d_followed" in log[i].reason for i in leave)
    out = run.poses_at_transitions[leave[0]]
    assert not (1.5 < out.x < 4.0 and 1.0 < out.y < 3.0), "left the boundary still inside the U"


def test_a_corridor_closed_at_its_end_is_left_and_gone_round() -> None:
    run = run_case("dead-end")
    check_reached(run)
    assert S.FOLLOW_WALL in visited(run)
    assert run.bug.time_in_state[S.FOLLOW_WALL.value] > 10.0


# ---- unreachable: a closed loop, in bounded time ----

@pytest.mark.parametrize("name", UNREACHABLE)
def test_an_enclosed_goal_fails_after_one_lap_when_no_narrow_mouth_was_passed(name: str) -> None:
    """The first lap at the wall distance passed no mouth narrower than twice that distance
    (that the second lap, nearer the wall, could take): "cannot be reached" after it, in the
    time of one lap (two laps took 40 s on both worlds)."""
    run = run_case(name)
    bug = run.bug
    assert bug.failed and not bug.done
    assert "cannot be reached" in bug.reason and "went round the boundary" in bug.reason
    assert "no opening narrower than 0.60 m" in bug.reason
    laps = [tr for tr in bug.transitions if tr.from_state is S.FOLLOW_WALL and "went round" in tr.reason]
    assert [tr.to_state for tr in laps] == [S.FAILED]
    assert run.t_end < 30.0  # one lap of a small boundary, not a timeout
    assert run.bumper_bits == 0 and run.min_clearance > 0.03
    assert run.commands_after[-1] == (0.0, 0.0)  # it brakes to a stop and stays there
    check_log(run)


def test_a_passage_narrower_than_twice_the_wall_distance_is_taken_on_the_second_lap() -> None:
    """A room whose only door is 0.50 m wide (the body is 0.35 m), the goal just beyond its
    wall: the first lap at 0.30 m from the wall takes the door for wall and comes round; the
    second, at 0.25 m, goes out through it."""
    run = run_case("narrow-door")
    check_reached(run)
    assert any("once more" in tr.reason for tr in run.bug.transitions)


def test_a_caller_timeout_ends_an_unfinished_run() -> None:
    run = drive("closed-box.txt", Pose(1.0, 2.0, 0.0), (3.5, 2.0), limit_s=8.0)
    assert not run.bug.finished  # still going round: the caller's timeout ends it
    assert sum(run.bug.time_in_state.values()) == pytest.approx(run.t_end)
    assert run.t_end == pytest.approx(8.0, abs=DT)


# ---- with the simulator's noise, and as the course simulator ----

@pytest.mark.parametrize("name, seed", [("wall", 1), ("long-walls", 2), ("l-room", 3), ("u-trap", 4)])
def test_noisy_sensors_and_odometry_still_reach_the_goal(name: str, seed: int) -> None:
    run = run_case(name, noise="default", seed=seed)
    check_reached(run)


@pytest.mark.parametrize("name", ["wall", "l-room", "closed-room"])
def test_the_course_simulator_277_rays_at_5_hz_to_5_m(name: str) -> None:
    run = run_case(name, persona="course", noise="default")
    assert run.min_clearance > 0.0  # the course reports no bumpers: the truth says
    if name in UNREACHABLE:
        assert run.bug.failed and "cannot be reached" in run.bug.reason
    else:
        assert run.bug.done and run.true_error < REACHED_M


def test_a_slower_top_speed_is_kept() -> None:
    run = drive("wall.txt", Pose(1.0, 2.0, 0.0), (4.0, 2.0), config=BugConfig(max_speed=0.25))
    check_reached(run)
    assert run.path_length / run.t_end < 0.25
