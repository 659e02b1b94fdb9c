"""Scan-to-map localisation: the field, the matcher's accuracy and its refusals, the map->odom
correction, and a closed drive across the arena on corrupted odometry that must end on
the goal in truth.

Scans are the simulator's, ray-cast in ``maps/arena.txt`` from a true pose; maps are the
same world rasterised by ``rmr_algos.mapio`` (or its exact polygons), sometimes with an
obstacle left out of the map but not the world.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rmr_algos.follower import WaypointFollower
from rmr_algos.geometry import wrap_angle
from rmr_algos.grid import OccupancyGrid
from rmr_algos.localisation import (
    REASON_DEGENERATE,
    REASON_FEW_HITS,
    REASON_OK,
    LikelihoodField,
    LocaliserConfig,
    MapLocaliser,
    WallConfig,
    hit_gate,
    match,
)
from rmr_algos.mapio import load_map, parse_polygon_world, rasterise_world, read_text_file
from rmr_algos.odometry import ENCODER_MASK, Odometry, Pose, encoder_delta
from rmr_algos.regulator_config import RegulatorConfig
from rmr_algos.transform import compose, invert
from rmr_tui.brain.config import BrainConfig
from rmr_tui.brain.map_state import MapState
from rmr_tui.link.kobuki import decode_feedback, encode_commands, velocity_to_base_control
from rmr_tui.link.lidar import decode_scan
from sims.kobuki import SimulatedKobuki
from sims.lidar import SimulatedLidar
from sims.noise import preset
from sims.simulator import Simulator
from sims.world import DEFAULT_WORLD, World, load_world

WORLD = load_world(DEFAULT_WORLD)
POLYGONS = parse_polygon_world(read_text_file(DEFAULT_WORLD))
LIDAR = SimulatedLidar()
BOX = 6  # polygon index of the 60 cm box (4.3-4.9, 1.3-1.9) in maps/arena.txt
PILLAR = 8  # polygon index of the triangular pillar near (1.3, 2.2)
RESOLUTIONS = (0.05, 0.02)
OFFSET = (0.05, -0.04, math.radians(2.0))  # the guess's error

# True poses spread over the arena's rooms, facing every way.
POSES = [Pose(0.5, 0.5, 0.0), Pose(2.5, 3.0, 1.0), Pose(4.5, 3.0, -2.0), Pose(1.0, 5.0, 0.3),
         Pose(5.5, 5.2, 2.5), Pose(2.6, 1.2, 0.7), Pose(5.2, 1.0, -0.4)]

EXACT_TOL_M = 0.01
EXACT_TOL_RAD = math.radians(0.5)
NOISY_TOL_M = 0.015
QUANTISATION_MARGIN_M = 0.005
GRID_TOL_RAD = {0.05: math.radians(1.0), 0.02: math.radians(0.5)}


@pytest.fixture(scope="module")
def exact_field() -> LikelihoodField:
    return LikelihoodField.from_polygons(POLYGONS)


@pytest.fixture(scope="module", params=RESOLUTIONS, ids=lambda r: f"{100 * r:.0f}cm")
def grid_field(request: pytest.FixtureRequest) -> LikelihoodField:
    return LikelihoodField.from_grid(load_map(DEFAULT_WORLD, request.param))


def cast(pose: Pose, world: World = WORLD) -> SimpleNamespace:
    """A scan as the link delivers it: ranges 0 where there is no return."""
    angles, ranges = LIDAR.scan(world, pose.x, pose.y, pose.theta)
    valid = np.isfinite(ranges)
    return SimpleNamespace(angles=angles, ranges=np.where(valid, ranges, 0.0), valid=valid)


def corrupt(scan: SimpleNamespace, rng: np.random.Generator, dropout: float = 0.05) -> SimpleNamespace:
    """RPLidar-like noise: 1 % or 1 cm of range noise, whichever is larger, and dropouts."""
    sigma = np.maximum(0.01, 0.01 * scan.ranges)
    ranges = scan.ranges + rng.normal(0.0, 1.0, scan.ranges.shape) * sigma
    valid = scan.valid & (rng.random(scan.ranges.shape) >= dropout)
    return SimpleNamespace(angles=scan.angles, ranges=np.where(valid, ranges, 0.0), valid=valid)


def offset(pose: Pose, dx: float, dy: float, dth: float) -> Pose:
    return Pose(pose.x + dx, pose.y + dy, wrap_angle(pose.theta + dth))


def errors(a: Pose, b: Pose) -> tuple[float, float, float]:
    return a.x - b.x, a.y - b.y, abs(wrap_angle(a.theta - b.theta))


def run_match(field: LikelihoodField, truth: Pose, scan: SimpleNamespace,
              guess_offset: tuple[float, float, float] = OFFSET) -> object:
    return match(field, offset(truth, *guess_offset), scan.angles, scan.ranges, scan.valid)


# ---------------------------------------------------------------- the field

def test_exact_field_is_signed_distance_to_the_walls(exact_field: LikelihoodField) -> None:
    # (1.0, 1.0) is 1 m from the outer wall: clipped. 0.1 m in from the left wall: 0.1.
    # Inside the box obstacle: negative. Beyond the outer wall: negative.
    d = exact_field.distance_at(np.array([1.0, 0.1, 4.6, -0.1, 3.0125]),
                                np.array([1.0, 1.0, 1.6, 1.0, 1.0]))
    assert d[0] == pytest.approx(exact_field.max_distance)
    assert d[1] == pytest.approx(0.1, abs=1e-9)
    assert d[2] == pytest.approx(-exact_field.max_distance)
    assert d[3] == pytest.approx(-0.1, abs=1e-9)
    assert d[4] < 0  # inside the 2.5 cm wall at x = 3.0..3.025


def test_gradient_is_the_derivative_of_the_interpolant(exact_field: LikelihoodField) -> None:
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 6.0, 500)
    y = rng.uniform(0.0, 7.0, 500)
    h = 1e-6
    _, gx, gy = exact_field.lookup(x, y)
    num_x = (exact_field.distance_at(x + h, y) - exact_field.distance_at(x - h, y)) / (2 * h)
    num_y = (exact_field.distance_at(x, y + h) - exact_field.distance_at(x, y - h)) / (2 * h)
    # Away from the node lines, where the interpolant has kinks, the two agree.
    res = exact_field.resolution
    fx = (x - exact_field.origin_x) / res % 1.0
    fy = (y - exact_field.origin_y) / res % 1.0
    smooth = (np.minimum(fx, 1 - fx) > 1e-3) & (np.minimum(fy, 1 - fy) > 1e-3)
    np.testing.assert_allclose(gx[smooth], num_x[smooth], atol=1e-4)
    np.testing.assert_allclose(gy[smooth], num_y[smooth], atol=1e-4)


def test_grid_field_reads_zero_on_occupied_cells_and_off_the_map_has_no_pull() -> None:
    grid = load_map(DEFAULT_WORLD, 0.05)
    field = LikelihoodField.from_grid(grid)
    rows, cols = np.nonzero(grid.occupied())
    x, y = grid.cell_to_world(rows, cols)
    d = field.distance_at(x, y)
    assert np.all(d <= 1e-9)
    boundary = np.isclose(d, 0.0)
    assert boundary.mean() > 0.5  # most wall cells are one cell thick: their centre is the wall
    far, gx, gy = field.lookup(np.array([-50.0, 80.0]), np.array([3.0, -40.0]))
    assert np.all(np.abs(far) <= field.max_distance) and np.all(gx == 0) and np.all(gy == 0)


def test_a_map_without_walls_is_refused() -> None:
    empty = rasterise_world([POLYGONS[0]], 0.05)
    empty.relabel(0.0, 0.0)
    with pytest.raises(ValueError):
        LikelihoodField.from_grid(empty)


# ---------------------------------------------------------------- matching

@pytest.mark.parametrize("truth", POSES, ids=str)
def test_exact_map_recovers_the_true_pose(exact_field: LikelihoodField, truth: Pose) -> None:
    result = run_match(exact_field, truth, cast(truth))
    ex, ey, eth = errors(result.pose, truth)
    assert result.accepted and result.reason == REASON_OK
    assert math.hypot(ex, ey) < EXACT_TOL_M and eth < EXACT_TOL_RAD
    assert result.inliers == result.valid_hits and result.score > 0.99


def test_grid_map_recovers_the_pose_within_its_cells(grid_field: LikelihoodField) -> None:
    """A rasterised wall is somewhere in its cell, so a grid map is right to half a cell
    per axis (the field reads the cell's centre); the guess starts further off than that."""
    tol = grid_field.resolution / 2.0 + QUANTISATION_MARGIN_M
    for truth in POSES:
        result = run_match(grid_field, truth, cast(truth))
        ex, ey, eth = errors(result.pose, truth)
        assert result.accepted, (truth, result.reason)
        assert abs(ex) < tol and abs(ey) < tol and eth < GRID_TOL_RAD[grid_field.resolution], truth


def test_a_wall_on_cell_centres_is_matched_exactly() -> None:
    """Where the rasterised walls lie on cell centres the grid is exact, and so is the match:
    a 4 x 3 m room with walls at odd multiples of half a 5 cm cell, and a box."""
    room = [np.array([[0.025, 0.025], [4.025, 0.025], [4.025, 3.025], [0.025, 3.025]]),
            np.array([[2.525, 1.025], [3.025, 1.025], [3.025, 1.525], [2.525, 1.525]])]
    world = World(tuple(room))
    field = LikelihoodField.from_grid(rasterise_world(room, 0.05))
    truth = Pose(1.2, 1.7, 0.4)
    result = run_match(field, truth, cast(truth, world))
    ex, ey, eth = errors(result.pose, truth)
    assert result.accepted and math.hypot(ex, ey) < EXACT_TOL_M and eth < EXACT_TOL_RAD


@pytest.mark.parametrize("resolution", RESOLUTIONS)
def test_an_obstacle_missing_from_the_map_does_not_pull(resolution: float) -> None:
    """The box is in the world (the scan sees it) but not in the map."""
    truth = Pose(4.6, 0.7, 1.2)  # just below the box, facing it
    scan = cast(truth)
    without = [p for i, p in enumerate(POLYGONS) if i != BOX]
    exact = LikelihoodField.from_polygons(without)
    result = run_match(exact, truth, scan)
    ex, ey, eth = errors(result.pose, truth)
    assert result.accepted and math.hypot(ex, ey) < NOISY_TOL_M and eth < EXACT_TOL_RAD
    assert result.inliers < result.valid_hits  # the box's hits are outliers
    grid = LikelihoodField.from_grid(rasterise_world(without, resolution))
    result = run_match(grid, truth, scan)
    ex, ey, eth = errors(result.pose, truth)
    tol = resolution / 2.0 + QUANTISATION_MARGIN_M
    assert result.accepted and abs(ex) < tol and abs(ey) < tol


def test_the_missing_box_really_is_seen(exact_field: LikelihoodField) -> None:
    """Guard for the test above: from that pose a good part of the scan lands on the box."""
    truth = Pose(4.6, 0.7, 1.2)
    scan = cast(truth)
    c, s = math.cos(truth.theta), math.sin(truth.theta)
    hx = truth.x + c * scan.ranges * np.cos(scan.angles) - s * scan.ranges * np.sin(scan.angles)
    hy = truth.y + s * scan.ranges * np.cos(scan.angles) + c * scan.ranges * np.sin(scan.angles)
    on_box = scan.valid & (hx > 4.29) & (hx < 4.91) & (hy > 1.29) & (hy < 1.91)
    assert on_box.sum() > 20


RADIATOR_WORLD = Path(__file__).resolve().parents[1] / "maps" / "worlds" / "radiator.txt"
RADIATOR_MAP = RADIATOR_WORLD.with_name("radiator-incomplete.txt")


def test_a_thing_the_map_lacks_in_front_of_a_wall_is_gated_out_when_tracking() -> None:
    """The radiator of ``maps/worlds/radiator.txt`` is 7.5 cm in front of the top wall, and
    the map lacks it. From a guess 1.4 cm off, a tracking match (the guess known to 2 cm)
    gates its hits out and stays on the truth; searching the whole basin from the same
    guess, as after a start, the match slides the radiator onto the wall, 6 cm off."""
    world = load_world(RADIATOR_WORLD)
    field = LikelihoodField.from_polygons(parse_polygon_world(read_text_file(RADIATOR_MAP)))
    truth = Pose(4.2, 3.6, 2.0)
    scan = cast(truth, world)
    guess = offset(truth, 0.01, -0.01, 0.005)
    tracking = match(field, guess, scan.angles, scan.ranges, scan.valid, prior_m=0.02)
    searching = match(field, guess, scan.angles, scan.ranges, scan.valid)
    assert tracking.accepted and math.hypot(*errors(tracking.pose, truth)[:2]) < 0.002
    assert math.hypot(*errors(searching.raw_pose, truth)[:2]) > 0.05


def test_the_gate_is_the_lidars_noise_and_half_a_node() -> None:
    field = LikelihoodField.from_polygons(POLYGONS, resolution=0.02)
    gate = hit_gate(np.array([0.4, 3.0]), np.array([0.0, 0.0]), field, LocaliserConfig())
    np.testing.assert_allclose(gate, [3 * (0.005 + 0.002) + 0.01, 3 * (0.005 + 0.015) + 0.01])


def test_the_guess_uncertainty_grows_with_driving_and_shrinks_with_a_match(exact_field: LikelihoodField) -> None:
    config = LocaliserConfig(walls=WallConfig(enabled=False))
    loc = MapLocaliser(exact_field, config)
    assert loc.uncertainty_m == config.max_distance  # the start: the whole basin
    truth = POSES[1]
    assert loc.update(truth, cast(truth))
    assert loc.uncertainty_m == pytest.approx(config.matched_m, abs=1e-3)
    empty = SimpleNamespace(angles=LIDAR.angles, ranges=np.zeros(360), valid=np.zeros(360, bool))
    moved = Pose(truth.x + 1.0, truth.y, truth.theta)
    assert not loc.update(moved, empty)  # a rejection does not widen it; a metre driven does
    assert loc.uncertainty_m == pytest.approx(config.matched_m + config.drift_fraction, abs=1e-3)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_noise_and_dropouts(exact_field: LikelihoodField, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for truth in POSES:
        result = run_match(exact_field, truth, corrupt(cast(truth), rng))
        ex, ey, eth = errors(result.pose, truth)
        assert result.accepted and math.hypot(ex, ey) < NOISY_TOL_M and eth < EXACT_TOL_RAD


def test_noise_on_a_grid_map_stays_within_its_cells(grid_field: LikelihoodField) -> None:
    rng = np.random.default_rng(7)
    tol = grid_field.resolution / 2.0 + QUANTISATION_MARGIN_M
    for truth in POSES:
        result = run_match(grid_field, truth, corrupt(cast(truth), rng, dropout=0.1))
        ex, ey, _ = errors(result.pose, truth)
        assert result.accepted and abs(ex) < tol and abs(ey) < tol


def test_too_few_hits_keeps_the_guess(exact_field: LikelihoodField) -> None:
    truth = POSES[1]
    scan = cast(truth)
    valid = scan.valid.copy()
    valid[20:] = False  # almost every record lost
    guess = offset(truth, *OFFSET)
    result = match(exact_field, guess, scan.angles, scan.ranges, valid)
    assert not result.accepted and result.reason == REASON_FEW_HITS and result.pose == guess


@pytest.mark.parametrize("far", [(1.0, 0.0, 0.0), (0.0, 0.0, math.radians(60.0)),
                                 (-0.4, 0.5, math.radians(25.0))], ids=str)
def test_a_guess_far_off_is_rejected(exact_field: LikelihoodField, far: tuple[float, float, float]) -> None:
    truth = POSES[0]
    guess = offset(truth, *far)
    scan = cast(truth)
    result = match(exact_field, guess, scan.angles, scan.ranges, scan.valid)
    assert not result.accepted and result.pose == guess
    assert result.reason != REASON_OK


def test_a_single_straight_wall_does_not_pin_the_pose(exact_field: LikelihoodField) -> None:
    """Every hit on one long wall: sliding along it changes nothing, so no match."""
    wall = World((np.array([[-10.0, 0.0], [10.0, 0.0]]),))
    truth = Pose(0.0, 1.0, 0.0)
    scan = cast(truth, wall)
    field = LikelihoodField.from_polygons([np.array([[-10.0, 0.0], [10.0, 0.0]])])
    result = run_match(field, truth, scan)
    assert not result.accepted and result.reason == REASON_DEGENERATE


# ---------------------------------------------------------------- the localiser

@settings(max_examples=50, deadline=None)
@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi, math.pi),
       st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi, math.pi))
