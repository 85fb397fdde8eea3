"""Improved DWA local planner (paper eq. 8-10), obstacle tracker and fusion helpers.

Thin Python front ends over the C++ core (``orchard_plugins._core``): every algorithm runs in
C++; this module only converts arguments and checks parameter names.

    dwa = ImprovedDWA(vx_samples=20)               # every DWAParams field by name
    baseline = ImprovedDWA(preset="traditional")    # the paper's traditional DWA
    cmd = dwa.compute(local_costmap, pose=(x, y, yaw), velocity=(v, w),
                      global_path=poses_n_by_3, obstacles=[Obstacle(x, y, vx, vy, radius)])
    cmd.v, cmd.w, cmd.mode, cmd.trajectory, cmd.scores, cmd.compute_ms
"""
import numpy as np

from . import _core
from ._params import preset_name, set_param

__all__ = [
    "ImprovedDWA",
    "ObstacleTracker",
    "Obstacle",
    "DWAParams",
    "DWAResult",
    "ObstacleTrackerParams",
    "TrackerResult",
    "KinematicLimits",
    "DynamicWindow",
    "GlobalPath",
    "RollingSubGoal",
    "FusionParams",
    "dynamic_window",
    "propagate",
    "braking_distance",
    "replan_needed",
    "goal_reached",
    "beam_poses",
    "DWA_PARAM_NAMES",
    "TRACKER_PARAM_NAMES",
    "DWA_MODES",
]

Obstacle = _core.Obstacle
DWAParams = _core.DWAParams
DWAResult = _core.DWAResult
ObstacleTrackerParams = _core.ObstacleTrackerParams
TrackerResult = _core.TrackerResult
KinematicLimits = _core.KinematicLimits
DynamicWindow = _core.DynamicWindow
GlobalPath = _core.GlobalPath
RollingSubGoal = _core.RollingSubGoal
FusionParams = _core.FusionParams
dynamic_window = _core.dynamic_window
propagate = _core.propagate
braking_distance = _core.braking_distance
replan_needed = _core.replan_needed
goal_reached = _core.goal_reached


def _field_names(obj):
    return tuple(n for n in dir(obj) if not n.startswith("_") and not callable(getattr(obj, n)))


#: Every ImprovedDWA parameter (the C++ DWAParams fields; also the ROS parameter names).
DWA_PARAM_NAMES = _field_names(_core.DWAParams())
#: Every ObstacleTracker parameter (the C++ ObstacleTrackerParams fields).
TRACKER_PARAM_NAMES = _field_names(_core.ObstacleTrackerParams())
#: The modes a DWA cycle can report.
DWA_MODES = ("normal", "warn", "stop", "escape", "replan", "rotate", "goal_reached",
             "no_valid_command")


def _fill(params, names, kwargs, owner):
    for key, value in kwargs.items():
        if key not in names:
            raise TypeError(f"{owner}() got an unexpected keyword argument '{key}'")
        set_param(params, key, value, owner)
    return params


def _grid_of(costmap):
    """(costs, resolution, origin) of an orchard_plugins.Costmap or any object with them."""
    try:
        costs, resolution, origin = costmap.costs, costmap.resolution, costmap.origin
    except AttributeError:
        raise ValueError("local_costmap must have .costs, .resolution and .origin "
                         "(an orchard_plugins.Costmap)") from None
    try:
        origin = (float(origin[0]), float(origin[1]))
    except (TypeError, ValueError, IndexError):
        raise ValueError(f"costmap origin must be two numbers, got {origin!r}") from None
    return costs, float(resolution), origin


def _pose3(value, what):
    try:
        x, y, yaw = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be three numbers (x, y, yaw), got {value!r}") from None
    return (x, y, yaw)


