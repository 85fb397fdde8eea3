"""The project's planners as the simulator drives them: ImprovedAStar, ImprovedDWA and
ObstacleTracker behind the small interface the closed loop calls (plan, check_path, track,
compute), and the core's smoother for two plans joined at a waypoint. No algorithm of the
planners is written again here.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from .. import _core
from ..planner_config import split_planner_params


# --------------------------------------------------------------------------- path joining
def smooth_joined_path(path: np.ndarray, distance_field, smoother_params=None):
    """``path`` (N, 3) (two plans joined at a waypoint) smoothed by the core's eq. 7 smoother
    against ``distance_field``, so the corner at the joint is rounded like the planner's own
    corners; None when it gives no usable path (the caller keeps the joined path)."""
    xy = np.ascontiguousarray(path[:, :2], dtype=float)
    args = (xy, float(path[-1, 2]), distance_field) + (() if smoother_params is None else (smoother_params,))
    poses, stats = _core.smooth_path(*args)
    out = np.asarray(poses, dtype=float)
    return out if out.ndim == 2 and len(out) >= 2 and np.isfinite(out).all() else None


# --------------------------------------------------------------------------- planners
def tracker_param_default(name: str):
    """The default of one ObstacleTrackerParams field (e.g. ``max_cluster_radius`` [m])."""
    return getattr(_core.ObstacleTrackerParams(), name)


class PlanFailed(RuntimeError):
    """A global plan could not be made; ``status`` names why (the planner's PlanningError)."""

    def __init__(self, status: str, reason: str = ""):
        super().__init__(f"{status}: {reason}" if reason else status)
        self.status = status


class LocalCommand(SimpleNamespace):
    """v [m/s], w [rad/s], mode (str), trajectory (M, 3) or None, compute_ms, lateral_error,
    replan (the planner asks for a new global plan: mode 'replan' or its replan flag)."""


def _as_path(result) -> np.ndarray:
    """(N, 3) float array from whatever the global planner returns (array, list of poses, or a
    result with ``.path`` / ``.poses``)."""
    for attr in ("path", "poses"):
        if hasattr(result, attr) and not isinstance(result, np.ndarray):
            result = getattr(result, attr)
            break
    arr = np.asarray(result, dtype=float)
    if arr.ndim == 2 and arr.shape[1] == 2:
        yaw = np.arctan2(np.gradient(arr[:, 1]), np.gradient(arr[:, 0])) if arr.shape[0] > 1 else np.zeros(1)
        arr = np.column_stack([arr, yaw])
    if arr.ndim != 2 or arr.shape[1] < 3 or arr.shape[0] == 0:
        raise PlanFailed("bad_path", f"planner returned an unusable path of shape {arr.shape}")
    return np.ascontiguousarray(arr[:, :3])


def _tracks_array(tracks) -> np.ndarray:
    rows = [(float(o.x), float(o.y), float(o.vx), float(o.vy), float(o.radius)) for o in tracks]
    return np.array(rows, dtype=float).reshape(-1, 5)


class DefaultPlanners:
    """The project's planners as the simulator drives them: ImprovedAStar on the global
    costmap, ImprovedDWA on the rolling local costmap, ObstacleTracker on the scans.

    ``planner_params``: the ROS shape, ``{"ImprovedAStarPlanner": {...}, "ImprovedDWAPlanner":
    {..., "tracker": {...}}}`` (``orchard_plugins.planner_config``, which splits it).
    """

    def __init__(self, planner_params=None):
        import orchard_plugins as op
        args = split_planner_params(planner_params)
        self._op = op
        self.global_planner = op.ImprovedAStar(args.astar_preset, **args.astar)
        self.local_planner = op.ImprovedDWA(args.dwa_preset, **args.dwa)
        self.tracker = op.ObstacleTracker(args.dwa_preset, **args.tracker)  # the tracker is the local planner's
        self._Obstacle = op.Obstacle
        self._PlanningError = op.PlanningError

    def reset(self):
        if hasattr(self.local_planner, "reset"):
            self.local_planner.reset()

    def plan(self, costmap, start, goal) -> np.ndarray:
        try:
            res = self.global_planner.plan(costmap, tuple(map(float, start)), tuple(map(float, goal)))
        except self._PlanningError as e:
            raise PlanFailed(str(getattr(e, "status", "planning_error")), str(e)) from e
        return _as_path(res)

    def check_path(self, master_costmap, path, pose, distance: float, skip: float):
        """The global planner's blocked-path test (``ImprovedAStar.check_path``) of the path
        stretch [skip, skip + distance] m ahead of ``pose`` on the un-inflated master costmap:
        True when the planner would no longer make it; None when the planner's
        ``path_check_clearance`` is 0 (the test is off: the caller checks lethal cells). The
        clearance is added to ``skip``: cells under the robot's own footprint never count."""
        c = self.global_planner.params.path_check_clearance
        if c <= 0.0:
            return None
        return bool(self.global_planner.check_path(master_costmap, path, pose, distance, skip + c).blocked)

    def track(self, scan, sensor_pose, static_costmap):
        """One scan into the tracker; ``sensor_pose``: the laser's (x, y, yaw) or one per beam (N, 3)."""
        tracks = self.tracker.update(scan.ranges, scan.angle_min, scan.angle_increment,
                                     sensor_pose, scan.stamp, static_costmap)
        return list(tracks)

    def tracks_array(self, tracks) -> np.ndarray:
        return _tracks_array(tracks)

    def _as_obstacle(self, t):
        """A core Obstacle from any object with x, y, vx, vy, radius (and, when it has them,
        id, age, hits, covariance and walked: the ground-truth tracks)."""
        o = self._Obstacle(float(t.x), float(t.y), float(t.vx), float(t.vy), float(t.radius))
        for name in ("id", "age", "hits", "covariance", "walked"):
            if hasattr(t, name):
                setattr(o, name, getattr(t, name))
        return o

    def compute(self, local_costmap, pose, velocity, path, tracks) -> LocalCommand:
        obs = [t if isinstance(t, self._Obstacle) else self._as_obstacle(t) for t in tracks]
        cmd = self.local_planner.compute(local_costmap, tuple(map(float, pose)), tuple(map(float, velocity)),
                                         path, obstacles=obs)
        traj = getattr(cmd, "trajectory", None)
        traj = None if traj is None else np.asarray(traj, dtype=float)
        mode = str(getattr(cmd, "mode", "normal"))
        return LocalCommand(v=float(cmd.v), w=float(cmd.w), mode=mode, trajectory=traj,
                            compute_ms=float(getattr(cmd, "compute_ms", float("nan"))),
                            lateral_error=float(getattr(cmd, "lateral_error", float("nan"))),
                            replan=mode == "replan" or bool(getattr(cmd, "replan_needed", False)))
