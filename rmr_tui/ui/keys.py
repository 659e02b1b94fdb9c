"""The key map: every binding has an id so a user keymap (``App.set_keymap``) can remap it.

Drive keys are priority bindings so that no widget that might take focus later can swallow
the arrows or the space bar. While the prompt is open the app disables every binding except
quitting (``RmrApp.check_action``), so the keys typed there reach the prompt instead.
``g`` takes a goal and goes with the chosen navigator, as ``n`` does to the goal already set;
``b`` chooses the navigator (planner or bug); ``p`` always plans; ``u`` sets the robot's pose
on the map (RViz's 2D Pose Estimate). The descriptions here are
the defaults; the key bar and the help screen say what a key does now (``rmr_tui.ui.words``).
Upper-case letters act as their lower-case keys (caps lock), see ``RmrApp.on_key``.
"""

from __future__ import annotations

from textual.binding import Binding, BindingType

BINDINGS: list[BindingType] = [
    # The key bar wraps at 80 columns: keep the descriptions short, one entry per group.
    Binding("w,up", "intent('drive', 'forward')", "Drive", key_display="wasd/↑↓←→",
            id="drive.forward", priority=True),
    Binding("s,down", "intent('drive', 'back')", "Back", show=False, id="drive.back", priority=True),
    Binding("a,left", "intent('drive', 'left')", "Left", show=False, id="drive.left", priority=True),
    Binding("d,right", "intent('drive', 'right')", "Right", show=False, id="drive.right",
            priority=True),
    Binding("space,x", "intent('stop')", "Stop", key_display="␣", id="drive.stop", priority=True),
    Binding("plus,equals_sign", "intent('faster')", "Speed", key_display="+/-", id="drive.faster"),
    Binding("minus", "intent('slower')", "Slower", key_display="-", show=False, id="drive.slower"),
    Binding("t", "intent('toggle_teleop_mode')", "Hold-to-drive", show=False, id="teleop.mode"),
    Binding("c", "intent('acknowledge')", "Clear stop", show=False, id="safety.acknowledge"),
    Binding("g", "goal_prompt", "Go to…", id="nav.goal"),
    Binding("n", "intent('navigate')", "Go", id="nav.navigate"),
    Binding("p", "intent('plan_and_go')", "Plan+go", id="nav.go"),
    Binding("escape", "intent('cancel')", "Cancel", key_display="esc", show=False, id="nav.cancel"),
    Binding("b", "intent('cycle_navigator')", "Use bug", id="nav.navigator"),
    Binding("r", "intent('cycle_planner')", "Use flood fill", show=False, id="nav.planner"),
    Binding("m", "intent('toggle_mapping')", "Mapping off", id="map.toggle"),
    Binding("ctrl+s", "save_prompt", "Save", key_display="^s", id="map.save"),
    Binding("o", "open_prompt", "Open", id="map.open"),
    Binding("u", "pose_prompt", "Set pose", show=False, id="map.pose"),
    Binding("h", "pan(-1, 0)", "Pan left", key_display="hjkl", show=False, id="view.pan_left"),
    Binding("j", "pan(0, -1)", "Pan down", show=False, id="view.pan_down"),
    Binding("k", "pan(0, 1)", "Pan up", show=False, id="view.pan_up"),
    Binding("l", "pan(1, 0)", "Pan right", show=False, id="view.pan_right"),
    Binding("f", "toggle_follow", "Free view", id="view.follow"),
    Binding("left_square_bracket", "zoom(-1)", "Zoom out", key_display="[", show=False, id="view.zoom_out"),
    Binding("right_square_bracket", "zoom(1)", "Zoom in", key_display="]", show=False, id="view.zoom_in"),
    Binding("v", "switch_view", "Lidar", id="view.switch"),
    Binding("e", "toggle_log", "Log", id="view.log"),
    Binding("ctrl+r", "toggle_recording", "Record", key_display="^r", show=False, id="app.record"),
    Binding("question_mark", "help", "Help", key_display="?", id="app.help"),
    Binding("q", "quit", "Quit", id="app.quit"),
    Binding("ctrl+c", "quit", "Quit", show=False, priority=True, id="app.quit_ctrl_c"),
]

# Actions that stay live while the prompt has the keyboard.
PROMPT_SAFE_ACTIONS = frozenset({"quit"})

# The help screen's groups, in order: (title, binding ids).
GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Drive", ("drive.forward", "drive.back", "drive.left", "drive.right", "drive.stop", "drive.faster",
               "drive.slower", "teleop.mode", "safety.acknowledge")),
    ("Navigate", ("nav.goal", "nav.navigate", "nav.go", "nav.cancel", "nav.navigator", "nav.planner")),
    ("Map", ("map.toggle", "map.save", "map.open", "map.pose")),
    ("View", ("view.pan_left", "view.pan_down", "view.pan_up", "view.pan_right", "view.zoom_in",
              "view.zoom_out", "view.follow", "view.switch", "view.log")),
    ("Console", ("app.record", "app.help", "app.quit", "app.quit_ctrl_c")),
)
