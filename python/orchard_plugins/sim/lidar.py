"""RPLIDAR A1 model: a rotating single-beam range finder ray-cast against discs and boxes.

Each beam of a revolution is taken at its own time and so from its own sensor pose (the scan is
taken while the robot moves, as on the real sensor). Ranges follow ``sensor_msgs/LaserScan``
conventions: beam ``i`` at ``angle_min + i * angle_increment`` in the laser frame, counter-
clockwise, taken at ``stamp + i * time_increment``; a missing or out-of-limits return is ``inf``
(REP 117).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from .geometry import ray_boxes, ray_discs

__all__ = ["LidarSpec", "Scan", "Lidar"]


@dataclass
class LidarSpec:
    """RPLIDAR A1 defaults (docs/benchmark_definition.md)."""

    beams: int = 360              #: beams per revolution
    rate_hz: float = 8.0          #: [Hz] revolutions per second
    range_min: float = 0.15       #: [m] shorter returns are invalid (inf)
    range_max: float = 12.0       #: [m] longer returns are invalid (inf)
    noise_fraction: float = 0.01  #: 1-sigma range noise as a fraction of the range
    noise_min: float = 0.005      #: [m] lower bound of the 1-sigma range noise
    dropout: float = 0.02         #: probability that a beam returns nothing (inf)
    mount_x: float = 0.0          #: [m] laser position in base_link
    mount_y: float = 0.0          #: [m]
    mount_yaw: float = 0.0        #: [rad]
    angle_min: float = -np.pi     #: [rad] angle of beam 0 in the laser frame
    #: Clutter: returns from grass and weeds that reach the scan plane (0: off, the default).
    #: Crossings of grass stems per metre of beam path [1/m]. A 2D lidar 0.2-0.4 m above an
    #: orchard floor meets the tops of stems that reach its plane: a mown alley with weeds has
    #: some 2-10 such stems per m^2, 3-6 mm across, so a beam crosses n * w = 0.006-0.06 of
    #: them per metre; 0.02 is a weedy alley, 0.05 an unmown one.
    clutter_density: float = 0.0
    clutter_near: float = 0.4     #: [m] no clutter closer: the robot's body and bumper keep
                                  #: the grass under and just ahead of it down
    clutter_range: float = 2.5    #: [m] no clutter farther: with the robot's pitch of a few
                                  #: degrees the plane clears the grass tops beyond a few metres

    def validate(self):
        if int(self.beams) < 1:
            raise ValueError("LidarSpec.beams must be >= 1")
        if int(self.beams) > 100_000:
            raise ValueError(f"LidarSpec.beams must be <= 100000, got {self.beams!r}")
        if self.rate_hz > 100.0:
            raise ValueError(f"LidarSpec.rate_hz must be <= 100 Hz, got {self.rate_hz!r}")
        for n in ("rate_hz", "range_max"):
            if not (np.isfinite(getattr(self, n)) and getattr(self, n) > 0):
                raise ValueError(f"LidarSpec.{n} must be finite and > 0")
        if not (0 <= self.range_min < self.range_max):
            raise ValueError("LidarSpec.range_min must be in [0, range_max)")
        if not (0.0 <= self.dropout <= 1.0):
            raise ValueError("LidarSpec.dropout must be in [0, 1]")
        if self.noise_fraction < 0 or self.noise_min < 0:
            raise ValueError("LidarSpec noise must be >= 0")
        if not (np.isfinite(self.clutter_density) and 0.0 <= self.clutter_density <= 10.0):
            raise ValueError(f"LidarSpec.clutter_density must be in [0, 10] per m, got "
                             f"{self.clutter_density!r}")
        if not (np.isfinite(self.clutter_near) and np.isfinite(self.clutter_range)
                and 0.0 <= self.clutter_near < self.clutter_range):
            raise ValueError("LidarSpec.clutter_near must be in [0, clutter_range)")

    @classmethod
    def from_dict(cls, d: dict) -> "LidarSpec":
        names = {f.name for f in dataclasses.fields(cls)}
        bad = set(d or {}) - names
        if bad:
            raise ValueError(f"LidarSpec: unknown field(s) {sorted(bad)}")
        s = cls(**(d or {}))
        s.validate()
        return s

    @property
    def period(self) -> float:
        return 1.0 / self.rate_hz

    @property
    def angle_increment(self) -> float:
        return 2.0 * np.pi / int(self.beams)

    @property
    def time_increment(self) -> float:
        return self.period / int(self.beams)


@dataclass
class Scan:
    """One revolution, as a ``sensor_msgs/LaserScan`` carries it."""

    stamp: float                  #: [s] time of beam 0
    ranges: np.ndarray            #: (beams,) float32 [m], inf = no valid return
    angle_min: float              #: [rad]
    angle_increment: float        #: [rad]
    time_increment: float         #: [s]
    range_min: float              #: [m]
    range_max: float              #: [m]
    scan_time: float              #: [s] one revolution
    sensor_pose: np.ndarray       #: (3,) TRUE laser pose (x, y, yaw) at beam 0 (for tests/plots)


def _sparse_disc_ranges(ox, oy, ang, dx, dy, discs, range_max):
    """Ranges of beams against static discs, testing each disc only against the beams whose
    angle falls inside the angular span it subtends from the (moving) beam origins.

    The beam angles ``ang`` must increase monotonically over the revolution (true while the
    robot turns slower than one beam spacing per beam time, i.e. < 50 rad/s on an A1).
    """
    n = ang.size
    r = np.full(n, np.inf)
    # the beam origins of one revolution lie on a short arc: its mid point and half its chord
    # (+ 1 cm for the arc's sagitta) bound every origin
    m = n // 2
    mx, my = ox[m], oy[m]
    spread = 0.5 * float(np.hypot(ox[-1] - ox[0], oy[-1] - oy[0])) + 0.01 if n > 1 else 0.0
    ex, ey = discs[:, 0] - mx, discs[:, 1] - my
    d = np.hypot(ex, ey)
    reach = d <= range_max + discs[:, 2] + spread
    if not reach.any():
        return r
    discs, ex, ey, d = discs[reach], ex[reach], ey[reach], d[reach]
    rel = ang - ang[0]                                          # 0 .. ~2 pi, increasing
    if n > 1 and not np.all(np.diff(rel) > 0):
        # not monotonic (extreme turn rate): dense test of every disc against every beam
        return ray_discs(ox[:, None], oy[:, None], dx[:, None], dy[:, None],
                         discs[None, :, 0], discs[None, :, 1], discs[None, :, 2])
    inc = (rel[-1] / (n - 1)) if n > 1 else 2 * np.pi
    margin = discs[:, 2] + spread + 1e-9
    half = np.where(d > margin, np.arcsin(np.minimum(margin / np.maximum(d, 1e-12), 1.0)), np.pi)
    half = half + inc                                           # one beam of slack each side
    lo = np.mod(np.arctan2(ey, ex) - half - ang[0], 2 * np.pi)
    idx_list, disc_list = [], []
    for shift in (-2 * np.pi, 0.0, 2 * np.pi):
        a = np.searchsorted(rel, lo + shift, "left")
        b = np.searchsorted(rel, lo + shift + 2 * half, "right")
        cnt = np.maximum(b - a, 0)
        tot = int(cnt.sum())
        if tot == 0:
            continue
        owner = np.repeat(np.arange(cnt.size), cnt)
        start = np.repeat(a - np.concatenate([[0], np.cumsum(cnt)[:-1]]), cnt)
        idx_list.append(start + np.arange(tot))
        disc_list.append(owner)
    if not idx_list:
        return r
    bi = np.concatenate(idx_list)
    di = np.concatenate(disc_list)
    hit = ray_discs(ox[bi], oy[bi], dx[bi], dy[bi], discs[di, 0], discs[di, 1], discs[di, 2])
    # ray_discs reduces over its last axis; pairs are 1-D here, so take the raw values
    np.minimum.at(r, bi, hit)
    return r


class Lidar:
    """Ray-casts revolutions. ``scan(...)`` is pure apart from the noise drawn from ``rng``."""

    def __init__(self, spec: Optional[LidarSpec] = None, rng: Optional[np.random.Generator] = None):
        self.spec = spec or LidarSpec()
        self.spec.validate()
        self.rng = np.random.default_rng(0) if rng is None else rng
        n = int(self.spec.beams)
        self._angles = self.spec.angle_min + np.arange(n) * self.spec.angle_increment
        self._dt = np.arange(n) * self.spec.time_increment
        self._clutter_rng = None

    def clutter(self, r: np.ndarray) -> np.ndarray:
        """Ranges ``r`` with grass returns: each beam meets its first stem at ``clutter_near``
        plus an exponential distance (rate ``clutter_density``), drawn anew every revolution
        (grass sways in and out of the plane: a return lives one scan); the stem is seen when
        it is nearer than both the true return and ``clutter_range``.

        The draws come from a stream of their own, spawned from the lidar's Generator's seed
        only when clutter is on, so with clutter off no draw is taken and every scan is what it
        was without the model."""
        s = self.spec
        if s.clutter_density <= 0.0:
            return r
        if self._clutter_rng is None:
            seq = getattr(self.rng.bit_generator, "seed_seq", None)
            self._clutter_rng = np.random.default_rng(
                seq.spawn(1)[0] if seq is not None else None)
        d = s.clutter_near + self._clutter_rng.exponential(1.0 / s.clutter_density, size=r.size)
        return np.where((d < r) & (d <= s.clutter_range), d, r)

    def true_ranges(self, poses: np.ndarray, discs: np.ndarray, boxes: np.ndarray = None,
                    moving_discs: np.ndarray = None, moving_boxes: Sequence[np.ndarray] = ()):
        """Noise-free range of every beam from base_link ``poses`` (B, 3), one per beam.

        ``discs`` (N, 3) and ``boxes`` (M, 5) are static; ``moving_discs`` (B, K, 3) gives each
        moving disc's geometry at each beam's time; ``moving_boxes`` a list of (B, 5) arrays.
        """
        s = self.spec
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        c, si = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        ox = poses[:, 0] + c * s.mount_x - si * s.mount_y
        oy = poses[:, 1] + si * s.mount_x + c * s.mount_y
        ang = poses[:, 2] + s.mount_yaw + self._angles[: poses.shape[0]]
        dx, dy = np.cos(ang), np.sin(ang)
        r = np.full(poses.shape[0], np.inf)
        discs = np.asarray(discs, dtype=float).reshape(-1, 3)
        if discs.shape[0]:
            r = np.minimum(r, _sparse_disc_ranges(ox, oy, ang, dx, dy, discs, s.range_max))
        if boxes is not None and len(boxes):
            r = np.minimum(r, ray_boxes(ox, oy, dx, dy, boxes))
        if moving_discs is not None and np.size(moving_discs):
            md = np.asarray(moving_discs, dtype=float)
            r = np.minimum(r, ray_discs(ox[:, None], oy[:, None], dx[:, None], dy[:, None],
                                        md[:, :, 0], md[:, :, 1], md[:, :, 2]))
        if len(moving_boxes):
            mb = np.stack([np.asarray(b, dtype=float) for b in moving_boxes], axis=1)  # (B, K, 5)
            r = np.minimum(r, ray_boxes(ox, oy, dx, dy, mb))
        return r

    def beam_times(self, stamp: float) -> np.ndarray:
        """[s] time of each beam of the revolution starting at ``stamp``."""
        return stamp + self._dt

    def scan(self, stamp: float, pose_at: Callable[[np.ndarray], np.ndarray], discs: np.ndarray,
             boxes: np.ndarray = None, obstacles: Sequence = ()) -> Scan:
        """One revolution starting at ``stamp``: ``pose_at(times)`` gives the TRUE base_link pose
        (B, 3) at the beam times; ``obstacles`` are MovingObstacle (their position at each beam's
        time is used)."""
        s = self.spec
        times = self.beam_times(stamp)
        poses = pose_at(times)
        mdiscs = [o for o in obstacles if not o.is_box]
        md = None
        if mdiscs:
            md = np.stack([np.concatenate([o.position(times), np.full((times.size, 1), o.radius)], axis=1)
                           for o in mdiscs], axis=1)  # (B, K, 3)
        mboxes = []
        for o in obstacles:
            if o.is_box:
                p = o.position(times)
                n = times.size
                mboxes.append(np.concatenate([p, np.full((n, 1), o.half_length), np.full((n, 1), o.half_width),
                                              np.full((n, 1), o.heading(stamp))], axis=1))
        r = self.clutter(self.true_ranges(poses, discs, boxes, md, mboxes))
        sigma = np.maximum(s.noise_fraction * np.where(np.isfinite(r), r, 0.0), s.noise_min)
        noise = self.rng.normal(0.0, 1.0, size=r.size) * sigma
        drop = self.rng.random(r.size) < s.dropout
        meas = r + noise                       # inf stays inf
        bad = drop | ~np.isfinite(meas) | (meas < s.range_min) | (meas > s.range_max)
        meas = np.where(bad, np.inf, meas).astype(np.float32)
        p0 = poses[0]
        c, si = np.cos(p0[2]), np.sin(p0[2])
        sensor = np.array([p0[0] + c * s.mount_x - si * s.mount_y, p0[1] + si * s.mount_x + c * s.mount_y,
                           p0[2] + s.mount_yaw])
        return Scan(stamp=float(stamp), ranges=meas, angle_min=float(s.angle_min),
                    angle_increment=float(s.angle_increment), time_increment=float(s.time_increment),
                    range_min=float(s.range_min), range_max=float(s.range_max), scan_time=float(s.period),
                    sensor_pose=sensor)
