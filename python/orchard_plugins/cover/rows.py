"""Tree rows of an orchard block: detected from an occupancy map, or given in a YAML file.

Detection (``detect_rows``): the occupied cells are labelled into blobs (``scipy.ndimage.label``,
8-connected); blobs no larger than ``max_trunk_diameter`` are trunks, their centroids the trunk
positions. The row direction is the dominant angle of the vectors between neighbouring trunks
(a KD-tree, ``scipy.spatial.cKDTree``), refined by the mean doubled angle near the peak. When the
plant and row spacings are close, the normal of that direction is a candidate too, and the lattice
alone does not say which of the two sets of lines are the rows: a block may be wider than it is
long. What tells a row from a cross-line is that the trunks stand closer along a row than the
rows stand apart, and that the gap between two rows is a free corridor: a candidate whose
corridors hold trunks is out, the others are scored by the spacing of their lines over the
trunk-to-trunk gap along a line (medians), and the clearly higher score wins
(``_choose_direction``). Only when the two are alike (equal spacing) does the block's shape
decide, and only when one set of lines is clearly the longer; a square block of a square lattice
is refused with a :class:`RowError` that asks for the rows file (``--rows``).

Trunks are grouped by their lateral coordinate (gaps wider than ``min_row_gap``), and each group
gets a robust low-order fit of the lateral offset against the along-row coordinate (a Huber loss
by iteratively re-weighted least squares, so a trunk far off its row weighs little). Rows are
planted parallel, so the block is fitted as one shape: an offset per row, a shared slope, and a
shared curvature (a bow of the whole block) when the Bayesian information criterion prefers it;
a row whose own line or parabola beats the shared shape by the same criterion (a row that bends
on its own) gets its own fit. Trunks are then re-assigned to their nearest fit once and the fits
repeated. Groups of fewer than ``min_trees`` trunks are not
rows (a lone post, a parked object drawn into the map).

Frame: every row carries the block frame ``u`` (unit vector along the rows) and ``n`` (its left
normal, REP 103); rows are sorted by increasing lateral coordinate ``t = p . n``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np
import yaml

from ..se2 import wrap_angle

__all__ = ["Row", "RowParams", "RowError", "detect_rows", "rows_from_occupancy", "load_rows_yaml",
           "rows_from_points", "rows_from_lines", "pass_lines"]


class RowError(ValueError):
    """Rows that cannot be detected or read, with a message that names the problem."""


@dataclass
class RowParams:
    """Row detection parameters."""

    max_trunk_diameter: float = 0.6   #: [m] bigger blobs are not trunks (walls, parked boxes)
    min_trees: int = 3                #: fewer trunks than this are not a row
    min_row_gap: float = 0.6          #: [m] lateral gap that separates two rows
    huber_scale: float = 0.05         #: [m] Huber loss scale of the row fits
    bend_gain: float = 1.0            #: BIC weight of the block's shared curvature parameter
    row_own_penalty: float = 3.0      #: BIC weight of each parameter of a row's own fit
    sample_step: float = 0.25         #: [m] spacing of the points of a row's polyline

    def validate(self):
        for n in ("max_trunk_diameter", "min_row_gap", "huber_scale", "sample_step"):
            v = getattr(self, n)
            if not (math.isfinite(v) and v > 0):
                raise RowError(f"RowParams.{n} must be finite and > 0, got {v!r}")
        if int(self.min_trees) < 2:
            raise RowError("RowParams.min_trees must be >= 2")
        for n in ("bend_gain", "row_own_penalty"):
            if not (math.isfinite(getattr(self, n)) and getattr(self, n) >= 1):
                raise RowError(f"RowParams.{n} must be >= 1")


@dataclass
class Row:
    """One tree row: its fitted centre line from the first to the last trunk.

    ``coef`` are the polynomial coefficients (highest first) of the lateral offset ``t(s)`` in the
    block frame (``u``, ``n``), ``s0``/``s1`` the along-row coordinates of its first and last trunk.
    """

    u: np.ndarray                 #: (2,) unit vector along the rows
    n: np.ndarray                 #: (2,) left normal of u
    coef: np.ndarray              #: polynomial t(s), highest power first
    s0: float                     #: [m] along-row coordinate of the first trunk
    s1: float                     #: [m] along-row coordinate of the last trunk
    trunks: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  #: (K, 2) [m]
    step: float = 0.25            #: [m] polyline point spacing

    def t(self, s) -> np.ndarray:
        """[m] lateral coordinate of the row line at along-row coordinate(s) ``s`` (extrapolated
        beyond the first and last trunk)."""
        return np.polyval(self.coef, np.asarray(s, dtype=float))

    def to_xy(self, s, t) -> np.ndarray:
        s, t = np.broadcast_arrays(np.asarray(s, dtype=float), np.asarray(t, dtype=float))
        return s[..., None] * self.u + t[..., None] * self.n

    @property
    def line(self) -> np.ndarray:
        """(N, 2) [m] the row line from its first to its last trunk."""
        k = max(2, int(math.ceil((self.s1 - self.s0) / self.step)) + 1)
        s = np.linspace(self.s0, self.s1, k)
        return self.to_xy(s, self.t(s))

    @property
    def length(self) -> float:
        """[m] length of the active span (first to last trunk) along the line."""
        return float(np.hypot(*np.diff(self.line, axis=0).T).sum())

    @property
    def t_mid(self) -> float:
        return float(self.t(0.5 * (self.s0 + self.s1)))

    def to_dict(self) -> dict:
        return {"points": [[round(float(x), 4), round(float(y), 4)] for x, y in self.line],
                "trunks": int(len(self.trunks))}


def _frame(angle: float):
    angle = wrap_angle(angle)
    if angle > math.pi / 2 + 1e-12 or angle <= -math.pi / 2:   # u points toward +x (or +y)
        angle -= math.copysign(math.pi, angle)
    u = np.array([math.cos(angle), math.sin(angle)])
    return u, np.array([-u[1], u[0]])


def _huber_lstsq(A: np.ndarray, t: np.ndarray, scale: float):
    """Huber fit of ``A x ~ t`` by iteratively re-weighted least squares (weight 1 within
    ``scale`` of the fit, scale/|r| beyond); returns (x, per-point weighted squared residuals)."""
    w = np.ones_like(t)
    for _ in range(15):
        sw = np.sqrt(w)
        x = np.linalg.lstsq(A * sw[:, None], t * sw, rcond=None)[0]
        r = np.abs(A @ x - t)
        w_new = np.where(r <= scale, 1.0, scale / np.maximum(r, 1e-12))
        if np.max(np.abs(w_new - w)) < 1e-4:
            break
        w = w_new
    return x, w * (A @ x - t) ** 2


def _bic(rss: float, n: int, k: float) -> float:
    return n * math.log(max(rss, 1e-12) / n) + k * math.log(n)


def _shared_fit(x: np.ndarray, t: np.ndarray, gid: np.ndarray, R: int, deg: int, scale: float):
    """Huber fit (IRLS) of t = offset[gid] + sum_k a_k x^k (k = 1 .. deg, shared by every
    group), solved by the weighted within-group transform (no dense design matrix).
    Returns (offsets (R,), shape coefficients (highest power first, constant 0), residuals^2*w)."""
    X = np.column_stack([x ** k for k in range(deg, 0, -1)])
    w = np.ones_like(t)
    for _ in range(15):
        ws = np.maximum(np.bincount(gid, w, R), 1e-12)
        mx = np.stack([np.bincount(gid, w * X[:, j], R) / ws for j in range(deg)], 1)
        mt = np.bincount(gid, w * t, R) / ws
        Xc, tc = X - mx[gid], t - mt[gid]
        sw = np.sqrt(w)
        a = np.linalg.lstsq(Xc * sw[:, None], tc * sw, rcond=None)[0]
        off = mt - mx @ a
        r = np.abs(off[gid] + X @ a - t)
        w_new = np.where(r <= scale, 1.0, scale / np.maximum(r, 1e-12))
        if np.max(np.abs(w_new - w)) < 1e-4:
            break
        w = w_new
    res = w * (off[gid] + X @ a - t) ** 2
    return off, np.concatenate([np.zeros(2 - deg), a]), res


def _fit_rows(s: np.ndarray, t: np.ndarray, groups: List[np.ndarray], p: RowParams) -> List[np.ndarray]:
    """Polynomials t(s) of the groups (highest power first). The rows of a block are planted
    parallel, so the block gets one shape, an offset per row plus a shared slope (and a shared
    curvature when the Bayesian information criterion prefers it: a bow of the whole block);
    a row whose own line or parabola beats the shared shape (BIC) gets its own."""
    sm = float(np.concatenate([s[g] for g in groups]).mean())
    sc = max(float(np.ptp(s)), 1e-6)
    x = (s - sm) / sc                                   # conditioned abscissa
    idx = np.concatenate(groups)
    R = len(groups)
    gid = np.concatenate([np.full(len(g), i) for i, g in enumerate(groups)])
    xi, tt, n = x[idx], t[idx], len(idx)
    off1, sh1, r_lin = _shared_fit(xi, tt, gid, R, 1, p.huber_scale)
    off2, sh2, r_quad = _shared_fit(xi, tt, gid, R, 2, p.huber_scale)
    if _bic(r_quad.sum(), n, R + 1 + p.bend_gain) < _bic(r_lin.sum(), n, R + 1):
        shape, res, base = sh2, r_quad, off2
    else:
        shape, res, base = sh1, r_lin, off1
    out = []
    for i in range(R):
        m = gid == i
        k = int(m.sum())
        a = np.array([shape[0], shape[1], base[i]])
        best = _bic(float(res[m].sum()), k, 1)
        for deg in (1, 2):
            if k < 3 * (deg + 1):
                continue
            V = np.column_stack([xi[m] ** e for e in range(deg, -1, -1)])
            own, r_own = _huber_lstsq(V, tt[m], p.huber_scale)
            b_own = _bic(float(r_own.sum()), k, 1 + deg * p.row_own_penalty)
            if b_own < best:
                best, a = b_own, np.concatenate([np.zeros(2 - deg), own])
        a2, a1, a0 = a                      # back to coefficients in s: x = (s - sm) / sc
        out.append(np.array([a2 / sc ** 2, a1 / sc - 2 * a2 * sm / sc ** 2,
                             a0 - a1 * sm / sc + a2 * sm ** 2 / sc ** 2]))
    return out


def _group(t: np.ndarray, gap: float) -> List[np.ndarray]:
    order = np.argsort(t)
    cuts = np.nonzero(np.diff(t[order]) > gap)[0] + 1
    return np.split(order, cuts)


def _dominant_angles(pts: np.ndarray) -> List[float]:
    """Candidate row directions [rad, 0..pi): the strongest angle of neighbour vectors, and the
    strongest angle near its normal when that is not much weaker (a lattice whose plant and row
    spacings are close: which of the two are the rows is decided by ``_choose_direction``)."""
    from scipy.spatial import cKDTree
    k = min(5, len(pts))
    d, idx = cKDTree(pts).query(pts, k=k)
    vec = pts[idx[:, 1:]] - pts[:, None, :]
    dist = d[:, 1:]
    near = dist <= 1.6 * np.median(dist[:, 0])
    ang = np.mod(np.arctan2(vec[..., 1], vec[..., 0])[near], math.pi)
    hist, edges = np.histogram(ang, bins=180, range=(0, math.pi))
    sm = hist + np.roll(hist, 1) + np.roll(hist, -1)
    i = int(np.argmax(sm))

    def refine(guess):
        """(mean doubled angle of the vectors within 6 degrees of ``guess``, their count)."""
        sel = np.abs(np.angle(np.exp(2j * (ang - guess)))) < math.radians(6)
        if not sel.any():
            return guess, 0
        return float(np.mod(0.5 * np.angle(np.exp(2j * ang[sel]).mean()), math.pi)), int(sel.sum())

    main, n_main = refine(0.5 * (edges[i] + edges[i + 1]))
    main, n_main = refine(main)
    normal, n_normal = refine(np.mod(main + math.pi / 2, math.pi))
    cands = [main]
    if n_normal >= 0.5 * n_main:
        cands.append(refine(normal)[0])
    return cands


def rows_from_points(trunks: np.ndarray, params: Optional[RowParams] = None,
                     angle: Optional[float] = None) -> List[Row]:
    """Rows fitted to trunk positions (K, 2) [m]; ``angle`` [rad] fixes the row direction."""
    p = params or RowParams()
    p.validate()
    pts = np.asarray(trunks, dtype=float).reshape(-1, 2)
    pts = pts[np.isfinite(pts).all(axis=1)]
    if len(pts) < p.min_trees:
        raise RowError(f"only {len(pts)} trunks found: need at least {p.min_trees} for a row")
    options = []
    for a in ([float(angle)] if angle is not None else _dominant_angles(pts)):
        rows = _rows_along(pts, a, p)
        if rows:
            options.append(rows)
    if not options:
        raise RowError(f"no row of >= {p.min_trees} aligned trunks among {len(pts)} trunks")
    return options[0] if len(options) == 1 else _choose_direction(pts, options[0], options[1])


#: a direction's corridor score must beat the other's by this factor to decide
DIRECTION_MARGIN = 1.1
#: with alike scores, one set of lines must be this much longer than the other to be the rows
LENGTH_MARGIN = 1.5


def _line_gap(rows: Sequence[Row]) -> float:
    """[m] median distance between consecutive trunks along the lines (a missing tree makes one
    gap double, which the median ignores)."""
    gaps = np.concatenate([np.diff(np.sort(r.trunks @ r.u)) for r in rows])
    return float(np.median(gaps)) if gaps.size else math.nan


#: a corridor whose middle half holds more than this share of the trunks beside it is not free
CORRIDOR_INTRUDERS = 0.2


def _corridors(pts: np.ndarray, rows: Sequence[Row]):
    """([m] median distance between neighbouring lines, whether every corridor between them is
    free): free when at most ``CORRIDOR_INTRUDERS`` of the trunks over the span two lines share
    stand in the middle half of the gap between them (a lone post in an alley is tolerated, a
    line of trunks is not)."""
    if len(rows) < 2:
        return math.nan, False
    u, n = rows[0].u, rows[0].n
    s, t = pts @ u, pts @ n
    apart, free = [], True
    for a, b in zip(rows[:-1], rows[1:]):
        lo, hi = max(a.s0, b.s0), min(a.s1, b.s1)
        sel = (s >= lo) & (s <= hi)
        if not sel.any():
            continue
        ta, tb = a.t(s[sel]), b.t(s[sel])
        gap = float(np.median(tb - ta))
        apart.append(gap)
        inside = np.abs(t[sel] - 0.5 * (ta + tb)) < 0.25 * gap
        free = free and float(inside.mean()) <= CORRIDOR_INTRUDERS
    if not apart:
        return math.nan, False
    return float(np.median(apart)), free


def _choose_direction(pts: np.ndarray, a: List[Row], b: List[Row]) -> List[Row]:
    """The rows of two candidate directions (a lattice direction and its normal): the lines
    with free corridors between them (``_corridors``) that stand
    apart clearly farther than their trunks stand apart along them. The score of a direction is
    the spacing of its lines over the trunk gap along them (medians, so that a missing tree or
    a jittered trunk does not sway it). With alike scores (equal spacing) the clearly longer
    lines are the rows; failing that the map cannot tell, and a RowError asks for the rows."""
    score = []
    for rows in (a, b):
        g = _line_gap(rows)
        apart, free = _corridors(pts, rows)
        ok = math.isfinite(g) and g > 0 and math.isfinite(apart) and free
        score.append(apart / g if ok else math.nan)
    if all(math.isfinite(x) for x in score):
        if score[0] > DIRECTION_MARGIN * score[1]:
            return a
        if score[1] > DIRECTION_MARGIN * score[0]:
            return b
    elif math.isfinite(score[0]) != math.isfinite(score[1]):
        return a if math.isfinite(score[0]) else b   # only one has free corridors between lines
    la, lb = (float(np.mean([r.s1 - r.s0 for r in rows])) for rows in (a, b))
    if la >= LENGTH_MARGIN * lb:
        return a
    if lb >= LENGTH_MARGIN * la:
        return b
    raise RowError(f"cannot tell the rows from the cross-lines: the trunks stand about as far "
                   f"apart along both ({_line_gap(a):.2f} m and {_line_gap(b):.2f} m) in a block "
                   f"about as long as it is wide; give the rows with --rows ROWS.yaml "
                   f"({{rows: [[[x, y], [x, y]], ...]}})")


def _rows_along(pts: np.ndarray, angle: float, p: RowParams) -> List[Row]:
    u, n = _frame(angle)
    s, t = pts @ u, pts @ n
    groups = [g for g in _group(t, p.min_row_gap) if len(g) >= p.min_trees]
    for _ in range(2):              # fit, re-assign every trunk to its nearest fit, fit again
        if not groups:
            return []
        coefs = _fit_rows(s, t, groups, p)
        lat = np.stack([np.abs(np.polyval(c, s) - t) for c in coefs])
        near = np.argmin(lat, axis=0)
        ok = lat[near, np.arange(len(s))] < p.min_row_gap
        groups = [np.nonzero((near == i) & ok)[0] for i in range(len(coefs))]
        groups = [g for g in groups if len(g) >= p.min_trees]
    rows = []
    if not groups:
        return []
    for g, c in zip(groups, _fit_rows(s, t, groups, p)):
        rows.append(Row(u, n, c, float(s[g].min()), float(s[g].max()), pts[g][np.argsort(s[g])], p.sample_step))
    rows.sort(key=lambda r: r.t_mid)
    return rows


def trunk_blobs(occupied: np.ndarray, resolution: float, origin=(0.0, 0.0, 0.0),
                max_diameter: float = 0.6) -> np.ndarray:
    """(K, 2) [m] centroids of the occupied blobs no wider than ``max_diameter``."""
    from scipy import ndimage
    occ = np.asarray(occupied, dtype=bool)
    lab, nlab = ndimage.label(occ, structure=np.ones((3, 3), dtype=bool))
    if nlab == 0:
        return np.zeros((0, 2))
    objs = ndimage.find_objects(lab)
    ext = np.array([[sl[0].stop - sl[0].start, sl[1].stop - sl[1].start] for sl in objs]) * resolution
    keep = np.nonzero(ext.max(axis=1) <= max_diameter + resolution)[0] + 1
    if keep.size == 0:
        return np.zeros((0, 2))
    cy, cx = np.array(ndimage.center_of_mass(occ, lab, keep)).reshape(-1, 2).T
    lx, ly = (cx + 0.5) * resolution, (cy + 0.5) * resolution
    ox, oy, oth = (float(v) for v in origin)
    c, sn = math.cos(oth), math.sin(oth)
    return np.stack([ox + c * lx - sn * ly, oy + sn * lx + c * ly], axis=1)


def rows_from_occupancy(occupied: np.ndarray, resolution: float, origin=(0.0, 0.0, 0.0),
                        params: Optional[RowParams] = None, angle: Optional[float] = None) -> List[Row]:
    """Rows detected in an occupancy grid (row 0 at the bottom, as ``analysis.mapio``)."""
    p = params or RowParams()
    p.validate()
    return rows_from_points(trunk_blobs(occupied, resolution, origin, p.max_trunk_diameter), p, angle)


def detect_rows(map_yaml, params: Optional[RowParams] = None, angle: Optional[float] = None) -> List[Row]:
    """Rows of a map_server map (YAML + PGM/PNG, read by ``analysis.mapio.load_map``)."""
    from ..analysis.mapio import load_map
    m = load_map(map_yaml)
    return rows_from_occupancy(m.occupied, m.resolution, m.origin, params, angle)


def load_rows_yaml(path, params: Optional[RowParams] = None) -> List[Row]:
    """Rows given explicitly: a YAML mapping ``rows: [[[x, y], [x, y], ...], ...]`` (or each row
    as ``{points: [[x, y], ...]}``), each row a polyline from its first to its last tree [m,
    map frame]. The rows must be roughly parallel; they are refitted as in the detection (a line
    or a parabola through the given points), in the frame of their mean direction."""
    p = params or RowParams()
    pth = Path(path)
    if not pth.is_file():
        raise RowError(f"{pth}: rows file not found")
    try:
        doc = yaml.safe_load(pth.read_text())
    except yaml.YAMLError as err:
        raise RowError(f"{pth}: not valid YAML: {err}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("rows"), list) or not doc["rows"]:
        raise RowError(f"{pth}: expected a mapping with a non-empty list 'rows'")
    lines = []
    for i, r in enumerate(doc["rows"]):
        pts = r.get("points") if isinstance(r, dict) else r
        try:
            a = np.asarray(pts, dtype=float)
        except (TypeError, ValueError):
            raise RowError(f"{pth}: row {i}: points must be [x, y] numbers") from None
        if a.ndim != 2 or a.shape[1] != 2 or len(a) < 2 or not np.isfinite(a).all():
            raise RowError(f"{pth}: row {i}: needs >= 2 finite [x, y] points")
        if np.hypot(*(a[-1] - a[0])) < 1e-6:
            raise RowError(f"{pth}: row {i}: first and last point coincide")
        lines.append(a)
    return rows_from_lines(lines, p)


def rows_from_lines(lines: Sequence[np.ndarray], params: Optional[RowParams] = None) -> List[Row]:
    """Rows from polylines (each (N, 2) [m], first to last tree, roughly parallel), refitted as in
    the detection (a line or a parabola through the points) in the frame of their mean
    direction; sorted across the rows. ``load_rows_yaml`` and a route read back from its JSON
    (``route.route_from_dict``) use it."""
    p = params or RowParams()
    lines = [np.asarray(l, dtype=float) for l in lines]
    if not lines:
        raise RowError("no rows")
    d = np.array([(l[-1] - l[0]) / np.hypot(*(l[-1] - l[0])) for l in lines])
    d = d * np.sign(d @ d[0])[:, None]
    angle = math.atan2(d[:, 1].mean(), d[:, 0].mean())
    u, n = _frame(angle)
    rows = []
    for l in lines:
        s, t = l @ u, l @ n
        c = np.polyfit(s, t, min(2, len(s) - 1)) if len(s) >= 3 else np.polyfit(s, t, 1)
        rows.append(Row(u, n, c, float(s.min()), float(s.max()), l, p.sample_step))
    rows.sort(key=lambda r: r.t_mid)
    return rows


def pass_lines(rows: Sequence[Row], outer_offset: Optional[float] = None):
    """Lateral coefficient sets of the ``len(rows) + 1`` pass lines: pass ``p`` runs between row
    ``p - 1`` and row ``p`` (the mid-line of the two fits); pass 0 and pass ``len(rows)`` run
    along the outer sides, ``outer_offset`` [m] outside the outer rows (default: half the
    neighbouring alley's width). Returns a list of polynomial coefficient arrays t(s)."""
    if len(rows) < 1:
        raise RowError("no rows")
    def pad(c, k):
        return np.concatenate([np.zeros(k - len(c)), c])
    k = max(len(r.coef) for r in rows)
    cs = [pad(np.asarray(r.coef, float), k) for r in rows]
    spacing = [rows[i + 1].t_mid - rows[i].t_mid for i in range(len(rows) - 1)]
    half = 0.5 * (float(np.mean(spacing)) if spacing else 2.0)
    lo = half if outer_offset is None else float(outer_offset)
    out = [cs[0].copy()]
    out[0][-1] -= (0.5 * spacing[0] if spacing and outer_offset is None else lo)
    for i in range(len(rows) - 1):
        out.append(0.5 * (cs[i] + cs[i + 1]))
    last = cs[-1].copy()
    last[-1] += (0.5 * spacing[-1] if spacing and outer_offset is None else lo)
    out.append(last)
    return out
