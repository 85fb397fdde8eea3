"""Footprint collision checks: the robot rectangle against every trunk, object and obstacle.

Used by the closed loop at every physics step (batched per control cycle) and available to
anything else that steps the simulated world (e.g. a ROS simulator node).

:func:`step_clearance_table` keeps the clearance to every object at every step, with the object's
category (``CATEGORIES``), because the safety figures (docs/benchmark_definition.md) hold each
kind of thing to its own floor: trunks, static objects the map does not have, and people, whom
the robot must keep its distance from only while it drives toward them (:func:`approach_speeds`).
The nearest-object reduction the contact check needs (:func:`step_clearances`) is taken from
the same table, so the figures cost one batch of distance computations per control cycle.
"""
from __future__ import annotations

import numpy as np

from dataclasses import dataclass
from typing import List

from .geometry import rect_box_pair_clearance, rect_disc_clearance

__all__ = ["CATEGORIES", "PERSON_KINDS", "ClearanceTable", "step_clearance_table", "step_clearances",
           "approach_speeds", "known_flags", "world_clearance_table", "world_clearances"]

#: What each column of a ClearanceTable is: "map" a static object the map has (known), "static"
#: one it does not have (an unknown world object or a parked obstacle), "person" a moving obstacle.
CATEGORIES = ("map", "static", "person")
#: Obstacle kinds that are people (they move, and may walk into a robot that stands still).
PERSON_KINDS = ("crosser", "walker", "stop_and_go")


@dataclass
class ClearanceTable:
    """Footprint clearances [m] of S physics steps: to the nearest trunk (S,) (inf when no trunk
    is within 2 m), and to every other object (S, M), with each column's id and category
    (:data:`CATEGORIES`), and every person's centre at each step (S, P, 2) for the columns
    ``person_cols``."""

    trunk: np.ndarray
    objects: np.ndarray
    ids: List[str]
    categories: List[str]
    person_xy: np.ndarray
    person_cols: np.ndarray

    def nearest(self):
        """(clearance to the nearest other object (S,), its id per step)."""
        S = self.trunk.shape[0]
        if self.objects.shape[1] == 0:
            return np.full(S, np.inf), [""] * S
        j = self.objects.argmin(axis=1)
        return self.objects[np.arange(S), j], [self.ids[i] for i in j]

    def least(self, category: str) -> np.ndarray:
        """(S,) clearance to the nearest object of ``category`` (inf when there is none)."""
        cols = [i for i, c in enumerate(self.categories) if c == category]
        if not cols:
            return np.full(self.trunk.shape[0], np.inf)
        return self.objects[:, cols].min(axis=1)

    @property
    def person(self) -> np.ndarray:
        """(S, P) clearance to each person."""
        return self.objects[:, self.person_cols]


def _rects(poses, hl, hw):
    """(S, 5) robot rectangles of poses (S, 3)."""
    return np.column_stack([poses[:, 0], poses[:, 1], np.full(len(poses), hl),
                            np.full(len(poses), hw), poses[:, 2]])


