"""The trajectory of a run for the figures: which series it is (the pose topic, else odometry),
resampled at a fixed rate with its gaps marked, and moved into another frame through /tf."""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..se2 import compose
from .run import RunData, Series

__all__ = ["trajectory", "resample_pose", "trajectory_in"]


def trajectory(run: RunData) -> Optional[Series]:
    return run.pose if run.pose is not None and len(run.pose) else run.odom


def resample_pose(s: Series, rate: float, gap: float):
    """Trajectory at ``rate`` [Hz]: times, (N, 3) poses, valid mask (False inside gaps)."""
    if len(s) < 2:
        return s.t.copy(), np.column_stack([s["x"], s["y"], s["yaw"]]), np.ones(len(s), bool)
    tg = np.arange(s.t[0], s.t[-1] + 1e-9, 1.0 / rate)
    yaw = np.unwrap(s["yaw"])
    pose = np.column_stack([np.interp(tg, s.t, s["x"]), np.interp(tg, s.t, s["y"]),
                            np.interp(tg, s.t, yaw)])
    i = np.clip(np.searchsorted(s.t, tg), 1, len(s) - 1)
    valid = (s.t[i] - s.t[i - 1]) <= gap
    return tg, pose, valid


def trajectory_in(frame: str, run: RunData, tg: np.ndarray, pose: np.ndarray,
                  traj_frame: str):
    """(poses in ``frame``, valid mask, reason-if-None)."""
    if traj_frame == frame:
        return pose, np.ones(len(tg), bool), None
    tr, ok = run.tf.lookup(frame, traj_frame, tg)
    if tr is None:
        frames = sorted(run.tf.frames)
        have = ", ".join(f"{a}->{b}" for a, b in run.tf.edges()) or "none"
        return None, ok, (f"plan frame '{frame}' differs from trajectory frame '{traj_frame}' "
                          f"and /tf has no transform between them (tf edges: {have})"
                          + ("" if frames else "; record /tf or pass --pose-topic /amcl_pose"))
    if not ok.any():
        return None, ok, (f"the {frame} <- {traj_frame} transform in /tf does not cover the "
                          f"trajectory's time span")
    return compose(tr, pose), ok, None
