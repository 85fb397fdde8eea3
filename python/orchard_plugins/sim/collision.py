"""Footprint collision checks: the robot rectangle against every trunk, object and obstacle.

Used by the closed loop at every physics step (batched per control cycle) and available to
anything else that steps the simulated world (e.g. a ROS simulator node).
"""
from __future__ import annotations

import numpy as np

from .geometry import rect_box_clearance, rect_disc_clearance

__all__ = ["step_clearances", "world_clearances"]


def step_clearances(poses, times, trunks, obj_discs, obj_ids, boxes, box_ids, obstacles, hl, hw):
    """Footprint clearances [m] at each physics step: to the nearest trunk (S,), to the nearest
    other object (S,) and that object's id per step. Exact rectangle-disc / rectangle-box."""
    S = poses.shape[0]
    x, y, yaw = poses[:, 0:1], poses[:, 1:2], poses[:, 2:3]
    ct = np.full(S, np.inf)
    if trunks.shape[0]:
        cx, cy = poses[S // 2, 0], poses[S // 2, 1]
        near = trunks[np.hypot(trunks[:, 0] - cx, trunks[:, 1] - cy) < 2.0 + trunks[:, 2]]
        if near.shape[0]:
            ct = rect_disc_clearance(x, y, yaw, hl, hw, near[None, :, 0], near[None, :, 1],
                                     near[None, :, 2]).min(axis=1)
    cols, ids = [], []
    if obj_discs.shape[0]:
        cols.append(rect_disc_clearance(x, y, yaw, hl, hw, obj_discs[None, :, 0], obj_discs[None, :, 1],
                                        obj_discs[None, :, 2]))
        ids += list(obj_ids)
    if boxes.shape[0]:
        cols.append(np.array([rect_box_clearance(p[0], p[1], p[2], hl, hw, boxes) for p in poses]))
        ids += list(box_ids)
    for o in obstacles:
        if o.is_box:
            c = np.array([rect_box_clearance(p[0], p[1], p[2], hl, hw, o.geometry(ti)[None, :])[0]
                          for p, ti in zip(poses, times)])
        else:
            q = o.position(times)
            c = rect_disc_clearance(poses[:, 0], poses[:, 1], poses[:, 2], hl, hw, q[:, 0], q[:, 1], o.radius)
        cols.append(c.reshape(S, 1))
        ids.append(o.name)
    if not cols:
        return ct, np.full(S, np.inf), [""] * S
    allc = np.concatenate(cols, axis=1)
    j = allc.argmin(axis=1)
    return ct, allc[np.arange(S), j], [ids[i] for i in j]


def world_clearances(world, obstacles, poses, times, half_length: float, half_width: float):
    """:func:`step_clearances` for an OrchardWorld (its trunks, disc and box objects) and
    MovingObstacles: poses (S, 3) [m, rad] of the robot at times (S,) [s]. Returns (trunk
    clearance (S,), other clearance (S,), id of the nearest other object per step)."""
    discs, ids = world.discs()
    n = len(world.trunks)
    boxes, box_ids = world.boxes()
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    times = np.asarray(times, dtype=float).reshape(-1)
    return step_clearances(poses, times, world.trunks, discs[n:], ids[n:], boxes, box_ids, obstacles,
                           half_length, half_width)
