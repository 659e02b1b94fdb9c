"""The brain's tunables in one frozen value, checked once against the base's limits."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from rmr_algos.bug import BugConfig
from rmr_algos.grid import DEFAULT_RESOLUTION_M
from rmr_algos.lidar_model import DEFAULT_LIDAR, LidarModel
from rmr_algos.localisation import LocaliserConfig
from rmr_algos.mapping import MappingConfig
from rmr_algos.odometry import ODOMETRY_MODES, OdometryMode, Pose
from rmr_algos.planning import PlanConfig
from rmr_algos.regulator_config import RegulatorConfig
from rmr_tui.brain.interface import NavigatorKind, TeleopMode
from rmr_tui.brain.recovery import RecoveryConfig
from rmr_tui.brain.settings import DEADMAN_TIMEOUT, NAV_SPEED, OWN_MAP, TELEOP_SPEED, TELEOP_TURN
from rmr_tui.link.peer import ARC_CHOICES, ArcChoice

__all__ = ["BrainConfig", "TeleopMode", "TELEOP_MODES"]

TELEOP_MODES: tuple[TeleopMode, ...] = ("latched", "deadman")


@dataclass(frozen=True)
class BrainConfig:
    """Speed limits, ramp, teleop, odometry, mapping, planning and regulator settings (SI).

    The teleop limits (``max_*``) bound the keyboard; navigation is bounded by the
    regulator's own ``max_speed`` and ``max_turn``.
    """

    max_linear_m_s: float = TELEOP_SPEED.default
    max_angular_rad_s: float = TELEOP_TURN.default
    accel_linear: float = 0.5
    accel_angular: float = 3.0
    linear_step: float = 0.05
    angular_step: float = 0.25
    teleop_mode: TeleopMode = "latched"
    deadman_timeout_s: float = DEADMAN_TIMEOUT.default
    odometry_mode: OdometryMode = "gyro"
    start: Pose = Pose(0.0, 0.0, 0.0)
    map_resolution_m: float = DEFAULT_RESOLUTION_M
    mapping: MappingConfig = field(default_factory=MappingConfig)
    planning: PlanConfig = field(default_factory=PlanConfig)
    regulator: RegulatorConfig = field(default_factory=RegulatorConfig)
    bug: BugConfig = field(default_factory=BugConfig)
    recovery: RecoveryConfig = field(default_factory=RecoveryConfig)
    navigator: NavigatorKind = "planner"
    replan: bool = True  # plan again when something the map did not have blocks the path
    localise: bool = True  # with a known map, correct the odometry by matching scans to it
    localise_own_map: bool | None = OWN_MAP.default  # with no map: match scans to the map being built (None: bug only)
    localise_every_scans: int = 2  # 5 Hz on a 10 Hz lidar: the drift it corrects is slow
    localise_max_turn_rate: float = 0.5  # rad/s; faster, a scan's sweep smears (as for mapping)
    scan_timeout_s: float = 0.6  # a navigation pauses after this long without a scan (3 at 5 Hz)
    arc_formula: ArcChoice = "auto"  # how arcs are sent: see rmr_tui.link.peer
    lidar: LidarModel = DEFAULT_LIDAR  # the mount and range gates, for mapping, localising and the bug

    @property
    def localiser(self) -> LocaliserConfig:
        """The scan matcher's settings, with this lidar."""
        return LocaliserConfig(lidar=self.lidar)

    def __post_init__(self) -> None:
        # One lidar for everything that reads scans: the mapping and the bug take this one.
        object.__setattr__(self, "mapping", replace(self.mapping, lidar=self.lidar))
        object.__setattr__(self, "bug", replace(self.bug, lidar=self.lidar))
        TELEOP_SPEED.check(self.max_linear_m_s, "max_linear_m_s")
        TELEOP_TURN.check(self.max_angular_rad_s, "max_angular_rad_s")
        DEADMAN_TIMEOUT.check(self.deadman_timeout_s, "deadman_timeout_s")
        NAV_SPEED.check(self.regulator.max_speed, "regulator.max_speed")
        for name in ("accel_linear", "accel_angular", "linear_step", "angular_step",
                     "map_resolution_m", "localise_every_scans",
                     "localise_max_turn_rate", "scan_timeout_s"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be positive, not {getattr(self, name)}")
        if self.teleop_mode not in TELEOP_MODES:
            raise ValueError(f"teleop_mode must be one of {TELEOP_MODES}, not {self.teleop_mode!r}")
        if self.arc_formula not in ARC_CHOICES:
            raise ValueError(f"arc_formula must be one of {ARC_CHOICES}, not {self.arc_formula!r}")
        if self.odometry_mode not in ODOMETRY_MODES:
            raise ValueError(
                f"odometry_mode must be one of {ODOMETRY_MODES}, not {self.odometry_mode!r}"
            )
