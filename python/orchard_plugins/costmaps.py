"""costmap_2d's layers on numpy: costmaps built the way costmap_2d builds them, used by the
simulator (``orchard_plugins.sim``) and by the navigation node on the robot
(``orchard_plugins.ros.nav_core``).

* static layer: the map (254 on occupied cells, 0 elsewhere);
* obstacle layer: from laser scans, ``ObstacleLayer`` style: each scan first clears the cells
  its beams pass through (ray-trace clearing up to ``raytrace_range``, the end cell excluded),
  then marks the end points closer than ``obstacle_range`` as lethal; with ``footprint_clearing``
  the robot's own footprint is cleared; ``inf`` returns clear to ``raytrace_range`` only when
  ``inf_is_valid`` (costmap_2d's default is False);
* standing tracks (``standing_track_layer``, not costmap_2d's): before each scan the whole disc
  of every track the tracker holds standing is marked in the obstacle layer, and the scan's
  ray-tracing clears what it sees through; a bin's unseen far half stays;
* inflation layer: costmap_2d's formula over an exact Euclidean distance transform, in the core
  (``_core.inflate_costs``).

One obstacle grid on the map frame serves both costmaps: the global costmap is the master (max
of static and obstacle layers) inflated; the local costmap is a rolling window of
``local_width`` x ``local_height`` centred on the robot, its origin snapped to the map's cells as
costmap_2d's ``updateOrigin`` does, inflated over the window only (what lies outside the window
is unknown to it). Cells outside the map are free (``track_unknown_space: false``).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from . import _core
from .maps import rasterize_discs
from .planner_config import split_planner_params

__all__ = ["CostmapSpec", "OrchardCostmaps", "standing_track_layer_on", "path_blocked", "LETHAL", "INSCRIBED",
           "FREE"]


FREE, INSCRIBED, LETHAL, UNKNOWN = 0, 253, 254, 255


# ------------------------------------------------------- the planners' Costmap, the core's inflation
def make_costmap(costs: np.ndarray, resolution: float, origin):
    """The planners' ``orchard_plugins.Costmap`` over a uint8 cost array (no copy)."""
    from .global_planner import Costmap
    return Costmap(costs, resolution, origin)


def inflation_params(inflation_radius: float, cost_scaling_factor: float, inscribed_radius: float):
    """``_core.InflationParams`` with costmap_2d's names; a ValueError names a bad value."""
    p = _core.InflationParams()
    p.inflation_radius = float(inflation_radius)
    p.cost_scaling_factor = float(cost_scaling_factor)
    p.inscribed_radius = float(inscribed_radius)
    err = p.validate()
    if err:
        raise ValueError(f"inflation parameters: {err}")
    return p


def new_distance_field():
    """A ``_core.DistanceField`` (content-cached exact EDT) to reuse across inflations."""
    return _core.DistanceField()


def inflate(costs: np.ndarray, resolution: float, origin, params, distance_field=None) -> np.ndarray:
    """Inflation layer: ``_core.inflate_costs`` (costmap_2d formula over the exact EDT)."""
    return _core.inflate_costs(np.ascontiguousarray(costs, dtype=np.uint8), float(resolution),
                               (float(origin[0]), float(origin[1])), params, distance_field)


