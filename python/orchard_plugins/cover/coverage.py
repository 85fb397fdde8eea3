"""Coverage of the tree rows from a driven trajectory.

The tool command along a trajectory (``tool_command``) is what a cover executive switches: on
while the robot drives a pass (its current goal is that pass's exit) and its projection onto the
pass lies within the span of a row the pass weeds (first to last trunk), off elsewhere (the
approach, headland transitions, run-in and run-out).

A point of a row's line counts as weeded (``row_coverage``) when some pose with the tool on has
it on the tool's side, at most ``reach`` sideways from base_link and at most half the head's
``width`` ahead or behind. A row's coverage is the weeded fraction of its line from its first to
its last trunk, sampled every ``step`` metres.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Sequence

import numpy as np

from .route import Route, ToolSpec, with_patches

__all__ = ["tool_command", "row_coverage", "CoverageReport", "coverage_report"]


def tool_command(route: Route, poses: np.ndarray, pass_of_cycle: np.ndarray) -> np.ndarray:
    """(N,) bool tool on, for poses (N, 3) and the index (into ``route.items``) of the pass each
    cycle drives (-1: not on a pass)."""
    poses = np.asarray(poses, dtype=float)
    on = np.zeros(len(poses), dtype=bool)
    for k, it in enumerate(route.items):
        sel = np.nonzero(pass_of_cycle == k)[0]
        if sel.size == 0:
            continue
        d = ((poses[sel, None, :2] - it.points[None, :, :2]) ** 2).sum(axis=2)
        on[sel] = it.active[np.argmin(d, axis=1)]
    return on


def row_coverage(rows, poses: np.ndarray, on: np.ndarray, tool: ToolSpec, step: float = 0.05,
                 masks: bool = False) -> List:
    """Fraction [0, 1] of each row's line weeded by the tool along ``poses`` (N, 3) (``masks``:
    the bool mask of the weeded line points instead)."""
    p = np.asarray(poses, dtype=float)[np.asarray(on, dtype=bool)]
    p = p[np.isfinite(p).all(axis=1)]
    out = []
    for r in rows:
        k = max(2, int(np.ceil((r.s1 - r.s0) / step)) + 1)
        s = np.linspace(r.s0, r.s1, k)
        q = r.to_xy(s, r.t(s))
        hit = np.zeros(len(q), dtype=bool)
        for i in range(0, len(p), 512):
            c = p[i:i + 512]
            dx = q[None, :, 0] - c[:, None, 0]
            dy = q[None, :, 1] - c[:, None, 1]
            ch, sh = np.cos(c[:, 2])[:, None], np.sin(c[:, 2])[:, None]
            along = ch * dx + sh * dy
            lat = -sh * dx + ch * dy            # + left of the robot
            side = {"right": (lat < 0), "left": (lat > 0), "both": np.ones_like(lat, dtype=bool)}[tool.side]
            hit |= ((np.abs(along) <= 0.5 * tool.width) & side & (np.abs(lat) <= tool.reach)).any(axis=0)
        out.append(hit if masks else float(hit.mean()))
    return out


#: [m] closest lane to a row line (the route's: half the footprint width + 0.15 m)
LANE_MIN = 0.40


def unreachable(route: Route, objects: np.ndarray, step: float = 0.05, clearance: Optional[float] = None,
                lane_min: float = LANE_MIN) -> List[np.ndarray]:
    """For each row, a bool mask over its line points (as ``row_coverage`` samples them) of the
    points no robot position can weed: every position on the row's tool side (the side of the
    pass that weeds it), ``lane_min`` to ``reach`` from the line, is within ``clearance`` of one
    of the static ``objects`` (K, 3: x, y, radius; objects not in the map, e.g. S5's parked
    ones). The tool reaching across an object is not modelled (it is counted reachable)."""
    if clearance is None:   # the improved A*'s inscribed radius (its default), the closest its plans pass
        from .. import _core
        clearance = float(_core.AStarParams().inscribed_radius)
    objects = np.asarray(objects, dtype=float).reshape(-1, 3)
    out = []
    for ri, r in enumerate(route.rows):
        k = max(2, int(np.ceil((r.s1 - r.s0) / step)) + 1)
        s = np.linspace(r.s0, r.s1, k)
        q = r.to_xy(s, r.t(s))
        bad = np.zeros(len(q), dtype=bool)
        its = [it for it in route.items if ri in it.covers]
        if len(objects) and its and route.tool.reach > lane_min:
            it = its[0]
            mid = it.points[len(it.points) // 2, :2]
            side = np.sign(float(np.dot(mid, r.n)) - float(r.t(np.dot(mid, r.u)))) or 1.0
            d = np.arange(lane_min, route.tool.reach + 1e-9, 0.02)
            c = q[:, None, :] + side * d[None, :, None] * r.n[None, None, :]          # (P, D, 2)
            gap = np.hypot(c[..., None, 0] - objects[:, 0], c[..., None, 1] - objects[:, 1]) - objects[:, 2]
            bad = ~(gap.min(axis=2) >= clearance).any(axis=1)
        out.append(bad)
    return out


@dataclass
class CoverageReport:
    rows: List[float]                    #: weeded fraction of each row
    distance_m: float                    #: driven distance
    time_s: float                        #: job time
    headland_time_s: float               #: time off the passes (approach, transitions)
    route_length_m: float                #: planned route length
    passes_done: int
    passes_total: int
    skipped: List[int] = field(default_factory=list)  #: route order numbers of passes not done
    outcome: str = ""
    trunk_collisions: int = 0
    resumed_from_pass: Optional[int] = None  #: interrupted and resumed: route order number of the pass driven again
    unreachable_m: List[float] = field(default_factory=list)  #: per row, strip length no position can weed
    rows_reachable: List[float] = field(default_factory=list)  #: per row, weeded fraction of its reachable strip
    missed_spans: List[dict] = field(default_factory=list)  #: spans the executive found missed at the route's end
    patches: List[dict] = field(default_factory=list)  #: the patch passes planned over them (cover.patch)
    patches_done: int = 0                #: patch passes whose exit was reached
    patch_route_m: float = 0.0           #: [m] planned length of the patch passes and their transitions
    patch_error: str = ""                #: why no patch pass could be planned over the missed spans

    def to_dict(self) -> dict:
        extra = {} if self.resumed_from_pass is None else {"resumed_from_pass": self.resumed_from_pass}
        if self.unreachable_m:
            extra["unreachable_m"] = [round(v, 2) for v in self.unreachable_m]
            extra["rows_reachable"] = [round(v, 4) for v in self.rows_reachable]
        if self.missed_spans or self.patches:
            planned = self.route_length_m + self.patch_route_m
            extra.update(missed_spans=self.missed_spans, patches=self.patches, patches_done=self.patches_done,
                         patch_route_m=round(self.patch_route_m, 3),
                         distance_over_route_and_patches=round(self.distance_m / planned, 4) if planned else None)
            if self.patch_error:
                extra["patch_error"] = self.patch_error
        return {**extra, "rows": [round(v, 4) for v in self.rows], "min_row_coverage": round(min(self.rows), 4),
                "distance_m": round(self.distance_m, 3), "route_length_m": round(self.route_length_m, 3),
                "distance_over_route": round(self.distance_m / self.route_length_m, 4) if self.route_length_m else None,
                "time_s": round(self.time_s, 2), "headland_time_s": round(self.headland_time_s, 2),
                "passes_done": self.passes_done, "passes_total": self.passes_total,
                "passes_skipped": list(self.skipped), "outcome": self.outcome,
                "trunk_collisions": self.trunk_collisions}

    def table(self) -> str:
        if self.unreachable_m:
            lines = ["| row | weeded | unreachable | weeded of the reachable |", "|---|---|---|---|"]
            lines += [f"| {i} | {100 * v:.1f} % | {u:.2f} m | {100 * w:.1f} % |"
                      for i, (v, u, w) in enumerate(zip(self.rows, self.unreachable_m, self.rows_reachable))]
        else:
            lines = ["| row | weeded |", "|---|---|"]
            lines += [f"| {i} | {100 * v:.1f} % |" for i, v in enumerate(self.rows)]
        d = self.to_dict()
        lines += ["", f"distance {d['distance_m']:.1f} m (route {d['route_length_m']:.1f} m, "
                      f"ratio {d['distance_over_route']}), time {d['time_s']:.0f} s, headland time "
                      f"{d['headland_time_s']:.0f} s, passes {self.passes_done}/{self.passes_total}, "
                      f"skipped {self.skipped or 'none'}, outcome {self.outcome}"
                      + ("" if self.resumed_from_pass is None else
                         f", interrupted and resumed at pass {self.resumed_from_pass + 1}")]
        if self.missed_spans or self.patches:
            spans = ", ".join(f"row {m['row']} {m['from_m']:.1f}-{m['to_m']:.1f} m" for m in self.missed_spans)
            lines += [f"missed at the route's end (by the robot's estimate): {spans or 'none'}; "
                      f"patches {self.patches_done}/{len(self.patches)} driven, {self.patch_route_m:.1f} m planned "
                      f"(distance over route and patches {d.get('distance_over_route_and_patches')})"]
        return "\n".join(lines)


def coverage_report(route: Route, t: np.ndarray, poses: np.ndarray, pass_of_cycle: np.ndarray,
                    distance: float, outcome: str = "", done: Optional[Sequence[int]] = None,
                    trunk_collisions: int = 0, objects: Optional[np.ndarray] = None,
                    patches: Optional[Route] = None) -> CoverageReport:
    """The report of one driven job: ``t`` (N,) [s], true ``poses`` (N, 3), ``pass_of_cycle``
    (N,) as in ``tool_command`` (indices past the route's items: its ``patches``' passes);
    ``done`` the route order numbers of the finished passes; ``objects`` (K, 3: x, y, radius)
    static objects not in the map, for the unreachable strip (``unreachable``)."""
    t = np.asarray(t, dtype=float)
    on = tool_command(with_patches(route, patches), poses, pass_of_cycle)
    hit = row_coverage(route.rows, poses, on, route.tool, masks=True)
    cov = [float(h.mean()) for h in hit]
    unreach, of_reach = [], []
    if objects is not None:
        for r, h, bad in zip(route.rows, hit, unreachable(route, objects)):
            step_m = (r.s1 - r.s0) / max(len(h) - 1, 1)
            unreach.append(float(bad.sum()) * step_m)
            of_reach.append(float(h[~bad].mean()) if (~bad).any() else 1.0)
    dt = np.diff(t, append=t[-1] if len(t) else 0.0)
    headland = float(dt[np.asarray(pass_of_cycle) < 0].sum())
    n = len(route.items)
    done = sorted(set(done if done is not None else []))
    rep = CoverageReport(cov, float(distance), float(t[-1] - t[0]) if len(t) else 0.0, headland,
                         route.length, len(done), n, [k for k in range(n) if k not in done], outcome,
                         trunk_collisions, None, unreach, of_reach)
    if patches is not None:
        rep.patches = [{"row": it.covers[0], "pass": it.p, "direction": it.d,
                        "entry": [round(float(v), 3) for v in it.entry], "exit": [round(float(v), 3) for v in it.exit],
                        "length_m": round(it.length, 3)} for it in patches.items]
        rep.patch_route_m = patches.length
    return rep
