"""Vectorised planar geometry of the simulator's physics: rays against discs and boxes, and the
exact distance from the robot's rectangular footprint to discs and boxes.

These are the simulated world's ground truth (what a beam really hits, whether the robot really
touches a trunk); the planners never call them.
"""
from __future__ import annotations

import numpy as np

__all__ = ["ray_discs", "ray_boxes", "rect_disc_clearance", "rect_box_clearance", "rect_box_pair_clearance",
           "box_corners"]


def ray_discs(ox, oy, dx, dy, cx, cy, r):
    """Range along each ray to the first disc surface, inf when there is no hit.

    ``ox, oy, dx, dy`` broadcast to the ray shape (dx, dy a unit direction); ``cx, cy, r`` are
    disc arrays broadcast against it along a trailing axis, e.g. rays (B, 1) and discs (1, N) or
    per-ray moving discs (B, M). Returns the minimum over the last axis, shape (B,); 1-D inputs
    are ray-disc pairs and give one range per pair. A ray whose origin lies inside a disc sees
    it at range 0.
    """
    ex = cx - ox
    ey = cy - oy
    t = ex * dx + ey * dy                      # along-ray distance of the closest approach
    perp2 = ex * ex + ey * ey - t * t          # squared distance of the centre from the ray line
    r2 = r * r
    half = np.sqrt(np.maximum(r2 - perp2, 0.0))
    hit_t = t - half
    inside = ex * ex + ey * ey <= r2
    valid = (perp2 <= r2) & (t + half >= 0.0)
    hit_t = np.where(inside, 0.0, hit_t)
    hit_t = np.where(valid | inside, hit_t, np.inf)
    if hit_t.ndim <= 1:
        return hit_t
    return hit_t.min(axis=-1)


def ray_boxes(ox, oy, dx, dy, boxes):
    """Range along each ray (shape (B,)) to the first of the oriented boxes ``boxes`` (M, 5:
    cx, cy, half length, half width, yaw; or (B, M, 5) per ray), slab method in each box's
    frame; inf if none. A ray starting inside a box sees it at range 0."""
    ox = np.asarray(ox, dtype=float).reshape(-1, 1)
    oy = np.asarray(oy, dtype=float).reshape(-1, 1)
    dx = np.asarray(dx, dtype=float).reshape(-1, 1)
    dy = np.asarray(dy, dtype=float).reshape(-1, 1)
    n = max(ox.shape[0], dx.shape[0])
    boxes = np.asarray(boxes, dtype=float)
    if boxes.ndim == 3:   # per-ray geometry (B, M, 5), e.g. a box that moves during a scan
        if boxes.shape[1] == 0:
            return np.full(n, np.inf)
        cx, cy, hl, hw, yaw = (boxes[:, :, i] for i in range(5))
    else:
        boxes = boxes.reshape(-1, 5)
        if boxes.shape[0] == 0:
            return np.full(n, np.inf)
        cx, cy, hl, hw, yaw = (boxes[:, i][None, :] for i in range(5))
    c, s = np.cos(yaw), np.sin(yaw)
    # ray in the box frame
    px = (ox - cx) * c + (oy - cy) * s
    py = -(ox - cx) * s + (oy - cy) * c
    ux = dx * c + dy * s
    uy = -dx * s + dy * c
    with np.errstate(divide="ignore", invalid="ignore"):
        tx1 = (-hl - px) / ux
        tx2 = (hl - px) / ux
        ty1 = (-hw - py) / uy
        ty2 = (hw - py) / uy
    # Parallel rays: inside the slab -> the slab does not limit t; outside -> no hit.
    par_x = np.abs(ux) < 1e-12
    par_y = np.abs(uy) < 1e-12
    in_x = np.abs(px) <= hl
    in_y = np.abs(py) <= hw
    txmin = np.where(par_x, np.where(in_x, -np.inf, np.inf), np.minimum(tx1, tx2))
    txmax = np.where(par_x, np.where(in_x, np.inf, -np.inf), np.maximum(tx1, tx2))
    tymin = np.where(par_y, np.where(in_y, -np.inf, np.inf), np.minimum(ty1, ty2))
    tymax = np.where(par_y, np.where(in_y, np.inf, -np.inf), np.maximum(ty1, ty2))
    tmin = np.maximum(txmin, tymin)
    tmax = np.minimum(txmax, tymax)
    hit = (tmax >= np.maximum(tmin, 0.0))
    t = np.where(hit, np.maximum(tmin, 0.0), np.inf)
    return np.broadcast_to(t, (n, t.shape[1])).min(axis=1)