@dataclass
class CostmapSpec:
    """costmap_2d parameters (same names) for both costmaps."""

    resolution: float = 0.05          #: [m/cell] (must equal the map's)
    local_width: float = 4.0          #: [m] rolling window size along x
    local_height: float = 4.0         #: [m] rolling window size along y
    obstacle_range: float = 2.5       #: [m] returns farther than this do not mark
    raytrace_range: float = 3.0       #: [m] beams clear at most this far
    inf_is_valid: bool = False        #: inf returns clear to raytrace_range when True
    footprint_clearing: bool = True   #: clear the robot's footprint from the obstacle layer
    inflation_radius: float = 0.55    #: [m] inflation layer radius
    cost_scaling_factor: float = 10.0  #: [1/m] exponential decay of the inflated cost
    inscribed_radius: Optional[float] = None  #: [m] None: from the footprint (half width)
    global_obstacle_layer: bool = True  #: the global costmap has the obstacle layer too
    #: before each scan, mark the whole disc of every track the tracker holds standing
    #: (``Obstacle.standing``) in the obstacle layer; the scan's ray-tracing then clears what
    #: it sees through, so what stays is the near face and the half no beam reaches: a lidar
    #: sees the near half of a bin, and a plan that passes on the side where the unseen far
    #: half lies runs into it. None: on for the improved planners, off for the ``traditional``
    #: preset (the paper's baseline has no tracker).
    standing_track_layer: Optional[bool] = None

    def validate(self):
        for n in ("resolution", "local_width", "local_height", "obstacle_range", "raytrace_range"):
            v = getattr(self, n)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"CostmapSpec.{n} must be finite and > 0, got {v!r}")
        for n in ("local_width", "local_height"):
            if getattr(self, n) > 100.0:
                raise ValueError(f"CostmapSpec.{n} must be <= 100 m (a rolling window), got {getattr(self, n)!r}")
        if not (np.isfinite(self.inflation_radius) and self.inflation_radius >= 0):
            raise ValueError("CostmapSpec.inflation_radius must be >= 0")
        if not (np.isfinite(self.cost_scaling_factor) and self.cost_scaling_factor >= 0):
            raise ValueError("CostmapSpec.cost_scaling_factor must be >= 0")

    @classmethod
    def from_dict(cls, d: dict) -> "CostmapSpec":
        names = {f.name for f in dataclasses.fields(cls)}
        bad = set(d or {}) - names
        if bad:
            raise ValueError(f"CostmapSpec: unknown field(s) {sorted(bad)}")
        s = cls(**(d or {}))
        s.validate()
        return s


def standing_track_layer_on(spec: Optional["CostmapSpec"], planner_params: Optional[dict]) -> bool:
    """Whether standing tracks mark the costmaps: ``spec.standing_track_layer`` when set, else
    on unless the local planner runs the ``traditional`` preset (the paper's baseline).
    ``planner_params``: the planner configuration (``planner_config``)."""
    flag = None if spec is None else spec.standing_track_layer
    if flag is not None:
        return bool(flag)
    return split_planner_params(planner_params).dwa_preset != "traditional"


