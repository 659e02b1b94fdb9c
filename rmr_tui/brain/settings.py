"""Every tunable a user can set, declared once: its default, its range, its unit, what it is.

The CLI builds its options from these (``rmr_tui.cli.options``), ``BrainConfig`` checks its
fields against them, and the README's tables say the same. A value outside its range is one
line that names the option, the range and the value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rmr_algos.kinematics import MAX_ANGULAR_SPEED_RAD_S, MAX_LINEAR_SPEED_M_S
from rmr_algos.regulator_config import RegulatorConfig

__all__ = ["Number", "SettingError", "TELEOP_SPEED", "TELEOP_TURN", "DEADMAN_TIMEOUT", "NAV_SPEED",
           "RUN_TIMEOUT", "CONNECT_TIMEOUT", "PROBE_SECONDS", "SCAN_RATE", "LIDAR_RECORDS", "Switch", "OWN_MAP"]


class SettingError(ValueError):
    """A value outside its setting's range; the message names both."""


@dataclass(frozen=True)
class Number:
    """A numeric setting: ``default``, within ``low``..``high`` (``low`` itself excluded when
    ``open_low``), in ``unit``, for ``about``."""

    default: float
    low: float
    high: float
    unit: str
    about: str
    open_low: bool = False

    @property
    def span(self) -> str:
        """'(0, 0.7] m/s'"""
        return f"{'(' if self.open_low else '['}{self.low:g}, {self.high:.4g}] {self.unit}".rstrip()

    @property
    def help(self) -> str:
        return f"{self.about} ({self.span})."

    def check(self, value: float, name: str) -> float:
        """``value`` if it is in range, else SettingError('NAME: must be in (0, 0.7] m/s, got 2')."""
        low_ok = value > self.low if self.open_low else value >= self.low
        if not (math.isfinite(value) and low_ok and value <= self.high):
            raise SettingError(f"{name}: must be in {self.span}, got {value:g}")
        return value


@dataclass(frozen=True)
class Switch:
    """An on/off setting: ``default`` (None: decided by the rest of the configuration, as
    ``auto`` says); ``flag`` names its CLI pair (``--flag/--no-flag``)."""

    default: bool | None
    flag: str
    about: str
    auto: str = ""

    @property
    def help(self) -> str:
        default = self.auto if self.default is None else ("on" if self.default else "off")
        return f"{self.about} (default: {default})."


TELEOP_SPEED = Number(0.3, 0.0, MAX_LINEAR_SPEED_M_S, "m/s", "Teleop speed limit (the base allows 0.7)",
                      open_low=True)
TELEOP_TURN = Number(1.5, 0.0, MAX_ANGULAR_SPEED_RAD_S, "rad/s",
                     "Teleop turn-rate limit (the gyro degrades above 1.9)", open_low=True)
DEADMAN_TIMEOUT = Number(0.7, 0.0, 10.0, "s", "Dead-man mode: stop this long after the last key", open_low=True)
NAV_SPEED = Number(RegulatorConfig.max_speed, 0.0, MAX_LINEAR_SPEED_M_S, "m/s", "Top speed going to a goal",
                   open_low=True)
RUN_TIMEOUT = Number(120.0, 1.0, 3600.0, "s", "Give up after this much robot time")
CONNECT_TIMEOUT = Number(5.0, 0.5, 120.0, "s", "With --robot: give up when it does not answer for this long")
PROBE_SECONDS = Number(3.0, 0.1, 600.0, "s", "How long to listen")
SCAN_RATE = Number(10.0, 0.5, 20.0, "Hz", "Lidar scans per second (robot 10, course 5)")
LIDAR_RECORDS = Number(360, 1, 1000, "", "Lidar records per scan (robot 360; the course simulator has its own)")
OWN_MAP = Switch(None, "own-map", "With no map given, localise by matching scans to the map being built "
                 "(bounds the odometry's drift over long runs; a half-cell bias on short ones)",
                 auto="with the bug navigator")
