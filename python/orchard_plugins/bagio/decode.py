"""Decoding a topic's messages into numpy arrays (:class:`TopicData`): a field per quantity
(poses as x, y, yaw), variable-size data (paths, scans, tf, markers) per message; ROS 1 Odometry
and Twist straight from their wire bytes when every message has the same layout."""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Dict, List

import numpy as np

from ..se2 import yaw_from_quaternion
from .msgtypes import (BOOL, LASER_SCAN, MARKER_ARRAY, ODOMETRY, PATH, POSE_STAMPED, POSE_WITH_COV,
                       TF_MESSAGE, TWIST, TWIST_STAMPED)

__all__ = ["TopicData", "TopicCollector", "SUPPORTED_TYPES"]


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


class TopicCollector:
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
        elif kind == BOOL:
            self.col("data", 1.0 if msg.data else 0.0)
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
                   POSE_WITH_COV, POSE_STAMPED, BOOL)