def test_compose_and_invert(ax: float, ay: float, at: float, bx: float, by: float, bt: float) -> None:
    a, b = Pose(ax, ay, at), Pose(bx, by, bt)
    back = compose(invert(a), compose(a, b))
    assert back.x == pytest.approx(b.x, abs=1e-9) and back.y == pytest.approx(b.y, abs=1e-9)
    assert abs(wrap_angle(back.theta - b.theta)) < 1e-9


def test_localiser_blends_towards_the_match_and_counts(exact_field: LikelihoodField) -> None:
    truth = POSES[1]
    # Odometry thinks it is 5 cm / -4 cm / 2 deg off, in a frame whose origin is far away
    # (a heading fix must not swing the pose around that origin).
    odom = offset(truth, *OFFSET)
    config = LocaliserConfig(blend_gain=0.5)
    loc = MapLocaliser(exact_field, config)
    assert loc.correct(odom) == odom
    before = math.hypot(*errors(loc.correct(odom), truth)[:2])
    assert loc.update(odom, cast(truth))
    halfway = loc.correct(odom)
    ex, ey, _ = errors(halfway, truth)
    assert math.hypot(ex, ey) == pytest.approx(before / 2, abs=0.002)
    for _ in range(10):
        loc.update(odom, cast(truth))
    ex, ey, eth = errors(loc.correct(odom), truth)
    assert math.hypot(ex, ey) < 0.001 and eth < math.radians(0.05)
    assert loc.accepted == 11 and loc.rejected == 0 and loc.last_score > 0.99
    # A hopeless scan is counted and changes nothing.
    kept = loc.correction
    empty = SimpleNamespace(angles=LIDAR.angles, ranges=np.zeros(360), valid=np.zeros(360, bool))
    assert not loc.update(odom, empty)
    assert loc.rejected == 1 and loc.correction == kept
    loc.reset()
    assert loc.correct(odom) == odom and loc.accepted == 0 and loc.last_result is None


