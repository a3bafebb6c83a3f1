"""Writes crates/tomslam/src/bag/definitions.rs: the ROS 2 message definitions (ros2msg
schema text, dependencies after lines of 80 '=') of the types tomslam writes and reads, as
rosbags' ROS 2 Jazzy typestore generates them.

Run from the repository's root: python crates/tomslam/tests/data/bags/definitions.py
(needs the rosbags package, pinned in crates/tomslam-py/requirements-ci.txt).
"""

from pathlib import Path

from rosbags.typesys import Stores, get_typestore

TYPES = [
    "builtin_interfaces/msg/Time",
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "geometry_msgs/msg/Twist",
    "nav_msgs/msg/Odometry",
    "nav_msgs/msg/Path",
    "sensor_msgs/msg/PointCloud2",
    "std_msgs/msg/String",
    "tf2_msgs/msg/TFMessage",
    "visualization_msgs/msg/MarkerArray",
]


def main() -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    out = [
        "//! The ROS 2 message definitions (`ros2msg` schema text) of the types tomslam writes, as",
        "//! rosbags' ROS 2 Jazzy typestore generates them (`tests/data/bags/definitions.py`",
        "//! wrote this file).",
        "",
        "/// (type name, definition) of every type, sorted by name.",
        "pub const DEFINITIONS: &[(&str, &str)] = &[",
    ]
    for name in TYPES:
        text, _ = store.generate_msgdef(name, ros_version=2)
        out.append(f"    ({name!r}, {text!r}),".replace("'", '"'))
    out.append("];")
    path = Path("crates/tomslam/src/bag/definitions.rs")
    path.write_text("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
