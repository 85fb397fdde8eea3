"""Run figures shared by the bag analysis and the simulator benchmark (docs/benchmark_definition.md definitions).

Numpy on top of the core: the point-to-path projection is the core's (``_core.GlobalPath``);
none needs ROS. Units: m, rad, s.
"""
from __future__ import annotations

from typing import Tuple

import numpy as np

from .. import _core

__all__ = [
    "count_oscillations",
    "lateral_errors",
    "project_to_path",
    "path_length",
    "cumulative_distance",
]


def count_oscillations(w_cmd, threshold: float = 0.05) -> int:
    """Oscillations of a commanded angular velocity series (docs/benchmark_definition.md).

    One oscillation is a sign change of ``w_cmd`` between two consecutive peaks of
    ``|w_cmd| > threshold`` [rad/s]: samples at or below the threshold are ignored, and what is
    left is counted for sign changes. A steady turn, one swerve and return to zero, or noise
    below the threshold count 0; left-right-left counts 2. NaN samples are ignored.

    Args:
        w_cmd: 1-D sequence of commanded angular velocities [rad/s], in time order.
        threshold: dead band [rad/s], >= 0.
    """
    w = np.asarray(w_cmd, dtype=np.float64).reshape(-1)
    if not np.isfinite(threshold) or threshold < 0:
        raise ValueError(f"threshold must be a finite number >= 0, got {threshold!r}")
    sig = np.sign(w[np.abs(w) > threshold])   # NaN compares False: dropped
    if sig.size < 2:
        return 0
    return int(np.count_nonzero(sig[1:] != sig[:-1]))


def _as_points(a, name: str) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] < 2:
        raise ValueError(f"{name} must be an (N, 2) array (extra columns are ignored), "
                         f"got shape {arr.shape}")
    arr = arr[:, :2]
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    return arr


def cumulative_distance(points) -> np.ndarray:
    """Arc length [m] at each point of an (N, 2) polyline, starting at 0."""
    p = np.asarray(points, dtype=np.float64)[:, :2]
    if len(p) == 0:
        return np.zeros(0)
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])


def path_length(path) -> float:
    """Length [m] of an (N, 2) polyline."""
    c = cumulative_distance(path)
    return float(c[-1]) if c.size else 0.0


def project_to_path(points, path) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distance of each point to a polyline, with the side and the arc length of the closest
    point, by the core's path projection (``_core.GlobalPath.project``, the one the local
    planner's re-plan trigger uses): an exact search over every segment.

    Args:
        points: (N, 2) query points [m] (extra columns ignored).
        path: (M, 2) or (M, 3) polyline [m] (x, y[, yaw]), M >= 1; for a one-pose path the side
            is taken from its yaw.

    Returns:
        (distance [m] (N,), signed distance [m] (N,) positive left of the path direction,
        arc length [m] along the path of the closest point (N,)).
    """
    pts = _as_points(points, "points")
    arr = np.asarray(path, dtype=np.float64)
    p = _as_points(arr, "path")
    if len(p) == 0:
        raise ValueError("path is empty")
    n = len(pts)
    out = np.empty((n, 3))
    if n == 0:
        return out[:, 0], out[:, 1], out[:, 2]
    yaw = arr[:, 2] if arr.shape[1] >= 3 and np.all(np.isfinite(arr[:, 2])) else np.zeros(len(p))
    project = _core.GlobalPath(np.column_stack([p, yaw])).project
    for i, (x, y) in enumerate(pts.tolist()):
        r = project(x, y)
        out[i] = (r.distance, r.lateral_error, r.s)
    return out[:, 0], out[:, 1], out[:, 2]


def lateral_errors(points_nx2, path_nx2, *, signed: bool = False) -> np.ndarray:
    """Distance [m] of each point to the polyline ``path_nx2`` (exact; see
    :func:`project_to_path`). With ``signed=True`` positive is left of the path direction."""
    dist, sgn, _ = project_to_path(points_nx2, path_nx2)
    return sgn if signed else dist
