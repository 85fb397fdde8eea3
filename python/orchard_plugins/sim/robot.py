"""Differential-drive robot: command latency, speed and acceleration limits, emergency braking,
wheel slip, wheel odometry and a localisation (AMCL-like) noise model.

Motion (per physics step): the command sent ``latency`` seconds ago is clipped to the speed
limits, rate-limited by the acceleration limits (a stop command may brake harder, at
``brake_decel``), turned into wheel speeds with eq. 1 (limited to ``max_wheel_speed``). Those are
what the encoders report. The ground speeds of the wheels differ by a slip factor ``1 + e`` with
``e ~ N(0, slip_sigma)`` per wheel, drawn again every ``slip_period``; the true pose integrates
the slipped speeds with eq. 2, the odometry integrates the encoder speeds, so odometry drifts
from the truth as slip accumulates.

Localisation: the estimated map pose is the true pose plus a first-order Gauss-Markov error
(stationary 1-sigma ``loc_sigma_xy`` per axis and ``loc_sigma_yaw``, correlation time
``loc_tau``; ``loc_tau = 0`` gives white noise), a tuned AMCL's behaviour.
"""
from __future__ import annotations

import dataclasses
import math
from collections import deque
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .. import _devices
from ..se2 import wrap_angle

__all__ = ["RobotSpec", "Robot"]


@dataclass
class RobotSpec:
    """Reference robot of docs/benchmark_definition.md."""

    length: float = 0.60          #: [m] footprint along x, centred on base_link
    width: float = 0.50           #: [m] footprint along y
    track_width: float = 0.42     #: [m] wheel separation B (eq. 1)
    v_max: float = 0.5            #: [m/s] forward speed limit
    v_min: float = 0.0            #: [m/s] reverse limit (<= 0)
    w_max: float = 1.0            #: [rad/s] yaw-rate limit (both signs)
    acc_v: float = 0.5            #: [m/s^2] linear acceleration / deceleration limit
    acc_w: float = 1.5            #: [rad/s^2] angular acceleration limit
    brake_decel: float = 1.0      #: [m/s^2] deceleration on a stop command (emergency braking)
    max_wheel_speed: float = 0.75  #: [m/s] wheel speed limit (eq. 1 output is scaled to it)
    latency: float = 0.1          #: [s] command latency (cmd_vel to wheels)
    slip_sigma: float = 0.03      #: 1-sigma relative wheel-speed slip
    slip_period: float = 0.1      #: [s] slip factors are drawn again this often
    loc_sigma_xy: float = 0.02    #: [m] 1-sigma localisation error per axis
    loc_sigma_yaw: float = math.radians(1.0)  #: [rad] 1-sigma localisation yaw error
    loc_tau: float = 1.0          #: [s] correlation time of the localisation error (0: white)

    def validate(self):
        for n in ("length", "width", "track_width", "v_max", "w_max", "acc_v", "acc_w",
                  "brake_decel", "max_wheel_speed", "slip_period"):
            v = getattr(self, n)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"RobotSpec.{n} must be finite and > 0, got {v!r}")
        for n in ("latency", "slip_sigma", "loc_sigma_xy", "loc_sigma_yaw", "loc_tau"):
            v = getattr(self, n)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"RobotSpec.{n} must be finite and >= 0, got {v!r}")
        if not (np.isfinite(self.v_min) and self.v_min <= 0):
            raise ValueError("RobotSpec.v_min must be finite and <= 0")

    @classmethod
    def from_dict(cls, d: dict) -> "RobotSpec":
        names = {f.name for f in dataclasses.fields(cls)}
        bad = set(d or {}) - names
        if bad:
            raise ValueError(f"RobotSpec: unknown field(s) {sorted(bad)}")
        s = cls(**(d or {}))
        s.validate()
        return s

    @property
    def half_length(self) -> float:
        return self.length / 2.0

    @property
    def half_width(self) -> float:
        return self.width / 2.0

    def footprint(self) -> np.ndarray:
        """(4, 2) footprint corners in base_link, counter-clockwise from front-left."""
        hl, hw = self.half_length, self.half_width
        return np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])


# ---------------------------------------------------------------- kinematics (eq. 1, 2)
_cpp_wheels = _devices.wheel_speeds_from_twist
_cpp_twist = _devices.twist_from_wheel_speeds
_cpp_arc = _devices.integrate_arc


def wheel_speeds_from_twist(v: float, w: float, track: float, vmax: float) -> Tuple[float, float]:
    """(v_left, v_right) [m/s] for a body twist: eq. 1 in C++, both wheels scaled to the
    wheel-speed limit keeping the curvature (a non-finite twist gives zero speeds)."""
    r = _cpp_wheels(v, w, track, vmax)
    return r.left, r.right


def twist_from_wheel_speeds(vl: float, vr: float, track: float) -> Tuple[float, float]:
    """(v, w) [m/s, rad/s] from wheel speeds: eq. 1 in C++."""
    return _cpp_twist(vl, vr, track)


