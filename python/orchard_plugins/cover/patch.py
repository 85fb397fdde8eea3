"""Patch passes: the spans of the rows a job missed, weeded from each row's other side.

A pass can miss part of its row. An object beside the row can leave the tool's side too narrow
for the footprint, and the robot goes round the object's far side, beyond the tool's reach. A
person standing by the row makes the robot keep its distance. The executive knows what it
weeded from its own pose estimate (the simulator's localisation, AMCL on a robot) and from the
tool command. At the end of the route it finds the spans it missed (``missed_spans``) and drives
a patch pass over each one (``patch_route``).

A patch runs along the lane on the row's other side, the side the job did not weed the row from,
where the object that blocked the first pass is not in the way. It is driven in the direction
that puts the tool on the row, from ``lead`` before the span to ``lead`` after it. The patches
are ordered for the least estimated driving from where the route ended: exactly for up to
``EXACT_MAX_SPANS`` spans (the route's dynamic programming, spans in place of rows), nearest
first beyond. They are joined by the improved A*, as the route's transitions are.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import List, Optional, Sequence

import numpy as np

from .coverage import row_coverage, tool_command
from .route import (Item, Route, RouteError, RouteParams, Segment, ToolSpec, _exact, _Grid, make_items,
                    plan_transition)

__all__ = ["Span", "PatchPlan", "missed_spans", "weeded_masks", "spans_from_masks", "weeded_intervals",
           "masks_from_intervals", "patch_items", "patch_route",
           "MIN_SPAN", "PATCH_LEAD", "EXACT_MAX_SPANS", "REACH_MARGIN"]

#: [m] a missed span shorter than this is not worth a patch (1 % of a 26 m row is 0.26 m)
MIN_SPAN = 0.2
#: [m] missed spans of one row closer than this are patched by one pass over both
MERGE_GAP = 2.0
#: [m] a patch starts this far before its span and ends this far after it: the robot lines up
#: on the lane before the tool comes on (the route's run-out)
PATCH_LEAD = 1.0
#: up to this many spans the patches' order is exact
EXACT_MAX_SPANS = 10
#: [m] the executive counts a point as weeded only within the tool's reach less this: its pose
#: estimate is good to a few centimetres, and a row weeded at the very edge of the reach by the
#: estimate was not, by the truth (our seed 5: 99.6 % by the estimate, 98.8 % true, the robot
#: 1.20 m from the row)
REACH_MARGIN = 0.05


@dataclass
class Span:
    """A stretch ``[s0, s1]`` (m, along the rows' direction, as ``Row.s0``/``s1``) of row ``row``."""

    row: int
    s0: float
    s1: float

    @property
    def length(self) -> float:
        return self.s1 - self.s0

    def to_dict(self) -> dict:
        return {"row": int(self.row), "from_m": round(float(self.s0), 3), "to_m": round(float(self.s1), 3),
                "length_m": round(float(self.length), 3)}


def weeded_masks(route: Route, poses: np.ndarray, pass_of_cycle: np.ndarray, step: float = 0.05,
                 reach_margin: float = REACH_MARGIN) -> List[np.ndarray]:
    """Per row, the bool mask of its line points (``coverage.row_coverage``'s samples) weeded
    along ``poses`` (N, 3) (the executive's own estimate) with the tool command of
    ``pass_of_cycle`` (N,) (``coverage.tool_command``), the tool's reach less ``reach_margin``."""
    poses = np.asarray(poses, dtype=float)
    poc = np.asarray(pass_of_cycle)
    n = min(len(poses), len(poc))
    on = tool_command(route, poses[:n], poc[:n])
    tool = ToolSpec(route.tool.side, max(route.tool.reach - reach_margin, 1e-3), route.tool.width)
    return row_coverage(route.rows, poses[:n], on, tool, step=step, masks=True)


def _runs(mask: np.ndarray, s: np.ndarray) -> List[List[float]]:
    """[lo, hi] of each run of True in ``mask`` over samples ``s`` (each sample its cell)."""
    ds = (s[-1] - s[0]) / max(len(s) - 1, 1)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return [[float(s[a]) - 0.5 * ds, float(s[b - 1]) + 0.5 * ds] for a, b in zip(edges[::2], edges[1::2])]


def _samples(r, n: int) -> np.ndarray:
    return np.linspace(r.s0, r.s1, n)


def spans_from_masks(route: Route, masks: Sequence[np.ndarray], min_length: float = MIN_SPAN,
                     merge_gap: float = MERGE_GAP) -> List[Span]:
    """The missed spans of weeded ``masks`` (``weeded_masks``): runs of unweeded line points,
    those closer than ``merge_gap`` joined, the ones at least ``min_length`` long kept."""
    out: List[Span] = []
    for ri, (r, hit) in enumerate(zip(route.rows, masks)):
        hit = np.asarray(hit, dtype=bool)
        if hit.all():
            continue
        runs: List[List[float]] = []
        for lo, hi in _runs(~hit, _samples(r, len(hit))):
            if runs and lo - runs[-1][1] < merge_gap:
                runs[-1][1] = hi
            else:
                runs.append([lo, hi])
        out += [Span(ri, float(max(lo, r.s0)), float(min(hi, r.s1))) for lo, hi in runs if hi - lo >= min_length]
    return out


def missed_spans(route: Route, poses: np.ndarray, pass_of_cycle: np.ndarray, min_length: float = MIN_SPAN,
                 merge_gap: float = MERGE_GAP, step: float = 0.05, reach_margin: float = REACH_MARGIN) -> List[Span]:
    """The spans of ``route``'s rows not weeded along ``poses`` (N, 3) (the executive's own
    estimate) with the tool command of ``pass_of_cycle`` (N,): ``spans_from_masks`` of
    ``weeded_masks``."""
    return spans_from_masks(route, weeded_masks(route, poses, pass_of_cycle, step, reach_margin),
                            min_length, merge_gap)


def weeded_intervals(route: Route, masks: Sequence[np.ndarray]) -> dict:
    """{row: [[s0, s1], ...]} the weeded runs of ``masks``: what an executive persists of a
    finished pass (``cover.progress.JobProgress.add_weeded``)."""
    out = {}
    for ri, (r, hit) in enumerate(zip(route.rows, masks)):
        hit = np.asarray(hit, dtype=bool)
        if hit.any():
            out[ri] = [[round(lo, 3), round(hi, 3)] for lo, hi in _runs(hit, _samples(r, len(hit)))]
    return out


def masks_from_intervals(route: Route, intervals: dict, step: float = 0.05) -> List[np.ndarray]:
    """Per row, the mask of its line points (as ``weeded_masks`` samples them) within one of the
    weeded ``intervals`` ({row: [[s0, s1], ...]}, keys int or str)."""
    out = []
    for ri, r in enumerate(route.rows):
        k = max(2, int(np.ceil((r.s1 - r.s0) / step)) + 1)
        s = _samples(r, k)
        m = np.zeros(k, dtype=bool)
        for lo, hi in intervals.get(ri, intervals.get(str(ri), [])):
            m |= (s >= float(lo) - 1e-9) & (s <= float(hi) + 1e-9)
        out.append(m)
    return out


def _cut(it: Item, span: Span, u: np.ndarray, lead: float, row, width: float) -> Optional[Item]:
    """``it`` (a whole lane, one direction) cut to ``span`` +- ``lead``; tool on over the span
    (+- half the head's width) within the row's trunks."""
    s = it.points[:, :2] @ u
    keep = (s >= span.s0 - lead) & (s <= span.s1 + lead)
    if keep.sum() < 2:
        return None
    pts = it.points[keep].copy()
    sk = s[keep]
    act = (sk >= span.s0 - 0.5 * width) & (sk <= span.s1 + 0.5 * width) & (sk >= row.s0) & (sk <= row.s1)
    return Item(it.p, it.d, (span.row,), pts[0, :2].copy(), pts[-1, :2].copy(), pts, act,
                float(np.hypot(*np.diff(pts[:, :2], axis=0).T).sum()))


def patch_items(route: Route, spans: Sequence[Span], params: Optional[RouteParams] = None,
                lead: float = PATCH_LEAD) -> List[List[Item]]:
    """For each span, the patch passes that weed it: along each lane beside its row that the
    route did not weed the row from (both lanes when it weeded it from both), in the direction
    that faces the tool to the row (both directions for a tool on both sides)."""
    params = params or RouteParams()
    lanes = {(it.p, it.d): it for it in make_items(route.rows, route.tool, params)}
    u = route.rows[0].u
    out = []
    for sp in spans:
        used = {it.p for it in route.items if sp.row in it.covers}
        beside = [p for p in (sp.row, sp.row + 1) if p not in used] or [sp.row, sp.row + 1]
        cands = []
        for p in beside:
            for d in (1, -1):
                it = lanes.get((p, d))
                if it is not None and sp.row in it.covers:
                    c = _cut(it, sp, u, lead, route.rows[sp.row], route.tool.width)
                    if c is not None:
                        cands.append(c)
        out.append(cands)
    return out


def _costs(items: Sequence[Item], u, n, start, ends) -> np.ndarray:
    """(m + 2, m + 2) estimated driving between patches (node m: the start; m + 1: the end, free):
    along the lane within one lane, else out to the nearer block end, across, and back in."""
    m = len(items)
    pts = [np.asarray(start, dtype=float)[:2]] + [it.entry for it in items]
    ex = [np.asarray(start, dtype=float)[:2]] + [it.exit for it in items]
    C = np.full((m + 2, m + 2), np.inf)
    node = [m] + list(range(m))
    for ia, a in enumerate(ex):
        for ib in range(1, m + 1):
            if ia == ib:
                continue
            b = pts[ib]
            sa, sb, ta, tb = float(a @ u), float(b @ u), float(a @ n), float(b @ n)
            if abs(ta - tb) < 0.5:
                c = abs(sa - sb)
            else:
                c = min(abs(sa - e) + abs(sb - e) for e in ends) + abs(ta - tb)
            C[node[ia], node[ib]] = c
    C[:m, m + 1] = 0.0
    return C


def _order(cands: Sequence[Sequence[Item]], start, u, n, ends) -> List[Item]:
    flat, owner = [], []
    for j, cs in enumerate(cands):
        for it in cs:
            flat.append(it)
            owner.append(j)
    if not flat:
        return []
    spans = sorted(set(owner))
    idx = {j: k for k, j in enumerate(spans)}
    C = _costs(flat, u, n, start, ends)
    L = np.array([it.length for it in flat])
    if len(spans) <= EXACT_MAX_SPANS:
        seq = _exact([SimpleNamespace(covers=(idx[o],)) for o in owner], C, L, len(spans))
    else:                                          # nearest first
        seq, left, cur = [], set(spans), len(flat)
        while left:
            i = min((i for i in range(len(flat)) if owner[i] in left), key=lambda i: C[cur, i])
            seq.append(i)
            left.discard(owner[i])
            cur = i
    return [flat[i] for i in seq]


@dataclass
class PatchPlan:
    """The patch passes as a Route (items, segments, length) and as the waypoints an executive
    drives: per patch the headland gates of its transition (a lane is left and entered at a
    block end, never across a tree row), its entry, points along it, its exit."""

    route: Route
    waypoints: np.ndarray      #: (M, 3) x, y, yaw (NaN: position only; the last has its yaw)
    tags: List[int]            #: (M,) index into route.items of the patch driven toward each (-1: transition)
    exits: List[int]           #: waypoint index of each patch's exit
    dropped: int = 0           #: patches left out: the A* found no headland transition to them


class _Lanes:
    """Where a point is: inside the block (between the first and last trunks, then in its
    nearest lane) or outside it (a headland), and each lane's gates at the block ends."""

    def __init__(self, route: Route, params: RouteParams):
        from .rows import pass_lines
        self.u, self.n = route.rows[0].u, route.rows[0].n
        self.lines = pass_lines(route.rows)
        self.s_in = (min(r.s0 for r in route.rows), max(r.s1 for r in route.rows))
        # the block ends: where the route's passes begin and end (its run-out beyond the trunks)
        s = np.concatenate([it.points[:, :2] @ self.u for it in route.items]) if route.items else None
        self.ends = ((float(s.min()), float(s.max())) if s is not None else
                     (self.s_in[0] - params.run_out, self.s_in[1] + params.run_out))

    def lane(self, xy) -> Optional[int]:
        s, t = float(np.dot(xy, self.u)), float(np.dot(xy, self.n))
        if not (self.s_in[0] <= s <= self.s_in[1]):
            return None
        return int(np.argmin([abs(t - np.polyval(c, s)) for c in self.lines]))

    def gate(self, p: int, e: float) -> np.ndarray:
        return e * self.u + float(np.polyval(self.lines[p], e)) * self.n

    def via(self, a, b, pa: Optional[int], pb: Optional[int]) -> List[np.ndarray]:
        """The gates between ``a`` (in lane ``pa``, None: outside) and ``b``: none within one
        lane or between two headland points, else out of the lane at the nearer block end and
        into the other one there."""
        if pa is not None and pa == pb:
            return []
        sa, sb = float(np.dot(a, self.u)), float(np.dot(b, self.u))
        e = min(self.ends, key=lambda e: abs(sa - e) + abs(sb - e))
        return ([] if pa is None else [self.gate(pa, e)]) + ([] if pb is None else [self.gate(pb, e)])


def _heading(a, b) -> float:
    return math.atan2(b[1] - a[1], b[0] - a[0])


def patch_route(route: Route, spans: Sequence[Span], start, occupied: Optional[np.ndarray] = None,
                resolution: float = 0.05, origin=(0.0, 0.0), params: Optional[RouteParams] = None,
                lead: float = PATCH_LEAD, end=None) -> Optional[PatchPlan]:
    """The patch passes over ``spans`` from pose ``start`` (x, y, yaw) (to pose ``end``, if
    given), ordered for the least estimated driving. A transition leaves a lane and enters
    another at the nearer block end (``_Lanes.via``); its headland part is planned by the
    improved A* on ``occupied`` with the route's footprint checks (``plan_transition``; None:
    straight lines), and a patch it cannot reach is left out. None when no span has a patch."""
    params = params or RouteParams()
    if not spans:
        return None
    lanes = _Lanes(route, params)
    chosen = _order(patch_items(route, spans, params, lead), start, lanes.u, lanes.n, lanes.ends)
    grid = planner = None
    if occupied is not None and params.plan_transitions:
        from ..global_planner import ImprovedAStar
        grid, planner = _Grid(occupied, resolution, origin), ImprovedAStar()
    spacing = route.pass_waypoint_spacing
    segs: List[Segment] = []
    items: List[Item] = []
    wps: List[np.ndarray] = []
    tags: List[int] = []
    exits: List[int] = []
    prev = np.asarray(start, dtype=float)
    dropped = 0

    def transition(a: np.ndarray, b: np.ndarray, pb: Optional[int], kind: str):
        """(segment, gate waypoints) from pose a to pose b, or None when the A* finds no way."""
        pa = lanes.lane(a[:2])
        # a gate where the robot stands (the route ended at a lane's end) is no waypoint
        gates = [g for g in lanes.via(a[:2], b[:2], pa, pb) if math.hypot(*(g - a[:2])) > 0.3]
        pts = [a[:2]] + gates + [b[:2]]
        poses = [np.array([*pts[0], a[2]])]
        poses += [np.array([*q, _heading(pts[k], q)]) for k, q in enumerate(pts[1:], start=0)]
        poses[-1][2] = b[2]
        out, length, turns = [poses[0]], 0.0, 0
        last = len(poses) - 2
        for k in range(last + 1):
            q0, q1 = poses[k], poses[k + 1]
            along = ((pa is not None and pa == pb and not gates) or (k == 0 and pa is not None and gates)
                     or (k == last and pb is not None and bool(gates)))
            if grid is not None and not along:
                try:
                    seg = plan_transition(grid, q0, q1, params, planner, f"patch {kind}")
                except RouteError:
                    return None
                out += list(seg.points[1:])
                length += seg.length
                turns += seg.turns
            else:                                 # along a lane
                out.append(q1)
                length += float(math.hypot(*(q1[:2] - q0[:2])))
        gw = [np.array([*g, np.nan]) for g in gates]
        return Segment(kind, np.array(out), np.zeros(len(out), dtype=bool), None, length, turns), gw

    for it in chosen:
        tr = transition(prev, it.points[0], it.p, "approach" if not items else "transition")
        if tr is None:
            dropped += 1
            continue
        seg, gw = tr
        segs.append(seg)
        segs.append(Segment("pass", it.points, it.active, it, it.length))
        k = len(items)
        items.append(it)
        wps += gw + [np.array([*it.points[0, :2], np.nan])]
        tags += [-1] * (len(gw) + 1)
        d = np.concatenate([[0.0], np.hypot(*np.diff(it.points[:, :2], axis=0).T).cumsum()])
        n_mid = int(it.length // spacing) if spacing > 0 else 0
        for m in range(1, n_mid):
            wps.append(np.array([*it.points[int(np.searchsorted(d, m * it.length / n_mid)), :2], np.nan]))
            tags.append(k)
        wps.append(it.points[-1].copy())
        tags.append(k)
        exits.append(len(wps) - 1)
        prev = it.points[-1]
    if not items:
        return None
    if end is not None:
        e = np.asarray(end, dtype=float)
        tr = transition(prev, e, lanes.lane(e[:2]), "return")
        if tr is not None:
            segs.append(tr[0])
            wps += tr[1] + [e.copy()]
            tags += [-1] * (len(tr[1]) + 1)
    W = np.array(wps, dtype=float)
    W[:-1, 2] = np.nan
    pr = Route(route.rows, route.tool, items, segs, "patch", 0.0, 0.0, 0.0, {}, spacing)
    return PatchPlan(pr, W, tags, exits, dropped)
