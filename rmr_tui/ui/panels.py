"""Text panels fed by session snapshots: pose and navigation, telemetry, link health and the
status line.

Each panel turns a snapshot into a rich ``Text`` with a pure function (easy to test, no
widget needed) and redraws only when that text changed, so a 10 Hz frame of an idle robot
costs a few string formats and no layout.
"""

from __future__ import annotations

import math

from rich.text import Text
from textual.widgets import Static

from rmr_tui.brain.interface import MappingState
from rmr_tui.brain.snapshot import SessionSnapshot
from rmr_tui.link.robot_link import LinkView
from rmr_tui.render.glyphs import UNICODE, Glyphs, current
from rmr_tui.ui.repaint import set_border
from rmr_tui.ui.words import nav_words, navigator_words, planner_words

BATTERY_EMPTY_V = 14.0
BATTERY_FULL_V = 16.7

OK = "green"
DIM = "grey58"
LABEL = "bold"
ACTIVE = "bold white on red"
LOST = "bold reverse red"
ALIVE = "bold green"
NAV_STYLE = "bold cyan"

def state_lead(g: Glyphs) -> str:
    """The navigation's state hangs off the navigator line above it."""
    return f"  {g.branch} "


NAV_STATE_LEAD = state_lead(UNICODE)
TELEOP_WORDS = {"latched": "latched", "deadman": "hold"}  # drive keys: latch a speed, or hold to move
STATUS_HOLD_S = 5.0  # a message stays on the status line this long while a navigation runs
READY = "ready: drive with wasd or the arrows, g goes to a goal, ? shows every key"


def battery_percent(volts: float) -> float:
    """Charge estimate from the pack voltage: linear from empty to full, clamped."""
    fraction = (volts - BATTERY_EMPTY_V) / (BATTERY_FULL_V - BATTERY_EMPTY_V)
    return 100.0 * min(1.0, max(0.0, fraction))


def _flags(text: Text, title: str, flags: tuple[tuple[str, bool], ...]) -> None:
    """'bump L C R' with active sensors shouted and quiet ones dimmed."""
    text.append(f"{title:<5}", LABEL)
    for name, on in flags:
        text.append(" ")
        text.append(name, ACTIVE if on else DIM)


def _chosen(glyphs: Glyphs | None) -> Glyphs:
    """The table given, else the one chosen for this terminal (``rmr_tui.render.glyphs``)."""
    return glyphs if glyphs is not None else current()


def pose_text(snap: SessionSnapshot, glyphs: Glyphs | None = None) -> Text:
    """Pose, commanded and target velocities, the drive keys' mode and steps (4 lines)."""
    g = _chosen(glyphs)
    pose = snap.pose
    v_cmd, w_cmd = snap.commanded
    v_tgt, w_tgt = snap.target
    t = Text(no_wrap=True, overflow="crop")
    t.append("x ", LABEL).append(f"{pose.x:+7.3f}  ")
    t.append("y ", LABEL).append(f"{pose.y:+7.3f}  ")
    t.append(f"{g.theta} ", LABEL).append(f"{math.degrees(pose.theta):+6.1f}{g.degree}\n")
    t.append("v ", LABEL).append(f"{v_cmd:+6.3f} ").append(g.to, DIM)
    t.append(f" {v_tgt:+6.3f} m/s  ")
    if snap.blocked:
        t.append("BLOCKED", ACTIVE)  # the status line says what was commanded
    else:
        t.append("moving" if snap.moving else "stopped", OK if not snap.moving else "bold yellow")
    t.append("\n")
    t.append("w ", LABEL).append(f"{w_cmd:+6.3f} ").append(g.to, DIM)
    t.append(f" {w_tgt:+6.3f} rad/s\n")
    t.append(f"{TELEOP_WORDS.get(snap.teleop_mode, snap.teleop_mode):<8}", LABEL)
    t.append("step ", LABEL).append(f"{snap.linear_step:.2f} m/s {snap.angular_step:.2f} rad/s")
    return t


