"""Poses at the physics rate, interpolated at arbitrary times (a lidar's beam times, a scan's
stamp): the true pose for the ray casting, the wheel odometry for the per-beam TF.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..se2 import wrap_angle

__all__ = ["PoseHistory"]


class PoseHistory:
    """Poses (x, y, yaw) by time, yaw kept unwrapped so that it interpolates across +-pi.

    ``window`` None keeps every pose (an episode: ``capacity`` sized to its time limit, so it
    never grows); a number keeps at least the last ``window`` poses (a node that runs for
    ever), dropping older ones in blocks so that ``add`` stays cheap.
    """

    def __init__(self, capacity: int, window: Optional[int] = None):
        if window is not None:
            window = max(2, int(window))
            capacity = max(int(capacity), 2 * window)
        self.window = window
        self.t = np.empty(max(1, int(capacity)))
        self.p = np.empty((self.t.size, 3))
        self.n = 0

    def add(self, t: float, pose: np.ndarray):
        if self.n == self.t.size:
            if self.window is None:   # grow (never expected: sized to the time limit)
                self.t = np.concatenate([self.t, np.empty(self.t.size)])
                self.p = np.concatenate([self.p, np.empty_like(self.p)])
            else:                     # keep the newest `window` poses
                lo = self.n - self.window
                self.t[:self.window] = self.t[lo:self.n]
                self.p[:self.window] = self.p[lo:self.n]
                self.n = self.window
        yaw = pose[2]
        if self.n:
            prev = self.p[self.n - 1, 2]
            yaw = prev + wrap_angle(yaw - prev)
        self.t[self.n] = t
        self.p[self.n] = (pose[0], pose[1], yaw)
        self.n += 1

    def at(self, times: np.ndarray) -> np.ndarray:
        """(B, 3) poses at ``times`` (B,), increasing; clamped to the oldest / newest pose kept."""
        lo = max(0, int(np.searchsorted(self.t[:self.n], times[0])) - 2)
        t, p = self.t[lo:self.n], self.p[lo:self.n]
        out = np.empty((np.size(times), 3))
        for i in range(3):
            out[:, i] = np.interp(times, t, p[:, i])
        return out