def test_config_is_validated() -> None:
    with pytest.raises(ValueError):
        LocaliserConfig(blend_gain=0.0)
    with pytest.raises(ValueError):
        LocaliserConfig(min_inlier_fraction=1.5)
    with pytest.raises(ValueError):
        LocaliserConfig(max_distance=-1.0)


# ---------------------------------------------------------------- a closed drive

PATH = [(2.5, 0.5), (2.5, 3.0), (3.5, 3.0), (3.5, 5.0)]  # 7.5 m from the start (0.5, 0.5)
START = Pose(0.5, 0.5, 0.0)
CONTROL_DT = 0.02  # 50 Hz feedback
SCAN_EVERY = 5  # 10 Hz scans
MAX_STEPS = 4000
WHEEL_SCALE = (1.01, 1.008)  # encoder scale errors: the wheels are about 1 % smaller than assumed
GYRO_BIAS_RAD_S = math.radians(4.0) / 60.0  # 4 deg/min of drift
GYRO_NOISE_RAD = math.radians(0.05)
GOAL_TOL_M = 0.03


def drive(field: LikelihoodField | None, seed: int) -> tuple[float, float, float]:
    """Drive PATH on corrupted odometry, steering by the corrected pose (or raw odometry when
    ``field`` is None). Returns (true distance to the goal, raw odometry error, corrected
    pose error) at the stop."""
    rng = np.random.default_rng(seed)
    robot = SimulatedKobuki(START)
    odometry = Odometry("gyro", START)
    localiser = MapLocaliser(field) if field is not None else None
    follower = WaypointFollower(PATH, RegulatorConfig(max_speed=0.3))
    ticks = [0.0, 0.0]
    last = robot.encoders
    pose = estimate = START
    for step in range(MAX_STEPS):
        now = robot.encoders
        for wheel in (0, 1):  # the encoders count a corrupted distance
            ticks[wheel] += encoder_delta(now[wheel], last[wheel]) * WHEEL_SCALE[wheel]
        last = now
        gyro = robot.gyro_heading + GYRO_BIAS_RAD_S * step * CONTROL_DT + rng.normal(0, GYRO_NOISE_RAD)
        pose = odometry.update(int(round(ticks[0])) & ENCODER_MASK,
                               int(round(ticks[1])) & ENCODER_MASK, gyro)
        if localiser is not None:
            if step % SCAN_EVERY == 0:
                localiser.update(pose, corrupt(cast(robot.pose), rng, dropout=0.03))
            estimate = localiser.correct(pose)
        else:
            estimate = pose
        command = follower.step(estimate, CONTROL_DT)
        if command.done:
            break
        robot.command(velocity_to_base_control(command.v, command.omega))
        robot.step(CONTROL_DT, WORLD)
    else:
        raise AssertionError("the drive did not finish")
    truth = robot.pose
    goal = PATH[-1]
    return (math.hypot(truth.x - goal[0], truth.y - goal[1]),
            math.hypot(pose.x - truth.x, pose.y - truth.y),
            math.hypot(estimate.x - truth.x, estimate.y - truth.y))