def step_clearance_table(poses, times, trunks, obj_discs, obj_ids, boxes, box_ids, obstacles, hl,
                         hw, obj_known=None, box_known=None) -> ClearanceTable:
    """Footprint clearances [m] at each physics step (poses (S, 3) at times (S,)) to the nearest
    trunk and to every other object: exact rectangle-disc / rectangle-box, vectorised over the
    steps. ``obj_known`` / ``box_known``: per disc / box object, whether the map has it (None:
    none has); obstacles of kind "parked" are static, the other kinds people."""
    S = poses.shape[0]
    x, y, yaw = poses[:, 0:1], poses[:, 1:2], poses[:, 2:3]
    ct = np.full(S, np.inf)
    if trunks.shape[0]:
        cx, cy = poses[S // 2, 0], poses[S // 2, 1]
        near = trunks[np.hypot(trunks[:, 0] - cx, trunks[:, 1] - cy) < 2.0 + trunks[:, 2]]
        if near.shape[0]:
            ct = rect_disc_clearance(x, y, yaw, hl, hw, near[None, :, 0], near[None, :, 1],
                                     near[None, :, 2]).min(axis=1)
    cols, ids, cats = [], [], []
    person_xy, person_cols = [], []
    if obj_discs.shape[0]:
        cols.append(rect_disc_clearance(x, y, yaw, hl, hw, obj_discs[None, :, 0], obj_discs[None, :, 1],
                                        obj_discs[None, :, 2]))
        ids += list(obj_ids)
        known = [False] * obj_discs.shape[0] if obj_known is None else list(obj_known)
        cats += ["map" if k else "static" for k in known]
    if boxes.shape[0]:
        M = boxes.shape[0]
        cols.append(rect_box_pair_clearance(np.repeat(_rects(poses, hl, hw), M, axis=0),
                                            np.tile(boxes, (S, 1))).reshape(S, M))
        ids += list(box_ids)
        known = [False] * M if box_known is None else list(box_known)
        cats += ["map" if k else "static" for k in known]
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
        if getattr(o, "kind", "crosser") in PERSON_KINDS:
            person_cols.append(len(cats))
            person_xy.append(q)
            cats.append("person")
        else:
            cats.append("static")
    allc = np.concatenate(cols, axis=1) if cols else np.zeros((S, 0))
    pxy = np.stack(person_xy, axis=1) if person_xy else np.zeros((S, 0, 2))
    return ClearanceTable(ct, allc, ids, cats, pxy, np.asarray(person_cols, dtype=int))


def step_clearances(poses, times, trunks, obj_discs, obj_ids, boxes, box_ids, obstacles, hl, hw):
    """Footprint clearances [m] at each physics step: to the nearest trunk (S,), to the nearest
    other object (S,) and that object's id per step. Exact rectangle-disc / rectangle-box."""
    table = step_clearance_table(poses, times, trunks, obj_discs, obj_ids, boxes, box_ids, obstacles,
                                 hl, hw)
    co, names = table.nearest()
    return table.trunk, co, names


def approach_speeds(poses, speeds, person_xy) -> np.ndarray:
    """(S, P) [m/s] the robot's speed toward each person: its true velocity (``speeds`` (S,)
    along the heading of ``poses`` (S, 3); negative when reversing) projected on the direction
    from the robot's centre to the person's centre (``person_xy`` (S, P, 2)). Positive while the
    robot closes in; a person who walks into a standing robot meets a speed of 0."""
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    pxy = np.asarray(person_xy, dtype=float).reshape(poses.shape[0], -1, 2)
    if pxy.shape[1] == 0:
        return np.zeros((poses.shape[0], 0))
    d = pxy - poses[:, None, :2]
    along = d[..., 0] * np.cos(poses[:, 2:3]) + d[..., 1] * np.sin(poses[:, 2:3])
    # a person at the robot's centre (n ~ 0) has along ~ 0 too: speed 0, not a division by 0
    n = np.maximum(np.hypot(d[..., 0], d[..., 1]), 1e-9)
    return np.asarray(speeds, dtype=float).reshape(-1, 1) * along / n


def known_flags(world):
    """(per disc object, per box object) whether the map has it, in ``world.discs()`` /
    ``world.boxes()`` order (trunks left out)."""
    objs = list(getattr(world, "objects", []) or [])
    return ([bool(o.known) for o in objs if not o.is_box], [bool(o.known) for o in objs if o.is_box])


def world_clearance_table(world, obstacles, poses, times, half_length: float,
                          half_width: float) -> ClearanceTable:
    """:func:`step_clearance_table` for an OrchardWorld (its trunks, disc and box objects, known
    or not) and MovingObstacles: poses (S, 3) [m, rad] of the robot at times (S,) [s]."""
    discs, ids = world.discs()
    n = len(world.trunks)
    boxes, box_ids = world.boxes()
    dk, bk = known_flags(world)
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    times = np.asarray(times, dtype=float).reshape(-1)
    return step_clearance_table(poses, times, world.trunks, discs[n:], ids[n:], boxes, box_ids,
                                obstacles, half_length, half_width, dk, bk)


def world_clearances(world, obstacles, poses, times, half_length: float, half_width: float):
    """:func:`step_clearances` for an OrchardWorld (its trunks, disc and box objects) and
    MovingObstacles: poses (S, 3) [m, rad] of the robot at times (S,) [s]. Returns (trunk
    clearance (S,), other clearance (S,), id of the nearest other object per step)."""
    table = world_clearance_table(world, obstacles, poses, times, half_length, half_width)
    co, names = table.nearest()
    return table.trunk, co, names
