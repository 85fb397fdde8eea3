"""Run figures shared by the bag analysis and the simulator benchmark (BENCH.md definitions).

All functions are vectorised numpy; none needs ROS. Units: m, rad, s.
"""
from __future__ import annotations

from typing import Tuple

import numpy as np
from scipy.spatial import cKDTree

__all__ = [
    "count_oscillations",
    "lateral_errors",
    "project_to_path",
    "path_length",
    "densify_path",
    "cumulative_distance",
]


def count_oscillations(w_cmd, threshold: float = 0.05) -> int:
    """Oscillations of a commanded angular velocity series (BENCH.md).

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


def densify_path(path, spacing: float) -> np.ndarray:
    """The polyline with extra vertices so that no segment is longer than ``spacing`` [m]
    (the shape is unchanged; repeated vertices are dropped)."""
    p = _as_points(path, "path")
    if spacing <= 0 or not np.isfinite(spacing):
        raise ValueError("spacing must be > 0")
    if len(p) < 2:
        return p.copy()
    seg = np.diff(p, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    keep = length > 0
    if not np.any(keep):
        return p[:1].copy()
    a, seg, length = p[:-1][keep], seg[keep], length[keep]
    n = np.maximum(1, np.ceil(length / spacing).astype(np.int64))
    idx = np.repeat(np.arange(len(a)), n)
    start = np.cumsum(n) - n
    frac = (np.arange(idx.size) - np.repeat(start, n)) / np.repeat(n, n)
    out = a[idx] + seg[idx] * frac[:, None]
    last = p[1:][keep][-1]
    return np.vstack([out, last])


def _segment_distance(pts: np.ndarray, a: np.ndarray, b: np.ndarray):
    """Distance of pts (N, 2) to segments a->b (N, K, 2) broadcast: (dist (N, K), signed
    cross (N, K), arc parameter u (N, K))."""
    ab = b - a
    ap = pts[:, None, :] - a
    den = np.einsum("nkj,nkj->nk", ab, ab)
    u = np.where(den > 0, np.einsum("nkj,nkj->nk", ap, ab) / np.where(den > 0, den, 1.0), 0.0)
    u = np.clip(u, 0.0, 1.0)
    foot = a + ab * u[..., None]
    d = pts[:, None, :] - foot
    dist = np.hypot(d[..., 0], d[..., 1])
    cross = ab[..., 0] * ap[..., 1] - ab[..., 1] * ap[..., 0]
    return dist, cross, u


def project_to_path(points, path, *, spacing: float = 0.05, k: int = 8
                    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact distance of each point to a polyline, with the side and the arc length of the
    closest point.

    Method: the path is densified to segments of at most ``spacing`` [m] and put in a KD-tree;
    the ``k`` nearest vertices give candidate segments. If the closest point lies on segment j,
    one end of j is within sqrt(d*^2 + (spacing/2)^2) <= sqrt(d_v^2 + spacing^2 / 4) of the query
    (d_v: distance to the nearest vertex), so when the k-th neighbour is farther than that the
    answer is exact; the few points where it is not (a path folding back near them) are
    computed against every segment.

    Args:
        points: (N, 2) query points [m].
        path: (M, 2) polyline [m], M >= 1.

    Returns:
        (distance [m] (N,), signed distance [m] (N,) positive left of the path direction,
        arc length [m] along the original path of the closest point (N,)).
    """
    pts = _as_points(points, "points")
    p = _as_points(path, "path")
    if len(p) == 0:
        raise ValueError("path is empty")
    n = len(pts)
    if n == 0:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    q = densify_path(p, spacing)
    if len(q) == 1:
        d = pts - q[0]
        dist = np.hypot(d[:, 0], d[:, 1])
        return dist, dist.copy(), np.zeros(n)
    arc = cumulative_distance(q)
    m = len(q) - 1                       # segments q[i] -> q[i+1]
    kk = int(min(max(k, 2), len(q)))
    tree = cKDTree(q)
    dv, iv = tree.query(pts, k=kk)
    # candidate segments: those ending or starting at each neighbour vertex
    cand = np.concatenate([iv - 1, iv], axis=1).clip(0, m - 1)
    dist, cross, u = _segment_distance(pts, q[cand], q[cand + 1])
    j = np.argmin(dist, axis=1)
    rows = np.arange(n)
    best = dist[rows, j]
    seg = cand[rows, j]
    side = cross[rows, j]
    along = arc[seg] + u[rows, j] * (arc[seg + 1] - arc[seg])
    # exactness check
    bound = np.sqrt(dv[:, 0] ** 2 + 0.25 * spacing ** 2)
    unsure = np.flatnonzero((dv[:, -1] <= bound) & (kk < len(q)))
    if unsure.size:
        a, b = q[:-1], q[1:]
        step = max(1, int(4_000_000 // max(m, 1)))
        for s in range(0, unsure.size, step):
            idx = unsure[s:s + step]
            aa = np.broadcast_to(a, (idx.size, m, 2))
            bb = np.broadcast_to(b, (idx.size, m, 2))
            dd, cc, uu = _segment_distance(pts[idx], aa, bb)
            jj = np.argmin(dd, axis=1)
            r = np.arange(idx.size)
            best[idx] = dd[r, jj]
            side[idx] = cc[r, jj]
            along[idx] = arc[jj] + uu[r, jj] * (arc[jj + 1] - arc[jj])
    signed = np.where(side < 0, -best, best)
    return best, signed, along


def lateral_errors(points_nx2, path_nx2, *, signed: bool = False) -> np.ndarray:
    """Distance [m] of each point to the polyline ``path_nx2`` (exact, vectorised; see
    :func:`project_to_path`). With ``signed=True`` positive is left of the path direction."""
    dist, sgn, _ = project_to_path(points_nx2, path_nx2)
    return sgn if signed else dist
