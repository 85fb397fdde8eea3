"""Improved A* global planner (paper eq. 5-7): Python front end of the C++ core.

``Costmap`` holds a costmap_2d-style uint8 grid, ``ImprovedAStar`` plans on it, and a failed
plan raises ``PlanningError`` whose ``.status`` names the cause (e.g. ``"goal_occupied"``).
"""
import math
import threading

import numpy as np

from . import _core
from ._params import preset_name, set_param

__all__ = [
    "Costmap",
    "ImprovedAStar",
    "PlanningError",
    "PlanResult",
    "InflationParams",
    "DistanceField",
    "AStarParams",
    "PARAM_NAMES",
    "ASTAR_PARAM_NAMES",
]

InflationParams = _core.InflationParams
DistanceField = _core.DistanceField
AStarParams = _core.AStarParams

#: Every ImprovedAStar parameter name (the C++ AStarParams fields, also the ROS parameters).
PARAM_NAMES = tuple(n for n in dir(_core.AStarParams()) if not n.startswith("_")
                    and not callable(getattr(_core.AStarParams(), n)))
ASTAR_PARAM_NAMES = PARAM_NAMES  # beside DWA_PARAM_NAMES in the package namespace


class PlanningError(RuntimeError):
    """A plan failed; ``.status`` is the readable cause ("no_path", "goal_occupied", ...)."""

    def __init__(self, status, message, result=None):
        super().__init__(f"{status}: {message}")
        self.status = status
        self.message = message
        self.result = result


class Costmap:
    """A uint8 cost grid (rows = y, cols = x; cell (0, 0) at `origin`, as costmap_2d).

    Codes: 0 free, 1..252 cost, 253 inscribed, 254 lethal, 255 unknown. The array is kept as
    given (no copy); it must be 2-D, uint8 and C-contiguous.
    """

    def __init__(self, costs, resolution=0.05, origin=(0.0, 0.0)):
        if not isinstance(costs, np.ndarray):
            raise ValueError(f"costs must be a numpy array, got {type(costs).__name__}")
        if costs.dtype != np.uint8:
            raise ValueError(f"costs must have dtype uint8, got {costs.dtype}")
        if costs.ndim != 2:
            raise ValueError(f"costs must be 2-D (rows = y, cols = x), got shape {costs.shape}")
        if not costs.flags.c_contiguous:
            raise ValueError("costs must be C-contiguous (use numpy.ascontiguousarray)")
        try:
            resolution = float(resolution)
        except (TypeError, ValueError):
            raise ValueError(f"resolution must be a number, got {resolution!r}") from None
        if not (math.isfinite(resolution) and resolution > 0):
            raise ValueError(f"resolution must be finite and > 0, got {resolution!r}")
        try:
            ox, oy = (float(v) for v in origin)
        except (TypeError, ValueError):
            raise ValueError(f"origin must be two numbers, got {origin!r}") from None
        if not (math.isfinite(ox) and math.isfinite(oy)):
            raise ValueError(f"origin must be finite, got {origin!r}")
        self.costs = costs
        self.resolution = resolution
        self.origin = (ox, oy)
        self._df = None
        self._df_lock = threading.Lock()  # the field is created once, even by racing threads

    @property
    def width(self):
        """Cells along x."""
        return self.costs.shape[1]

    @property
    def height(self):
        """Cells along y."""
        return self.costs.shape[0]

    @property
    def size_m(self):
        """(width, height) [m]."""
        return self.width * self.resolution, self.height * self.resolution

    def world_to_cell(self, x, y):
        """(cx, cy) integer cell of world point (x, y) (floor, like costmap_2d::worldToMap);
        raises ValueError outside the map or for non-finite input."""
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"point ({x}, {y}) is not finite")
        cx = math.floor((x - self.origin[0]) / self.resolution)
        cy = math.floor((y - self.origin[1]) / self.resolution)
        if not (0 <= cx < self.width and 0 <= cy < self.height):
            raise ValueError(f"point ({x}, {y}) is outside the map")
        return cx, cy

    def cell_to_world(self, cx, cy):
        """World (x, y) of the centre of cell (cx, cy)."""
        return (self.origin[0] + (cx + 0.5) * self.resolution,
                self.origin[1] + (cy + 0.5) * self.resolution)

    def distance_field(self, obstacle_threshold=254):
        """The exact distance field [m] of this map (a cached ``_core.DistanceField``: recomputed
        only when the array's contents change). Its ``.data`` is a (rows, cols) float32 view.

        Thread-safe: threads calling this at once share one field, computed once (the core
        serialises updates of one field; the later callers find it cached)."""
        with self._df_lock:
            if self._df is None:
                self._df = _core.DistanceField()
            df = self._df
        df.update(self.costs, self.resolution, self.origin, obstacle_threshold)
        return df

    def __getstate__(self):  # pickle / deepcopy: the cached field and its lock stay behind
        state = dict(self.__dict__)
        state["_df"] = state["_df_lock"] = None
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._df_lock = threading.Lock()

    def inflated(self, params=None, **kwargs):
        """A new Costmap inflated like costmap_2d's inflation layer. `params` is an
        InflationParams, or give its fields by name (inscribed_radius, inflation_radius,
        cost_scaling_factor)."""
        if params is None:
            params = _core.InflationParams()
        elif kwargs:
            raise TypeError("give either an InflationParams or keyword fields, not both")
        for k, v in kwargs.items():
            if not hasattr(params, k) or k.startswith("_") or k == "validate":
                raise TypeError(f"unknown inflation parameter {k!r}")
            setattr(params, k, v)
        err = params.validate()
        if err:
            raise ValueError(f"invalid inflation parameters: {err}")
        out = _core.inflate_costs(self.costs, self.resolution, self.origin, params,
                                  self.distance_field())
        return Costmap(out, self.resolution, self.origin)

    def __repr__(self):
        return (f"Costmap({self.width}x{self.height} cells, resolution={self.resolution}, "
                f"origin={self.origin})")


