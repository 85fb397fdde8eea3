"""ROS 1 bag of a recorded episode, written with orchard_plugins.bagio (rosbags underneath).

Topics: /odom (nav_msgs/Odometry, odom -> base_link), /scan (sensor_msgs/LaserScan, laser),
/cmd_vel (geometry_msgs/Twist), /tf (map -> odom from the localisation estimate, odom ->
base_link from the wheel odometry), /tf_static (base_link -> laser), the global plans on
/move_base/<plan_name>/plan, the local plan on /move_base/ImprovedDWAPlanner/local_plan, the
tracked obstacles on /move_base/ImprovedDWAPlanner/tracked_obstacles (MarkerArray), the true
obstacles on /sim/obstacles and the trunks (latched, once) on /sim/trunks.
"""
from __future__ import annotations

import numpy as np

from ..se2 import compose_inverse

__all__ = ["write_episode_bag"]


def write_episode_bag(log, path: str, plan_name: str = "ImprovedAStarPlanner",
                      local_name: str = "ImprovedDWAPlanner") -> str:
    """Writes ``log`` (an EpisodeLog from ``run_episode(..., record=True)``) to ``path``."""
    from ..bagio import BagWriter
    if log.scans is None or log.odom_pose is None:
        raise ValueError("write_bag needs an episode run with record=True")
    ok = np.isfinite(log.odom_pose).all(axis=1) & np.isfinite(log.pose_est).all(axis=1)
    with BagWriter(path, overwrite=True) as bag:
        mx, my, myaw = log.laser_mount
        bag.tf_static(0.0, [("base_link", "laser", mx, my, myaw)])
        if log.trunks is not None and len(log.trunks):
            bag.markers(0.0, "/sim/trunks", log.trunks, ns="trunks", color=(0.4, 0.25, 0.1, 1.0))
        for k in np.where(ok)[0]:
            t = float(log.t[k])
            od, est = log.odom_pose[k], log.pose_est[k]
            v, w = log.odom_twist[k]
            bag.odom(t, od[0], od[1], od[2], float(np.nan_to_num(v)), float(np.nan_to_num(w)))
            bag.tf(t, [("map", "odom", *compose_inverse(est, od)), ("odom", "base_link", od[0], od[1], od[2])])
            cv, cw = log.cmd[k]
            if np.isfinite(cv) and np.isfinite(cw):
                bag.cmd_vel(t, float(cv), float(cw))
            if log.obstacle_xy.shape[1]:
                xy = log.obstacle_xy[k]
                bag.markers(t, "/sim/obstacles", np.column_stack([xy, log.obstacle_radii]), ns="true_obstacles",
                            color=(0.8, 0.1, 0.1, 0.6))
        info = log.scan_info
        for stamp, ranges in log.scans:
            bag.scan(float(stamp), info["angle_min"], info["angle_increment"], ranges, info["range_min"],
                     info["range_max"], scan_time=info["scan_time"], time_increment=info["time_increment"])
        for t, plan in log.global_plans:
            bag.path(float(t), f"/move_base/{plan_name}/plan", plan)
        for t, traj in log.local_plans:
            traj = np.asarray(traj, dtype=float)
            if traj.ndim == 2 and traj.shape[1] >= 2 and np.isfinite(traj[:, :3]).all():
                bag.path(float(t), f"/move_base/{local_name}/local_plan", traj[:, :3])
        for t, tr in (log.tracks or []):
            bag.markers(float(t), f"/move_base/{local_name}/tracked_obstacles",
                        np.asarray(tr, dtype=float).reshape(-1, 5)[:, [0, 1, 4]])
    return path
