"""The independent safety layer between the local planner's command and the wheels (cmd_vel).

A thin front end over the C++ core (``orchard_plugins._core.SafetyLayer``): it works on the
raw laser scan alone (no costmap, no tracker), with a stop zone (``stop_margin`` around the
footprint) and a slow-down zone (``slow_margin``), judged on where the command takes the
footprint within ``horizon`` seconds plus the braking distance. Whatever the planner asks, the
command let through keeps the stop zone; a point already inside it may not come closer, so the
robot can still back away and turn away.

    layer = SafetyLayer(footprint=[[0.3, 0.25], [0.3, -0.25], [-0.3, -0.25], [-0.3, 0.25]],
                        stop_margin=0.05)
    layer.set_scan(ranges, angle_min, angle_increment, range_min, range_max,
                   mount=(0.1, 0.0, 0.0), stamp=t_scan)        # the laser in base_link
    r = layer.filter(v, w, velocity=(v_odom, w_odom), now=t)
    r.v, r.w, r.state ('clear' | 'slow' | 'stop'), r.reason, r.nearest, r.fraction
"""
import math

import numpy as np

from . import _core
from ._params import set_param

__all__ = ["SafetyLayer", "SafetyLayerParams", "SafetyResult", "SAFETY_PARAM_NAMES", "SAFETY_STATES",
           "parse_footprint", "make_footprint"]

SafetyLayerParams = _core.SafetyLayerParams
SafetyResult = _core.SafetyResult

#: Every SafetyLayer parameter (the C++ SafetyLayerParams fields; also the ROS parameter names).
SAFETY_PARAM_NAMES = tuple(n for n in dir(_core.SafetyLayerParams())
                           if not n.startswith("_") and not callable(getattr(_core.SafetyLayerParams(), n)))
#: The states a filtered command can have.
SAFETY_STATES = ("clear", "slow", "stop")


def parse_footprint(value):
    """A costmap_2d ``footprint`` parameter as a list of (x, y) [m]: the string form
    ("[[0.3, 0.25], [0.3, -0.25], ...]") or a list of pairs. Raises a one-line ValueError."""
    if isinstance(value, str):
        import yaml
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError:
            raise ValueError(f"footprint must be a list of [x, y] points, got {value!r}") from None
    try:
        pts = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"footprint must be a list of [x, y] points, got {value!r}") from None
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 3 or not np.isfinite(pts).all():
        raise ValueError(f"footprint must be >= 3 finite [x, y] points, got {value!r}")
    return [(float(x), float(y)) for x, y in pts]


def make_footprint(footprint=None, robot_radius=0.0):
    """A ``_core.Footprint`` from a Footprint, a polygon (either form of :func:`parse_footprint`),
    a robot radius > 0 (when ``footprint`` is None or empty), or the default 0.60 x 0.50 m
    rectangle."""
    if isinstance(footprint, _core.Footprint):
        return footprint
    empty = footprint is None or (isinstance(footprint, str) and footprint.strip() in ("", "[]")) \
        or (not isinstance(footprint, str) and len(footprint) == 0)
    if empty:
        r = float(robot_radius or 0.0)
        if not (math.isfinite(r) and r >= 0):
            raise ValueError(f"robot_radius must be a finite number >= 0, got {robot_radius!r}")
        return _core.Footprint(radius=r) if r > 0 else _core.Footprint()
    return _core.Footprint(polygon=parse_footprint(footprint))


class SafetyLayer:
    """Stop and slow-down zones around the footprint on the raw scan (``_core.SafetyLayer``).

    Args:
        footprint: a ``_core.Footprint``, a costmap_2d footprint polygon, or None (the default
            0.60 x 0.50 m rectangle, or a circle of ``robot_radius``).
        robot_radius: [m] a circular robot (only without a polygon).
        **params: any SafetyLayerParams field by name (see :data:`SAFETY_PARAM_NAMES`).
    """

    def __init__(self, footprint=None, robot_radius=0.0, **params):
        p = _core.SafetyLayerParams()
        for key, value in params.items():
            if key not in SAFETY_PARAM_NAMES:
                raise TypeError(f"SafetyLayer() got an unexpected keyword argument '{key}'")
            set_param(p, key, value, "SafetyLayer")
        err = p.validate()
        if err:
            raise ValueError(f"SafetyLayer: {err}")
        self._layer = _core.SafetyLayer(p, make_footprint(footprint, robot_radius))

    @property
    def params(self):
        return self._layer.params

    @property
    def point_count(self) -> int:
        """Points of the current scan (valid returns)."""
        return self._layer.point_count

    def set_scan(self, ranges, angle_min, angle_increment, range_min, range_max, mount=(0.0, 0.0, 0.0),
                 stamp=0.0) -> str:
        """Takes a scan in its laser frame (sensor_msgs/LaserScan's fields; ``mount``: the laser
        in base_link, (x, y, yaw) or one pose per beam as an (N, 3) array) taken at ``stamp``
        [s]. Returns "" or why it is unusable; an unusable scan (empty, NaN, malformed) makes
        every command a stop until a usable one comes, never an exception."""
        try:
            r = np.asarray(ranges, dtype=float).reshape(-1)
            m = np.asarray(mount, dtype=float)
            args = [float(angle_min), float(angle_increment), float(range_min), float(range_max)]
            stamp = float(stamp)
        except (TypeError, ValueError):
            return self.invalidate("scan invalid: not numbers")
        if not (m.shape == (3,) or (m.ndim == 2 and m.shape == (r.size, 3))):
            return self.invalidate("scan invalid: one laser mount, or one per beam")
        mount = tuple(m) if m.shape == (3,) else m
        return self._layer.set_scan(r, *args, mount, stamp)

    def set_points(self, xs, ys, stamp=0.0):
        """Points (x, y) already in base_link at ``stamp`` (tests, other sensors)."""
        self._layer.set_points(list(map(float, xs)), list(map(float, ys)), float(stamp))

    def clear_scan(self):
        self._layer.clear_scan()

    def invalidate(self, why: str) -> str:
        """Forgets the scan as unusable: every command is a stop with reason ``why``."""
        self._layer.invalidate(why)
        return why

    def filter(self, v, w, velocity=(0.0, 0.0), now=0.0):
        """The command to send at ``now`` [s] for the planner's (v, w) [m/s, rad/s], with the
        robot's current twist ``velocity`` (v0, w0). Non-numbers are a stop, not an error."""
        def number(x):
            try:
                return float(x)
            except (TypeError, ValueError):
                return math.nan
        try:
            v0, w0 = (number(x) for x in velocity)
        except (TypeError, ValueError):   # not a pair
            v0 = w0 = math.nan
        return self._layer.filter(number(v), number(w), (v0, w0), number(now))