def pose_title(snap: SessionSnapshot, glyphs: Glyphs | None = None) -> str:
    """'Pose · gyro odometry · Nav': where the pose comes from."""
    sep = _chosen(glyphs).sep
    return f"Pose {sep} {snap.odometry_mode} odometry {sep} Nav"


def mapping_label(snap: SessionSnapshot) -> tuple[str, str]:
    """'on', 'off' or 'paused' (the map's title says why), with the style to show it in."""
    if snap.mapping is MappingState.OFF:
        return "off", DIM
    if snap.mapping is not MappingState.ON:
        return "paused", "bold yellow"
    return "on", OK


def elapsed_label(seconds: float | None, glyphs: Glyphs | None = None) -> str:
    """'12.3 s' of the running navigation, or a dash while none runs."""
    return _chosen(glyphs).dash if seconds is None else f"{seconds:.1f} s"


def nav_text(snap: SessionSnapshot, glyphs: Glyphs | None = None) -> Text:
    """Goal with its distance and mapping; the navigator running (or the one g and n will
    start, marked 'next') with its planner and time; the navigation's state and replans (3 lines)."""
    g = _chosen(glyphs)
    nav = snap.nav
    t = Text(no_wrap=True, overflow="crop")
    t.append("goal ", LABEL)
    if nav.goal is None:
        t.append(g.dash, DIM)
    else:
        t.append(f"{nav.goal[0]:+.2f} {nav.goal[1]:+.2f}")
        if nav.goal_distance_m is not None:
            t.append(f"  {nav.goal_distance_m:.2f} m")
    label, style = mapping_label(snap)
    t.append("  map ", LABEL).append(label, style)
    t.append("\n")
    t.append("nav  ", LABEL)
    kind = nav.navigator if nav.running else nav.chosen
    if not nav.running:
        t.append("next: ", DIM)
    t.append(navigator_words(kind), LABEL)
    if kind == "planner":
        t.append(" ").append(planner_words(nav.planner), DIM)
    if nav.running:
        t.append("  ").append(elapsed_label(nav.elapsed_s, g))
    t.append("\n")
    t.append(state_lead(g), DIM).append(nav_words(nav), NAV_STYLE)
    if nav.running:
        t.append(f"  {nav.replans} replan{'' if nav.replans == 1 else 's'}",
                 "bold yellow" if nav.replans else DIM)
    return t


def pose_nav_text(snap: SessionSnapshot, glyphs: Glyphs | None = None) -> Text:
    """The Pose panel: where the robot is and what it is doing, then where it is going."""
    t = pose_text(snap, glyphs)
    t.append("\n")
    t.append_text(nav_text(snap, glyphs))
    return t


def _wheel(text: Text, side: str, ticks: int, amps: float | None, g: Glyphs) -> None:
    """'L  6655 0.29 A': one wheel's encoder and motor current (a dash before any current)."""
    text.append(f"{side} {ticks:5d} ")
    if amps is None:
        text.append(g.dash, DIM)
    else:
        text.append(f"{amps:4.2f} A")


