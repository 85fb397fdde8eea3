"""The safety layer in the simulator's loop: between the local planner's command and the robot.

It sees what a ROS node between move_base and the base would see: the lidar's own ranges in the
laser frame, the latest revolution only (one every 1/8 s), and the wheel odometry's twist. Each
beam's laser pose in base_link at the scan's stamp comes from the odometry over the revolution
(what laser_geometry's high-fidelity projection does on the robot), so a turning robot's scan
is not smeared. A scan older than ``scan_timeout`` is a stop, as on the robot.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Dict, List, Tuple

import numpy as np

from ..safety_layer import SAFETY_PARAM_NAMES, SafetyLayer
from ..se2 import compose, relative

__all__ = ["SafetyLayerSpec", "SimSafetyLayer"]

#: Parameters the simulator takes from the robot it simulates unless the spec sets them.
_FROM_ROBOT = {"latency": "latency", "accel_v": "acc_v", "accel_w": "acc_w", "brake_decel": "brake_decel"}


@dataclass
class SafetyLayerSpec:
    """``EpisodeConfig.safety_layer``: ``enabled`` and any SafetyLayerParams field by name
    (``stop_margin``, ``slow_margin``, ``horizon``, ``scan_timeout``, ...; the C++ defaults
    otherwise, and the robot's own latency / acceleration / braking for the rollout model).

    In a scenario file: ``sim: {safety_layer: {enabled: true, stop_margin: 0.05}}``."""

    enabled: bool = False
    params: Dict[str, Any] = field(default_factory=dict)

    def validate(self):
        if not isinstance(self.enabled, bool):
            raise ValueError(f"SafetyLayerSpec.enabled must be true or false, got {self.enabled!r}")
        bad = sorted(set(self.params) - set(SAFETY_PARAM_NAMES))
        if bad:
            raise ValueError(f"SafetyLayerSpec: unknown parameter(s) {bad} "
                             f"(known: {', '.join(SAFETY_PARAM_NAMES)})")
        SafetyLayer(**self.params)   # the core's own checks, as a one-line ValueError / TypeError

    @classmethod
    def from_dict(cls, d) -> "SafetyLayerSpec":
        """From ``{enabled: ..., <parameter>: value, ...}`` (a scenario's mapping) or a spec."""
        if isinstance(d, cls):
            return d
        if d is None:
            return cls()
        if not isinstance(d, dict):
            raise ValueError(f"safety_layer must be a mapping, got {d!r}")
        d = dict(d)
        params = dict(d.pop("params", None) or {})
        enabled = d.pop("enabled", False)
        params.update(d)
        spec = cls(enabled=enabled, params=params)
        try:
            spec.validate()
        except TypeError as e:
            raise ValueError(str(e)) from None
        return spec

    def to_dict(self) -> Dict[str, Any]:
        return {"enabled": self.enabled, **self.params}


class SimSafetyLayer:
    """The layer as the loop runs it: ``update(scans, odom_history)`` with the revolutions
    completed since the last cycle, then ``filter(t, v, w, (v0, w0))`` -> (v, w, stop).

    Counts per episode (:meth:`summary`): cycles slowed or stopped, events (a change into slow
    / stop), the reasons, and the per-cycle (t, state)."""

    def __init__(self, spec: SafetyLayerSpec, robot_spec, lidar_spec):
        params = {k: float(getattr(robot_spec, r)) for k, r in _FROM_ROBOT.items()}
        params.update(spec.params)
        hl, hw = robot_spec.half_length, robot_spec.half_width
        self.layer = SafetyLayer(footprint=[(hl, hw), (hl, -hw), (-hl, -hw), (-hl, hw)], **params)
        self.mount = np.array([lidar_spec.mount_x, lidar_spec.mount_y, lidar_spec.mount_yaw])
        self.times: List[float] = []
        self.states: List[str] = []
        self.reasons: Counter = Counter()
        self._reasons: List[str] = []
        self.nearest: List[float] = []

    def update(self, scans, odom_history) -> None:
        """The latest of ``scans`` (the loop's completed revolutions) becomes the layer's scan."""
        if not scans:
            return
        sc = scans[-1]
        n = sc.ranges.size
        bt = sc.stamp + np.arange(n) * sc.time_increment
        od = odom_history.at(bt)
        mounts = compose(relative(od[0], od), self.mount[None, :])  # base_link at the stamp
        self.layer.set_scan(sc.ranges, sc.angle_min, sc.angle_increment, sc.range_min, sc.range_max,
                            mounts, sc.stamp)

    def filter(self, t: float, v: float, w: float, velocity: Tuple[float, float]):
        r = self.layer.filter(v, w, velocity, t)
        self.times.append(float(t))
        self.states.append(r.state)
        self._reasons.append(r.reason)
        if r.state != "clear":
            self.reasons[r.reason] += 1
        self.nearest.append(np.nan if r.nearest is None else r.nearest[2])
        return r.v, r.w, r.state == "stop"

    def summary(self, gap: float = 1.0) -> Dict[str, Any]:
        """Counts of the episode. An event is an entry into a state after at least ``gap``
        seconds out of it (a robot held at the stop margin flickers between slow and stop from
        one cycle to the next: that is one event). ``stop_events`` / ``stop_cycles`` count the
        stops the zones made (the robot near a point), ``sensor_stop_cycles`` the cycles stopped
        for want of a usable scan (none yet at the start, stale, invalid)."""
        s = self.states
        zone = [x == "stop" and r.startswith("stop zone") for x, r in zip(s, self._reasons)]
        slow = [x == "slow" for x in s]

        def events(flags):
            n, last = 0, -np.inf
            for t, f in zip(self.times, flags):
                if f:
                    if t - last > gap + 1e-9:
                        n += 1
                    last = t
            return n

        return {"cycles": len(s), "slow_cycles": sum(slow), "stop_cycles": sum(zone),
                "slow_events": events(slow), "stop_events": events(zone),
                "sensor_stop_cycles": s.count("stop") - sum(zone),
                "reasons": dict(self.reasons), "t": np.array(self.times),
                "state": np.array(s, dtype=object), "nearest": np.array(self.nearest)}
