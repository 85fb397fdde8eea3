"""Perfect perception (``EpisodeConfig.perception = "ground_truth"``): what the planners would
see with an ideal sensor and tracker.

Each control cycle, instead of the scans going into the obstacle layer and the tracker:

* every object that is not in the map (moving obstacles of every kind, unknown static objects)
  becomes *perceived* the first time its true surface comes within range of the laser (no
  occlusion) and stays perceived (a perfect memory); the range is the costmap's
  ``obstacle_range`` for the obstacle layer and the lidar's ``range_max`` for the tracks;
* the obstacle layer is rebuilt from the current true geometry of the perceived objects (discs
  and oriented boxes rasterised as the static layer is; no scan marks, no ray-trace clearing,
  no trails);
* the tracks are the perceived objects' true centres, bounding radii and velocities at the cycle
  time (no tracker delay, no velocity error; zero covariance; a yielding obstacle reports zero
  velocity). Objects wider than the tracker's ``max_cluster_radius`` are left to the costmap,
  as the tracker leaves them. A track is ``walked`` once its object has been ``walk_distance``
  (the tracker's ``moving_displacement``, 0.5 m) from where it was first tracked, as the tracker
  marks a person who walked (a person who stops stays one).

The difference between a configuration and its ground-truth twin is then the perception's
(tracker's and obstacle layer's) share of the failures.
"""
from __future__ import annotations

import math
from types import SimpleNamespace
from typing import List, Sequence

import numpy as np

from ..costmaps import LETHAL
from .geometry import rect_box_clearance, rect_disc_clearance
from .world import rasterize_static

__all__ = ["PERCEPTIONS", "GroundTruthPerception"]

#: Values of ``EpisodeConfig.perception``.
PERCEPTIONS = ("sensor", "ground_truth")


class GroundTruthPerception:
    """True-state costmap layer and tracks for one episode.

    Args:
        world: the OrchardWorld (its unknown objects are perceived; known ones are in the map).
        obstacles: the episode's MovingObstacles (their true states).
        costmaps: the OrchardCostmaps whose obstacle layer is rebuilt.
        mark_range: [m] objects this close to the laser enter the obstacle layer.
        track_range: [m] objects this close to the laser become tracks.
        max_track_radius: [m] wider objects are costmap-only (the tracker's max_cluster_radius).
    """

    def __init__(self, world, obstacles: Sequence, costmaps, mark_range: float, track_range: float,
                 max_track_radius: float = math.inf, walk_distance: float = 0.5):
        self.world = world
        self.obstacles = list(obstacles)
        self.cms = costmaps
        self.mark_range = float(mark_range)
        self.track_range = float(track_range)
        self.max_track_radius = float(max_track_radius)
        self.unknown = [o for o in world.objects if not o.known]
        n = len(self.unknown) + len(self.obstacles)
        self._marked = np.zeros(n, dtype=bool)
        self._tracked_since = np.full(n, np.nan)
        self.walk_distance = float(walk_distance)
        self._first_xy = np.full((n, 2), np.nan)   # where each object was first tracked
        self._walked = np.zeros(n, dtype=bool)

    def _geometries(self, t: float):
        """(discs (N, 3) or None per object, boxes (5,) or None per object), unknown objects
        first, then the moving obstacles at time t."""
        out = []
        for o in self.unknown:
            out.append(np.array([o.x, o.y, o.length / 2, o.width / 2, o.yaw]) if o.is_box
                       else np.array([o.x, o.y, o.radius]))
        out += [o.geometry(t) for o in self.obstacles]
        return out

    @staticmethod
    def _distance(g: np.ndarray, px: float, py: float) -> float:
        """[m] from a point to an object's surface (a box by its zero-size footprint test)."""
        if g.size == 5:
            return float(rect_box_clearance(px, py, 0.0, 0.0, 0.0, g[None, :])[0])
        return float(rect_disc_clearance(px, py, 0.0, 0.0, 0.0, g[0:1], g[1:2], g[2:3])[0])

    def update(self, t: float, laser_xy) -> List[SimpleNamespace]:
        """Rebuilds the obstacle layer at time ``t`` and returns the tracks (objects with x, y,
        vx, vy, radius, id, age, hits, covariance, walked) for a laser at ``laser_xy`` (true pose)."""
        geoms = self._geometries(t)
        for i, g in enumerate(geoms):
            if self._marked[i] and not math.isnan(self._tracked_since[i]):
                continue
            d = self._distance(g, float(laser_xy[0]), float(laser_xy[1]))
            if d <= self.mark_range:
                self._marked[i] = True
            if d <= self.track_range and math.isnan(self._tracked_since[i]):
                self._tracked_since[i] = t
        discs = [g for g, m in zip(geoms, self._marked) if m and g.size == 3]
        boxes = [g for g, m in zip(geoms, self._marked) if m and g.size == 5]
        cms = self.cms
        h, w = cms.static.shape
        occ = rasterize_static(np.array(discs).reshape(-1, 3), np.array(boxes).reshape(-1, 5),
                               w * cms.res, h * cms.res, cms.res, cms.origin)
        cms.obstacle[:] = 0
        cms.obstacle[occ] = LETHAL
        tracks = []
        n_unknown = len(self.unknown)
        for i, g in enumerate(geoms):
            since = self._tracked_since[i]
            if math.isnan(since):
                continue
            radius = float(math.hypot(g[2], g[3])) if g.size == 5 else float(g[2])
            if radius > self.max_track_radius:
                continue
            if i < n_unknown:
                vel = np.zeros(2)
            else:
                o = self.obstacles[i - n_unknown]
                vel = np.zeros(2) if getattr(o, "yielding", False) else o.velocity(t)
            if np.isnan(self._first_xy[i, 0]):
                self._first_xy[i] = g[0:2]
            elif math.hypot(g[0] - self._first_xy[i, 0], g[1] - self._first_xy[i, 1]) >= self.walk_distance:
                self._walked[i] = True
            tracks.append(SimpleNamespace(x=float(g[0]), y=float(g[1]), vx=float(vel[0]),
                                          vy=float(vel[1]), radius=radius, id=i + 1,
                                          age=float(t - since), hits=1_000_000,
                                          covariance=np.zeros((4, 4)),
                                          walked=bool(self._walked[i])))
        return tracks
