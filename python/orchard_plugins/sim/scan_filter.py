"""A filter for grass returns in laser scans: a small cluster of returns (at most
``SMALL_BEAMS`` neighbouring beams whose ranges agree within ``SAME_SURFACE`` m) is kept only
when each of the previous ``scans`` revolutions had a return within ``radius`` of it (in the map
frame); every larger cluster passes at once.

Why: grass and weeds that reach a 2D lidar's plane (the lidar's ``clutter``) give returns of one
beam that live one revolution, at a new place the next time; a trunk or a bin is seen again
where it was. A person or a crosser covers many beams (0.4 m at 2 m: 11 beams of an A1), so it
is never held back: holding every return back for three revolutions (375 ms) let a crosser
walk into the robot on S3. A rejected beam is reported as no return (inf), as a ROS laser
filter chain does, so the costmap neither marks nor clears along it.
"""
from __future__ import annotations

from collections import deque
from dataclasses import replace

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["ScanPersistence", "small_clusters"]

#: Clusters of at most this many beams are suspect (grass is one stem, one beam).
SMALL_BEAMS = 2
#: [m] neighbouring beams whose ranges differ by less than this see the same surface.
SAME_SURFACE = 0.1


def small_clusters(ranges: np.ndarray, size: int = SMALL_BEAMS,
                   same: float = SAME_SURFACE) -> np.ndarray:
    """(B,) True for each return in a run of at most ``size`` neighbouring beams whose ranges
    agree within ``same`` (the scan is a ring: the last beam neighbours the first)."""
    r = np.asarray(ranges, dtype=float)
    ok = np.isfinite(r)
    if not ok.any():
        return np.zeros(r.size, dtype=bool)
    rz = np.where(ok, r, 0.0)
    link = ok & np.roll(ok, -1) & (np.abs(rz - np.roll(rz, -1)) < same)   # i joined to i + 1
    if link.all():
        return np.zeros(r.size, dtype=bool)
    # runs of returns between breaks, started after a beam that does not link on
    shift = int(np.flatnonzero(~link)[0]) + 1
    lk, okr = np.roll(link, -shift), np.roll(ok, -shift)
    run_id = np.concatenate([[0], np.cumsum(~lk[:-1])])
    sizes = np.bincount(run_id)
    small = okr & (sizes[run_id] <= size)
    return np.roll(small, shift)


class ScanPersistence:
    def __init__(self, scans: int = 3, radius: float = 0.08):
        if int(scans) < 1:
            raise ValueError(f"scan persistence needs >= 1 previous scan, got {scans!r}")
        if not (np.isfinite(radius) and radius > 0):
            raise ValueError(f"scan persistence radius must be > 0, got {radius!r}")
        self.radius = float(radius)
        self._history = deque(maxlen=int(scans))

    @staticmethod
    def points(scan, beams: np.ndarray) -> np.ndarray:
        """(B, 2) map-frame end point of every beam (NaN for no return); ``beams`` (B, 3) is
        each beam's laser pose, as the costmaps take them."""
        r = np.asarray(scan.ranges, dtype=float)
        ang = beams[:, 2] + scan.angle_min + np.arange(r.size) * scan.angle_increment
        ok = np.isfinite(r)
        rr = np.where(ok, r, np.nan)
        return np.stack([beams[:, 0] + rr * np.cos(ang), beams[:, 1] + rr * np.sin(ang)], axis=1)

    def filter(self, scan, beams: np.ndarray):
        """The scan with its small clusters that did not persist set to inf (the raw scan is
        remembered for the next ones)."""
        pts = self.points(scan, beams)
        ok = np.isfinite(pts[:, 0])
        suspect = small_clusters(scan.ranges)
        if suspect.any():
            if len(self._history) < self._history.maxlen or any(t is None for t in self._history):
                suspect_kept = np.zeros(suspect.sum(), dtype=bool)
            else:
                q = pts[suspect]
                suspect_kept = np.ones(len(q), dtype=bool)
                for tree in self._history:
                    d, _ = tree.query(q, k=1, distance_upper_bound=self.radius)
                    suspect_kept &= np.isfinite(d)
            drop = np.zeros(ok.size, dtype=bool)
            drop[np.flatnonzero(suspect)[~suspect_kept]] = True
        else:
            drop = np.zeros(ok.size, dtype=bool)
        self._history.append(cKDTree(pts[ok]) if ok.any() else None)
        if not drop.any():
            return scan
        ranges = np.where(drop, np.inf, scan.ranges).astype(np.float32)
        return replace(scan, ranges=ranges)
