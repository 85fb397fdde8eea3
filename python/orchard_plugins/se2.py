"""Planar rigid transforms (SE(2)): poses and transforms as (x, y, yaw) [m, m, rad], yaw about z.

The one home of the project's planar pose math: angle wrapping, yaw <-> quaternion, composing,
inverting and applying transforms. Numpy only, no ROS; the ROS nodes, the bag tools, the
simulator and the bag analysis all use these.
"""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

__all__ = ["wrap_angle", "quaternion_from_yaw", "yaw_from_quaternion",
           "yaw_from_quaternion_any_norm", "compose", "invert", "apply", "relative",
           "compose_inverse"]


def wrap_angle(a: float) -> float:
    """Angle ``a`` [rad] wrapped to [-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


def quaternion_from_yaw(yaw: float) -> Tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation by ``yaw`` [rad] about z."""
    half = 0.5 * float(yaw)
    return 0.0, 0.0, math.sin(half), math.cos(half)


def yaw_from_quaternion(x, y, z, w):
    """Yaw [rad] of quaternion(s) (scalars or numpy arrays), the z-y-x Euler convention."""
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def yaw_from_quaternion_any_norm(x: float, y: float, z: float, w: float) -> float:
    """Yaw [rad] of one quaternion of any norm (scaling it does not change the yaw), the z-y-x
    Euler convention: for quaternions a user types (a goal with z = w = 1), where
    :func:`yaw_from_quaternion` assumes a unit one."""
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


# --------------------------------------------------------------------------- arrays (..., 3)
def compose(a, b):
    """a * b for arrays of planar transforms (..., 3) = (x, y, yaw) (b expressed in a's frame;
    the yaw is not wrapped)."""
    ax, ay, ath = a[..., 0], a[..., 1], a[..., 2]
    c, s = np.cos(ath), np.sin(ath)
    return np.stack([ax + c * b[..., 0] - s * b[..., 1],
                     ay + s * b[..., 0] + c * b[..., 1],
                     ath + b[..., 2]], axis=-1)


def invert(a):
    """Inverse of planar transforms (..., 3)."""
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    x, y = a[..., 0], a[..., 1]
    return np.stack([-(c * x + s * y), s * x - c * y, -a[..., 2]], axis=-1)


def apply(a, xy):
    """Transforms points (..., 2) by planar transforms a (..., 3)."""
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack([a[..., 0] + c * xy[..., 0] - s * xy[..., 1],
                     a[..., 1] + s * xy[..., 0] + c * xy[..., 1]], axis=-1)


def relative(a, b) -> np.ndarray:
    """Poses b (N, 3) expressed in the frame of one pose a (3,): a^-1 * b (the yaw is not
    wrapped)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[:, 0] - a[0], b[:, 1] - a[1]
    return np.stack([c * dx + s * dy, -s * dx + c * dy, b[:, 2] - a[2]], axis=1)


# --------------------------------------------------------------------------- one pose
def compose_inverse(a, b) -> Tuple[float, float, float]:
    """a * b^-1 for two poses (x, y, yaw), the yaw wrapped: the transform T with T * b = a (e.g.
    map -> odom from the estimated pose a and the odometry pose b)."""
    yaw = a[2] - b[2]
    c, s = math.cos(yaw), math.sin(yaw)
    x = a[0] - (c * b[0] - s * b[1])
    y = a[1] - (s * b[0] + c * b[1])
    return x, y, wrap_angle(yaw)