@pytest.mark.parametrize("seed", [0, 1])
def test_closed_drive_ends_on_the_goal_in_truth(seed: int) -> None:
    """The map lacks the pillar in view of the first legs; the localiser still brings the robot
    home."""
    without = [p for i, p in enumerate(POLYGONS) if i != PILLAR]
    field = LikelihoodField.from_polygons(without)
    to_goal, raw_error, estimate_error = drive(field, seed)
    assert to_goal < GOAL_TOL_M and estimate_error < GOAL_TOL_M
    assert raw_error > 2 * GOAL_TOL_M > estimate_error  # the raw odometry has drifted away
    blind_to_goal, _, _ = drive(None, seed)
    assert blind_to_goal > 2 * GOAL_TOL_M  # and without the localiser the robot misses


def test_closed_drive_on_a_2cm_grid_map() -> None:
    without = [p for i, p in enumerate(POLYGONS) if i != PILLAR]
    field = LikelihoodField.from_grid(rasterise_world(without, 0.02))
    to_goal, raw_error, estimate_error = drive(field, 3)
    assert to_goal < GOAL_TOL_M and estimate_error < GOAL_TOL_M < raw_error


# ---------------------------------------------------------------- the whole stack

SUBSCRIBE = b"\x00"  # the lidar subscribe byte
DEFAULT_CONFIG = LocaliserConfig()
SIM_TICK_S = 0.005  # how finely the console's loop advances the simulator


