"""The options of the bag analysis (the flags of ``orchard-nav analyze``, same names) and their
limits: one place that says what a user may ask for, checked before a bag is read."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Optional, Tuple

import numpy as np

__all__ = ["AnalysisOptions"]


@dataclass
class AnalysisOptions:
    """Options of the analysis (CLI flags of ``orchard-nav analyze``, same names)."""

    plan_topic: Optional[str] = None        #: global plan (nav_msgs/Path); None: auto
    odom_topic: str = "/odom"               #: nav_msgs/Odometry (twist = actual v, w)
    cmd_topic: str = "/cmd_vel"             #: geometry_msgs/Twist(Stamped) commands
    pose_topic: Optional[str] = None        #: trajectory from this pose topic instead of odom+tf
    map_path: Optional[str] = None          #: map_server YAML, for the clearance figures
    waypoints: Optional[np.ndarray] = None  #: (K, 2) key points [m] in the plan frame
    n_waypoints: int = 20                   #: key points evenly spaced along the first plan
    sample_rate: float = 10.0               #: [Hz] trajectory sampling (docs/benchmark_definition.md: 10 Hz)
    max_latency: float = 1.0                #: [s] largest command latency searched
    latency_step: float = 0.005             #: [s] grid of the cross-correlation
    cmd_timeout: float = 0.5                #: [s] a command older than this no longer holds
    gap: float = 0.5                        #: [s] trajectory gaps longer than this are not sampled
    tf_tolerance: float = 1.0               #: [s] hold of a tf edge beyond its recorded span
    stop_speed: float = 0.02                #: [m/s] below this the robot is stopped
    stop_min_duration: float = 0.5          #: [s] shortest stop counted
    oscillation_threshold: float = 0.05     #: [rad/s] docs/benchmark_definition.md dead band
    new_goal_distance: float = 0.25         #: [m] plan end moved more than this: a new goal
    footprint: Optional[Tuple[float, float]] = (0.60, 0.50)  #: [m] length, width; None: centre
    time_source: str = "auto"               #: 'auto', 'header' or 'record'
    progress: bool = True                   #: tqdm bars on long bags

    #: Upper bounds of what a user can type (validate() refuses more, before reading the bag).
    MAX_SAMPLE_RATE: ClassVar[float] = 1000.0   #: [Hz] odometry is rarely recorded faster
    MAX_WAYPOINTS: ClassVar[int] = 10_000       #: key points
    MAX_LATENCY_LAGS: ClassVar[int] = 100_000   #: max_latency / latency_step
    MIN_LATENCY_STEP: ClassVar[float] = 1e-3    #: [s] the correlation grid spans the whole bag

    def validate(self) -> None:
        for name in ("sample_rate", "max_latency", "latency_step", "cmd_timeout", "gap",
                     "tf_tolerance", "stop_min_duration", "new_goal_distance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        for name in ("stop_speed", "oscillation_threshold"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        if self.latency_step > self.max_latency:
            raise ValueError("latency_step must not exceed max_latency")
        if self.sample_rate > self.MAX_SAMPLE_RATE:
            raise ValueError(f"sample_rate must be <= {self.MAX_SAMPLE_RATE:g} Hz, got {self.sample_rate!r}")
        if self.latency_step < self.MIN_LATENCY_STEP:
            raise ValueError(f"latency_step must be >= {self.MIN_LATENCY_STEP:g} s, got {self.latency_step!r}")
        if self.max_latency / self.latency_step > self.MAX_LATENCY_LAGS:
            raise ValueError(f"max_latency must be <= {self.MAX_LATENCY_LAGS * self.latency_step:g} s "
                             f"({self.MAX_LATENCY_LAGS} steps of latency_step {self.latency_step:g} s), "
                             f"got {self.max_latency!r}")
        if int(self.n_waypoints) < 1:
            raise ValueError("n_waypoints must be >= 1")
        if int(self.n_waypoints) > self.MAX_WAYPOINTS:
            raise ValueError(f"n_waypoints must be <= {self.MAX_WAYPOINTS}, got {self.n_waypoints!r}")
        if self.time_source not in ("auto", "header", "record"):
            raise ValueError("time_source must be 'auto', 'header' or 'record'")
        if self.footprint is not None:
            if len(self.footprint) != 2 or not all(math.isfinite(v) and v > 0
                                                   for v in self.footprint):
                raise ValueError("footprint must be (length, width) > 0")
        if self.waypoints is not None:
            wp = np.asarray(self.waypoints, dtype=np.float64)
            if wp.ndim != 2 or wp.shape[1] != 2 or len(wp) == 0 or not np.all(np.isfinite(wp)):
                raise ValueError("waypoints must be a non-empty finite (K, 2) array")
