"""The ROS 2 message definitions the recorder writes into each bag's schemas.

ROS 2 Humble's standard messages (sensor_msgs, nav_msgs, tf2_msgs, geometry_msgs, std_msgs,
builtin_interfaces), as ``ros2 bag`` stores them: a type's own fields, then each message it
uses after a line of ``=`` and ``MSG: name``. Each definition is written once here and the
full texts are put together from them; the tests compare them with the ``rosbags`` type
store's. ``rmr_tui/msg/Datagram`` is ours: one datagram as it crossed the wire.
"""

from __future__ import annotations

__all__ = ["MSGDEFS", "DATAGRAM"]

DATAGRAM = "rmr_tui/msg/Datagram"
SEPARATOR = "=" * 80

# Each message's own fields.
FIELDS: dict[str, str] = {
    "std_msgs/Header": (
        'builtin_interfaces/Time stamp\n'
        'string frame_id\n'
    ),
    "builtin_interfaces/Time": (
        'int32 sec\n'
        'uint32 nanosec\n'
    ),
    "sensor_msgs/LaserScan": (
        'std_msgs/Header header\n'
        'float32 angle_min\n'
        'float32 angle_max\n'
        'float32 angle_increment\n'
        'float32 time_increment\n'
        'float32 scan_time\n'
        'float32 range_min\n'
        'float32 range_max\n'
        'float32[] ranges\n'
        'float32[] intensities\n'
    ),
    "geometry_msgs/PoseWithCovariance": (
        'geometry_msgs/Pose pose\n'
        'float64[36] covariance\n'
    ),
    "geometry_msgs/Pose": (
        'geometry_msgs/Point position\n'
        'geometry_msgs/Quaternion orientation\n'
    ),
    "geometry_msgs/Point": (
        'float64 x\n'
        'float64 y\n'
        'float64 z\n'
    ),
    "geometry_msgs/Quaternion": (
        'float64 x\n'
        'float64 y\n'
        'float64 z\n'
        'float64 w\n'
    ),
    "geometry_msgs/TwistWithCovariance": (
        'geometry_msgs/Twist twist\n'
        'float64[36] covariance\n'
    ),
    "geometry_msgs/Twist": (
        'geometry_msgs/Vector3 linear\n'
        'geometry_msgs/Vector3 angular\n'
    ),
    "geometry_msgs/Vector3": (
        'float64 x\n'
        'float64 y\n'
        'float64 z\n'
    ),
    "nav_msgs/Odometry": (
        'std_msgs/Header header\n'
        'string child_frame_id\n'
        'geometry_msgs/PoseWithCovariance pose\n'
        'geometry_msgs/TwistWithCovariance twist\n'
    ),
    "geometry_msgs/TransformStamped": (
        'std_msgs/Header header\n'
        'string child_frame_id\n'
        'geometry_msgs/Transform transform\n'
    ),
    "geometry_msgs/Transform": (
        'geometry_msgs/Vector3 translation\n'
        'geometry_msgs/Quaternion rotation\n'
    ),
    "tf2_msgs/TFMessage": (
        'geometry_msgs/TransformStamped[] transforms\n'
    ),
    "nav_msgs/MapMetaData": (
        'builtin_interfaces/Time map_load_time\n'
        'float32 resolution\n'
        'uint32 width\n'
        'uint32 height\n'
        'geometry_msgs/Pose origin\n'
    ),
    "nav_msgs/OccupancyGrid": (
        'std_msgs/Header header\n'
        'nav_msgs/MapMetaData info\n'
        'int8[] data\n'
    ),
    "geometry_msgs/PoseStamped": (
        'std_msgs/Header header\n'
        'geometry_msgs/Pose pose\n'
    ),
    "nav_msgs/Path": (
        'std_msgs/Header header\n'
        'geometry_msgs/PoseStamped[] poses\n'
    ),
    "sensor_msgs/BatteryState": (
        'uint8 POWER_SUPPLY_STATUS_UNKNOWN=0\n'
        'uint8 POWER_SUPPLY_STATUS_CHARGING=1\n'
        'uint8 POWER_SUPPLY_STATUS_DISCHARGING=2\n'
        'uint8 POWER_SUPPLY_STATUS_NOT_CHARGING=3\n'
        'uint8 POWER_SUPPLY_STATUS_FULL=4\n'
        'uint8 POWER_SUPPLY_HEALTH_UNKNOWN=0\n'
        'uint8 POWER_SUPPLY_HEALTH_GOOD=1\n'
        'uint8 POWER_SUPPLY_HEALTH_OVERHEAT=2\n'
        'uint8 POWER_SUPPLY_HEALTH_DEAD=3\n'
        'uint8 POWER_SUPPLY_HEALTH_OVERVOLTAGE=4\n'
        'uint8 POWER_SUPPLY_HEALTH_UNSPEC_FAILURE=5\n'
        'uint8 POWER_SUPPLY_HEALTH_COLD=6\n'
        'uint8 POWER_SUPPLY_HEALTH_WATCHDOG_TIMER_EXPIRE=7\n'
        'uint8 POWER_SUPPLY_HEALTH_SAFETY_TIMER_EXPIRE=8\n'
        'uint8 POWER_SUPPLY_TECHNOLOGY_UNKNOWN=0\n'
        'uint8 POWER_SUPPLY_TECHNOLOGY_NIMH=1\n'
        'uint8 POWER_SUPPLY_TECHNOLOGY_LION=2\n'
        'uint8 POWER_SUPPLY_TECHNOLOGY_LIPO=3\n'
        'uint8 POWER_SUPPLY_TECHNOLOGY_LIFE=4\n'
        'uint8 POWER_SUPPLY_TECHNOLOGY_NICD=5\n'
        'uint8 POWER_SUPPLY_TECHNOLOGY_LIMN=6\n'
        'std_msgs/Header header\n'
        'float32 voltage\n'
        'float32 temperature\n'
        'float32 current\n'
        'float32 charge\n'
        'float32 capacity\n'
        'float32 design_capacity\n'
        'float32 percentage\n'
        'uint8 power_supply_status\n'
        'uint8 power_supply_health\n'
        'uint8 power_supply_technology\n'
        'bool present\n'
        'float32[] cell_voltage\n'
        'float32[] cell_temperature\n'
        'string location\n'
        'string serial_number\n'
    ),
    "std_msgs/String": (
        'string data\n'
    ),
    "rmr_tui/Datagram": (
        'builtin_interfaces/Time stamp  # when it arrived (in) or left (out)\n'
        'string stream  # base or lidar\n'
        'string direction  # in: from the robot; out: to it\n'
        'uint8[] data  # the bytes, exactly\n'
        "float64 session_s  # the same moment on the session's own clock: what a replay runs on\n"
    ),
}

