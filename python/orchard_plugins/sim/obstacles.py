"""Moving and parked obstacles: lateral crossers, head-on walkers, stop-and-go movers, parked
objects (discs or boxes such as a tractor).

Every obstacle is a piecewise-linear motion (``waypoints`` with times relative to its start)
released by a trigger:

* ``start_time`` [s]: released at that simulation time;
* ``meet_time`` [s]: released when the robot's *true* time to meet it (distance along the robot's
  heading to the obstacle's meet point over the robot's true speed) falls to this value, so it
  meets the robot that many seconds ahead. The trigger reads the robot's true state only (never
  the planner), through :meth:`MovingObstacle.maybe_trigger`.

Every random value comes from the Generator handed to :func:`draw_obstacles`.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np

from .geometry import rect_box_clearance, rect_disc_clearance
from .world import OrchardWorld, draw_value

__all__ = ["ObstacleSpec", "MovingObstacle", "draw_obstacles", "KINDS"]

KINDS = ("crosser", "walker", "stop_and_go", "parked")

Range = Union[float, Sequence[float], None]


@dataclass
class ObstacleSpec:
    """How one kind of obstacle is drawn. A field given as ``[lo, hi]`` is drawn uniformly.

    Positions are in alley coordinates: ``alley`` (index), ``x`` along the alley [m] (world x)
    and ``lateral`` offset from the alley centre line [m, +y].
    """

    kind: str = "crosser"        #: crosser | walker | stop_and_go | parked
    name: str = ""               #: id prefix in collision causes (default: the kind)
    count: Range = 1             #: how many (a range is drawn and rounded)
    radius: Range = 0.2          #: [m] disc radius (ignored for boxes)
    length: Range = None         #: [m] box length along its heading (box when length and width)
    width: Range = None          #: [m] box width
    speed: Range = 0.2           #: [m/s] walking speed (crosser, walker, stop_and_go)
    alley: int = 0               #: alley index
    x: Range = None              #: [m] along-alley position: crosser gap / walker start / parked
                                 #: centre; None draws it in [x_min, x_max]
    x_min: Optional[float] = None  #: [m] range for a drawn x (default: the route's extent)
    x_max: Optional[float] = None
    lateral: Range = 0.0         #: [m] offset from the centre line (walker, parked, stop_and_go)
    side: int = 0                #: crosser: +1 enters from the +y row, -1 from -y, 0 random
    heading: Range = None        #: [rad] stop_and_go direction / parked yaw (None: along alley)
    meet_time: Range = (2.0, 4.0)  #: [s] trigger: robot's true time to meet (None: start_time)
    start_time: Range = 0.0      #: [s] trigger when meet_time is None
    travel: Range = None         #: [m] distance walked before standing still (None: 2 alleys)
    go_time: Range = 2.0         #: [s] stop_and_go: moving phase
    stop_time: Range = 2.0       #: [s] stop_and_go: standing phase
    stop_distance: Range = None  #: [m] a moving obstacle pauses while its distance to the
                                 #: robot footprint is below this (None: never yields)

    def validate(self):
        if self.kind not in KINDS:
            raise ValueError(f"ObstacleSpec.kind must be one of {KINDS}, got {self.kind!r}")

    @classmethod
    def from_dict(cls, d: dict) -> "ObstacleSpec":
        names = {f.name for f in dataclasses.fields(cls)}
        bad = set(d) - names
        if bad:
            raise ValueError(f"ObstacleSpec: unknown field(s) {sorted(bad)}")
        spec = cls(**d)
        spec.validate()
        return spec


class MovingObstacle:
    """One obstacle: a disc (``radius``) or a box (``half_length``, ``half_width``) following
    ``waypoints`` (K, 3: t_rel [s], x, y) from its release time on; before release it stands at
    its first waypoint."""

    def __init__(self, name: str, waypoints: np.ndarray, radius: Optional[float] = None,
                 half_length: Optional[float] = None, half_width: Optional[float] = None,
                 yaw: Optional[float] = None, start_time: Optional[float] = None,
                 meet_time: Optional[float] = None, meet_point: Optional[Tuple[float, float]] = None,
                 kind: str = "crosser", stop_distance: Optional[float] = None):
        self.name = name
        self.kind = kind
        self.waypoints = np.asarray(waypoints, dtype=float).reshape(-1, 3)
        self.radius = radius
        self.half_length = half_length
        self.half_width = half_width
        self.yaw = yaw
        self.meet_time = meet_time
        self.meet_point = None if meet_point is None else np.asarray(meet_point, dtype=float)
        self.release_time = start_time if meet_time is None else None
        self.stop_distance = stop_distance
        self.paused = 0.0          # [s] time spent yielding to the robot since release
        self.yielding = False      # the last yield_to call paused the motion

    @property
    def is_box(self) -> bool:
        return self.half_length is not None

    @property
    def bounding_radius(self) -> float:
        if self.is_box:
            return float(np.hypot(self.half_length, self.half_width))
        return float(self.radius)

    def maybe_trigger(self, t: float, x: float, y: float, yaw: float, v: float) -> bool:
        """Releases a meet-time obstacle when the robot's TRUE time to meet <= meet_time.

        Time to meet = (meet point - robot) projected on the robot heading / true speed; it is
        only defined while the robot moves forward (v > 0.02 m/s) toward the point. Returns True
        on the call that releases it.
        """
        if self.release_time is not None or self.meet_time is None:
            return False
        ahead = (self.meet_point[0] - x) * np.cos(yaw) + (self.meet_point[1] - y) * np.sin(yaw)
        if v <= 0.02 or ahead <= 0.0:
            return False
        if ahead / v <= self.meet_time:
            self.release_time = float(t)
            return True
        return False

    def position(self, t) -> np.ndarray:
        """Centre [m] at time(s) ``t`` (scalar -> (2,), array (B,) -> (B, 2))."""
        t = np.asarray(t, dtype=float)
        wp = self.waypoints
        if self.release_time is None:
            rel = np.zeros_like(t)
        else:
            rel = t - self.release_time - self.paused
        x = np.interp(rel, wp[:, 0], wp[:, 1])
        y = np.interp(rel, wp[:, 0], wp[:, 2])
        return np.stack([x, y], axis=-1)

    def yield_to(self, t: float, dt: float, pose, half_length: float, half_width: float) -> bool:
        """With ``stop_distance``: pauses the motion for ``dt`` while the robot's TRUE footprint
        is closer than stop_distance (a pedestrian who waits for the robot). Returns True while
        yielding."""
        self.yielding = False
        if self.stop_distance is None or self.release_time is None or t < self.release_time:
            return False
        g = self.geometry(t)
        if self.is_box:
            c = float(rect_box_clearance(pose[0], pose[1], pose[2], half_length, half_width, g[None, :])[0])
        else:
            c = float(rect_disc_clearance(pose[0], pose[1], pose[2], half_length, half_width,
                                          g[0:1], g[1:2], g[2:3])[0])
        if c < self.stop_distance:
            self.paused += dt
            self.yielding = True
            return True
        return False

    def velocity(self, t: float) -> np.ndarray:
        """[m/s] velocity at time ``t`` (finite difference of the motion)."""
        if self.release_time is None:
            return np.zeros(2)
        h = 1e-3
        return (self.position(t + h) - self.position(t - h)) / (2 * h)

    def heading(self, t: float) -> float:
        """[rad] box yaw: fixed ``yaw`` or the direction of the motion."""
        if self.yaw is not None:
            return float(self.yaw)
        d = self.waypoints[-1, 1:] - self.waypoints[0, 1:]
        return float(np.arctan2(d[1], d[0])) if np.hypot(*d) > 1e-9 else 0.0

    def geometry(self, t: float) -> np.ndarray:
        """Disc (3: x, y, r) or box (5: x, y, hl, hw, yaw) at time ``t``."""
        p = self.position(t)
        if self.is_box:
            return np.array([p[0], p[1], self.half_length, self.half_width, self.heading(t)])
        return np.array([p[0], p[1], self.radius])

    def reset(self):
        """Back to the un-released state (the same draw can be run again)."""
        if self.meet_time is not None:
            self.release_time = None
        self.paused = 0.0
        self.yielding = False


def _line(t0: float, p0, p1, speed: float) -> List[Tuple[float, float, float]]:
    d = float(np.hypot(p1[0] - p0[0], p1[1] - p0[1]))
    return [(t0, p0[0], p0[1]), (t0 + d / max(speed, 1e-6), p1[0], p1[1])]


def draw_obstacles(specs: Sequence[ObstacleSpec], world: OrchardWorld, rng: np.random.Generator,
                   x_range: Tuple[float, float] = None) -> List[MovingObstacle]:
    """Draws every obstacle of ``specs`` in ``world``. ``x_range`` [m] bounds drawn x positions
    when a spec gives no x_min/x_max (the bench passes the route's along-alley extent)."""
    out: List[MovingObstacle] = []
    xr = (0.0, world.width) if x_range is None else (float(x_range[0]), float(x_range[1]))
    for si, spec in enumerate(specs):
        spec = spec if isinstance(spec, ObstacleSpec) else ObstacleSpec.from_dict(spec)
        spec.validate()
        n = int(round(draw_value(rng, spec.count)))
        for j in range(n):
            name = f"{spec.name or spec.kind}{j}" if n > 1 or not spec.name else spec.name
            if any(o.name == name for o in out):
                name = f"{name}_{si}"
            out.append(_draw_one(spec, name, world, rng, xr))
    return out


def _draw_one(spec: ObstacleSpec, name: str, world: OrchardWorld, rng: np.random.Generator,
              xr: Tuple[float, float]) -> MovingObstacle:
    lo = spec.x_min if spec.x_min is not None else xr[0]
    hi = spec.x_max if spec.x_max is not None else xr[1]
    # Draw every value of the spec in a fixed order, whether or not the kind uses it.
    radius = draw_value(rng, spec.radius)
    length = draw_value(rng, spec.length)
    width = draw_value(rng, spec.width)
    speed = draw_value(rng, spec.speed)
    x = draw_value(rng, spec.x) if spec.x is not None else float(rng.uniform(lo, hi))
    lateral = draw_value(rng, spec.lateral)
    side = spec.side if spec.side in (-1, 1) else (1 if rng.random() < 0.5 else -1)
    heading = draw_value(rng, spec.heading)
    meet = draw_value(rng, spec.meet_time)
    start = draw_value(rng, spec.start_time)
    travel = draw_value(rng, spec.travel)
    go = draw_value(rng, spec.go_time)
    stop = draw_value(rng, spec.stop_time)
    stop_d = draw_value(rng, spec.stop_distance)
    box = length is not None and width is not None
    hl, hw = (length / 2, width / 2) if box else (None, None)
    r = None if box else radius
    if not box and (radius is None or radius <= 0):
        raise ValueError(f"obstacle {name}: radius must be > 0")
    yc = world.alley_y(spec.alley)
    rs = world.spec.row_spacing
    travel = 2.0 * rs if travel is None else travel
    kw = dict(radius=r, half_length=hl, half_width=hw, kind=spec.kind,
              stop_distance=None if spec.kind == "parked" else stop_d)
    if spec.kind == "crosser":
        # Enters from the nearest inter-tree gap of the row on `side`, walks across the alley.
        i = int(np.clip(np.round((x - world.tree_x(0)) / world.spec.plant_spacing - 0.5), 0,
                        max(world.spec.trees_per_row - 2, 0)))
        gx = world.gap_x(i) if world.spec.trees_per_row > 1 else x
        p0 = (gx, yc + side * rs / 2.0)
        p1 = (gx, p0[1] - side * travel)
        wp = _line(0.0, p0, p1, speed)
        return MovingObstacle(name, wp, start_time=start, meet_time=meet, meet_point=(gx, yc),
                              yaw=-side * np.pi / 2 if box else None, **kw)
    if spec.kind == "walker":
        # Walks down the alley toward -x (toward a robot that drives +x), from x at `lateral`.
        p0 = (x, yc + lateral)
        p1 = (x - travel, yc + lateral)
        wp = _line(0.0, p0, p1, speed)
        return MovingObstacle(name, wp, start_time=start, meet_time=meet, meet_point=p0,
                              yaw=np.pi if box else None, **kw)
    if spec.kind == "stop_and_go":
        hd = np.pi if heading is None else heading
        u = np.array([np.cos(hd), np.sin(hd)])
        p = np.array([x, yc + lateral])
        wp, t, walked = [(0.0, p[0], p[1])], 0.0, 0.0
        while walked < travel - 1e-9:
            step = min(speed * go, travel - walked)
            p = p + u * step
            t += step / max(speed, 1e-6)
            walked += step
            wp.append((t, p[0], p[1]))
            t += stop
            wp.append((t, p[0], p[1]))
        return MovingObstacle(name, wp, start_time=start, meet_time=meet,
                              meet_point=(x, yc + lateral), yaw=hd if box else None, **kw)
    # parked: never moves
    yaw = 0.0 if heading is None else heading
    return MovingObstacle(name, [(0.0, x, yc + lateral)], start_time=0.0, meet_time=None,
                          yaw=yaw if box else None, **kw)
