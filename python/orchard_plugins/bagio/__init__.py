"""ROS 1 bag input and output without a ROS install, over `rosbags`.

Writing: :class:`BagWriter` records the topics a navigation run produces (``/odom``, ``/cmd_vel``,
``/scan``, ``/tf``, plans, obstacle markers, ``amcl_pose``, a tool's ``std_msgs/Bool``) into a ROS 1 bag (format 2.0) with the
ROS Noetic message definitions and md5sums, so the bag opens in rviz, ``rosbag play`` and Foxglove.

Reading: :class:`BagReader` opens a ROS 1 bag (``.bag``) or a ROS 2 bag (a directory, or its
``.db3``/``.mcap`` file) with :class:`rosbags.highlevel.AnyReader` and returns each topic as numpy
arrays (:class:`TopicData`), in one pass over the file.

Frames follow REP 105 (map -> odom -> base_link -> laser), units REP 103 (m, rad, s). Times given
to the writer are seconds (float) and become both the record time and ``header.stamp``.

Modules: ``msgtypes`` (the message type names, the ROS 1 type store, :class:`BagError`),
``writer`` (:class:`BagWriter`), ``decode`` (messages into :class:`TopicData` arrays) and
``reader`` (:class:`BagReader`, :func:`read_bag`).
"""
from .decode import SUPPORTED_TYPES, TopicData
from .msgtypes import (LASER_SCAN, MARKER_ARRAY, ODOMETRY, PATH, POSE_STAMPED, POSE_WITH_COV,
                       TF_MESSAGE, TWIST, TWIST_STAMPED, BagError, ros1_typestore)
from .reader import BagReader, read_bag
from .writer import BagWriter

__all__ = [
    "BagError",
    "BagWriter",
    "BagReader",
    "TopicData",
    "read_bag",
    "ros1_typestore",
]
