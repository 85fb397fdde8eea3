"""Reading ROS 1 and ROS 2 bags: :class:`BagReader` tells the bag's kind from the file, opens it
with :class:`rosbags.highlevel.AnyReader` and reads the topics asked for in one pass into
:class:`TopicData` arrays; :func:`read_bag` is the one-call form."""
from __future__ import annotations

import math
from pathlib import Path as FsPath
from typing import Dict, Iterable, List, Optional, Tuple

import numpy as np

from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.typesys import Stores, get_typestore

from .decode import SUPPORTED_TYPES, TopicCollector, TopicData
from .msgtypes import ODOMETRY, TWIST, BagError, ros1_typestore

__all__ = ["BagReader", "read_bag"]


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
        collectors: Dict[str, TopicCollector] = {}
        for c in conns:
            have = collectors.get(c.topic)
            if have is not None:
                if have.msgtype != c.msgtype:
                    raise BagError(f"{self.path}: topic {c.topic} carries two types "
                                   f"({have.msgtype}, {c.msgtype})")
                continue
            collectors[c.topic] = TopicCollector(c.topic, c.msgtype)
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
