"""ROS 1 bag input and output without a ROS install, over `rosbags`.

Writing: :class:`BagWriter` records the topics a navigation run produces (``/odom``, ``/cmd_vel``,
``/scan``, ``/tf``, plans, obstacle markers, ``amcl_pose``) into a ROS 1 bag (format 2.0) with the
ROS Noetic message definitions and md5sums, so the bag opens in rviz, ``rosbag play`` and Foxglove.

Reading: :class:`BagReader` opens a ROS 1 bag (``.bag``) or a ROS 2 bag (a directory, or its
``.db3``/``.mcap`` file) with :class:`rosbags.highlevel.AnyReader` and returns each topic as numpy
arrays (:class:`TopicData`), in one pass over the file.

Frames follow REP 105 (map -> odom -> base_link -> laser), units REP 103 (m, rad, s). Times given
to the writer are seconds (float) and become both the record time and ``header.stamp``.
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path as FsPath
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import Writer, WriterError
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

from .se2 import quaternion_from_yaw, yaw_from_quaternion

__all__ = [
    "BagError",
    "BagWriter",
    "BagReader",
    "TopicData",
    "read_bag",
    "ros1_typestore",
]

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


class BagError(RuntimeError):
    """A bag that cannot be written or read, with a message that names the problem."""


def ros1_typestore():
    """The ROS 1 Noetic type store of rosbags, plus tf2_msgs/TFMessage."""
    store = get_typestore(Stores.ROS1_NOETIC)
    if TF_MESSAGE not in store.types:
        store.register(get_types_from_msg(_TFMESSAGE_DEF, TF_MESSAGE))
    return store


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

    def pose(self, t: float, topic: str, x: float, y: float, yaw: float, *,
             frame: str = "map") -> None:
        """geometry_msgs/PoseStamped, e.g. the goal on ``/move_base_simple/goal``."""
        _finite("pose", x, y, yaw)
        msg = self._types[POSE_STAMPED](header=self._header(topic, t, frame),
                                        pose=self._pose(x, y, yaw))
        self.write(topic, POSE_STAMPED, t, msg)


# =============================================================================================
# Reading
# =============================================================================================

@dataclass
class TopicData:
    """One topic of a bag as arrays.

    ``t`` is the record time [s] of each message, ``stamp`` its ``header.stamp`` [s] (NaN for
    messages without a header), ``frame`` the most common ``header.frame_id`` (``frame_ids``: each
    stamped message's, without a leading '/'); ``fields`` holds
    one array per quantity (see :meth:`BagReader.read`), ``items`` per-message variable-size data
    (paths as (N, 3) arrays, marker obstacles as (N, 3) arrays, tf transform lists).
    """

    topic: str
    msgtype: str
    t: np.ndarray
    stamp: np.ndarray
    frame: str = ""
    child_frame: str = ""
    fields: Dict[str, np.ndarray] = field(default_factory=dict)
    items: List = field(default_factory=list)
    frames: Counter = field(default_factory=Counter)
    frame_ids: List[str] = field(default_factory=list)

    def __len__(self) -> int:
        return int(self.t.size)

    def __getitem__(self, key: str) -> np.ndarray:
        return self.fields[key]


def _stamp(header) -> float:
    # via integer nanoseconds, the way record times are converted, so equal instants compare equal
    return (header.stamp.sec * 1_000_000_000 + header.stamp.nanosec) * 1e-9


#: ROS 1 wire layouts after the header strings (little-endian, packed): Odometry is
#: header (seq, sec, nsec, frame_id), child_frame_id, pose (position, orientation, 36 covariance),
#: twist (linear, angular, 36 covariance); Twist is linear, angular.
_ODOM_TAIL = np.dtype([("p", "<f8", 3), ("q", "<f8", 4), ("pc", "<f8", 36), ("lin", "<f8", 3),
                       ("ang", "<f8", 3), ("tc", "<f8", 36)])
_TWIST = np.dtype([("lin", "<f8", 3), ("ang", "<f8", 3)])


def _u32(raw: np.ndarray, col: int) -> np.ndarray:
    return raw[:, col:col + 4].copy().view("<u4").reshape(-1)


class _Collector:
    """Accumulates one topic's messages into lists; :meth:`finish` makes arrays.

    ROS 1 Odometry and Twist are kept as raw bytes and decoded in bulk with numpy when every
    message has the same size and frame names (the usual case); otherwise, message by message
    with rosbags."""

    def __init__(self, topic: str, msgtype: str, deserialize=None, fast: bool = False):
        self.topic, self.msgtype = topic, msgtype
        self.deserialize = deserialize
        self.fast = fast and msgtype in (ODOMETRY, TWIST)
        self.raw: List[bytes] = []
        self.t: List[float] = []
        self.stamp: List[float] = []
        self.cols: Dict[str, List] = {}
        self.items: List = []
        self.frames: Counter = Counter()
        self.frame_ids: List[str] = []
        self.children: Counter = Counter()

    def col(self, name: str, value) -> None:
        self.cols.setdefault(name, []).append(value)

    def add(self, t: float, msg) -> None:
        self.t.append(t)
        header = getattr(msg, "header", None)
        if header is not None:
            self.stamp.append(_stamp(header))
            self.frames[header.frame_id] += 1
            self.frame_ids.append(header.frame_id.lstrip("/"))
        else:
            self.stamp.append(math.nan)
        kind = self.msgtype
        if kind == ODOMETRY:
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            tw = msg.twist.twist
            self.children[msg.child_frame_id] += 1
            for k, v in (("x", p.x), ("y", p.y), ("qx", q.x), ("qy", q.y), ("qz", q.z),
                         ("qw", q.w), ("v", tw.linear.x), ("vy", tw.linear.y),
                         ("w", tw.angular.z)):
                self.col(k, v)
        elif kind in (TWIST, TWIST_STAMPED):
            tw = msg if kind == TWIST else msg.twist
            self.col("v", tw.linear.x)
            self.col("vy", tw.linear.y)
            self.col("w", tw.angular.z)
        elif kind in (POSE_WITH_COV, POSE_STAMPED):
            pose = msg.pose.pose if kind == POSE_WITH_COV else msg.pose
            p, q = pose.position, pose.orientation
            for k, v in (("x", p.x), ("y", p.y), ("qx", q.x), ("qy", q.y), ("qz", q.z),
                         ("qw", q.w)):
                self.col(k, v)
        elif kind == LASER_SCAN:
            for k in ("angle_min", "angle_increment", "range_min", "range_max", "scan_time",
                      "time_increment"):
                self.col(k, getattr(msg, k))
            self.items.append(np.asarray(msg.ranges, dtype=np.float32))
        elif kind == PATH:
            n = len(msg.poses)
            arr = np.empty((n, 7))
            for i, ps in enumerate(msg.poses):
                p, q = ps.pose.position, ps.pose.orientation
                arr[i] = (p.x, p.y, q.x, q.y, q.z, q.w, 0.0)
            out = np.column_stack([arr[:, 0], arr[:, 1],
                                   yaw_from_quaternion(arr[:, 2], arr[:, 3], arr[:, 4], arr[:, 5])])
            self.items.append(out)
            self.col("n_poses", n)
        elif kind == TF_MESSAGE:
            rows = []
            for tr in msg.transforms:
                tt, q = tr.transform.translation, tr.transform.rotation
                rows.append((tr.header.frame_id.lstrip("/"), tr.child_frame_id.lstrip("/"),
                             _stamp(tr.header), tt.x, tt.y,
                             float(yaw_from_quaternion(q.x, q.y, q.z, q.w))))
            self.items.append(rows)
        elif kind == MARKER_ARRAY:
            obs = [(m.pose.position.x, m.pose.position.y, 0.5 * max(m.scale.x, m.scale.y))
                   for m in msg.markers if m.action == 0]
            self.items.append(np.asarray(obs, dtype=np.float64).reshape(-1, 3))

    def add_raw(self, t: float, raw: bytes) -> None:
        self.t.append(t)
        self.raw.append(raw)

    def _bulk(self) -> bool:
        """Decodes self.raw with numpy; False when the layout is not uniform."""
        n = len(self.raw)
        size = len(self.raw[0])
        if any(len(r) != size for r in self.raw):
            return False
        raw = np.frombuffer(b"".join(self.raw), dtype=np.uint8).reshape(n, size)
        if self.msgtype == TWIST:
            if size != _TWIST.itemsize:
                return False
            rec = raw.view(_TWIST).reshape(n)
            self.stamp = [math.nan] * n
        else:
            lf = _u32(raw, 12)
            if np.any(lf != lf[0]) or 16 + int(lf[0]) + 4 > size:
                return False
            off = 16 + int(lf[0])
            lc = _u32(raw, off)
            if np.any(lc != lc[0]) or off + 4 + int(lc[0]) + _ODOM_TAIL.itemsize != size:
                return False
            frame = bytes(raw[0, 16:off]).decode("utf-8", "replace")
            child = bytes(raw[0, off + 4:off + 4 + int(lc[0])]).decode("utf-8", "replace")
            if not (np.all(raw[:, 16:off] == raw[0, 16:off]) and
                    np.all(raw[:, off + 4:off + 4 + int(lc[0])] == raw[0, off + 4:off + 4 + int(lc[0])])):
                return False
            rec = np.ascontiguousarray(raw[:, off + 4 + int(lc[0]):]).view(_ODOM_TAIL).reshape(n)
            ns = _u32(raw, 4).astype(np.int64) * 1_000_000_000 + _u32(raw, 8).astype(np.int64)
            self.stamp = ns * 1e-9
            self.frames[frame] = n
            self.frame_ids = [frame.lstrip("/")] * n
            self.children[child] = n
            self.cols.update(x=rec["p"][:, 0], y=rec["p"][:, 1], qx=rec["q"][:, 0],
                             qy=rec["q"][:, 1], qz=rec["q"][:, 2], qw=rec["q"][:, 3])
        self.cols.update(v=rec["lin"][:, 0], vy=rec["lin"][:, 1], w=rec["ang"][:, 2])
        return True

    def finish(self) -> TopicData:
        if self.raw:
            if not self._bulk():
                raws, times = self.raw, self.t
                self.raw, self.t = [], []
                for t, r in zip(times, raws):
                    self.add(t, self.deserialize(r))
            self.raw = []
        fields = {k: np.asarray(v, dtype=np.float64) for k, v in self.cols.items()}
        if {"qx", "qy", "qz", "qw"} <= fields.keys():
            fields["yaw"] = yaw_from_quaternion(fields.pop("qx"), fields.pop("qy"),
                                                fields.pop("qz"), fields.pop("qw"))
        if self.msgtype == LASER_SCAN and self.items:
            sizes = {r.size for r in self.items}
            if len(sizes) == 1:
                fields["ranges"] = np.vstack(self.items)
        frame = self.frames.most_common(1)[0][0] if self.frames else ""
        child = self.children.most_common(1)[0][0] if self.children else ""
        return TopicData(self.topic, self.msgtype, np.asarray(self.t, dtype=np.float64),
                         np.asarray(self.stamp, dtype=np.float64), frame.lstrip("/"),
                         child.lstrip("/"), fields, self.items, self.frames, self.frame_ids)


#: message types :class:`BagReader` turns into arrays (others give times only).
SUPPORTED_TYPES = (ODOMETRY, TWIST, TWIST_STAMPED, LASER_SCAN, TF_MESSAGE, PATH, MARKER_ARRAY,
                   POSE_WITH_COV, POSE_STAMPED)


def _bag_paths(path) -> List[FsPath]:
    p = FsPath(path)
    if not p.exists():
        raise BagError(f"{p}: no such file or directory")
    if p.is_dir():
        if not (p / "metadata.yaml").exists():
            raise BagError(f"{p}: a directory but not a ROS 2 bag (no metadata.yaml)")
        return [p]
    with p.open("rb") as fh:
        magic = fh.read(13)
    if magic == b"#ROSBAG V2.0\n":
        if p.suffix != ".bag":
            raise BagError(f"{p}: a ROS 1 bag needs the .bag suffix to be read; rename it")
        return [p]
    if p.suffix in (".db3", ".mcap") and (p.parent / "metadata.yaml").exists():
        return [p.parent]
    if p.suffix == ".bag":
        if not magic:
            raise BagError(f"{p}: empty file, not a ROS 1 bag")
        raise BagError(f"{p}: not a ROS 1 bag (no '#ROSBAG V2.0' header: garbage or an "
                       f"old format)")
    raise BagError(f"{p}: neither a ROS 1 bag (.bag) nor a ROS 2 bag directory")


class BagReader:
    """Reads a ROS 1 or ROS 2 bag into :class:`TopicData` arrays. Use as a context manager::

        with BagReader("run.bag") as bag:
            print(bag.topics)                 # {topic: (msgtype, count)}
            data = bag.read(["/odom", "/cmd_vel"], progress=True)
            data["/odom"]["x"], data["/odom"].t

    Fields per type: Odometry x, y, yaw, v, vy, w (+ frame, child_frame); Twist and TwistStamped
    v, vy, w; PoseWithCovarianceStamped and PoseStamped x, y, yaw; LaserScan angle_min,
    angle_increment, range_min, range_max, scan_time, time_increment and ranges (M, beams) when
    every scan has the same beam count (items: the range arrays); Path n_poses (items: (N, 3)
    x, y, yaw arrays); TFMessage items: lists of (parent, child, stamp, x, y, yaw);
    MarkerArray items: (N, 3) x, y, radius of the ADD markers.
    """

    def __init__(self, path):
        self.path = FsPath(path)
        paths = _bag_paths(path)
        self._is2 = paths[0].is_dir()
        default = get_typestore(Stores.ROS2_HUMBLE) if self._is2 else ros1_typestore()
        try:
            self._reader = AnyReader(paths, default_typestore=default)
        except (AnyReaderError, Exception) as err:   # rosbags raises several error types
            raise BagError(f"{self.path}: cannot open bag: {err}") from None
        self._opened = False

    def __enter__(self) -> "BagReader":
        try:
            self._reader.open()
        except Exception as err:   # garbage, truncated index, bad definitions
            raise BagError(f"{self.path}: cannot read bag: {err}") from None
        self._opened = True
        return self

    def __exit__(self, *exc) -> bool:
        if self._opened:
            self._opened = False
            self._reader.close()
        return False

    @property
    def is_ros2(self) -> bool:
        return self._is2

    @property
    def topics(self) -> Dict[str, Tuple[str, int]]:
        """{topic: (msgtype, message count)} of every connection in the bag."""
        out: Dict[str, Tuple[str, int]] = {}
        for c in self._reader.connections:
            typ, n = out.get(c.topic, (c.msgtype, 0))
            out[c.topic] = (typ, n + c.msgcount)
        return out

    @property
    def message_count(self) -> int:
        return int(self._reader.message_count) if self._reader.connections else 0

    def read(self, topics: Optional[Iterable[str]] = None, *, progress: bool = False,
             progress_min: int = 20000) -> Dict[str, TopicData]:
        """Reads ``topics`` (default all) in one pass; topics not in the bag are left out of
        the result. ``progress`` shows a tqdm bar when more than ``progress_min`` messages are
        read. A message that cannot be decoded raises :class:`BagError` naming topic and time."""
        wanted = None if topics is None else set(topics)
        conns = [c for c in self._reader.connections if wanted is None or c.topic in wanted]
        collectors: Dict[str, _Collector] = {}
        for c in conns:
            have = collectors.get(c.topic)
            if have is not None:
                if have.msgtype != c.msgtype:
                    raise BagError(f"{self.path}: topic {c.topic} carries two types "
                                   f"({have.msgtype}, {c.msgtype})")
                continue
            collectors[c.topic] = _Collector(c.topic, c.msgtype)
        if not conns:
            return {}
        total = sum(c.msgcount for c in conns)
        bar = None
        if progress and total >= progress_min:
            from tqdm import tqdm
            bar = tqdm(total=total, unit="msg", desc=f"reading {self.path.name}", leave=False)
        reader = self._reader
        supported = set(SUPPORTED_TYPES)

        def decoder(conn):
            def decode(raw, _typ=conn.msgtype):
                try:
                    return reader.deserialize(raw, _typ)
                except Exception as err:
                    raise BagError(f"{self.path}: cannot decode {conn.topic} ({_typ}): "
                                   f"{err}") from None
            return decode

        for c in conns:
            collectors[c.topic].deserialize = decoder(c)
            collectors[c.topic].fast = not self._is2 and c.msgtype in (ODOMETRY, TWIST)
        try:
            # one connection at a time: each is in time order in the index, and the reader
            # then loads every chunk once per connection instead of jumping between chunks
            for c in conns:
                col = collectors[c.topic]
                decode = col.deserialize
                count = 0
                for _, ns, raw in reader.messages(connections=[c]):
                    t = ns * 1e-9
                    if col.fast:
                        col.add_raw(t, raw)
                    elif col.msgtype in supported:
                        col.add(t, decode(raw))
                    else:
                        col.t.append(t)
                        col.stamp.append(math.nan)
                    count += 1
                    if bar is not None and count == 4096:
                        bar.update(count)
                        count = 0
                if bar is not None:
                    bar.update(count)
            result = {k: v.finish() for k, v in collectors.items()}
        except BagError:
            raise
        except Exception as err:   # truncated chunk, bad compression
            raise BagError(f"{self.path}: bag is damaged: {err}") from None
        finally:
            if bar is not None:
                bar.close()
        for d in result.values():   # several connections of one topic: time order
            if d.t.size > 1 and np.any(np.diff(d.t) < 0):
                _sort_topic(d)
        return result




def _sort_topic(d: TopicData) -> None:
    """Record-time order for a topic read from several connections (publishers)."""
    order = np.argsort(d.t, kind="stable")
    d.t, d.stamp = d.t[order], d.stamp[order]
    d.fields = {k: (v[order] if v.shape[:1] == order.shape else v) for k, v in d.fields.items()}
    if len(d.items) == order.size:
        d.items = [d.items[i] for i in order]
    if len(d.frame_ids) == order.size:
        d.frame_ids = [d.frame_ids[i] for i in order]


def read_bag(path, topics: Optional[Iterable[str]] = None, *, progress: bool = False):
    """Shortcut: ``(topics_in_bag, data)`` of :meth:`BagReader.topics` and :meth:`BagReader.read`."""
    with BagReader(path) as bag:
        return bag.topics, bag.read(topics, progress=progress)