def integrate_arc(x: float, y: float, yaw: float, v: float, w: float, dt: float):
    """Pose after driving (v, w) for dt: the exact arc of eq. 2, in C++."""
    return _cpp_arc(x, y, yaw, v, w, dt)


def _approach(cur: float, target: float, up: float, down: float) -> float:
    """Moves ``cur`` toward ``target`` by at most ``up`` when |speed| grows, ``down`` when it
    shrinks (same sign) or crosses zero."""
    if target == cur:
        return cur
    growing = abs(target) > abs(cur) and (cur == 0 or math.copysign(1, target) == math.copysign(1, cur))
    lim = up if growing else down
    return cur + max(-lim, min(lim, target - cur))


class Robot:
    """True state, odometry and localisation of one simulated robot."""

    def __init__(self, spec: Optional[RobotSpec], pose: Tuple[float, float, float],
                 rng: Optional[np.random.Generator] = None):
        self.spec = spec or RobotSpec()
        self.spec.validate()
        self.rng = np.random.default_rng(0) if rng is None else rng
        self.pose = np.array(pose, dtype=float)          # true map pose
        self.odom = np.zeros(3)                          # odom frame starts at the start pose
        self.v = 0.0                                     # [m/s] body twist after the limits
        self.w = 0.0
        self.enc_v = 0.0                                 # twist the wheel encoders report (eq. 1)
        self.enc_w = 0.0
        self.true_v = 0.0                                # true ground twist (with slip)
        self.true_w = 0.0
        self._queue = deque()                            # (time applied, v, w, brake)
        self._cmd = (0.0, 0.0, True)
        self._slip = np.zeros(2)
        self._slip_t = -math.inf
        self._loc_err = self._draw_loc(first=True)

    # ---------------------------------------------------------------- commands
    def command(self, t: float, v: float, w: float, brake: bool = False):
        """Sends a cmd_vel at time ``t``; it reaches the wheels at ``t + latency``. ``brake``
        marks a stop (emergency braking allowed). NaN/inf commands are treated as a stop."""
        if not (math.isfinite(v) and math.isfinite(w)):
            v, w, brake = 0.0, 0.0, True
        self._queue.append((t + self.spec.latency, float(v), float(w), bool(brake)))

    def _active_command(self, t: float):
        while self._queue and self._queue[0][0] <= t + 1e-9:
            _, v, w, b = self._queue.popleft()
            self._cmd = (v, w, b)
        return self._cmd

    # ---------------------------------------------------------------- physics
    def step(self, t: float, dt: float):
        """Advances the robot from ``t`` to ``t + dt``."""
        s = self.spec
        v_c, w_c, brake = self._active_command(t)
        v_t = min(max(v_c, s.v_min), s.v_max)
        w_t = min(max(w_c, -s.w_max), s.w_max)
        stop = brake or (v_t == 0.0 and w_t == 0.0)
        dec_v = (s.brake_decel if stop else s.acc_v) * dt
        self.v = _approach(self.v, v_t, s.acc_v * dt, dec_v)
        self.w = _approach(self.w, w_t, s.acc_w * dt, s.acc_w * dt)
        vl, vr = wheel_speeds_from_twist(self.v, self.w, s.track_width, s.max_wheel_speed)
        self.enc_v, self.enc_w = twist_from_wheel_speeds(vl, vr, s.track_width)
        if t - self._slip_t >= s.slip_period - 1e-9:
            self._slip = self.rng.normal(0.0, 1.0, size=2) * s.slip_sigma
            self._slip_t = t
        self.true_v, self.true_w = twist_from_wheel_speeds(vl * (1 + self._slip[0]), vr * (1 + self._slip[1]),
                                                           s.track_width)
        x, y, yaw = integrate_arc(self.pose[0], self.pose[1], self.pose[2], self.true_v, self.true_w, dt)
        self.pose[:] = (x, y, wrap_angle(yaw))
        x, y, yaw = integrate_arc(self.odom[0], self.odom[1], self.odom[2], self.enc_v, self.enc_w, dt)
        self.odom[:] = (x, y, wrap_angle(yaw))

    # ---------------------------------------------------------------- localisation
    def _draw_loc(self, first: bool = False, dt: float = 0.0) -> np.ndarray:
        s = self.spec
        sig = np.array([s.loc_sigma_xy, s.loc_sigma_xy, s.loc_sigma_yaw])
        n = self.rng.normal(0.0, 1.0, size=3)
        if first or s.loc_tau <= 0:
            return n * sig
        a = math.exp(-dt / s.loc_tau)
        return a * self._loc_err + math.sqrt(1.0 - a * a) * sig * n

    def localize(self, dt: float) -> np.ndarray:
        """Advances the localisation error by ``dt`` and returns the estimated map pose."""
        self._loc_err = self._draw_loc(dt=dt)
        return self.estimate()

    def estimate(self) -> np.ndarray:
        """The current estimated map pose (true pose + localisation error)."""
        e = self.pose + self._loc_err
        e[2] = wrap_angle(e[2])
        return e
