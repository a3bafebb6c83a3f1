"""Writes rosbags_odometry.mcap beside this file: a bag written by rosbags (an independent
ROS 2 writer) for the Rust tests of `tomslam::bag`.

A robot on the corridor scenario's path (from (0, 0) along +x) stands still for 2 s, drives
at 0.15 m/s for 30 s (two fwd15), turns on the spot at 5 deg/s for 36 s (rotate), drives
back at 0.10 m/s for 15 s (back10) and stops at 83 s. nav_msgs/msg/Odometry on
/odometry/filtered once a second (header stamps = log times) with the pose covariance of
`covariance(t)` below, geometry_msgs/msg/Twist on /cmd_vel twice a second, the action names
as std_msgs/msg/String on /actions at each action's start.

Run from the repository's root: python crates/tomslam/tests/data/bags/make_fixture.py
(needs rosbags, pinned in crates/tomslam-py/requirements-ci.txt).
"""

import math
import shutil
import tempfile
from pathlib import Path

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

HERE = Path(__file__).parent
# (name, start s, duration s, v m/s, omega rad/s)
ACTIONS = [
    ("fwd15", 2.0, 15.0, 0.15, 0.0),
    ("fwd15", 17.0, 15.0, 0.15, 0.0),
    ("rotate", 32.0, 36.0, 0.0, math.radians(5.0)),
    ("back10", 68.0, 15.0, 0.10, 0.0),
]
END_S = 83.0


def covariance(t: float) -> list[float]:
    """The 6x6 row-major pose covariance at t: x, y and yaw variances and an x-y term."""
    c = [0.0] * 36
    c[0] = 1e-5 * (1.0 + t)
    c[7] = 0.5e-5 * (1.0 + t) ** 1.2
    c[1] = c[6] = 1e-7 * t
    c[35] = 2e-6 * (1.0 + t)
    return c


def pose(t: float) -> tuple[float, float, float]:
    """x, y, yaw of the robot at t (dead reckoning of the commands)."""
    x, yaw = 0.0, 0.0
    for _, start, duration, v, omega in ACTIONS:
        dt = min(max(t - start, 0.0), duration)
        x += v * dt * math.cos(yaw)
        yaw += omega * dt
    return x, 0.0, yaw


def command(t: float) -> tuple[float, float]:
    for _, start, duration, v, omega in ACTIONS:
        if start <= t < start + duration:
            return v, omega
    return 0.0, 0.0


def main() -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    odometry = store.types["nav_msgs/msg/Odometry"]
    header = store.types["std_msgs/msg/Header"]
    stamp = store.types["builtin_interfaces/msg/Time"]
    pwc = store.types["geometry_msgs/msg/PoseWithCovariance"]
    twc = store.types["geometry_msgs/msg/TwistWithCovariance"]
    pose_t = store.types["geometry_msgs/msg/Pose"]
    point = store.types["geometry_msgs/msg/Point"]
    quat = store.types["geometry_msgs/msg/Quaternion"]
    twist = store.types["geometry_msgs/msg/Twist"]
    vector3 = store.types["geometry_msgs/msg/Vector3"]
    string = store.types["std_msgs/msg/String"]
    import numpy as np

    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bag"
        with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
            odom = w.add_connection("/odometry/filtered", odometry.__msgtype__, typestore=store)
            cmd = w.add_connection("/cmd_vel", twist.__msgtype__, typestore=store)
            act = w.add_connection("/actions", string.__msgtype__, typestore=store)
            messages = []
            for k in range(int(END_S) + 1):
                t = float(k)
                x, y, yaw = pose(t)
                ns = round(t * 1e9)
                msg = odometry(
                    header=header(stamp=stamp(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="map"),
                    child_frame_id="base_link",
                    pose=pwc(
                        pose=pose_t(
                            position=point(x=x, y=y, z=0.0),
                            orientation=quat(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)),
                        ),
                        covariance=np.array(covariance(t), dtype=np.float64),
                    ),
                    twist=twc(
                        twist=twist(linear=vector3(x=0.0, y=0.0, z=0.0), angular=vector3(x=0.0, y=0.0, z=0.0)),
                        covariance=np.zeros(36, dtype=np.float64),
                    ),
                )
                messages.append((ns, 0, odom, store.serialize_cdr(msg, odometry.__msgtype__)))
            for k in range(int(2 * END_S) + 1):
                t = k / 2.0
                v, omega = command(t)
                msg = twist(linear=vector3(x=v, y=0.0, z=0.0), angular=vector3(x=0.0, y=0.0, z=omega))
                messages.append((round(t * 1e9), 1, cmd, store.serialize_cdr(msg, twist.__msgtype__)))
            for name, start, *_ in ACTIONS:
                msg = string(data=name)
                messages.append((round(start * 1e9), 2, act, store.serialize_cdr(msg, string.__msgtype__)))
            for ns, _, conn, data in sorted(messages, key=lambda m: (m[0], m[1])):
                w.write(conn, ns, data)
        (mcap,) = bag.glob("*.mcap")
        shutil.copy(mcap, HERE / "rosbags_odometry.mcap")


if __name__ == "__main__":
    main()