class ImprovedDWA:
    """The improved DWA local planner; ``preset="traditional"`` is the paper's baseline.

    Keyword arguments are DWAParams fields (``DWA_PARAM_NAMES``); they override the preset. An
    unknown name raises TypeError, an inconsistent set ValueError.

    Thread-safe: compute() releases the GIL, and concurrent calls on one planner run one after
    the other, each a whole cycle (the state then follows the order the threads came in); use
    one planner per robot and thread, separate planners run in parallel.
    """

    def __init__(self, preset=None, **params):
        preset = preset_name(preset, "ImprovedDWA")
        p = _core.DWAParams.preset(preset)
        _fill(p, DWA_PARAM_NAMES, params, "ImprovedDWA")
        self.preset = preset
        self._core = _core.ImprovedDWA(p)

    @property
    def params(self):
        """A copy of the current DWAParams."""
        return self._core.params

    def set_params(self, **params):
        """Changes some parameters (state is reset)."""
        p = self._core.params
        _fill(p, DWA_PARAM_NAMES, params, "ImprovedDWA.set_params")
        self._core.set_params(p)

    def reset(self):
        """Clears hysteresis, progress (escape), rotation and sub-goal state."""
        self._core.reset()

    def compute(self, local_costmap, pose, velocity=(0.0, 0.0), global_path=None, obstacles=()):
        """One control cycle; returns a DWAResult (.v .w .mode .trajectory .scores ...).

        Bad values inside valid containers (NaN pose, empty path, robot in collision) give a
        zero command with mode "no_valid_command" and a ``.reason``; malformed arguments
        (wrong dtype or shape) raise ValueError.
        """
        costs, resolution, origin = _grid_of(local_costmap)
        pose = _pose3(pose, "pose")
        try:
            v, w = (float(x) for x in velocity)
        except (TypeError, ValueError):
            raise ValueError(f"velocity must be two numbers (v, w), got {velocity!r}") from None
        return self._core.compute(costs, resolution, origin, pose, (v, w), global_path,
                                  list(obstacles) if obstacles is not None else [])

    def lateral_threat(self, pose, v, obstacle):
        """Eq. 10 lateral threat T [1/s] of one obstacle."""
        return self._core.lateral_threat(_pose3(pose, "pose"), float(v), obstacle)

    def escape_velocity(self, remaining_path):
        """Escape velocity [m/s] of the window expansion for a remaining path length [m]."""
        return self._core.escape_velocity(float(remaining_path))


def beam_poses(first, last, n: int) -> np.ndarray:
    """(n, 3) laser poses of one scan's beams: from the first beam's pose (at the scan's stamp)
    to the last beam's (at stamp + (n - 1) * time_increment), x and y linearly, the yaw along the
    shorter arc (laser_geometry's high-fidelity projection). For ``ObstacleTracker.update`` and
    the costmaps' ``update_scan``: a laser turning with the robot then puts every return where
    it was taken."""
    return _core.beam_poses(_pose3(first, "first"), _pose3(last, "last"), int(n))


class ObstacleTracker:
    """Laser scans -> constant-velocity obstacle tracks (``Obstacle`` objects, map frame).

    ``preset`` is the local planner's (``"traditional"``: the tracker the paper's baseline was
    measured with, without the restart of a track that left its gate); keyword arguments are
    ObstacleTrackerParams fields (``TRACKER_PARAM_NAMES``) on top of it.
    Thread-safe like ImprovedDWA (one lock per tracker; separate trackers run in parallel).
    """

    def __init__(self, preset=None, **params):
        p = _fill(_core.ObstacleTrackerParams.preset(preset_name(preset, "ObstacleTracker")), TRACKER_PARAM_NAMES, params, "ObstacleTracker")
        err = p.validate()
        if err:
            raise ValueError(f"invalid ObstacleTracker parameters: {err}")
        self._core = _core.ObstacleTracker(p)
        self.last_result = None

    @property
    def params(self):
        return self._core.params

    def reset(self):
        """Forgets every track."""
        self._core.reset()

    def update(self, ranges, angle_min, angle_increment, sensor_pose, stamp, static_costmap=None):
        """One scan; returns the confirmed tracks (list of Obstacle with id, age, covariance).

        ``sensor_pose``: the laser's pose in the map frame, (x, y, yaw), or one per beam, an
        (N, 3) array for the N ranges (the scan projected at each beam's time: a laser turning
        with the robot then puts every return where it was, see ``beam_poses``).
        ``static_costmap`` (an orchard_plugins.Costmap or None) removes returns on mapped
        obstacles; its distance field is cached by content. ``self.last_result`` holds the
        status, reason and counts of this update (a NaN pose or an old stamp leaves the tracks
        unchanged and says so there).
        """
        if static_costmap is None:
            costs, resolution, origin = None, 0.05, (0.0, 0.0)
        else:
            costs, resolution, origin = _grid_of(static_costmap)
        # beam poses go to the core as they are (it checks their shape against the ranges)
        pose = sensor_pose if np.ndim(sensor_pose) == 2 else _pose3(sensor_pose, "sensor_pose")
        result = self._core.update(ranges, float(angle_min), float(angle_increment), pose,
                                   float(stamp), costs, resolution, origin)
        self.last_result = result
        return list(result.tracks)
