"""Localisation against a known map: lidar scan-to-map matching on a likelihood field.

Wheel odometry drifts (a 1 % wheel-scale error is 6 cm over 6 m), but the walls of a known
map do not. Every scan is matched against the map, Hector-SLAM style: the hits are moved
by the pose (x, y, theta) that brings them onto the mapped walls, found by Gauss-Newton on
a precomputed distance field (``rmr_algos.likelihood_field``), and the result corrects
odometry through a map -> odom transform, as ROS's localisers publish it.

The map lacks some things (a missing obstacle, a person). A hit further from every mapped
wall than the lidar's noise and the guess's own uncertainty allow is an outlier: it gets no
weight at all, so it cannot pull the pose. What the lidar keeps seeing where the map has
nothing is confirmed as a wall and joins the field (``rmr_algos.added_walls``), so that the
robot localises on it too; the given walls stay trusted as they are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from dataclasses import field as dc_field

import numpy as np

from rmr_algos.added_walls import AddedWalls, WallConfig
from rmr_algos.geometry import wrap_angle
from rmr_algos.grid import OccupancyGrid
from rmr_algos.lidar_model import LidarModel
from rmr_algos.likelihood_field import DEFAULT_MAX_DISTANCE_M, LikelihoodField
from rmr_algos.mapping import ScanLike
from rmr_algos.transform import IDENTITY, Pose, apply, compose, invert, rotate

__all__ = [
    "LocaliserConfig",
    "LikelihoodField",
    "MatchResult",
    "WallConfig",
    "match",
    "hit_gate",
    "MapLocaliser",
    "REASON_OK",
    "REASON_FEW_HITS",
    "REASON_FEW_INLIERS",
    "REASON_LARGE_CORRECTION",
    "REASON_DEGENERATE",
]

STEP_TOLERANCE_M = 1e-4  # Gauss-Newton has converged once a step moves less than this...
STEP_TOLERANCE_RAD = 1e-4  # ...and turns less than this
# Levenberg damping, relative to the mean diagonal of the normal matrix: keeps a step
# finite along a direction the scan does not observe (a long corridor) without slowing the
# observed ones.
DAMPING = 1e-3
MIN_CONDITION = 1e-6  # smallest/largest eigenvalue below this: the scan pins no pose
TINY_RESIDUAL_M = 1e-12  # guards the Huber weight delta / |r| against a zero residual

REASON_OK = "ok"
REASON_FEW_HITS = "too few valid hits"
REASON_FEW_INLIERS = "too few inliers"
REASON_LARGE_CORRECTION = "implausibly large correction"
REASON_DEGENERATE = "scan does not constrain the pose"


@dataclass(frozen=True)
class LocaliserConfig:
    """The numbers of the matcher and the localiser (metres, radians).

    - ``max_distance``: the field is clipped at this distance from a wall. It is the basin
      of attraction (a hit further than this from every wall has no gradient) and the
      outlier plateau; 0.3 m is several times the drift between two scans and well below
      the spacing of walls that could be confused.
    - ``huber_delta``: residuals beyond it count linearly, not squared (IRLS weight
      ``delta / |r|``); 3 cm is about 3 sigma of the range noise at 1 m.
    - ``range_sigma_m`` / ``range_sigma_fraction``: the lidar's range noise, sigma =
      5 mm + 0.5 % of the range: the RPLidar A1's "< 1 % of the distance" read as two sigma,
      with a floor for its near returns (the simulator's default noise is the same).
    - ``gate_sigmas``: the hard gate. A hit further from every mapped wall than
      ``gate_sigmas`` sigma of its range, plus half a node of the field (where a grid map
      puts a wall in its cell), gets weight 0; 3 sigma keeps 99.7 % of the hits of the
      right pose. For the first ``coarse_iterations`` the guess's own uncertainty is added
      (``match``'s ``prior_m``: the drift since the last match). So a thing the map lacks
      7.5 cm in front of a wall, 40 cm from the robot, is out (the gate is 3 cm there),
      where a fixed cut at 10 cm let it pull the pose by 6 cm.
    - ``iterations``: at most this many Gauss-Newton steps (it converges in 3-6).
    - ``inlier_distance`` / ``min_inlier_fraction``: after convergence at least this
      fraction of the valid hits must lie within ``inlier_distance`` of the map, or the
      match is rejected (the scan sees mostly things the map lacks, or the guess was so far
      off that it slid into a wrong minimum). In the arena a right match has 92-99 % of
      its noisy hits within 5 cm (84 % with a 60 cm box missing from the map); the wrong
      minima reached from guesses 0.5-1 m off had at most 54 %, so 60 % splits them.
    - ``tracking_inlier_fraction`` / ``tracking_prior_m``: while tracking (the guess is
      known to within ``tracking_prior_m``, so no wrong minimum half a metre away is in
      reach) the fraction may be this low instead. A long wall the map lacks, beside the
      robot, took half of the hits: at 60 % every match was refused for 20 s and the
      odometry drifted 7.8 cm along it; at 35 % it stayed within 1.2 cm.
    - ``max_correction_m`` / ``max_correction_rad``: a match further than this from the
      guess is rejected; odometry cannot drift 30 cm or 10 deg between two scans.
    - ``max_hits``: a scan with more valid hits is thinned evenly to this many (half the
      simulator's 360, a quarter of a real RPLidar's 720): the cost of a match is per hit,
      and its accuracy is set by the map, not by the count.
    - ``min_valid_hits``: fewer valid hits than this cannot pin three degrees of freedom
      robustly (an RPLidar returns 300+ in a room).
    - ``blend_gain``: the corrected pose moves this fraction of the way to an accepted
      match per scan. 0.5 halves the error per scan (under 1 % left after 0.7 s at 10 Hz)
      while a single bad match can only move the pose by half its error, and the regulator
      never sees a step of more than half the residual drift.
    - ``matched_m``: the uncertainty of a pose just matched, beyond what the blend leaves
      of the correction: 1 cm, the matcher's error on a noisy scan.
    - ``drift_fraction``: the uncertainty grows by this fraction of the distance driven
      since: 3 % is two sigma of the default odometry's scale error and slip (1 % and
      0.5 %). A rejected match leaves it as it was: it says the scan saw things the map
      lacks, not that odometry jumped, and widening the gate then lets those things pull
      (by 6 cm beside the radiator of ``maps/worlds/radiator.txt``).
    - ``walls``: when what the map lacks becomes a wall of the field (``WallConfig``).
    - ``lidar``: where the lidar sits and which records are hits (``LidarModel``).
    """

    max_distance: float = DEFAULT_MAX_DISTANCE_M
    huber_delta: float = 0.03
    range_sigma_m: float = 0.005
    range_sigma_fraction: float = 0.005
    gate_sigmas: float = 3.0
    coarse_iterations: int = 2
    iterations: int = 10
    inlier_distance: float = 0.05
    min_inlier_fraction: float = 0.6
    tracking_inlier_fraction: float = 0.35
    tracking_prior_m: float = 0.1
    max_correction_m: float = 0.3
    max_correction_rad: float = math.radians(10.0)
    min_valid_hits: int = 30
    max_hits: int = 180
    blend_gain: float = 0.5
    drift_fraction: float = 0.03
    matched_m: float = 0.01
    walls: WallConfig = WallConfig()
    lidar: LidarModel = LidarModel()

    def __post_init__(self) -> None:
        positive = ("max_distance", "huber_delta", "range_sigma_m", "gate_sigmas", "inlier_distance",
                    "max_correction_m", "max_correction_rad")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive")
        if not (self.range_sigma_fraction >= 0 and self.drift_fraction >= 0 and self.matched_m >= 0):
            raise ValueError("range_sigma_fraction, drift_fraction and matched_m must be >= 0")
        if self.iterations < 1 or self.coarse_iterations < 0 or self.min_valid_hits < 3:
            raise ValueError("need iterations >= 1, coarse_iterations >= 0, min_valid_hits >= 3")
        if not 0.0 <= self.tracking_inlier_fraction <= self.min_inlier_fraction <= 1.0:
            raise ValueError("need 0 <= tracking_inlier_fraction <= min_inlier_fraction <= 1")
        if not 0.0 < self.blend_gain <= 1.0:
            raise ValueError("blend_gain must be in (0, 1]")


# ---------------------------------------------------------------- matching

@dataclass(frozen=True)
class MatchResult:
    """The outcome of one scan match.

    ``pose`` is the matched pose when ``accepted``, else the guess unchanged (keep
    odometry); ``raw_pose`` is what the optimiser reached either way. ``score`` is the mean
    Gaussian likelihood ``exp(-r^2 / (2 huber_delta^2))`` of the valid hits at ``raw_pose``
    (1 = every hit on a wall); ``inliers`` counts hits within ``inlier_distance`` of the map
    among ``valid_hits``. ``reason`` says why a match was rejected (``"ok"`` otherwise).
    """

    pose: Pose
    score: float
    inliers: int
    converged: bool
    iterations: int
    accepted: bool = False
    valid_hits: int = 0
    raw_pose: Pose = dc_field(default_factory=Pose)
    reason: str = REASON_OK

    @property
    def inlier_fraction(self) -> float:
        return self.inliers / self.valid_hits if self.valid_hits else 0.0


def scan_points(angles: np.ndarray, ranges: np.ndarray, valid: np.ndarray | None,
                config: LocaliserConfig) -> tuple[np.ndarray, np.ndarray]:
    """The hits of a scan (``config.lidar``'s gates) in the robot frame (x, y)."""
    a = np.asarray(angles, dtype=np.float64)
    r = np.asarray(ranges, dtype=np.float64)
    keep = config.lidar.hits(a, r, valid)
    return config.lidar.to_robot(a[keep], r[keep])


def hit_gate(px: np.ndarray, py: np.ndarray, field: LikelihoodField,
             config: LocaliserConfig) -> np.ndarray:
    """How far from the map each hit (robot frame) may lie and still count: ``gate_sigmas``
    sigma of its range noise plus half a node of the field. The range is taken from the
    robot's centre, near enough the lidar's for its noise."""
    sigma = config.range_sigma_m + config.range_sigma_fraction * np.hypot(px, py)
    gate: np.ndarray = config.gate_sigmas * sigma + field.resolution / 2.0
    return gate


def _inlier_floor(config: LocaliserConfig, prior_m: float | None) -> float:
    """The inlier fraction a match needs: lower while tracking (see ``LocaliserConfig``)."""
    tracking = prior_m is not None and prior_m <= config.tracking_prior_m
    return config.tracking_inlier_fraction if tracking else config.min_inlier_fraction


def match(field: LikelihoodField, pose_guess: Pose, angles: np.ndarray, ranges: np.ndarray,
          valid: np.ndarray | None = None, config: LocaliserConfig = LocaliserConfig(),
          prior_m: float | None = None) -> MatchResult:
    """Find the pose near ``pose_guess`` that puts the scan's hits on the mapped walls.

    Gauss-Newton with Levenberg damping over (x, y, theta) on the robust cost
    ``sum rho(d(T(pose) p_i))``: IRLS weights from Huber, and a hard gate: a hit further
    from the map than ``hit_gate`` gets weight 0, and for the first ``coarse_iterations``
    the gate is wider by ``prior_m``, how far the guess may be off (None: unknown, the
    whole ``max_distance``). The result is checked (enough hits, enough inliers, plausible
    correction, a well-posed problem) and on any failure the guess comes back unchanged
    with ``accepted=False``.
    """
    if not all(math.isfinite(v) for v in (pose_guess.x, pose_guess.y, pose_guess.theta)):
        raise ValueError(f"the guess must be a finite pose, got {pose_guess!r}")
    px, py = scan_points(angles, ranges, valid, config)
    if px.size > config.max_hits:  # evenly thinned: neighbouring hits say nearly the same
        keep = np.linspace(0, px.size - 1, config.max_hits).astype(np.intp)
        px, py = px[keep], py[keep]
    n = int(px.size)
    if n < config.min_valid_hits:
        return MatchResult(pose_guess, 0.0, 0, False, 0, False, n, pose_guess, REASON_FEW_HITS)
    x, y, th = float(pose_guess.x), float(pose_guess.y), float(pose_guess.theta)
    converged = False
    iterations = 0
    degenerate = False
    delta = config.huber_delta
    gate = hit_gate(px, py, field, config)
    coarse_gate = gate + (config.max_distance if prior_m is None else prior_m)
    for k in range(config.iterations):
        rx, ry = rotate(th, px, py)  # hit offsets from the robot, turned into the map
        r, gx, gy = field.lookup(x + rx, y + ry)
        ar = np.abs(r)
        w = np.minimum(1.0, delta / np.maximum(ar, TINY_RESIDUAL_M))
        w = np.where(ar < (coarse_gate if k < config.coarse_iterations else gate), w, 0.0)
        jt = gy * rx - gx * ry  # d r / d theta
        wgx, wgy, wjt = w * gx, w * gy, w * jt
        h = np.array([
            [wgx @ gx, wgx @ gy, wgx @ jt],
            [0.0, wgy @ gy, wgy @ jt],
            [0.0, 0.0, wjt @ jt],
        ])
        h[1, 0], h[2, 0], h[2, 1] = h[0, 1], h[0, 2], h[1, 2]
        b = np.array([wgx @ r, wgy @ r, wjt @ r])
        iterations = k + 1
        scale = np.trace(h) / 3.0
        if not scale > 0:
            degenerate = True
            break
        step = np.linalg.solve(h + DAMPING * scale * np.eye(3), -b)
        x += float(step[0])
        y += float(step[1])
        th = wrap_angle(th + float(step[2]))
        if math.hypot(step[0], step[1]) < STEP_TOLERANCE_M and abs(step[2]) < STEP_TOLERANCE_RAD:
            converged = True
            break
    if not degenerate:
        # Normalise the angle column by the scan's spread so metres and radians compare.
        spread = math.sqrt(float(np.mean(px * px + py * py)))
        norm = np.array([1.0, 1.0, spread])
        eig = np.linalg.eigvalsh(h / np.outer(norm, norm))
        degenerate = not eig[-1] > 0 or eig[0] / eig[-1] < MIN_CONDITION
    raw = Pose(x, y, th)
    r_final = field.distance_at(*apply(raw, px, py))
    inliers = int(np.count_nonzero(np.abs(r_final) < config.inlier_distance))
    score = float(np.mean(np.exp(-0.5 * (r_final / delta) ** 2)))
    moved = math.hypot(x - pose_guess.x, y - pose_guess.y)
    turned = abs(wrap_angle(th - pose_guess.theta))
    if degenerate:
        reason = REASON_DEGENERATE
    elif inliers < _inlier_floor(config, prior_m) * n:
        reason = REASON_FEW_INLIERS
    elif moved > config.max_correction_m or turned > config.max_correction_rad:
        reason = REASON_LARGE_CORRECTION
    else:
        return MatchResult(raw, score, inliers, converged, iterations, True, n, raw, REASON_OK)
    return MatchResult(pose_guess, score, inliers, converged, iterations, False, n, raw, reason)


# ---------------------------------------------------------------- the localiser

class MapLocaliser:
    """Keeps the map -> odom correction that scan matching finds, as ROS's ``map -> odom``.

    Odometry stays smooth and continuous at its own 50 Hz; the correction changes only when
    a scan (10 Hz) is matched, and then only part of the way (``blend_gain``), so the
    corrected pose the planner and regulator use never jumps hard mid-control. It keeps
    how far its guess may be off (``uncertainty_m``) to gate the matcher with, and the
    walls that mapping confirms (``walls``; ``field`` is the given field with them merged).
    """

    def __init__(self, field: LikelihoodField, config: LocaliserConfig = LocaliserConfig(),
                 correction: Pose = IDENTITY) -> None:
        self.known_field = field
        self.config = config
        self.reset(correction)

    def reset(self, correction: Pose = IDENTITY) -> None:
        """Forget the matches so far and the walls they confirmed; ``correction`` becomes the
        map -> odom transform, known no better than the field's basin."""
        self.correction = correction
        self.accepted = 0
        self.rejected = 0
        self.last_score = 0.0
        self.last_result: MatchResult | None = None
        self.uncertainty_m = self.config.max_distance
        self._last_odom: Pose | None = None
        walls = self.config.walls
        self.walls = AddedWalls(self.known_field, walls) if walls.enabled else None
        self.field = self.walls.field if self.walls is not None else self.known_field

    def correct(self, odom_pose: Pose) -> Pose:
        """The map-frame pose of an odometry pose: ``correction ∘ odom_pose``."""
        return compose(self.correction, odom_pose).wrapped()

    def update(self, odom_pose: Pose, scan: ScanLike) -> bool:
        """Match ``scan``, taken at ``odom_pose``; on success move the correction towards it.

        Returns True when the match was accepted. The corrected pose moves by
        ``blend_gain`` of the way from where it was to the match (in the map frame, so a
        far odom origin does not turn a small heading fix into a large jump). A good
        match's hits are evidence for walls the map lacks.
        """
        config = self.config
        guess = self.correct(odom_pose)
        if self._last_odom is not None:
            driven = math.hypot(odom_pose.x - self._last_odom.x, odom_pose.y - self._last_odom.y)
            self.uncertainty_m = min(config.max_distance, self.uncertainty_m + config.drift_fraction * driven)
        self._last_odom = odom_pose
        prior = self.uncertainty_m
        result = match(self.field, guess, scan.angles, scan.ranges, scan.valid, config, prior)
        self.last_result = result
        self.last_score = result.score
        if not result.accepted:
            self.rejected += 1
            return False
        self.accepted += 1
        gain = config.blend_gain
        target = result.pose
        blended = Pose(guess.x + gain * (target.x - guess.x),
                       guess.y + gain * (target.y - guess.y),
                       wrap_angle(guess.theta + gain * wrap_angle(target.theta - guess.theta)))
        self.correction = compose(blended, invert(odom_pose)).wrapped()
        moved = math.hypot(target.x - guess.x, target.y - guess.y)
        self.uncertainty_m = config.matched_m + (1.0 - gain) * moved
        if self.walls is not None and self._good_for_walls(result, prior):
            px, py = scan_points(scan.angles, scan.ranges, scan.valid, config)
            self.walls.observe(target, *apply(target, px, py), hit_gate(px, py, self.field, config))
        return True

    def confirm_walls(self, grid: OccupancyGrid) -> int:
        """Let the walls seen often enough by good matches, that ``grid`` (the mapper's,
        given map and lidar together) holds confidently occupied, join the field; returns
        how many nodes joined. Call it after each scan is mapped."""
        return self.walls.confirm(grid) if self.walls is not None else 0

    def _good_for_walls(self, result: MatchResult, prior: float) -> bool:
        """Whether a match is trusted enough to place walls with (see ``WallConfig``)."""
        walls = self.config.walls
        return result.inlier_fraction >= walls.min_inlier_fraction and prior <= walls.max_prior_m