class PlanResult:
    """A successful plan: ``poses`` (N, 3) float64 x, y, yaw; ``length`` [m];
    ``min_clearance`` [m]; ``expansions``; timings ``compute_ms``, ``distance_field_ms``,
    ``search_ms``, ``smooth_ms``; ``status`` ("ok"); ``raw`` the core result."""

    def __init__(self, raw):
        self.raw = raw
        self.poses = raw.poses
        self.status = raw.status.name
        self.message = raw.message
        self.length = raw.length
        self.min_clearance = raw.min_clearance
        self.expansions = raw.expansions
        self.compute_ms = raw.compute_ms
        self.distance_field_ms = raw.distance_field_ms
        self.search_ms = raw.search_ms
        self.smooth_ms = raw.smooth_ms
        self.goal_adjusted = raw.goal_adjusted
        self.distance_field_cached = raw.distance_field_cached

    def __repr__(self):
        return (f"PlanResult(status={self.status!r}, poses={len(self.poses)}, "
                f"length={self.length:.3f}, min_clearance={self.min_clearance:.3f}, "
                f"expansions={self.expansions}, compute_ms={self.compute_ms:.3f})")


def _pose3(value, what):
    try:
        vals = [float(v) for v in value]
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be (x, y) or (x, y, yaw) numbers, got {value!r}") from None
    if len(vals) == 2:
        vals.append(0.0)
    if len(vals) != 3:
        raise ValueError(f"{what} must be (x, y) or (x, y, yaw), got {len(vals)} values")
    return tuple(vals)


class ImprovedAStar:
    """Improved A* (eq. 5-6) with eq. 7 smoothing.

    ``ImprovedAStar(preset=None, **params)``: start from the C++ defaults or a preset
    ("improved", "traditional": the paper's baseline, l3 = 0 and no smoothing), then set every
    given parameter by name (see PARAM_NAMES; an unknown name raises TypeError). ``heuristic``
    takes "octile", "euclidean" or "zero".

    Thread-safe: plan() releases the GIL, and concurrent calls on one planner run one after the
    other (a per-planner lock); separate planners run in parallel, so use one per thread.
    """

    def __init__(self, preset=None, **params):
        p = _core.AStarParams.preset(preset_name(preset, "ImprovedAStar"))
        for name, value in params.items():
            if name not in PARAM_NAMES:
                raise TypeError(f"ImprovedAStar got an unknown parameter {name!r}")
            if name == "heuristic" and isinstance(value, str):
                try:
                    value = _core.Heuristic.__members__[value]
                except KeyError:
                    raise ValueError(f"heuristic must be one of {sorted(_core.Heuristic.__members__)}, "
                                     f"got {value!r}") from None
            set_param(p, name, value, "ImprovedAStar")
        err = p.validate()
        if err:
            raise ValueError(f"invalid ImprovedAStar parameters: {err}")
        self._planner = _core.ImprovedAStar(p)

    @property
    def params(self):
        """A copy of the C++ AStarParams in use."""
        return self._planner.params

    def plan(self, costmap, start, goal):
        """Plan from start (x, y[, yaw]) to goal (x, y[, yaw]) on `costmap`; returns a PlanResult
        or raises PlanningError (``.status`` names the cause)."""
        if not isinstance(costmap, Costmap):
            raise TypeError(f"costmap must be a Costmap, got {type(costmap).__name__}")
        s = _pose3(start, "start")
        g = _pose3(goal, "goal")
        raw = self._planner.plan(costmap.costs, costmap.resolution, costmap.origin, s, g)
        if raw.status != _core.PlanStatus.ok:
            raise PlanningError(raw.status.name, raw.message, raw)
        return PlanResult(raw)

    def check_path(self, costmap, path, pose, distance: float, skip: float = 0.0):
        """Would this planner still make ``path`` (N, 3) on ``costmap``? The ``distance`` m of it
        that start ``skip`` m after the pose nearest to ``pose`` (x, y[, yaw]) must keep
        ``inscribed_radius`` (less half a cell) from every lethal cell; returns the core's
        PathCheckResult (``.blocked``, ``.blocked_s``, ``.min_clearance``)."""
        if not isinstance(costmap, Costmap):
            raise TypeError(f"costmap must be a Costmap, got {type(costmap).__name__}")
        p = _pose3(tuple(pose)[:2] + (0.0,), "pose")
        arr = np.ascontiguousarray(np.asarray(path, dtype=float).reshape(-1, 3))
        return self._planner.check_path(costmap.costs, costmap.resolution, costmap.origin, arr, p[0], p[1],
                                        float(skip), float(distance))

    @property
    def distance_field(self):
        """The planner's cached DistanceField (of the last map planned on)."""
        return self._planner.distance_field

    @property
    def memory_bytes(self):
        """Bytes held by the planner's own buffers (distance field, g, state, heap)."""
        return self._planner.memory_bytes

    @property
    def core(self):
        """The underlying ``_core.ImprovedAStar``."""
        return self._planner
