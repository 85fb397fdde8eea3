"""The message types the bag tools know, by their rosbags names, and the ROS 1 Noetic type store
with the one definition it lacks (tf2_msgs/TFMessage); :class:`BagError`, the error of every
bag that cannot be written or read."""
from __future__ import annotations

from rosbags.typesys import Stores, get_typestore, get_types_from_msg

__all__ = ["BagError", "ros1_typestore", "ODOMETRY", "TWIST", "TWIST_STAMPED", "LASER_SCAN",
           "TF_MESSAGE", "PATH", "MARKER_ARRAY", "POSE_WITH_COV", "POSE_STAMPED", "BOOL"]


#: tf2_msgs/TFMessage is not in rosbags' Noetic store; its definition is one line.
_TFMESSAGE_DEF = "geometry_msgs/TransformStamped[] transforms"

ODOMETRY = "nav_msgs/msg/Odometry"
TWIST = "geometry_msgs/msg/Twist"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
LASER_SCAN = "sensor_msgs/msg/LaserScan"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
PATH = "nav_msgs/msg/Path"
MARKER_ARRAY = "visualization_msgs/msg/MarkerArray"
POSE_WITH_COV = "geometry_msgs/msg/PoseWithCovarianceStamped"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
BOOL = "std_msgs/msg/Bool"   #: e.g. a weeding tool's on/off command (orchard_cover_node's ~tool)


class BagError(RuntimeError):
    """A bag that cannot be written or read, with a message that names the problem."""


def ros1_typestore():
    """The ROS 1 Noetic type store of rosbags, plus tf2_msgs/TFMessage."""
    store = get_typestore(Stores.ROS1_NOETIC)
    if TF_MESSAGE not in store.types:
        store.register(get_types_from_msg(_TFMESSAGE_DEF, TF_MESSAGE))
    return store
