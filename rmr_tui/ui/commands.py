"""The command palette's console commands (Ctrl-P): every action by name, for those who would
rather search than remember a key."""

from __future__ import annotations

from functools import partial

from textual.command import DiscoveryHit, Hit, Hits, Provider

__all__ = ["ConsoleCommands", "COMMANDS"]

# (name shown, what it does, the app action it runs)
COMMANDS: tuple[tuple[str, str, str], ...] = (
    ("Goal or tour…", "type x y and go with the chosen navigator, or x y; x y; ... (a mapping tour)",
     "goal_prompt"),
    ("Navigate to the goal", "with the chosen navigator (planner or bug)", "intent('navigate')"),
    ("Plan and go", "plan on the map and follow the path", "intent('plan_and_go')"),
    ("Cancel the navigation", "and stop the robot", "intent('cancel')"),
    ("Stop", "stop the robot at once", "intent('stop')"),
    ("Switch the navigator", "planner or tangent bug, for Navigate", "intent('cycle_navigator')"),
    ("Switch the planner", "A* or the course's flood fill", "intent('cycle_planner')"),
    ("Mapping on or off", "build the map from the lidar, or not", "intent('toggle_mapping')"),
    ("Set the robot's pose…", "where it is on the map, as RViz's 2D Pose Estimate: x y heading, or a click",
     "pose_prompt"),
    ("Open a map…", ".yaml, .pgm, a seed .txt map or a course world", "open_prompt"),
    ("Save the map…", ".yaml (map_server) or .txt (seed map)", "save_prompt"),
    ("Switch the view", "map or lidar sweep", "switch_view"),
    ("Follow the robot on or off", "keep the robot in view", "toggle_follow"),
    ("Teleop mode", "latched or dead-man", "intent('toggle_teleop_mode')"),
    ("Acknowledge the safety stop", "once the bumper, cliff or wheel drop cleared", "intent('acknowledge')"),
    ("Record or stop recording", "a ROS 2 bag (MCAP) of everything, in a new directory", "toggle_recording"),
    ("Message log", "show or hide the last messages with their times", "toggle_log"),
    ("Help: every key", "every key, grouped, with what it does now", "help"),
    ("Quit", "stop the robot and leave", "quit"),
)


class ConsoleCommands(Provider):
    """The console's actions, searched by name."""

    async def discover(self) -> Hits:
        for name, help_text, action in COMMANDS:
            yield DiscoveryHit(name, partial(self.app.run_action, action), help=help_text)

    async def search(self, query: str) -> Hits:
        matcher = self.matcher(query)
        for name, help_text, action in COMMANDS:
            score = matcher.match(name)
            if score > 0:
                yield Hit(score, matcher.highlight(name), partial(self.app.run_action, action), help=help_text)
