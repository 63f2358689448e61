"""What the interop peers share: rosbags' Jazzy typestore, the link's
message types, the rmw_zenoh key of a topic, and the .msg files
zenoh-ros2-sdk's registry reads.

Imported by the peers beside it (a script's own folder is on Python's path);
importing it needs rosbags, so the peers import it where they check their
packages.
"""

import os

from rosbags.typesys import Stores, get_typestore

TS = get_typestore(Stores.ROS2_JAZZY)

# The link's message types (the robot's `MESSAGE_TYPES`, in its order).
LINK_TYPES = [
    "sensor_msgs/msg/JointState",
    "trajectory_msgs/msg/JointTrajectory",
    "std_msgs/msg/Bool",
    "std_msgs/msg/Empty",
    "std_msgs/msg/String",
    "std_msgs/msg/Header",
    "geometry_msgs/msg/PoseStamped",
    "diagnostic_msgs/msg/DiagnosticArray",
]

# The types zenoh-ros2-sdk's peers declare, each with the types it holds.
SDK_TYPES = [
    "sensor_msgs/msg/JointState",
    "trajectory_msgs/msg/JointTrajectory",
    "trajectory_msgs/msg/JointTrajectoryPoint",
    "std_msgs/msg/Header",
    "std_msgs/msg/Bool",
    "builtin_interfaces/msg/Time",
    "builtin_interfaces/msg/Duration",
]

# What separates the sections of rosbags' msgdef text.
SEPARATOR = "=" * 80


def dds(t):
    """The DDS type name rmw_zenoh puts in keys: `pkg::msg::dds_::Name_`."""
    pkg, kind, name = t.split("/")
    return f"{pkg}::{kind}::dds_::{name}_"


def key(topic, t, ns="acroboter", domain=0):
    """The rmw_zenoh key of `topic` of type `t`."""
    return f"{domain}/{ns}/{topic}/{dds(t)}/{TS.hash_rihs01(t)}"


def write_definitions(folder, types=SDK_TYPES):
    """Each type's own .msg text (the first section of rosbags' msgdef) as
    <folder>/<pkg>/msg/<Name>.msg, the layout the SDK's registry reads; the
    typestore."""
    for t in types:
        text, _ = TS.generate_msgdef(t, ros_version=2)
        own = text.split(SEPARATOR)[0].strip() + "\n"
        pkg, _, name = t.split("/")
        path = os.path.join(folder, pkg, "msg")
        os.makedirs(path, exist_ok=True)
        with open(os.path.join(path, f"{name}.msg"), "w") as f:
            f.write(own)
    return TS
