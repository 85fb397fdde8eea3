"""The coverage route of a block: which passes, in which order and direction, joined how.

Passes: pass ``p`` (0 .. R) runs between row ``p - 1`` and row ``p`` of the R rows (``rows.
pass_lines``), on their mid-line; pass 0 and pass R run along the block's outer sides. A pass
that weeds one row only is moved toward it where the tool would not reach it from the mid-line
(to ``reach - 0.1`` m from the row, never closer than half the footprint width + 0.15 m). Driven along +u (direction
+1) a pass has row ``p - 1`` on its right and row ``p`` on its left; driven along -u the other
way round. A tool on the ``right`` (``left``) weeds the row on that side, a tool on ``both``
sides weeds both. An *item* is a (pass, direction) pair and covers the rows its tool side faces;
an item that covers nothing is never driven.

Order (``order_items``): every row must be covered by some item; the route is a sequence of
items from the start pose (to the end pose, when one is given). The cost of a sequence is the
sum of the pass lengths (entry to exit) and of the transitions, estimated from the geometry: the
straight line between an exit and an entry at the same end of the block (the headland), the
Manhattan distance (along the rows and across) between opposite ends. For up to
``exact_max_rows`` rows the least-cost sequence is found exactly by dynamic programming over
(set of covered rows, last item) (Held-Karp for this generalised TSP); beyond, a local search
(segment moves, Or-opt, and swapping an item for the other one that covers the same rows) from
the snake order and a nearest-first order, within ``time_budget_s``. The snake order (a
serpentine over the passes, then back over the rows it left) is the baseline reported.

Transitions (``plan_transition``): each headland transition of the chosen sequence is planned by
the core's improved A* (``orchard_plugins.ImprovedAStar``) on the map cropped around its two
ends, obstacles inflated by the footprint's inscribed radius and the map's edge marked lethal;
the plan must keep the footprint's half width clear everywhere and its circumscribed radius
where the robot turns on the spot (a differential-drive robot turns in place at the ends of a
pass and at the plan's sharp corners), otherwise the route fails with a RouteError naming the
transition.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..se2 import wrap_angle
from .rows import Row, pass_lines

__all__ = ["ToolSpec", "RouteParams", "RouteError", "Item", "Segment", "Route", "plan_route", "route_from_dict",
           "with_patches",
           "order_items", "snake_items", "make_items", "sequence_cost", "plan_transition", "check_pass_clearance"]

SIDES = ("left", "right", "both")
_REACH_MARGIN = 0.1   #: [m] a one-sided lane is moved toward its row to keep it this far within reach
_TRUNK_MARGIN = 0.15  #: [m] ... but keeps the footprint this far clear of the row line


class RouteError(ValueError):
    """A route that cannot be planned, with a message that names the problem."""


@dataclass
class ToolSpec:
    """The weeding tool."""

    side: str = "right"     #: left | right | both: the side of the robot it weeds
    reach: float = 1.2      #: [m] farthest lateral distance from base_link to a row line it weeds
    width: float = 0.3      #: [m] extent of the weeding head along the row (coverage tolerance)

    def validate(self):
        if self.side not in SIDES:
            raise RouteError(f"tool side must be one of {SIDES}, got {self.side!r}")
        for n in ("reach", "width"):
            v = getattr(self, n)
            if not (math.isfinite(v) and v > 0):
                raise RouteError(f"tool {n} must be finite and > 0, got {v!r}")


@dataclass
class RouteParams:
    """Route planning parameters."""

    run_out: float = 1.0          #: [m] a pass starts/ends this far beyond the first/last trunk
    exact_max_rows: int = 12      #: up to this many rows the order is exact (dynamic programming)
    time_budget_s: float = 0.4    #: [s] local search budget beyond exact_max_rows
    crop_margin: float = 3.0      #: [m] map margin around a transition's ends for its A*
    step: float = 0.25            #: [m] point spacing along passes
    robot_length: float = 0.60    #: [m] footprint along x
    robot_width: float = 0.50     #: [m] footprint along y
    turn_angle: float = math.radians(45)  #: [rad] heading change counted as a turn on the spot
    inflation_radius: float = 0.55  #: [m] inflation of the transition A*'s costmap
    plan_transitions: bool = True   #: False: straight-line transitions (ordering studies only)
    pass_waypoint_spacing: float = 4.0  #: [m] waypoints along a pass for execution (0: entry, exit only)

    def validate(self):
        for n in ("run_out", "crop_margin", "step", "robot_length", "robot_width", "time_budget_s",
                  "inflation_radius"):
            v = getattr(self, n)
            if not (math.isfinite(v) and v > 0):
                raise RouteError(f"RouteParams.{n} must be finite and > 0, got {v!r}")
        if int(self.exact_max_rows) < 1 or int(self.exact_max_rows) > 16:
            raise RouteError("RouteParams.exact_max_rows must be in 1..16")

    @property
    def half_width(self) -> float:
        return 0.5 * self.robot_width

    @property
    def circumscribed(self) -> float:
        return 0.5 * math.hypot(self.robot_length, self.robot_width)


@dataclass
class Item:
    """One pass driven in one direction."""

    p: int                  #: pass index (0 .. R)
    d: int                  #: +1 along u, -1 against
    covers: Tuple[int, ...]  #: rows its tool weeds
    entry: np.ndarray       #: (2,) [m]
    exit: np.ndarray        #: (2,) [m]
    points: np.ndarray      #: (N, 3) [m, m, rad] from entry to exit
    active: np.ndarray      #: (N,) bool: tool on (the point is within a covered row's span)
    length: float = 0.0     #: [m]

    @property
    def end(self) -> int:
        """Block end of the exit: +1 (high s) or -1 (low s)."""
        return self.d


@dataclass
class Segment:
    kind: str               #: "approach", "pass", "transition", "return"
    points: np.ndarray      #: (N, 3) [m, m, rad]
    active: np.ndarray      #: (N,) bool tool on
    item: Optional[Item] = None
    length: float = 0.0
    turns: int = 0          #: turns on the spot in it


@dataclass
class Route:
    rows: List[Row]
    tool: ToolSpec
    items: List[Item]                 #: in driving order
    segments: List[Segment]
    method: str = "exact"             #: exact | heuristic
    estimated_cost: float = 0.0       #: [m] the optimiser's cost of the order
    baseline_cost: float = 0.0        #: [m] the snake order's cost (same estimate)
    compute_ms: float = 0.0
    timings: dict = field(default_factory=dict)
    pass_waypoint_spacing: float = 4.0  #: [m] default spacing of waypoints along a pass

    @property
    def length(self) -> float:
        return float(sum(s.length for s in self.segments))

    @property
    def pass_length(self) -> float:
        return float(sum(s.length for s in self.segments if s.kind == "pass"))

    @property
    def poses(self) -> np.ndarray:
        return np.concatenate([s.points for s in self.segments])

    @property
    def active(self) -> np.ndarray:
        return np.concatenate([s.active for s in self.segments])

    def waypoints(self, spacing: Optional[float] = None) -> Tuple[np.ndarray, List[int], List[int]]:
        """Waypoints (x, y, yaw) for the simulator's loop or a cover executive: the start, then
        every pass's entry, points along it every ``spacing`` metres (default
        ``pass_waypoint_spacing``; they keep the robot on the pass line after a detour) and its
        exit (yaw along the pass), then the end pose if one was given. Returns (waypoints, the
        index into ``items`` of the pass driven on the way to each waypoint (-1: approach or
        headland), the waypoint index of each pass's exit)."""
        spacing = self.pass_waypoint_spacing if spacing is None else float(spacing)
        wps, tags, exits = [self.segments[0].points[0]], [-1], []
        for k, it in enumerate(self.items):
            wps.append(it.points[0])
            tags.append(-1)
            d = np.concatenate([[0.0], np.hypot(*np.diff(it.points[:, :2], axis=0).T).cumsum()])
            n_mid = int(it.length // spacing) if spacing > 0 else 0
            for m in range(1, n_mid):
                wps.append(it.points[int(np.searchsorted(d, m * it.length / n_mid))])
                tags.append(k)
            wps.append(it.points[-1])
            tags.append(k)
            exits.append(len(wps) - 1)
        last = self.segments[-1]
        if last.kind == "return":
            wps.append(last.points[-1])
            tags.append(-1)
        return np.array(wps, dtype=float), tags, exits

    def to_dict(self) -> dict:
        def pts(a):
            return [[round(float(v), 4) for v in p] for p in a]
        return {
            "tool": {"side": self.tool.side, "reach": self.tool.reach, "width": self.tool.width},
            "method": self.method, "length_m": round(self.length, 3),
            "pass_length_m": round(self.pass_length, 3),
            "estimated_cost_m": round(self.estimated_cost, 3), "snake_cost_m": round(self.baseline_cost, 3),
            "compute_ms": round(self.compute_ms, 2),
            "rows": [r.to_dict() for r in self.rows],
            "passes": [{"order": k, "pass": it.p, "direction": it.d, "rows": list(it.covers),
                        "entry": pts([it.entry])[0], "exit": pts([it.exit])[0],
                        "length_m": round(it.length, 3)} for k, it in enumerate(self.items)],
            "segments": [{"kind": s.kind, "length_m": round(s.length, 3), "turns": s.turns,
                          "pass": None if s.item is None else s.item.p,
                          "poses": pts(s.points), "tool_on": [bool(a) for a in s.active]}
                         for s in self.segments],
        }


# --------------------------------------------------------------------------- items
def _covers(p: int, d: int, n_rows: int, side: str) -> Tuple[int, ...]:
    right, left = (p - 1, p) if d > 0 else (p, p - 1)
    rows = {"right": [right], "left": [left], "both": [right, left]}[side]
    return tuple(sorted(r for r in rows if 0 <= r < n_rows))


def make_items(rows: Sequence[Row], tool: ToolSpec, params: RouteParams) -> List[Item]:
    """Every (pass, direction) with its geometry and the rows its tool weeds (none for an outer
    side driven with the tool facing out: the snake baseline drives those, the optimiser not)."""
    tool.validate()
    params.validate()
    R = len(rows)
    if R < 1:
        raise RouteError("no rows to cover")
    lines = pass_lines(rows)
    u, n = rows[0].u, rows[0].n
    items = []
    for p, c in enumerate(lines):
        nb = [rows[i] for i in (p - 1, p) if 0 <= i < R]
        s_lo = min(r.s0 for r in nb) - params.run_out
        s_hi = max(r.s1 for r in nb) + params.run_out
        k = max(2, int(math.ceil((s_hi - s_lo) / params.step)) + 1)
        s = np.linspace(s_lo, s_hi, k)
        t_mid = np.polyval(c, s)
        for d in (1, -1):
            cov = _covers(p, d, R, tool.side)
            t = t_mid
            if len(cov) == 1:
                # one row weeded: the lane keeps the row within reach (the alley's mid-line, or
                # closer to the row when the tool does not reach that far)
                r = rows[cov[0]]
                off = r.t(s) - t_mid
                need = np.abs(off) - (tool.reach - _REACH_MARGIN)
                if need.max() > 0:
                    t = t_mid + np.sign(off) * np.maximum(need, 0.0)
                    if (np.abs(r.t(s) - t)).min() < params.half_width + _TRUNK_MARGIN:
                        raise RouteError(f"pass {p}: the tool reach {tool.reach:.2f} m does not reach row "
                                         f"{cov[0]} from a lane clear of its trunks")
            for r in cov:
                off = float(np.abs(rows[r].t(s) - t).max())
                if off > tool.reach:
                    raise RouteError(f"pass {p} runs {off:.2f} m from row {r}: beyond the tool reach "
                                     f"{tool.reach:.2f} m")
            ss, tt = (s, t) if d > 0 else (s[::-1], t[::-1])
            xy = ss[:, None] * u + tt[:, None] * n
            dxy = np.gradient(xy, axis=0)
            yaw = np.arctan2(dxy[:, 1], dxy[:, 0])
            act = np.zeros(len(ss), dtype=bool)
            for r in cov:
                act |= (ss >= rows[r].s0) & (ss <= rows[r].s1)
            pts = np.column_stack([xy, yaw])
            items.append(Item(p, d, cov, xy[0].copy(), xy[-1].copy(), pts, act,
                              float(np.hypot(*np.diff(xy, axis=0).T).sum())))
    return items


def _cost_matrix(items: Sequence[Item], u: np.ndarray, n: np.ndarray, start, end):
    """(m + 2, m + 2) estimated transition costs; node m is the start, m + 1 the end."""
    m = len(items)
    ex = np.array([it.exit for it in items])
    en = np.array([it.entry for it in items])
    same = np.array([it.end for it in items])[:, None] == -np.array([it.d for it in items])[None, :]
    d = ex[:, None, :] - en[None, :, :]
    eu = np.hypot(d[..., 0], d[..., 1])
    man = np.abs(d @ u) + np.abs(d @ n)
    C = np.full((m + 2, m + 2), np.inf)
    C[:m, :m] = np.where(same, eu, man)
    np.fill_diagonal(C[:m, :m], np.inf)
    st = np.asarray(start, dtype=float)[:2]
    C[m, :m] = np.hypot(*(en - st).T)
    if end is not None:
        C[:m, m + 1] = np.hypot(*(ex - np.asarray(end, dtype=float)[:2]).T)
    else:
        C[:m, m + 1] = 0.0
    return C


def sequence_cost(seq: Sequence[int], C: np.ndarray, L: np.ndarray) -> float:
    m = C.shape[0] - 2
    nodes = [m] + list(seq) + [m + 1]
    return float(sum(C[a, b] for a, b in zip(nodes[:-1], nodes[1:])) + L[list(seq)].sum())


def _exact(items, C, L, R) -> List[int]:
    """Held-Karp over (covered rows, last item): the least-cost sequence covering every row."""
    m = len(items)
    cov = np.array([sum(1 << r for r in it.covers) for it in items], dtype=np.int64)
    full = (1 << R) - 1
    dp = np.full((full + 1, m), np.inf)
    par = np.full((full + 1, m, 2), -1, dtype=np.int64)
    dp[cov, np.arange(m)] = np.minimum(dp[cov, np.arange(m)], C[m, :m] + L)
    step = C[:m, :m] + L[None, :]
    for mask in range(1, full + 1):
        row = dp[mask]
        if not np.isfinite(row).any() or mask == full:
            continue
        cand = row[:, None] + step              # (from i, to j)
        best_i = np.argmin(cand, axis=0)
        best = cand[best_i, np.arange(m)]
        new = (cov & ~mask) != 0
        for j in np.nonzero(new & np.isfinite(best))[0]:
            nm = mask | int(cov[j])
            if best[j] < dp[nm, j]:
                dp[nm, j] = best[j]
                par[nm, j] = (mask, best_i[j])
    tot = dp[full] + C[:m, m + 1]
    j = int(np.argmin(tot))
    if not np.isfinite(tot[j]):
        raise RouteError("no sequence of passes covers every row")
    seq, mask = [], full
    while j >= 0:
        seq.append(j)
        pm, pi = par[mask, j]
        mask, j = int(pm), int(pi)
        if mask < 0:
            break
    return seq[::-1]


def snake_items(items: Sequence[Item], R: int, start) -> List[int]:
    """The baseline: the plain serpentine over the alleys (passes 1 .. R-1, alternating
    direction, from the side of the block nearer the start, each alley driven once), then back
    over the rows it left unweeded, each by the item nearest the current position."""
    by = {(it.p, it.d): i for i, it in enumerate(items)}
    st = np.asarray(start, dtype=float)[:2]
    alleys = list(range(1, R)) or [0]
    first = min((by[(p, d)] for p in (alleys[0], alleys[-1]) for d in (1, -1)),
                key=lambda i: np.hypot(*(items[i].entry - st)))
    if items[first].p != alleys[0]:
        alleys = alleys[::-1]
    d = items[first].d
    seq, covered = [], set()
    for p in alleys:
        seq.append(by[(p, d)])
        covered |= set(items[by[(p, d)]].covers)
        d = -d
    pos = items[seq[-1]].exit
    while len(covered) < R:
        cands = [i for i, it in enumerate(items) if set(it.covers) - covered]
        i = min(cands, key=lambda i: np.hypot(*(items[i].entry - pos)))
        seq.append(i)
        covered |= set(items[i].covers)
        pos = items[i].exit
    return seq


def _greedy(items, C, R) -> List[int]:
    m = len(items)
    seq, covered, cur = [], set(), m
    while len(covered) < R:
        cands = [i for i in range(m) if set(items[i].covers) - covered]
        i = min(cands, key=lambda i: C[cur, i])
        seq.append(i)
        covered |= set(items[i].covers)
        cur = i
    return seq


def _local_search(seq: List[int], items, C, L, budget_s: float) -> List[int]:
    """Or-opt (move a run of 1-3 items elsewhere) and alternative swaps (the other item that
    covers the same rows), first improvement, until none improves or the budget is spent."""
    m = len(items)
    by_cover: dict = {}
    for i, it in enumerate(items):
        by_cover.setdefault(it.covers, []).append(i)
    alt = {i: [j for j in by_cover[it.covers] if j != i] for i, it in enumerate(items)}
    t_end = time.perf_counter() + budget_s
    seq = list(seq)
    improved = True
    while improved and time.perf_counter() < t_end:
        improved = False
        nodes = np.array([m] + seq + [m + 1])
        # swaps
        for k in range(1, len(nodes) - 1):
            a, b, c = nodes[k - 1], nodes[k], nodes[k + 1]
            for j in alt[int(b)]:
                delta = C[a, j] + C[j, c] + L[j] - C[a, b] - C[b, c] - L[b]
                if delta < -1e-9:
                    nodes[k] = j
                    b = j
                    improved = True
        seq = [int(v) for v in nodes[1:-1]]
        # Or-opt
        for k in (1, 2, 3):
            i = 0
            while i + k <= len(seq) and time.perf_counter() < t_end:
                nodes = np.array([m] + seq + [m + 1])
                a, f, l, b = nodes[i], nodes[i + 1], nodes[i + k], nodes[i + k + 1]
                gain = C[a, f] + C[l, b] - C[a, b]
                rest = np.concatenate([nodes[:i + 1], nodes[i + k + 1:]])
                x, y = rest[:-1], rest[1:]
                ins = C[x, f] + C[l, y] - C[x, y]
                ins[i] = np.inf                      # its own place
                j = int(np.argmin(ins))
                if ins[j] < gain - 1e-9:
                    seg = seq[i:i + k]
                    rest_seq = seq[:i] + seq[i + k:]
                    seq = rest_seq[:j] + seg + rest_seq[j:]
                    improved = True
                else:
                    i += 1
    return seq


def order_items(items: Sequence[Item], R: int, start, end=None, params: Optional[RouteParams] = None):
    """(sequence of item indices, method, its estimated cost, the snake baseline's cost)."""
    p = params or RouteParams()
    u, n = _frame_of(items)
    C = _cost_matrix(items, u, n, start, end)
    L = np.array([it.length for it in items])
    snake = snake_items(items, R, start)
    if R <= int(p.exact_max_rows):
        seq, method = _exact(items, C, L, R), "exact"
    else:
        useful, seen = [], set()
        for i in snake:                     # the snake without the passes that weed nothing new
            if set(items[i].covers) - seen:
                useful.append(i)
                seen |= set(items[i].covers)
        cands = [_local_search(s, items, C, L, p.time_budget_s / 2) for s in (useful, _greedy(items, C, R))]
        seq, method = min(cands, key=lambda s: sequence_cost(s, C, L)), "heuristic"
    return seq, method, sequence_cost(seq, C, L), sequence_cost(snake, C, L)


def _frame_of(items):
    d = items[0].points[-1, :2] - items[0].points[0, :2]
    u = d / max(np.hypot(*d), 1e-12) * items[0].d
    return u, np.array([-u[1], u[0]])


# --------------------------------------------------------------------------- transitions
class _Grid:
    """The map for transition planning: lethal cells (map obstacles and the map's outer ring)."""

    def __init__(self, occupied: np.ndarray, resolution: float, origin=(0.0, 0.0)):
        occ = np.array(occupied, dtype=bool)
        occ[0, :] = occ[-1, :] = True
        occ[:, 0] = occ[:, -1] = True
        self.occ = occ
        self.res = float(resolution)
        self.origin = (float(origin[0]), float(origin[1]))

    def crop(self, lo, hi):
        h, w = self.occ.shape
        i0 = max(int((lo[0] - self.origin[0]) / self.res), 0)
        i1 = min(int(math.ceil((hi[0] - self.origin[0]) / self.res)), w)
        j0 = max(int((lo[1] - self.origin[1]) / self.res), 0)
        j1 = min(int(math.ceil((hi[1] - self.origin[1]) / self.res)), h)
        if i1 - i0 < 2 or j1 - j0 < 2:
            raise RouteError("transition lies outside the map")
        return self.occ[j0:j1, i0:i1], (self.origin[0] + i0 * self.res, self.origin[1] + j0 * self.res)


def _turns(points: np.ndarray, yaw_in: float, yaw_out: float, angle: float) -> List[int]:
    """Indices of the points where the heading changes by more than ``angle`` (turn on the spot)."""
    xy = points[:, :2]
    seg = np.diff(xy, axis=0)
    keep = np.hypot(*seg.T) > 1e-6
    hd = np.arctan2(seg[:, 1], seg[:, 0])
    idx = np.nonzero(keep)[0]
    hs = [yaw_in] + list(hd[idx]) + [yaw_out]
    at = [0] + list(idx) + [len(xy) - 1]
    out = []
    # headings smoothed over ~0.3 m: a corner of the smoothed plan is not a turn on the spot
    for k in range(1, len(hs)):
        dh = abs(wrap_angle(hs[k] - hs[k - 1]))
        if dh > angle:
            out.append(int(at[k - 1] if k - 1 < len(at) else at[-1]))
    return out


def plan_transition(grid: _Grid, a: np.ndarray, b: np.ndarray, params: RouteParams, planner=None,
                    what: str = "transition") -> Segment:
    """The improved A*'s path from pose ``a`` to pose ``b`` (x, y, yaw) on the cropped map, with
    the footprint checks of the module docstring."""
    from ..global_planner import Costmap, ImprovedAStar, PlanningError
    planner = planner or ImprovedAStar()
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    mg = params.crop_margin
    if math.hypot(*(b[:2] - a[:2])) < 2 * grid.res:          # a turn on the spot
        occ, origin = grid.crop(a[:2] - mg, a[:2] + mg)
        df = np.asarray(Costmap(np.where(occ, np.uint8(254), np.uint8(0)).astype(np.uint8), grid.res,
                                origin).distance_field().data, dtype=float)
        c = df[int((a[1] - origin[1]) / grid.res), int((a[0] - origin[0]) / grid.res)] - 0.5 * grid.res
        if c < params.circumscribed - 1e-6:
            raise RouteError(f"{what}: no room to turn on the spot at ({a[0]:.2f}, {a[1]:.2f}) ({c:.2f} m "
                             f"< circumscribed radius {params.circumscribed:.2f} m); a wider headland is needed")
        pts = np.array([a, b])
        return Segment(what, pts, np.zeros(2, dtype=bool), None, 0.0, 1)
    lo = np.minimum(a[:2], b[:2]) - mg
    hi = np.maximum(a[:2], b[:2]) + mg
    occ, origin = grid.crop(lo, hi)
    cm = Costmap(np.where(occ, np.uint8(254), np.uint8(0)).astype(np.uint8), grid.res, origin)
    cmi = cm.inflated(inscribed_radius=params.half_width, inflation_radius=params.inflation_radius)
    try:
        res = planner.plan(cmi, tuple(a), tuple(b))
    except PlanningError as err:
        raise RouteError(f"{what} from ({a[0]:.2f}, {a[1]:.2f}) to ({b[0]:.2f}, {b[1]:.2f}): "
                         f"the improved A* found no path ({err.status})") from None
    pts = np.asarray(res.poses, dtype=float)
    df = np.asarray(cm.distance_field().data, dtype=float)
    ci = np.clip(((pts[:, 0] - origin[0]) / grid.res).astype(int), 0, occ.shape[1] - 1)
    cj = np.clip(((pts[:, 1] - origin[1]) / grid.res).astype(int), 0, occ.shape[0] - 1)
    clear = df[cj, ci] - 0.5 * grid.res
    if clear.min() < params.half_width - 1e-6:
        raise RouteError(f"{what} near ({pts[int(np.argmin(clear)), 0]:.2f}, "
                         f"{pts[int(np.argmin(clear)), 1]:.2f}): {clear.min():.2f} m clearance, less than "
                         f"the footprint's half width {params.half_width:.2f} m")
    turns = _turns(pts, a[2], b[2], params.turn_angle)
    for k in turns:
        if clear[k] < params.circumscribed - 1e-6:
            raise RouteError(f"{what}: no room to turn on the spot at ({pts[k, 0]:.2f}, {pts[k, 1]:.2f}) "
                             f"({clear[k]:.2f} m < circumscribed radius {params.circumscribed:.2f} m); "
                             "a wider headland is needed")
    return Segment(what, pts, np.zeros(len(pts), dtype=bool), None, float(res.length), len(turns))


def check_pass_clearance(items: Sequence[Item], rows: Sequence[Row], params: RouteParams,
                         trunks: Optional[np.ndarray] = None) -> None:
    """Raises a RouteError naming the first of ``items`` whose footprint would not clear a row:
    a pass closer than the footprint's half width to a row's line (within the row's span) or to
    a trunk's surface. ``trunks`` (K, 2 or 3: x, y[, radius]) are the block's trunks (a
    simulator world's); None: the rows' own trunk points. Rows that coincide or lie closer than
    the robot's width put the pass between them onto the trunks, and a route that drove it would
    report its rows weeded."""
    hw = params.half_width
    if trunks is None:
        trunks = np.concatenate([np.asarray(r.trunks, dtype=float).reshape(-1, 2) for r in rows] or [np.zeros((0, 2))])
    tr = np.asarray(trunks, dtype=float)
    tr = np.column_stack([tr.reshape(len(tr), -1)[:, :2], tr[:, 2] if tr.ndim == 2 and tr.shape[1] > 2
                          else np.zeros(len(tr))]) if len(tr) else np.zeros((0, 3))
    for it in items:
        xy = it.points[:, :2]
        for j, r in enumerate(rows):
            s, t = xy @ r.u, xy @ r.n
            inside = (s >= r.s0) & (s <= r.s1)
            if not inside.any():
                continue
            d = np.abs(t[inside] - r.t(s[inside]))
            k = int(np.argmin(d))
            if d[k] < hw - 1e-6:
                at = xy[inside][k]
                raise RouteError(f"pass {it.p} runs {d[k]:.2f} m from row {j}'s line at ({at[0]:.2f}, {at[1]:.2f}): "
                                 f"{d[k]:.2f} m clearance, less than the footprint's half width {hw:.2f} m "
                                 "(rows that coincide or lie closer than the robot's width cannot be driven between)")
        if not len(tr):
            continue
        lo, hi = xy.min(axis=0) - hw - tr[:, 2].max(), xy.max(axis=0) + hw + tr[:, 2].max()
        near = tr[((tr[:, :2] >= lo) & (tr[:, :2] <= hi)).all(axis=1)]
        if not len(near):
            continue
        a, b = xy[:-1], xy[1:]                       # the pass's segments, each against each trunk
        ab = b - a
        L2 = np.maximum((ab ** 2).sum(axis=1), 1e-12)
        w = np.clip(((near[:, None, :2] - a[None]) * ab[None]).sum(axis=2) / L2[None], 0.0, 1.0)
        d = np.hypot(*(a[None] + w[..., None] * ab[None] - near[:, None, :2]).transpose(2, 0, 1)).min(axis=1)
        d -= near[:, 2]
        k = int(np.argmin(d))
        if d[k] < hw - 1e-6:
            raise RouteError(f"pass {it.p} runs {max(d[k], 0.0):.2f} m from the trunk at ({near[k, 0]:.2f}, "
                             f"{near[k, 1]:.2f}): {max(d[k], 0.0):.2f} m clearance, less than the footprint's half "
                             f"width {hw:.2f} m (are the rows where the trunks are?)")


def plan_route(rows: Sequence[Row], start, occupied: Optional[np.ndarray] = None, resolution: float = 0.05,
               origin=(0.0, 0.0), end=None, tool: Optional[ToolSpec] = None,
               params: Optional[RouteParams] = None, trunks: Optional[np.ndarray] = None) -> Route:
    """Plans the coverage route of ``rows`` from ``start`` (x, y, yaw) (to ``end``, optional).
    ``occupied`` (H, W bool, row 0 at y = origin[1]) is the map the transitions are planned on;
    None (or ``params.plan_transitions`` False) joins the passes with straight lines. The passes
    chosen must clear the rows and ``trunks`` (``check_pass_clearance``)."""
    w0 = time.perf_counter()
    tool = tool or ToolSpec()
    p = params or RouteParams()
    tool.validate()
    p.validate()
    st = np.asarray(start, dtype=float)
    if st.shape != (3,) or not np.isfinite(st).all():
        raise RouteError(f"start must be a finite (x, y, yaw), got {start!r}")
    en = None if end is None else np.asarray(end, dtype=float)
    if en is not None and (en.shape != (3,) or not np.isfinite(en).all()):
        raise RouteError(f"end must be a finite (x, y, yaw), got {end!r}")
    rows = list(rows)
    items = make_items(rows, tool, p)
    t1 = time.perf_counter()
    seq, method, est, base = order_items(items, len(rows), st, en, p)
    t2 = time.perf_counter()
    chosen = [items[i] for i in seq]
    check_pass_clearance(chosen, rows, p, trunks)
    grid = None
    if occupied is not None and p.plan_transitions:
        grid = _Grid(occupied, resolution, origin)
        from ..global_planner import ImprovedAStar
        planner = ImprovedAStar()
    segs: List[Segment] = []

    def join(a, b, kind):
        if grid is None:
            pts = np.array([a, b], dtype=float)
            return Segment(kind, pts, np.zeros(2, dtype=bool), None, float(math.hypot(*(b[:2] - a[:2]))))
        return plan_transition(grid, a, b, p, planner, kind)

    prev = st
    for k, it in enumerate(chosen):
        segs.append(join(prev, it.points[0], "approach" if k == 0 else "transition"))
        segs.append(Segment("pass", it.points, it.active, it, it.length))
        prev = it.points[-1]
    if en is not None:
        segs.append(join(prev, en, "return"))
    t3 = time.perf_counter()
    return Route(rows, tool, chosen, segs, method, est, base, (t3 - w0) * 1e3,
                 {"items_ms": (t1 - w0) * 1e3, "order_ms": (t2 - t1) * 1e3, "transitions_ms": (t3 - t2) * 1e3},
                 p.pass_waypoint_spacing)


def route_from_dict(d: dict) -> Route:
    """A Route read back from its ``Route.to_dict()`` (route.json): the rows refitted from their
    lines, the passes from their segments (points and tool flags), for an executive that has
    only the file (``orchard_cover_node``'s patch passes)."""
    from .rows import rows_from_lines
    try:
        rows = rows_from_lines([np.asarray(r["points"], dtype=float) for r in d["rows"]])
        t = d["tool"]
        tool = ToolSpec(str(t["side"]), float(t["reach"]), float(t["width"]))
        segs, items = [], []
        passes = iter(d["passes"])
        for s in d["segments"]:
            pts = np.asarray(s["poses"], dtype=float).reshape(-1, 3)
            act = np.asarray(s["tool_on"], dtype=bool)
            it = None
            if s["kind"] == "pass":
                p = next(passes)
                it = Item(int(p["pass"]), int(p["direction"]), tuple(int(r) for r in p["rows"]), pts[0, :2].copy(),
                          pts[-1, :2].copy(), pts, act, float(s["length_m"]))
                items.append(it)
            segs.append(Segment(str(s["kind"]), pts, act, it, float(s["length_m"]), int(s.get("turns", 0))))
    except (KeyError, TypeError, ValueError, StopIteration) as err:
        raise RouteError(f"not a route (route.json) dict: {err!r}") from None
    tool.validate()
    return Route(rows, tool, items, segs, str(d.get("method", "exact")), float(d.get("estimated_cost_m", 0.0)),
                 float(d.get("snake_cost_m", 0.0)), float(d.get("compute_ms", 0.0)))


def with_patches(route: Route, patches: Optional[Route]) -> Route:
    """The route and its patch passes (``cover.patch``; None: none) as one, items and segments
    in driving order: the tool command over a whole job (``coverage.tool_command``)."""
    if patches is None:
        return route
    return Route(route.rows, route.tool, list(route.items) + list(patches.items),
                 list(route.segments) + list(patches.segments), route.method, route.estimated_cost,
                 route.baseline_cost, route.compute_ms, dict(route.timings), route.pass_waypoint_spacing)
