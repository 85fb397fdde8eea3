"""Writing ROS 1 bags (format 2.0) of a navigation run: :class:`BagWriter` builds each message
from plain numbers (poses as x, y, yaw) with the Noetic definitions and md5sums."""
from __future__ import annotations

import math
from collections import Counter
from pathlib import Path as FsPath
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from rosbags.rosbag1 import Writer, WriterError

from ..se2 import quaternion_from_yaw
from .msgtypes import (BOOL, LASER_SCAN, MARKER_ARRAY, ODOMETRY, PATH, POSE_STAMPED, POSE_WITH_COV,
                       TF_MESSAGE, TWIST, BagError, ros1_typestore)

__all__ = ["BagWriter"]


def _to_ns(t: float) -> int:
    t = float(t)
    if not math.isfinite(t) or t < 0.0:
        raise ValueError(f"bag time must be a finite number of seconds >= 0, got {t!r}")
    return int(round(t * 1e9))


def _finite(name: str, *values: float) -> None:
    for v in values:
        if not math.isfinite(float(v)):
            raise ValueError(f"{name}: value {v!r} is not finite")


class BagWriter:
    """Writes a ROS 1 bag of a navigation run. Use as a context manager::

        with BagWriter("run.bag") as bag:
            bag.odom(t, x, y, yaw, v, w)
            bag.cmd_vel(t, v, w)

    Every method takes the time ``t`` [s] first; it is the record time and ``header.stamp``
    (stamped messages take ``stamp=`` [s] for a header stamp other than the record time).
    One connection is made per topic on first use; writing another type to a topic is an error.
    Messages may be written in any time order (a bag is indexed by time).

    Args:
        path: file to create (``.bag``).
        overwrite: replace an existing file (otherwise an existing file is an error).
        compression: None, ``"bz2"`` or ``"lz4"``.
        callerid: the node name recorded as publisher of every connection.
        sort_buffer_mb: messages are held in memory up to this size [MB] and written in time
            order, so that chunks mix topics like ``rosbag record``'s and a time-ordered reader
            (rosbag play, rviz, Foxglove) does not jump between chunks; None holds everything.
    """

    def __init__(self, path, *, overwrite: bool = False, compression: Optional[str] = None,
                 callerid: Optional[str] = "/orchard_plugins",
                 sort_buffer_mb: Optional[float] = 64.0):
        self.filename = FsPath(path)
        if self.filename.exists():
            if not overwrite:
                raise BagError(f"{self.filename} exists already (pass overwrite=True to replace it)")
            self.filename.unlink()
        self._store = ros1_typestore()
        self._types = self._store.types
        self._writer = Writer(self.filename)
        if compression is not None:
            try:
                fmt = Writer.CompressionFormat[compression.upper()]
            except KeyError:
                raise ValueError(f"compression must be None, 'bz2' or 'lz4', got {compression!r}") from None
            self._writer.set_compression(fmt)
        self._callerid = callerid
        self._conns: Dict[str, Tuple[str, object]] = {}
        self._seq: Counter = Counter()
        self._open = False
        self._buffer: List[Tuple[int, int, object, bytes]] = []
        self._buffered = 0
        self._limit = None if sort_buffer_mb is None else int(sort_buffer_mb * (1 << 20))
        #: messages written per topic
        self.counts: Counter = Counter()

    # -- lifecycle -------------------------------------------------------------------------
    def open(self) -> "BagWriter":
        try:
            self._writer.open()
        except WriterError as err:
            raise BagError(str(err)) from None
        self._open = True
        return self

    def flush(self) -> None:
        """Writes the held messages in time order (stable for equal times)."""
        self._buffer.sort(key=lambda m: (m[0], m[1]))
        for ns, _, conn, data in self._buffer:
            self._writer.write(conn, ns, data)
        self._buffer.clear()
        self._buffered = 0

    def close(self) -> None:
        if self._open:
            self._open = False
            self.flush()
            self._writer.close()

    def __enter__(self) -> "BagWriter":
        return self.open()

    def __exit__(self, *exc) -> bool:
        self.close()
        return False

    # -- generic ---------------------------------------------------------------------------
    def _connection(self, topic: str, msgtype: str, latching: bool):
        if not self._open:
            raise BagError(f"{self.filename}: the bag is not open (use BagWriter as a context manager)")
        if not topic or not topic.startswith("/"):
            raise ValueError(f"topic names must be absolute ('/name'), got {topic!r}")
        have = self._conns.get(topic)
        if have is not None:
            if have[0] != msgtype:
                raise BagError(f"topic {topic} already carries {have[0]}, cannot write {msgtype}")
            return have[1]
        conn = self._writer.add_connection(topic, msgtype, typestore=self._store,
                                           callerid=self._callerid,
                                           latching=1 if latching else 0)
        self._conns[topic] = (msgtype, conn)
        return conn

    def write(self, topic: str, msgtype: str, t: float, msg, *, latching: bool = False) -> None:
        """Writes a rosbags message object ``msg`` of ``msgtype`` (e.g. 'nav_msgs/msg/Path')."""
        conn = self._connection(topic, msgtype, latching)
        data = self._store.serialize_ros1(msg, msgtype)
        self._buffer.append((_to_ns(t), len(self._buffer), conn, data))
        self._buffered += len(data) + 64
        self.counts[topic] += 1
        if self._limit is not None and self._buffered > self._limit:
            self.flush()

    def _header(self, topic: str, t: float, frame: str, stamp: Optional[float] = None):
        ns = _to_ns(t if stamp is None else stamp)
        seq = self._seq[topic]
        self._seq[topic] += 1
        T = self._types
        return T["std_msgs/msg/Header"](
            seq=seq, stamp=T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000,
                                                          nanosec=ns % 1_000_000_000),
            frame_id=frame)

    def _pose(self, x: float, y: float, yaw: float, z: float = 0.0):
        T = self._types
        qx, qy, qz, qw = quaternion_from_yaw(yaw)
        return T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=float(z)),
            orientation=T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw))

    def _twist(self, v: float, w: float, vy: float = 0.0):
        T = self._types
        V3 = T["geometry_msgs/msg/Vector3"]
        return T["geometry_msgs/msg/Twist"](linear=V3(x=float(v), y=float(vy), z=0.0),
                                            angular=V3(x=0.0, y=0.0, z=float(w)))

    @staticmethod
    def _cov(cov, name: str) -> np.ndarray:
        if cov is None:
            return np.zeros(36, dtype=np.float64)
        arr = np.asarray(cov, dtype=np.float64).reshape(-1)
        if arr.size == 3:   # (var x [m^2], var y [m^2], var yaw [rad^2])
            full = np.zeros((6, 6))
            full[0, 0], full[1, 1], full[5, 5] = arr
            return full.reshape(-1)
        if arr.size != 36:
            raise ValueError(f"{name}: covariance must have 3 (x, y, yaw variances) or 36 values")
        return arr

    # -- the project's topics --------------------------------------------------------------
    def odom(self, t: float, x: float, y: float, yaw: float, v: float, w: float, *,
             frame: str = "odom", child: str = "base_link", topic: str = "/odom",
             pose_cov=None, twist_cov=None, stamp: Optional[float] = None) -> None:
        """nav_msgs/Odometry: pose (x, y [m], yaw [rad]) in ``frame``, twist (v [m/s] forward,
        w [rad/s]) in ``child``."""
        _finite("odom", x, y, yaw, v, w)
        T = self._types
        msg = T[ODOMETRY](
            header=self._header(topic, t, frame, stamp), child_frame_id=child,
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=self._pose(x, y, yaw),
                                                           covariance=self._cov(pose_cov, "odom")),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=self._twist(v, w),
                                                             covariance=self._cov(twist_cov, "odom")))
        self.write(topic, ODOMETRY, t, msg)

    def cmd_vel(self, t: float, v: float, w: float, *, topic: str = "/cmd_vel") -> None:
        """geometry_msgs/Twist: commanded v [m/s], w [rad/s] (no header: the record time is
        the command time)."""
        _finite("cmd_vel", v, w)
        self.write(topic, TWIST, t, self._twist(v, w))

    def scan(self, t: float, angle_min: float, angle_increment: float, ranges,
             range_min: float, range_max: float, *, frame: str = "laser", scan_time: float = 0.0,
             time_increment: float = 0.0, intensities=None, topic: str = "/scan",
             stamp: Optional[float] = None) -> None:
        """sensor_msgs/LaserScan. ``ranges`` [m] (inf / NaN allowed: no return, as drivers
        publish them); angle_max is derived as angle_min + (n - 1) * angle_increment."""
        _finite("scan", angle_min, angle_increment, range_min, range_max, scan_time, time_increment)
        r = np.ascontiguousarray(ranges, dtype=np.float32).reshape(-1)
        inten = (np.zeros(0, dtype=np.float32) if intensities is None
                 else np.ascontiguousarray(intensities, dtype=np.float32).reshape(-1))
        if inten.size not in (0, r.size):
            raise ValueError("scan: intensities must be empty or as long as ranges")
        n = r.size
        msg = self._types[LASER_SCAN](
            header=self._header(topic, t, frame, stamp), angle_min=float(angle_min),
            angle_max=float(angle_min + max(n - 1, 0) * angle_increment),
            angle_increment=float(angle_increment), time_increment=float(time_increment),
            scan_time=float(scan_time), range_min=float(range_min), range_max=float(range_max),
            ranges=r, intensities=inten)
        self.write(topic, LASER_SCAN, t, msg)

    def tf(self, t: float, transforms: Iterable[Sequence], *, topic: str = "/tf",
           stamp: Optional[float] = None) -> None:
        """tf2_msgs/TFMessage of 2-D transforms ``(parent, child, x, y, yaw)``, all stamped ``t``.
        Use ``tf_static`` for fixed transforms (base_link -> laser)."""
        T = self._types
        items = []
        for tr in transforms:
            parent, child, x, y, yaw = tr
            _finite(f"tf {parent}->{child}", x, y, yaw)
            qx, qy, qz, qw = quaternion_from_yaw(yaw)
            items.append(T["geometry_msgs/msg/TransformStamped"](
                header=self._header(topic, t, parent, stamp), child_frame_id=child,
                transform=T["geometry_msgs/msg/Transform"](
                    translation=T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=0.0),
                    rotation=T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw))))
        if not items:
            raise ValueError("tf: at least one transform is needed")
        self.write(topic, TF_MESSAGE, t, T[TF_MESSAGE](transforms=items),
                   latching=topic == "/tf_static")

    def tf_static(self, t: float, transforms: Iterable[Sequence]) -> None:
        """Fixed transforms on the latched ``/tf_static``."""
        self.tf(t, transforms, topic="/tf_static")

    def path(self, t: float, topic: str, poses_nx3, *, frame: str = "map",
             latching: bool = False, stamp: Optional[float] = None) -> None:
        """nav_msgs/Path of poses (x [m], y [m], yaw [rad]) as an (N, 3) array (N >= 0), e.g.
        ``/move_base/ImprovedAStarPlanner/plan`` or ``/move_base/ImprovedDWAPlanner/local_plan``."""
        poses = np.asarray(poses_nx3, dtype=np.float64)
        if poses.size == 0:
            poses = poses.reshape(0, 3)
        if poses.ndim != 2 or poses.shape[1] not in (2, 3):
            raise ValueError(f"path: poses must be (N, 3) x, y, yaw (or (N, 2)), got {poses.shape}")
        if not np.all(np.isfinite(poses)):
            raise ValueError("path: poses contain NaN or inf")
        if poses.shape[1] == 2:   # headings along the path
            d = np.diff(poses, axis=0)
            yaw = np.arctan2(d[:, 1], d[:, 0]) if len(d) else np.zeros(0)
            yaw = np.append(yaw, yaw[-1] if len(yaw) else 0.0)
            poses = np.column_stack([poses, yaw])
        T = self._types
        header = self._header(topic, t, frame, stamp)
        stamped = [T[POSE_STAMPED](header=header, pose=self._pose(px, py, pyaw))
                   for px, py, pyaw in poses]
        self.write(topic, PATH, t, T[PATH](header=header, poses=stamped), latching=latching)

    def markers(self, t: float, topic: str, obstacles, *, frame: str = "map",
                height: float = 1.0, ns: str = "obstacles",
                color: Tuple[float, float, float, float] = (0.9, 0.3, 0.1, 0.8),
                lifetime: float = 0.0) -> None:
        """visualization_msgs/MarkerArray: one DELETEALL, then one CYLINDER per obstacle row
        ``(x [m], y [m], radius [m])`` of height ``height`` [m]."""
        obs = np.asarray(obstacles, dtype=np.float64)
        if obs.size == 0:
            obs = obs.reshape(0, 3)
        if obs.ndim != 2 or obs.shape[1] != 3:
            raise ValueError(f"markers: obstacles must be (N, 3) x, y, radius, got {obs.shape}")
        if not np.all(np.isfinite(obs)) or np.any(obs[:, 2] < 0):
            raise ValueError("markers: obstacles must be finite with radius >= 0")
        T = self._types
        M = T["visualization_msgs/msg/Marker"]
        header = self._header(topic, t, frame)
        life_ns = _to_ns(lifetime)
        dur = T["builtin_interfaces/msg/Duration"](sec=life_ns // 1_000_000_000,
                                                   nanosec=life_ns % 1_000_000_000)
        rgba = T["std_msgs/msg/ColorRGBA"](r=float(color[0]), g=float(color[1]),
                                           b=float(color[2]), a=float(color[3]))
        V3 = T["geometry_msgs/msg/Vector3"]

        def marker(i, action, pose, scale):
            return M(header=header, ns=ns, id=i, type=M.CYLINDER, action=action, pose=pose,
                     scale=scale, color=rgba, lifetime=dur, frame_locked=False, points=[],
                     colors=[], text="", mesh_resource="", mesh_use_embedded_materials=False)

        items = [marker(0, M.DELETEALL, self._pose(0, 0, 0), V3(x=1.0, y=1.0, z=1.0))]
        for i, (ox, oy, rad) in enumerate(obs):
            d = max(2.0 * rad, 1e-3)
            items.append(marker(i, M.ADD, self._pose(ox, oy, 0.0, z=0.5 * height),
                                V3(x=d, y=d, z=float(height))))
        self.write(topic, MARKER_ARRAY, t, T[MARKER_ARRAY](markers=items))

    def pose_with_cov(self, t: float, topic: str, x: float, y: float, yaw: float, *,
                      frame: str = "map", covariance=None,
                      stamp: Optional[float] = None) -> None:
        """geometry_msgs/PoseWithCovarianceStamped, as amcl publishes on ``/amcl_pose``.
        ``covariance``: None, 3 variances (x, y, yaw) or the full 36."""
        _finite("pose_with_cov", x, y, yaw)
        T = self._types
        msg = T[POSE_WITH_COV](header=self._header(topic, t, frame, stamp),
                               pose=T["geometry_msgs/msg/PoseWithCovariance"](
                                   pose=self._pose(x, y, yaw),
                                   covariance=self._cov(covariance, "pose_with_cov")))
        self.write(topic, POSE_WITH_COV, t, msg)

    def bool_msg(self, t: float, topic: str, value: bool, *, latching: bool = False) -> None:
        """std_msgs/Bool, e.g. a weeding tool's command on ``/orchard_cover_node/tool``."""
        self.write(topic, BOOL, t, self._types[BOOL](data=bool(value)), latching=latching)

    def pose(self, t: float, topic: str, x: float, y: float, yaw: float, *,
             frame: str = "map") -> None:
        """geometry_msgs/PoseStamped, e.g. the goal on ``/move_base_simple/goal``."""
        _finite("pose", x, y, yaw)
        msg = self._types[POSE_STAMPED](header=self._header(topic, t, frame),
                                        pose=self._pose(x, y, yaw))
        self.write(topic, POSE_STAMPED, t, msg)