# Each recorded type: its own definition, then those it uses, in the order ROS writes them.
USES: dict[str, tuple[str, ...]] = {
    "sensor_msgs/msg/LaserScan": ('std_msgs/Header', 'builtin_interfaces/Time'),
    "nav_msgs/msg/Odometry": (
        "std_msgs/Header",
        "builtin_interfaces/Time",
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose",
        "geometry_msgs/Point",
        "geometry_msgs/Quaternion",
        "geometry_msgs/TwistWithCovariance",
        "geometry_msgs/Twist",
        "geometry_msgs/Vector3",
    ),
    "tf2_msgs/msg/TFMessage": (
        "geometry_msgs/TransformStamped",
        "std_msgs/Header",
        "builtin_interfaces/Time",
        "geometry_msgs/Transform",
        "geometry_msgs/Vector3",
        "geometry_msgs/Quaternion",
    ),
    "nav_msgs/msg/OccupancyGrid": (
        "std_msgs/Header",
        "builtin_interfaces/Time",
        "nav_msgs/MapMetaData",
        "geometry_msgs/Pose",
        "geometry_msgs/Point",
        "geometry_msgs/Quaternion",
    ),
    "nav_msgs/msg/Path": (
        "std_msgs/Header",
        "builtin_interfaces/Time",
        "geometry_msgs/PoseStamped",
        "geometry_msgs/Pose",
        "geometry_msgs/Point",
        "geometry_msgs/Quaternion",
    ),
    "geometry_msgs/msg/PoseStamped": (
        "std_msgs/Header",
        "builtin_interfaces/Time",
        "geometry_msgs/Pose",
        "geometry_msgs/Point",
        "geometry_msgs/Quaternion",
    ),
    "sensor_msgs/msg/BatteryState": ('std_msgs/Header', 'builtin_interfaces/Time'),
    "std_msgs/msg/String": (),
    "rmr_tui/msg/Datagram": ('builtin_interfaces/Time',),
}


def full_text(msgtype: str) -> str:
    """The definition of ``msgtype`` as a bag's schema holds it."""
    own = FIELDS[msgtype.replace("/msg/", "/")]
    return own + "".join(f"{SEPARATOR}\nMSG: {name}\n{FIELDS[name]}" for name in USES[msgtype])


MSGDEFS: dict[str, str] = {msgtype: full_text(msgtype) for msgtype in USES}