class OrchardCostmaps:
    """Static + obstacle layers on the map grid, the inflated global costmap and the rolling
    local window.

    Args:
        static_costs: (H, W) uint8 static layer, row 0 at the map origin's y.
        origin: (x, y) [m] of the lower-left corner of cell (0, 0).
        spec: CostmapSpec.
        footprint_half: (half length, half width) [m] of the robot rectangle.
    """

    def __init__(self, static_costs: np.ndarray, origin: Tuple[float, float], spec: CostmapSpec = None,
                 footprint_half: Tuple[float, float] = (0.30, 0.25)):
        self.spec = spec or CostmapSpec()
        self.spec.validate()
        self.static = np.ascontiguousarray(static_costs, dtype=np.uint8)
        if self.static.ndim != 2:
            raise ValueError("static_costs must be a 2-D uint8 array")
        self.origin = (float(origin[0]), float(origin[1]))
        self.res = float(self.spec.resolution)
        self.obstacle = np.zeros_like(self.static)
        self.footprint_half = (float(footprint_half[0]), float(footprint_half[1]))
        self.inscribed_radius = (min(self.footprint_half) if self.spec.inscribed_radius is None
                                 else float(self.spec.inscribed_radius))
        self._n_local = (int(round(self.spec.local_width / self.res)), int(round(self.spec.local_height / self.res)))
        self.static_costmap = make_costmap(self.static, self.res, self.origin)
        self._inflation = inflation_params(self.spec.inflation_radius, self.spec.cost_scaling_factor,
                                           self.inscribed_radius)
        self._df_global = new_distance_field()   # cached: recomputed only when the grid changed
        self._df_local = new_distance_field()

    @property
    def shape(self) -> Tuple[int, int]:
        return self.static.shape

    # ---------------------------------------------------------------- obstacle layer
    def _cells(self, x, y):
        ix = np.floor((x - self.origin[0]) / self.res).astype(np.int64)
        iy = np.floor((y - self.origin[1]) / self.res).astype(np.int64)
        h, w = self.static.shape
        ok = (ix >= 0) & (iy >= 0) & (ix < w) & (iy < h)
        return ix, iy, ok

    def update_scan(self, ranges: np.ndarray, angle_min: float, angle_increment: float,
                    sensor_pose, range_min: float = 0.0):
        """Clears along every beam, then marks the end points (ObstacleLayer order).

        ``sensor_pose`` is where the robot believes the laser is: one (x, y, yaw), or one pose
        per beam (B, 3) when the scan is projected beam by beam at the beams' times (as
        laser_geometry's high-fidelity projection does for costmap_2d). Beams with a non-finite
        sensor pose are ignored.
        """
        r = np.asarray(ranges, dtype=float).ravel()
        sp = np.asarray(sensor_pose, dtype=float)
        if sp.ndim == 1:
            sp = np.broadcast_to(sp, (r.size, 3))
        if sp.shape != (r.size, 3):
            raise ValueError(f"sensor_pose must be (3,) or ({r.size}, 3), got {sp.shape}")
        good = np.isfinite(sp).all(axis=1)
        if not good.any():
            return
        ox, oy = sp[:, 0], sp[:, 1]
        ang = sp[:, 2] + angle_min + np.arange(r.size) * angle_increment
        c, s = np.cos(ang), np.sin(ang)
        finite = np.isfinite(r) & (r >= range_min) & good
        spec = self.spec
        clear_to = np.where(finite, np.minimum(r, spec.raytrace_range),
                            spec.raytrace_range if spec.inf_is_valid else 0.0)
        clear_to = np.where(good, clear_to, 0.0)
        # clearing: like Bresenham, one sample per cell along the ray's major axis, freeing the
        # cells strictly before its end cell
        step = self.res / np.maximum(np.abs(c), np.abs(s))
        cnt = np.maximum(np.ceil((clear_to - 0.5 * self.res) / step).astype(np.int64), 0)
        tot = int(cnt.sum())
        if tot:
            beam = np.repeat(np.arange(r.size), cnt)
            k = np.arange(tot) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            dist = k * step[beam]
            ix, iy, ok = self._cells(ox[beam] + dist * c[beam], oy[beam] + dist * s[beam])
            self.obstacle[iy[ok], ix[ok]] = FREE
        mark = finite & (r <= spec.obstacle_range)
        if mark.any():
            ix, iy, ok = self._cells(ox[mark] + r[mark] * c[mark], oy[mark] + r[mark] * s[mark])
            self.obstacle[iy[ok], ix[ok]] = LETHAL

    def clear_footprint(self, pose: Tuple[float, float, float]):
        """Frees the cells under the robot rectangle in the obstacle layer."""
        if not self.spec.footprint_clearing or not all(math.isfinite(v) for v in pose):
            return
        hl, hw = self.footprint_half
        rr = math.hypot(hl, hw)
        h, w = self.static.shape
        i0 = max(int((pose[0] - rr - self.origin[0]) / self.res), 0)
        i1 = min(int((pose[0] + rr - self.origin[0]) / self.res) + 1, w)
        j0 = max(int((pose[1] - rr - self.origin[1]) / self.res), 0)
        j1 = min(int((pose[1] + rr - self.origin[1]) / self.res) + 1, h)
        if i0 >= i1 or j0 >= j1:
            return
        xs = self.origin[0] + (np.arange(i0, i1) + 0.5) * self.res - pose[0]
        ys = self.origin[1] + (np.arange(j0, j1) + 0.5) * self.res - pose[1]
        c, s = math.cos(pose[2]), math.sin(pose[2])
        lx = xs[None, :] * c + ys[:, None] * s
        ly = -xs[None, :] * s + ys[:, None] * c
        inside = (np.abs(lx) <= hl) & (np.abs(ly) <= hw)
        sub = self.obstacle[j0:j1, i0:i1]
        sub[inside] = FREE

    def reset_obstacles(self):
        self.obstacle[:] = FREE

    def mark_standing_tracks(self, tracks, min_age: float = 0.0, max_speed: float = math.inf,
                             sensor_pose=None):
        """Marks the discs (centre, ``radius``) of the ``tracks`` the tracker holds standing
        (``standing`` True), at least ``min_age`` [s] old and slower than ``max_speed`` [m/s]
        (the tracker's moving_min_age and moving_speed_on: a younger track stands by default,
        not by evidence, and a walker first seen is one; a walker's disc in the costmap put the
        robot in the person's way) lethal in the obstacle layer, at the tracker's range (farther than a scan
        marks: the planners learn an object's extent while there is still room to choose its
        side); moving and non-finite tracks are left out. Called before a scan's ``update_scan``, whose
        ray-tracing clears the cells of the disc it sees through (a centre or radius that is a
        little off costs nothing where the lidar can look); the caller decides whether it is on
        (``standing_track_layer_on``).

        ``sensor_pose``: the laser's pose ((3,), or (N, 3) per beam, as ``update_scan`` takes it).
        A disc is then marked only when all of it lies within ``raytrace_range`` of the laser,
        costmap_2d's rule that nothing is marked farther than it can be cleared. The tracker sees
        to its range_max (12 m), where a 1 deg yaw error moves a centre by 0.2 m: far discs of one
        parked bin, marked from alleys away at wandering centres, added up to a lethal blob 1 m
        across that no beam came close enough to clear (a cover job's pass beside a 0.36 m bin
        went round it through the tree row instead of through the 0.7 m gap)."""
        reach = math.inf
        if sensor_pose is not None:
            sp = np.asarray(sensor_pose, dtype=float).reshape(-1, 3)
            sx, sy = float(sp[len(sp) // 2, 0]), float(sp[len(sp) // 2, 1])
            reach = float(self.spec.raytrace_range)
        discs = []
        for o in tracks or ():
            if not getattr(o, "standing", False) or not float(getattr(o, "age", 0.0)) >= min_age:
                continue
            if not math.hypot(float(o.vx), float(o.vy)) < max_speed:
                continue
            x, y, r = float(o.x), float(o.y), float(o.radius)
            if not (all(math.isfinite(v) for v in (x, y, r)) and r > 0.0):
                continue
            if reach < math.inf and math.hypot(x - sx, y - sy) + r > reach:
                continue
            discs.append((x, y, r))
        if discs:   # the maps' rasteriser, marking in place (cells whose centre is in a disc)
            d = np.asarray(discs)
            h, w = self.obstacle.shape
            rasterize_discs(d[:, :2], d[:, 2], w * self.res, h * self.res, self.res, self.origin,
                            cover="centre", out=self.obstacle)

    def _disc(self, x: float, y: float, r: float):
        """(the grid window around the disc (x, y, r) as a slice pair, the mask of the cells
        whose centres lie in the disc), or (None, None) when it misses the grid."""
        h, w = self.static.shape
        i0, i1 = max(int((x - r - self.origin[0]) / self.res), 0), min(int((x + r - self.origin[0]) / self.res) + 1, w)
        j0, j1 = max(int((y - r - self.origin[1]) / self.res), 0), min(int((y + r - self.origin[1]) / self.res) + 1, h)
        if i0 >= i1 or j0 >= j1:
            return None, None
        xs = self.origin[0] + (np.arange(i0, i1) + 0.5) * self.res - x
        ys = self.origin[1] + (np.arange(j0, j1) + 0.5) * self.res - y
        return np.s_[j0:j1, i0:i1], xs[None, :] ** 2 + ys[:, None] ** 2 <= r * r

    # ---------------------------------------------------------------- costmaps
    def master(self) -> np.ndarray:
        """(H, W) uint8 max of static and obstacle layers (no inflation)."""
        if self.spec.global_obstacle_layer:
            return np.maximum(self.static, self.obstacle)
        return self.static.copy()

    def global_costs(self) -> np.ndarray:
        """(H, W) uint8 inflated global costmap."""
        return inflate(self.master(), self.res, self.origin, self._inflation, self._df_global)

    def global_costmap(self):
        """The inflated global costmap as an ``orchard_plugins.Costmap``."""
        return make_costmap(self.global_costs(), self.res, self.origin)

    def local_window(self, pose: Tuple[float, float, float]) -> Tuple[np.ndarray, Tuple[float, float]]:
        """(costs (ny, nx) uint8 inflated, origin (x, y)) of the rolling window centred on
        ``pose``; origin snapped to the map's cell grid."""
        nx, ny = self._n_local
        cx = int(math.floor((pose[0] - self.origin[0]) / self.res)) - nx // 2
        cy = int(math.floor((pose[1] - self.origin[1]) / self.res)) - ny // 2
        h, w = self.static.shape
        win = np.zeros((ny, nx), dtype=np.uint8)
        x0, x1 = max(cx, 0), min(cx + nx, w)
        y0, y1 = max(cy, 0), min(cy + ny, h)
        if x0 < x1 and y0 < y1:
            st = self.static[y0:y1, x0:x1]
            ob = self.obstacle[y0:y1, x0:x1]
            win[y0 - cy:y1 - cy, x0 - cx:x1 - cx] = np.maximum(st, ob)
        origin = (self.origin[0] + cx * self.res, self.origin[1] + cy * self.res)
        return inflate(win, self.res, origin, self._inflation, self._df_local), origin

    def local_costmap(self, pose: Tuple[float, float, float]):
        """The rolling local window as an ``orchard_plugins.Costmap``."""
        costs, origin = self.local_window(pose)
        return make_costmap(costs, self.res, origin)

    def master_without_movers(self, tracks, speed_min: float = 0.1, margin: float = 0.3) -> np.ndarray:
        """The master grid with the obstacle-layer cells within ``radius + margin`` of every
        track moving at least ``speed_min`` [m/s] (and not held standing by the tracker's standing
        test, ``Obstacle.standing``) freed (the static layer kept): the grid the
        blocked-path test reads. A person walking the alley marks a trail of lethal cells that
        the local planner deals with; re-planning the global path around them every second is a
        re-planning storm, not a re-route. ``tracks``: objects with x, y, vx, vy, radius."""
        m = self.master()
        if not self.spec.global_obstacle_layer:
            return m
        for o in tracks or ():
            x, y, vx, vy, r = (float(o.x), float(o.y), float(o.vx), float(o.vy), float(o.radius))
            if not all(math.isfinite(v) for v in (x, y, vx, vy, r)) or math.hypot(vx, vy) < speed_min:
                continue
            if getattr(o, "standing", False):   # the tracker holds it standing: its cells stay
                continue
            win, near = self._disc(x, y, r + margin)
            if win is not None:
                m[win][near] = self.static[win][near]
        return m

    def lethal_along(self, xy: np.ndarray) -> np.ndarray:
        """True for each point (K, 2) whose master cell is lethal (the blocked-path test);
        points off the map are not lethal."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        ix, iy, ok = self._cells(xy[:, 0], xy[:, 1])
        out = np.zeros(xy.shape[0], dtype=bool)
        if ok.any():
            m = self.static[iy[ok], ix[ok]] >= LETHAL
            if self.spec.global_obstacle_layer:
                m |= self.obstacle[iy[ok], ix[ok]] >= LETHAL
            out[ok] = m
        return out


# ------------------------------------------------------- the blocked-path test
#: Tests of a plan where the global planner's own (``check``) is off (path_check_clearance 0, the
#: ``traditional`` preset). The navigation node's samples the plan every quarter cell beyond the
#: robot's footprint against the inflated global costmap (cost >= INSCRIBED), so a one-cell
#: obstacle line between two plan poses is not stepped over. The simulator's is the older one, a
#: lethal master cell under one of the plan's poses (it steps over such a line); it stays until
#: the traditional baseline's figures may change.
INSCRIBED_SAMPLES, LETHAL_POSES = "inscribed samples", "lethal poses"


def path_blocked(costmaps: OrchardCostmaps, path, pose, *, skip: float, check=None,
                 distance: Optional[float] = None, ahead: Optional[float] = None, tracks=(),
                 window: Optional[float] = None, without_check: str = LETHAL_POSES) -> bool:
    """The blocked-path test of the plan ``path`` (N, 3) followed from ``pose``, for the
    simulator's loop and the navigation node: True when the planner would not make the plan now
    (an object the map did not have, or seen only after the plan was made).

    ``check``: the global planner's own test with ``DefaultPlanners.check_path``'s interface,
    ``check(master costmap, path, pose, distance, skip)`` -> True / False, or None where its
    ``path_check_clearance`` is 0 (off); it reads the master grid with the cells of moving tracks
    left out (``master_without_movers(tracks)``), within ``window`` m (a square's half size)
    of ``pose`` when given (the planner's distance field of a 200 x 100 m map costs ~170 ms, of a
    window well under 1 ms, with the same answer), and the ``distance`` m of the plan (None: the
    rest) that begin ``skip`` m (the robot's own cells) plus its clearance beyond the pose
    nearest the robot. Without ``check``, or where it is off, ``without_check`` names the test
    (INSCRIBED_SAMPLES or LETHAL_POSES) of the ``ahead`` m of the plan from the pose nearest the
    robot (None: the rest)."""
    if path is None or len(path) == 0:
        return False
    if check is not None:
        grid, origin = costmaps.master_without_movers(tracks), costmaps.origin
        if window is not None:
            grid, origin = _window(grid, costmaps.res, origin, pose, window)
        dist = math.inf if distance is None else float(distance)
        blocked = check(make_costmap(grid, costmaps.res, origin), path, pose, min(dist, 1e6), skip)
        if blocked is not None:
            return bool(blocked)
    if without_check == INSCRIBED_SAMPLES:
        return _inscribed_on_samples(costmaps, path, pose, skip, math.inf if ahead is None else ahead)
    if without_check == LETHAL_POSES:
        return _lethal_on_poses(costmaps, path, pose, ahead)
    raise ValueError(f"without_check must be {INSCRIBED_SAMPLES!r} or {LETHAL_POSES!r}, got {without_check!r}")


def _nearest_pose(path: np.ndarray, pose) -> int:
    return int(np.argmin((path[:, 0] - pose[0]) ** 2 + (path[:, 1] - pose[1]) ** 2))


def _inscribed_on_samples(cm: OrchardCostmaps, path, pose, skip: float, distance: float) -> bool:
    """A cell of cost >= INSCRIBED in the inflated global costmap (within the inscribed radius
    of a lethal cell) on the plan from ``skip`` to ``distance`` m beyond the pose nearest the
    robot, sampled every quarter cell."""
    p = np.asarray(path, dtype=float)[:, :2]
    p = p[_nearest_pose(p, pose):]
    seg = np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1]))
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0.0:
        return False
    if skip >= min(distance, s[-1]):
        return False
    q = np.arange(skip, min(distance, s[-1]), 0.25 * cm.res)
    xy = np.column_stack([np.interp(q, s, p[:, 0]), np.interp(q, s, p[:, 1])])
    ix = np.floor((xy[:, 0] - cm.origin[0]) / cm.res).astype(np.int64)
    iy = np.floor((xy[:, 1] - cm.origin[1]) / cm.res).astype(np.int64)
    h, w = cm.shape
    ok = (ix >= 0) & (iy >= 0) & (ix < w) & (iy < h)  # off the map: not blocked
    if not ok.any():
        return False
    return bool(cm.global_costs()[iy[ok], ix[ok]].max() >= INSCRIBED)


def _lethal_on_poses(cm: OrchardCostmaps, path, pose, ahead: Optional[float]) -> bool:
    """A lethal master cell under one of the plan's poses from the one nearest the robot, up to
    ``ahead`` m of the plan (None: all)."""
    rest = path[_nearest_pose(path, pose):]
    if ahead is not None:
        seg = np.hypot(*np.diff(rest[:, :2], axis=0).T).cumsum() if len(rest) > 1 else np.zeros(0)
        rest = rest[:1 + int(np.searchsorted(seg, ahead))]
    return bool(cm.lethal_along(rest[:, :2]).any())


def _window(grid: np.ndarray, res: float, origin, center, half: float):
    """The cells of ``grid`` within ``half`` metres (a square) of ``center``, and its origin."""
    h, w = grid.shape
    n = int(math.ceil(half / res))
    ci = int(math.floor((center[0] - origin[0]) / res))
    cj = int(math.floor((center[1] - origin[1]) / res))
    i0, i1 = max(ci - n, 0), min(ci + n + 1, w)
    j0, j1 = max(cj - n, 0), min(cj + n + 1, h)
    if i0 >= i1 or j0 >= j1:     # the robot is off the map: check it all
        return grid, (origin[0], origin[1])
    return (np.ascontiguousarray(grid[j0:j1, i0:i1]),
            (origin[0] + i0 * res, origin[1] + j0 * res))