def telemetry_text(snap: SessionSnapshot, glyphs: Glyphs | None = None) -> Text:
    """Battery, charger, bumpers, cliffs, wheel drops, gyro, then each wheel's encoder and
    motor current (4 lines: the side column must fit 80x24 with the key bar)."""
    g = _chosen(glyphs)
    t = Text(no_wrap=True, overflow="crop")
    fb = snap.feedback
    if fb is None or fb.basic is None:
        t.append("no feedback yet", DIM)
        return t
    basic = fb.basic
    t.append("bat  ", LABEL)
    if basic.battery_v <= 0.0:  # the course simulator sends 0: no battery, no charger
        t.append("not reported", DIM)
    else:
        pct = battery_percent(basic.battery_v)
        t.append(f"{basic.battery_v:5.2f} V ")
        t.append(f"{pct:3.0f}%", "bold red" if pct < 20.0 else OK)
        t.append(f" {basic.charger_state}")
        if basic.on_adapter:
            t.append(" adapter", DIM)
    t.append("\n")
    _flags(t, "bump", (("L", basic.bumper_left), ("C", basic.bumper_centre),
                       ("R", basic.bumper_right)))
    t.append("  ")
    _flags(t, "cliff", (("L", basic.cliff_left), ("C", basic.cliff_centre),
                        ("R", basic.cliff_right)))
    t.append("  ")
    _flags(t, "drop", (("L", basic.wheel_drop_left), ("R", basic.wheel_drop_right)))
    t.append("\n")
    inertial = fb.inertial
    t.append("gyro ", LABEL)
    if inertial is None:
        t.append(g.dash, DIM)
    else:
        t.append(f"{math.degrees(inertial.heading_rad):+6.1f}{g.degree} "
                 f"{math.degrees(inertial.heading_rate_rad_s):+5.1f}{g.degree}/s")
    t.append(" driven ", LABEL).append(f"{snap.distance_m:.1f} m")
    t.append("\n")
    current = fb.motor_current
    t.append("whl  ", LABEL)
    _wheel(t, "L", basic.encoder_left, None if current is None else current.left_a, g)
    t.append("  ")
    _wheel(t, "R", basic.encoder_right, None if current is None else current.right_a, g)
    return t


def _stream_line(t: Text, name: str, address: str, alive: bool, age_s: float | None) -> None:
    t.append(f"{name:<6}", LABEL).append(f"{address} ")
    if alive:
        t.append(" ALIVE ", ALIVE)
    else:
        t.append(" LOST ", LOST)
        if age_s is not None:
            t.append(f" {age_s:.1f}s", "red")
    t.append("\n")


def link_text(snap: SessionSnapshot) -> Text:
    """Addresses, rates, points per scan, bad and foreign counts, ALIVE or LOST."""
    link = snap.link
    t = Text(no_wrap=True, overflow="crop")
    _stream_line(t, "base", link.base_address, link.alive, link.base.age_s)
    t.append(f"{link.base.rate_hz:5.1f} Hz  ")
    t.append(f"bad {link.base.bad}  foreign {link.base.foreign}\n", DIM)
    _stream_line(t, "lidar", link.lidar_address, link.lidar_alive, link.lidar.age_s)
    t.append(f"{link.lidar.rate_hz:5.1f} Hz  {link.points_per_scan:3d} pts  ")
    t.append(f"bad {link.lidar.bad}  foreign {link.lidar.foreign}", DIM)
    return t


def link_subtitle(link: LinkView, glyphs: Glyphs | None = None) -> str:
    """'arcs vendor (auto: robot data) · resubscribed 2×': the arc formula in use and why, and
    how often the lidar had to be subscribed again."""
    g = _chosen(glyphs)
    arc = link.arc
    parts = [f"arcs {arc.formula or '?'} ({arc.tag})" if arc.tag else f"arcs {arc.formula or '?'}"]
    if link.resubscribes:
        parts.append(f"resubscribed {link.resubscribes}{g.times}")
    return f" {g.sep} ".join(parts)


def status_text(snap: SessionSnapshot, error: str | None = None,
                glyphs: Glyphs | None = None) -> tuple[Text, bool]:
    """The one status line and whether it is an alarm (safety latch, link down, crash).

    Never 'ready' while nothing answers; during a navigation a message older than
    ``STATUS_HOLD_S`` gives way to the navigation's live state, so a tour is never shown as
    its first leg's start. Cut at the screen's width with an ellipsis; the reason comes first.
    """
    g = _chosen(glyphs)
    if error:
        return _line(error), True
    if snap.fault:
        return _line(f"INTERNAL ERROR: {snap.fault} {g.dash} stops sent, motion off; please report it"), True
    if snap.safety_latched:
        return _line(f"SAFETY STOP: {snap.safety_reason} {g.dash} clear it, then press c"), True
    link = snap.link
    if snap.feedback is None:
        return _line(f"waiting for the robot at {link.base_address}: nothing heard yet "
                     f"(lidar {link.lidar_address})"), False
    if not link.alive:
        age = f" for {link.base.age_s:.1f} s" if link.base.age_s is not None else ""
        return _line(f"robot at {link.base_address} not answering{age}: stopped, still trying"), True
    last = snap.log[-1] if snap.log else None
    nav = snap.nav
    if nav.running and (last is None or snap.uptime_s - last.time_s > STATUS_HOLD_S):
        return _line(live_nav_line(snap, g)), False
    if last is None:
        return _line(READY), False
    return _line(last.text), False


