"""A small planar transform buffer for bag analysis: the /tf and /tf_static edges of a recording,
interpolated in time, and chained between two frames (x, y, yaw; z, roll, pitch are dropped,
as for a ground robot on REP 105 frames map -> odom -> base_link)."""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Tuple

import numpy as np

from ..se2 import compose, invert

__all__ = ["TransformBuffer2D"]


@dataclass
class _Edge:
    t: np.ndarray          # [s], sorted
    xyt: np.ndarray        # (N, 3) parent <- child, yaw unwrapped
    static: bool


class TransformBuffer2D:
    """Edges parent -> child of a tf tree over time.

    Args:
        tolerance: [s] how far outside an edge's recorded time span a lookup may hold its first
            or last value (static edges are valid at every time).
    """

    def __init__(self, tolerance: float = 1.0):
        self.tolerance = float(tolerance)
        self._raw: Dict[Tuple[str, str], List[Tuple[float, float, float, float]]] = {}
        self._static: set = set()
        self._edges: Optional[Dict[Tuple[str, str], _Edge]] = None

    def add(self, parent: str, child: str, t: float, x: float, y: float, yaw: float,
            static: bool = False) -> None:
        """Adds one transform (parent <- child at time t [s])."""
        key = (parent.lstrip("/"), child.lstrip("/"))
        self._raw.setdefault(key, []).append((t, x, y, yaw))
        if static:
            self._static.add(key)
        self._edges = None

    def add_messages(self, items: Iterable[List[tuple]], static: bool = False) -> None:
        """Adds bagio TFMessage items (lists of (parent, child, stamp, x, y, yaw))."""
        for rows in items:
            for parent, child, stamp, x, y, yaw in rows:
                self.add(parent, child, stamp, x, y, yaw, static=static)

    def _build(self) -> Dict[Tuple[str, str], _Edge]:
        if self._edges is None:
            edges = {}
            for key, rows in self._raw.items():
                arr = np.asarray(rows, dtype=np.float64)
                arr = arr[np.all(np.isfinite(arr), axis=1)]
                if len(arr) == 0:
                    continue
                arr = arr[np.argsort(arr[:, 0], kind="stable")]
                keep = np.append(np.diff(arr[:, 0]) > 0, True)   # last of equal stamps
                arr = arr[keep]
                xyt = arr[:, 1:4].copy()
                xyt[:, 2] = np.unwrap(xyt[:, 2])
                edges[key] = _Edge(arr[:, 0], xyt, key in self._static)
            self._edges = edges
        return self._edges

    @property
    def frames(self) -> set:
        return {f for key in self._build() for f in key}

    def edges(self) -> List[Tuple[str, str]]:
        return sorted(self._build())

    def chain(self, target: str, source: str) -> Optional[List[Tuple[str, str, bool]]]:
        """Edges (parent, child, forward) from ``target`` down to ``source``, or None."""
        target, source = target.lstrip("/"), source.lstrip("/")
        if target == source:
            return []
        nbr: Dict[str, List[Tuple[str, Tuple[str, str, bool]]]] = {}
        for parent, child in self._build():
            nbr.setdefault(parent, []).append((child, (parent, child, True)))
            nbr.setdefault(child, []).append((parent, (parent, child, False)))
        prev: Dict[str, Tuple[str, Tuple[str, str, bool]]] = {}
        seen = {target}
        queue = deque([target])
        while queue:
            f = queue.popleft()
            if f == source:
                break
            for g, e in nbr.get(f, []):
                if g not in seen:
                    seen.add(g)
                    prev[g] = (f, e)
                    queue.append(g)
        if source not in seen:
            return None
        out = []
        f = source
        while f != target:
            f, e = prev[f]
            out.append(e)
        return out[::-1]

    def _edge_at(self, e: _Edge, times: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        if e.static:
            return np.broadcast_to(e.xyt[-1], (times.size, 3)).copy(), np.ones(times.size, bool)
        if len(e.t) == 1:
            val = np.broadcast_to(e.xyt[0], (times.size, 3)).copy()
        else:
            val = np.stack([np.interp(times, e.t, e.xyt[:, i]) for i in range(3)], axis=-1)
        ok = (times >= e.t[0] - self.tolerance) & (times <= e.t[-1] + self.tolerance)
        return val, ok

    def lookup(self, target: str, source: str, times) -> Tuple[Optional[np.ndarray], np.ndarray]:
        """Transforms target <- source at ``times`` [s]: ((N, 3) x, y, yaw, valid (N,) bool),
        or (None, all False) when the frames are not connected."""
        times = np.asarray(times, dtype=np.float64).reshape(-1)
        ch = self.chain(target, source)
        if ch is None:
            return None, np.zeros(times.size, dtype=bool)
        total = np.zeros((times.size, 3))
        valid = np.ones(times.size, dtype=bool)
        edges = self._build()
        for parent, child, forward in ch:
            val, ok = self._edge_at(edges[(parent, child)], times)
            total = compose(total, val if forward else invert(val))
            valid &= ok
        return total, valid