def drive_simulator(field: LikelihoodField | None, seed: int, noise: str = "default",
                    path: list[tuple[float, float]] = PATH, world: World = WORLD, start: Pose = START,
                    grid: OccupancyGrid | None = None, config: LocaliserConfig = DEFAULT_CONFIG,
                    scan_s: list[float] | None = None) -> tuple[float, float, float]:
    """Drive ``path`` on the built-in simulator with its seeded noise, through the bytes:
    feedback decoded into ``Odometry``, scans decoded into the localiser (their pose is the
    odometry pose when they arrive), commands encoded back. With ``grid`` (the given map's)
    the scans go through the brain's ``MapState`` as in a run: localised every other steady
    scan, mapped into ``grid``, confirmed walls joining the field. ``scan_s`` collects the
    seconds each scan took. Returns (true distance to the goal, raw odometry error,
    corrected pose error) at the stop."""
    sim = Simulator(world, start, seed=seed, noise=preset(noise))
    odometry = Odometry("gyro", start)
    localiser = MapLocaliser(field, config) if field is not None else None
    maps = MapState(BrainConfig(start=start), grid, localiser) if grid is not None else None
    follower = WaypointFollower(path, RegulatorConfig(max_speed=0.3))
    sim.receive_base(encode_commands(velocity_to_base_control(0.0, 0.0)))
    sim.receive_lidar(SUBSCRIBE)
    pose = estimate = start
    done = False
    t = 0.0
    while not done:
        t += SIM_TICK_S
        if t > MAX_STEPS * CONTROL_DT:
            raise AssertionError("the drive did not finish")
        for stream, data in sim.advance_to(t):
            if stream == "lidar":
                began = time.perf_counter()
                if maps is not None:
                    maps.on_scan(pose, decode_scan(data))
                elif localiser is not None:
                    localiser.update(pose, decode_scan(data))
                if scan_s is not None:
                    scan_s.append(time.perf_counter() - began)
                continue
            fb = decode_feedback(data)
            assert fb.basic is not None and fb.inertial is not None
            pose = odometry.update(fb.basic.encoder_left, fb.basic.encoder_right,
                                   fb.inertial.heading_rad)
            estimate = localiser.correct(pose) if localiser is not None else pose
            command = follower.step(estimate, CONTROL_DT)
            done = command.done
            sim.receive_base(encode_commands(velocity_to_base_control(command.v, command.omega)))
    truth = sim.true_pose
    goal = path[-1]
    return (math.hypot(truth.x - goal[0], truth.y - goal[1]),
            math.hypot(pose.x - truth.x, pose.y - truth.y),
            math.hypot(estimate.x - truth.x, estimate.y - truth.y))


def test_simulator_with_default_noise_ends_on_the_goal_in_truth() -> None:
    """The competition's setting: default noise on every sensor and the link, the pillar
    missing from the map. Over a few seeds the median true error is within 3 cm, and the
    raw odometry is off by more."""
    without = [p for i, p in enumerate(POLYGONS) if i != PILLAR]
    field = LikelihoodField.from_polygons(without)
    runs = [drive_simulator(field, seed) for seed in range(3)]
    to_goal = [r[0] for r in runs]
    raw = [r[1] for r in runs]
    assert max(to_goal) < GOAL_TOL_M
    assert np.median(raw) > np.median(to_goal) + 0.01