def rect_disc_clearance(x, y, yaw, half_length, half_width, cx, cy, r):
    """Exact distance [m] from a rectangle (centre x, y, heading yaw, half sizes) to each disc's
    surface; negative or zero means contact. ``cx, cy, r`` are arrays (N,)."""
    c, s = np.cos(yaw), np.sin(yaw)
    ex = np.asarray(cx, dtype=float) - x
    ey = np.asarray(cy, dtype=float) - y
    lx = ex * c + ey * s
    ly = -ex * s + ey * c
    qx = np.abs(lx) - half_length
    qy = np.abs(ly) - half_width
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)   # signed distance of the centre, <0 inside
    return outside + inside - np.asarray(r, dtype=float)


def box_corners(boxes):
    """(M, 4, 2) corners of the oriented boxes (M, 5: cx, cy, hl, hw, yaw), counter-clockwise."""
    boxes = np.asarray(boxes, dtype=float).reshape(-1, 5)
    cx, cy, hl, hw, yaw = (boxes[:, i:i + 1] for i in range(5))
    sx = np.array([[1.0, -1.0, -1.0, 1.0]])
    sy = np.array([[1.0, 1.0, -1.0, -1.0]])
    lx, ly = sx * hl, sy * hw
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([cx + lx * c - ly * s, cy + lx * s + ly * c], axis=2)


def _point_segments_distance(p, a, b):
    """Distance of points p (..., 2) to segments a->b (..., 2), broadcast."""
    ab = b - a
    L2 = np.maximum((ab * ab).sum(-1), 1e-18)
    t = np.clip(((p - a) * ab).sum(-1) / L2, 0.0, 1.0)
    d = p - (a + t[..., None] * ab)
    return np.sqrt((d * d).sum(-1))


def _overlap_sat(pa, pb):
    """True where convex quads pa, pb (M, 4, 2) overlap (separating axis theorem)."""
    res = np.ones(pa.shape[0], dtype=bool)
    for poly in (pa, pb):
        edges = np.roll(poly, -1, axis=1) - poly
        normals = np.stack([-edges[..., 1], edges[..., 0]], axis=-1)  # (M, 4, 2)
        prj_a = np.einsum("mkd,mjd->mkj", normals, pa)
        prj_b = np.einsum("mkd,mjd->mkj", normals, pb)
        sep = (prj_a.max(2) < prj_b.min(2)) | (prj_b.max(2) < prj_a.min(2))
        res &= ~sep.any(1)
    return res


def rect_box_clearance(x, y, yaw, half_length, half_width, boxes):
    """Exact distance [m] between the robot rectangle and each oriented box (M, 5); 0 when they
    touch or overlap (penetration depth is not computed)."""
    boxes = np.asarray(boxes, dtype=float).reshape(-1, 5)
    if boxes.shape[0] == 0:
        return np.zeros(0)
    robot = np.array([[x, y, half_length, half_width, yaw]])
    return rect_box_pair_clearance(np.broadcast_to(robot, boxes.shape), boxes)


def rect_box_pair_clearance(rects, boxes):
    """Exact distance [m] between each rectangle (M, 5: cx, cy, hl, hw, yaw) and the box of
    the same row (M, 5); 0 when they touch or overlap (many robot poses at once)."""
    rob = box_corners(rects)                                               # (M, 4, 2)
    other = box_corners(boxes)                                             # (M, 4, 2)
    # corners of each polygon against edges of the other
    d1 = _point_segments_distance(rob[:, :, None, :], other[:, None, :, :],
                                  np.roll(other, -1, axis=1)[:, None, :, :]).min(axis=(1, 2))
    d2 = _point_segments_distance(other[:, :, None, :], rob[:, None, :, :],
                                  np.roll(rob, -1, axis=1)[:, None, :, :]).min(axis=(1, 2))
    d = np.minimum(d1, d2)
    return np.where(_overlap_sat(rob, other), 0.0, d)
