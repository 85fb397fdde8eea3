"""A recorded run as the analysis sees it: cleaned time series, the global plans and the tf tree,
on one time base. :func:`analysis.loading.load_run` reads one from a bag; the simulator can build
one without writing a bag."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from .tf2d import TransformBuffer2D

__all__ = ["Series", "Plan", "RunData"]


@dataclass
class Series:
    """A time series after cleaning: times [s] (sorted, unique) and columns."""

    name: str
    t: np.ndarray
    cols: Dict[str, np.ndarray]
    frame: str = ""

    def __len__(self) -> int:
        return int(self.t.size)

    def __getitem__(self, key):
        return self.cols[key]


@dataclass
class Plan:
    t: float                 # [s] when it came in force
    frame: str
    poses: np.ndarray        # (N, 3)


@dataclass
class RunData:
    """What the analysis uses of a recording, already on one time base."""

    odom: Optional[Series] = None      # x, y, yaw, v, w in odom.frame
    cmd: Optional[Series] = None       # v, w
    pose: Optional[Series] = None      # x, y, yaw in pose.frame (the --pose-topic)
    fallback_pose: Optional[Series] = None   # /amcl_pose, used when odometry cannot be moved
    plans: List[Plan] = field(default_factory=list)
    tf: TransformBuffer2D = field(default_factory=TransformBuffer2D)
    topics: Dict[str, str] = field(default_factory=dict)     # role -> topic used
    time_base: str = "record"
    problems: List[str] = field(default_factory=list)
    missing_inputs: Dict[str, str] = field(default_factory=dict)   # role -> why