def live_nav_line(snap: SessionSnapshot, glyphs: Glyphs | None = None) -> str:
    """'planner to (2.20, 1.60): following 3/7 leg 2/4 · 1.23 m to go · 14 s'."""
    g = _chosen(glyphs)
    nav = snap.nav
    where = f" to ({nav.goal[0]:.2f}, {nav.goal[1]:.2f})" if nav.goal is not None else ""
    left = f" {g.sep} {nav.goal_distance_m:.2f} m to go" if nav.goal_distance_m is not None else ""
    return (f"{navigator_words(nav.navigator)}{where}: {nav_words(nav)}{left} {g.sep} "
            f"{elapsed_label(nav.elapsed_s, g)}")


def _line(text: str) -> Text:
    return Text(f" {text}", no_wrap=True, overflow="ellipsis")


class SnapshotPanel(Static):
    """A Static that redraws only when the text made from a snapshot changed."""

    TITLE = ""  # "{sep}" stands for the title separator of the glyphs in use

    def __init__(self, *, id: str | None = None, title: str | None = None) -> None:
        super().__init__("", id=id)
        self.base_title = title if title is not None else self.TITLE.format(sep=current().sep)
        self.border_title = self.base_title
        self.auto_links = False  # no text here is a link: spare Textual's link styling of each line
        self._last: Text | None = None

    def make_text(self, snap: SessionSnapshot) -> Text:
        raise NotImplementedError

    def show(self, snap: SessionSnapshot) -> bool:
        text = self.make_text(snap)
        if text == self._last:
            return False
        # The panels are as tall as their text and as wide as the side column: only a
        # change in the number of lines needs a layout of the screen.
        relayout = self._last is None or text.plain.count("\n") != self._last.plain.count("\n")
        self._last = text
        self.update(text, layout=relayout)
        return True

    @property
    def text(self) -> str:
        """The plain text shown now (for tests and debugging)."""
        return self._last.plain if self._last is not None else ""


class PosePanel(SnapshotPanel):
    TITLE = "Pose {sep} Nav"  # until the first snapshot, which names the odometry

    def make_text(self, snap: SessionSnapshot) -> Text:
        return pose_nav_text(snap)

    def show(self, snap: SessionSnapshot) -> bool:
        set_border(self, title=pose_title(snap))
        return super().show(snap)


class TelemetryPanel(SnapshotPanel):
    TITLE = "Robot"

    def make_text(self, snap: SessionSnapshot) -> Text:
        return telemetry_text(snap)


class LinkPanel(SnapshotPanel):
    TITLE = "Link"

    def make_text(self, snap: SessionSnapshot) -> Text:
        return link_text(snap)

    def show(self, snap: SessionSnapshot) -> bool:
        set_border(self, subtitle=link_subtitle(snap.link))
        return super().show(snap)


class StatusLine(Static):
    """Last event, or a loud red line while the safety latch holds."""

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__("", id=id)
        self.auto_links = False
        self._last: tuple[str, bool] | None = None
        self.error: str | None = None

    def show(self, snap: SessionSnapshot) -> bool:
        text, alarm = status_text(snap, self.error)
        key = (text.plain, alarm)
        if key == self._last:
            return False
        self._last = key
        self.set_class(alarm, "alarm")
        self.update(text, layout=False)  # one row, always
        return True

    @property
    def text(self) -> str:
        return self._last[0] if self._last is not None else ""
