"""Footprint collision checks: the robot rectangle against every trunk, object and obstacle.

Used by the closed loop at every physics step (batched per control cycle) and available to
anything else that steps the simulated world (e.g. a ROS simulator node).
"""
from __future__ import annotations

import numpy as np

from .geometry import rect_box_pair_clearance, rect_disc_clearance

__all__ = ["step_clearances", "world_clearances"]


def _rects(poses, hl, hw):
    """(S, 5) robot rectangles of poses (S, 3)."""
    return np.column_stack([poses[:, 0], poses[:, 1], np.full(len(poses), hl),
                            np.full(len(poses), hw), poses[:, 2]])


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
        M = boxes.shape[0]
        cols.append(rect_box_pair_clearance(np.repeat(_rects(poses, hl, hw), M, axis=0),
                                            np.tile(boxes, (S, 1))).reshape(S, M))
        ids += list(box_ids)
    for o in obstacles:
        if o.is_box:
            q = o.position(times)
            g = np.column_stack([q, np.full(S, o.half_length), np.full(S, o.half_width),
                                 np.full(S, o.heading(0.0))])
            c = rect_box_pair_clearance(_rects(poses, hl, hw), g)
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
