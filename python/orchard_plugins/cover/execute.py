"""A coverage route driven in the simulator: the closed loop of ``sim.loop.run_episode`` over the
route's waypoints (start, then each pass's entry and exit), one progress bar per pass, and the
coverage report from the true trajectory.

The loop plans every leg with the improved A* on its own global costmap (the headland
transitions included; waypoints every ``pass_waypoint_spacing`` metres along a pass bring the
robot back onto the pass line soon after a detour) and drives it with the improved DWA; intermediate waypoints are driven
through where the turn allows it (``EpisodeConfig.waypoint_through_max_turn``, 0.35 rad for a
job: the waypoints along a pass, not its entry and exit, where the robot turns on the spot as
the route planned). The tool is on
while the robot drives toward a pass's exit and its projection is within a weeded row's span
(``coverage.tool_command``).
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence

import numpy as np

from ..planner_config import ASTAR, DWA, planner_sections
from .coverage import coverage_report
from .route import Route, RouteError

__all__ = ["episode_config", "drive_route", "pass_of_cycles", "static_objects", "INTERRUPTED"]


def episode_config(route: Route, world_spec, obstacles: Sequence = (), time_factor: float = 3.0,
                   waypoints: Optional[np.ndarray] = None, **fields):
    """The EpisodeConfig of a job: the route's waypoints (or ``waypoints``: a resumed job's), a
    time limit of ``time_factor`` times the route length at the nominal speed (0.3 m/s) plus a
    minute."""
    from ..sim.episode import EpisodeConfig
    wps = route.waypoints()[0] if waypoints is None else np.asarray(waypoints, dtype=float)
    wps = wps.copy()
    wps[1:-1, 2] = np.nan                          # intermediate waypoints: position only
    fields.setdefault("waypoint_through_max_turn", JOB_THROUGH_MAX_TURN)
    fields.setdefault("goal_xy_tolerance", JOB_GOAL_TOLERANCE)
    fields.setdefault("time_limit_s", time_factor * route.length / 0.3 + 60.0)
    cfg = EpisodeConfig(world=world_spec, obstacles=list(obstacles), route=[tuple(w) for w in wps], **fields)
    cfg.validate()
    return cfg


def pass_of_cycles(route: Route, waypoint_index: np.ndarray) -> np.ndarray:
    """(N,) index into route.items of the pass each cycle drives (-1: approach/headland)."""
    _, tags, _ = route.waypoints()
    tags = np.asarray(tags)
    wi = np.nan_to_num(np.asarray(waypoint_index, dtype=float), nan=0).astype(int)
    return tags[np.clip(wi, 0, len(tags) - 1)]


class _Bars:
    """One tqdm bar per pass, advanced by the along-pass progress of the true pose."""

    def __init__(self, route: Route, enabled: bool):
        self.route, self.enabled = route, enabled
        _, self.tags, _ = route.waypoints()
        self.items = list(route.items)     # the route's passes, then any patch passes
        self.bar, self.k = None, -1

    def __call__(self, t, pose, wp_i):
        if not self.enabled:
            return
        k = self.tags[wp_i] if wp_i < len(self.tags) else -1
        if k != self.k:
            self.close()
            self.k = k
            if k >= 0:
                from tqdm import tqdm
                it = self.items[k]
                n = len(self.route.items)
                what = f"pass {k + 1}/{n}" if k < n else f"patch {k - n + 1}/{len(self.items) - n}"
                self.bar = tqdm(total=round(it.length, 1), unit="m", leave=True,
                                desc=f"{what} (rows {list(it.covers)})")
        if self.bar is not None and self.k >= 0:
            it = self.items[self.k]
            i = int(np.argmin(np.hypot(it.points[:, 0] - pose[0], it.points[:, 1] - pose[1])))
            done = round(float(np.hypot(*np.diff(it.points[:i + 1, :2], axis=0).T).sum()), 1)
            if done > self.bar.n:
                self.bar.update(min(done, self.bar.total) - self.bar.n)

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None


#: [rad] a job drives through the waypoints along a pass (collinear) but stops and turns at a
#: pass's entry and exit: rounding those corners would cut the ends of the rows off the pass
JOB_THROUGH_MAX_TURN = 0.35

#: [m] position tolerance of the waypoints a job stops at (a pass's entry and exit). The entry
#: is where the robot lines up on the pass: the alley's mid-line is 1.0 m from the row in S1's
#: geometry and the tool reaches 1.2 m, so the default 0.2 m is all of the lateral slack; a
#: robot stopped 0.2 m off the line drives the next leg toward a waypoint 4 m on and is still
#: 0.2 m off at the first trunk, 1 m in (measured: the 3-row test block's least row 95.0 %,
#: its first 0.5 m beyond reach; 100 % with 0.05 m)
JOB_GOAL_TOLERANCE = 0.05

#: [m] the job's A* clearance: the footprint's half width (0.25 m) and 0.05 m to every surface,
#: where the footprint fits past an object. The planner's 0.33 m closed the 0.66-0.72 m gaps
#: between a parked object and the trunks of the row a pass weeds, and the pass went round the
#: object's far side, beyond the tool's reach (measured, docs/coverage.md: the shipped job
#: resumed after an interruption, row 4 77.7 -> 100 %; our seed 4, row 3 74.9 -> 91.7 %).
#: Through move_base the A* plugin takes the costmap's inscribed radius (0.25 m) instead.
JOB_INSCRIBED_RADIUS = 0.30

#: planner parameters of a job: a waypoint on a pass that an obstacle covers is replaced by the
#: nearest free cell within 0.6 m (move_base's default_tolerance), so the robot goes around it;
#: the A*'s clearance JOB_INSCRIBED_RADIUS; the local planner's goal tolerance is the job's (JOB_GOAL_TOLERANCE)
JOB_PLANNER_PARAMS = {ASTAR: {"default_tolerance": 0.6, "inscribed_radius": JOB_INSCRIBED_RADIUS},
                      DWA: {"xy_goal_tolerance": JOB_GOAL_TOLERANCE}}

#: the improved A*'s keep_side for a tool side: a one-sided tool weeds the row beside an object
#: only when the robot passes the object on the tool's side (REP 103: +1 left, -1 right)
KEEP_SIDE = {"right": -1, "left": 1, "both": 0}


def job_planner_params(route: Route) -> dict:
    """JOB_PLANNER_PARAMS with the global planner's detours kept on the tool's side where the
    footprint fits there (``keep_side``; docs/global_planner.md)."""
    return {ASTAR: dict(JOB_PLANNER_PARAMS[ASTAR], keep_side=KEEP_SIDE[route.tool.side]),
            DWA: dict(JOB_PLANNER_PARAMS[DWA])}


class _Trace:
    """The run_episode ``progress`` hook of a job: the progress bars, and the true poses and
    waypoint indices of every cycle, kept for the report of a job stopped by Ctrl-C (the
    episode's own log is lost with the exception)."""

    def __init__(self, bars):
        self.bars = bars
        self.t: List[float] = []
        self.pose: List[np.ndarray] = []
        self.wi: List[int] = []

    def __call__(self, t, pose, wp_i):
        self.t.append(float(t))
        self.pose.append(np.array(pose[:3], dtype=float))
        self.wi.append(int(wp_i))
        self.bars(t, pose, wp_i)

    def partial_log(self):
        """An EpisodeLog-like record of the cycles driven (outcome and cause ``interrupted``)."""
        from types import SimpleNamespace
        n = min(len(self.t), len(self.pose), len(self.wi))   # the signal may land mid-append
        poses = np.array(self.pose[:n], dtype=float).reshape(-1, 3)
        dist = float(np.hypot(*np.diff(poses[:, :2], axis=0).T).sum()) if n > 1 else 0.0
        return SimpleNamespace(t=np.array(self.t[:n], dtype=float), pose_true=poses, pose_est=poses.copy(),
                               waypoint_index=np.array(self.wi[:n], dtype=float), distance=dist,
                               outcome=INTERRUPTED, cause=INTERRUPTED)


#: the outcome and cause of a job stopped by Ctrl-C
INTERRUPTED = "interrupted"


class _Patcher:
    """The run_episode ``extend`` hook of a job: once the route's last waypoint is reached, the
    spans the robot missed by its own pose estimate (``patch.missed_spans``) become patch passes
    (``patch.patch_route``, planned on the map the route was) appended to the episode's
    waypoints, once. ``tags`` (the pass of each waypoint, shared with the progress bars) and
    ``bars.items`` grow with them."""

    def __init__(self, route: Route, tags: list, bars, occupied, resolution: float, prior_est=None,
                 prior_poc=None):
        self.route, self.tags, self.bars = route, tags, bars
        self.occupied, self.resolution = occupied, resolution
        self.prior_est = np.zeros((0, 3)) if prior_est is None else np.asarray(prior_est, dtype=float)
        self.prior_poc = np.zeros(0, dtype=int) if prior_poc is None else np.asarray(prior_poc)
        self.spans: list = []
        self.patches: Optional[Route] = None
        self.exits: List[int] = []          # waypoint index of each patch's exit
        self.error = ""                     # why no patch could be planned
        self.done: List[int] = []           # the patches whose exit was reached (set after the episode)
        self.called = False

    def __call__(self, t, est, wi):
        from .patch import missed_spans, patch_route
        if self.called:
            return None
        self.called = True
        wi = np.nan_to_num(np.asarray(wi, dtype=float), nan=0).astype(int)
        poc = np.asarray(self.tags)[np.clip(wi, 0, len(self.tags) - 1)]
        self.spans = missed_spans(self.route, np.vstack([self.prior_est, est]),
                                  np.concatenate([self.prior_poc, poc]))
        if not self.spans:
            return None
        start = est[-1] if len(est) else self.route.segments[-1].points[-1]
        end = self.route.segments[-1].points[-1] if self.route.segments[-1].kind == "return" else None
        try:
            plan = patch_route(self.route, self.spans, start, self.occupied, self.resolution, end=end)
        except RouteError as err:       # no lane geometry for a patch: the spans stay reported
            self.error = str(err)
            return None
        if plan is None:
            return None
        self.patches = plan.route
        n = len(self.route.items)
        first = len(self.tags)
        self.tags.extend(k + n if k >= 0 else -1 for k in plan.tags)
        self.exits = [first + e for e in plan.exits]
        self.bars.items.extend(plan.route.items)
        return plan.waypoints


def _drive(route: Route, world_spec, seed: int, obstacles, planner_params, progress: bool, record: bool,
           first: int = 0, start=None, patch_map=None, prior=None, **fields):
    """One episode over the route's waypoints from pass ``first`` on (from pose ``start``, or the
    route's start). ``patch_map`` (occupied (H, W) bool, resolution): the spans missed are
    patched at the end of the route (``_Patcher``; ``prior``: the estimated poses and passes of
    an earlier, interrupted episode of the job). Returns (log, tags of its cycles' passes (N,),
    route order numbers of the passes whose exit it reached, the patcher or None)."""
    from ..sim.loop import run_episode
    wps, tags, exits = route.waypoints()
    tags = np.asarray(tags)
    i0 = 1 if first == 0 else exits[first - 1] + 1          # waypoint index of pass first's entry
    sub_wps = np.vstack([wps[:1] if start is None else np.asarray(start, dtype=float)[None, :3], wps[i0:]])
    sub_tags = [-1] + [int(v) for v in tags[i0:]]
    cfg = episode_config(route, world_spec, obstacles, waypoints=sub_wps, **fields)
    bars = _Bars(route, progress)
    bars.tags = sub_tags
    patcher = None
    if patch_map is not None:
        patcher = _Patcher(route, sub_tags, bars, patch_map[0], patch_map[1],
                           *(prior if prior is not None else (None, None)))
    trace = _Trace(bars)
    try:
        log = run_episode(cfg, seed, planner_params, record=record, progress=trace, extend=patcher)
    except KeyboardInterrupt:
        # Ctrl-C: the job stops where the robot stands, and what it drove is reported, as an
        # interrupted bench or sweep keeps its finished episodes
        log = trace.partial_log()
    finally:
        bars.close()
    wi = np.nan_to_num(np.asarray(log.waypoint_index, dtype=float), nan=0).astype(int)
    tag_arr = np.asarray(sub_tags)
    poc = tag_arr[np.clip(wi, 0, len(tag_arr) - 1)]
    reached = int(wi.max()) if len(wi) else 0
    if log.outcome == "success":
        reached = len(tag_arr)
    done = [k for k in range(first, len(exits)) if exits[k] - i0 + 1 < reached]
    if patcher is not None:
        patcher.done = [j for j, e in enumerate(patcher.exits) if e < reached]
    log.patches = None if patcher is None else patcher.patches    # the patch passes driven (a Route)
    return log, poc, done, patcher


def static_objects(log) -> np.ndarray:
    """(K, 3) x, y, radius of the episode's obstacles that never moved (S5's parked objects; not
    in the map), for the report's unreachable strip."""
    xy = np.asarray(getattr(log, "obstacle_xy", np.zeros((0, 0, 2))), dtype=float)
    rad = np.asarray(getattr(log, "obstacle_radii", None) if getattr(log, "obstacle_radii", None) is not None
                     else np.zeros(0), dtype=float)
    if xy.ndim != 3 or xy.shape[1] == 0 or len(xy) == 0:
        return np.zeros((0, 3))
    still = np.nanmax(np.hypot(*(xy - xy[:1]).transpose(2, 0, 1)), axis=0) < 0.01
    return np.column_stack([xy[0, still], rad[still]])


def drive_route(route: Route, world_spec, seed: int, obstacles: Sequence = (), planner_params=None,
                progress: bool = True, record: bool = False, interrupt_at_s: Optional[float] = None,
                patches: bool = True, **fields):
    """Drives ``route`` in the simulator; returns (EpisodeLog, CoverageReport).

    ``patches``: at the end of the route the spans the robot missed, by its own pose estimate,
    are weeded from each row's other side in the same episode (``cover.patch``); the report
    lists them.

    ``interrupt_at_s``: the job is stopped after that many seconds (the episode's time limit: a
    crash or a shutdown mid-pass) and resumed, as ``orchard_cover_node`` does from its progress
    file, by a second episode from where the robot stood: the passes whose exit was reached are
    not driven again, the interrupted one is, from its entry. The report is over both
    trajectories; the log returned is the last episode's (its ``pose_true``, ``t`` and
    ``pass_of_cycle`` are those of the two joined, ``resumed_at_s`` the time of the restart).

    Ctrl-C (KeyboardInterrupt) while an episode runs stops the job there: the log returned is a
    record of the cycles driven (``outcome`` and ``cause`` ``INTERRUPTED``) and the report covers
    them; no resumed episode follows."""
    planner_params = (job_planner_params(route) if planner_params is None
                      else planner_sections(planner_params, stacklevel=2))  # the former shape, converted
    patch_map = None
    if patches:
        from ..sim.episode import EpisodeConfig
        from ..sim.loop import build_world
        world, _ = build_world(EpisodeConfig(world=world_spec), seed)
        patch_map = (world.occupancy(), world.resolution)
    if interrupt_at_s is None:
        log, poc, done, pt = _drive(route, world_spec, seed, obstacles, planner_params, progress, record,
                                    patch_map=patch_map, **fields)
        log.pass_of_cycle = poc
        return log, _report(route, log.t, log.pose_true, poc, log.distance, log.cause, done,
                            int(log.cause == "collision:trunk"), static_objects(log), pt)
    log1, poc1, done1, pt1 = _drive(route, world_spec, seed, obstacles, planner_params, progress, record,
                                    time_limit_s=float(interrupt_at_s), patch_map=patch_map, **fields)
    if log1.outcome in ("success", INTERRUPTED) or log1.cause == "collision:trunk":
        log1.pass_of_cycle = poc1
        return log1, _report(route, log1.t, log1.pose_true, poc1, log1.distance, log1.cause, done1,
                             int(log1.cause == "collision:trunk"), static_objects(log1), pt1)
    first = next(k for k in range(len(route.items)) if k not in done1)
    log2, poc2, done2, pt2 = _drive(route, world_spec, seed, obstacles, planner_params, progress, record,
                                    first=first, start=log1.pose_true[-1], patch_map=patch_map,
                                    prior=(log1.pose_est, poc1), **fields)
    t = np.concatenate([log1.t, log2.t + log1.t[-1] + 0.1])
    poses = np.concatenate([log1.pose_true, log2.pose_true])
    poc = np.concatenate([poc1, poc2])
    collisions = int(log1.cause == "collision:trunk") + int(log2.cause == "collision:trunk")
    rep = _report(route, t, poses, poc, log1.distance + log2.distance, log2.cause, done1 + done2, collisions,
                  static_objects(log1), pt2)
    rep.resumed_from_pass = first
    log2.t, log2.pose_true = t, poses
    log2.resumed_at_s = float(log1.t[-1])
    log2.pass_of_cycle = poc
    return log2, rep


def _report(route: Route, t, poses, poc, distance, outcome, done, collisions, objects, patcher):
    """coverage_report over the route and the patches the patcher added (if any)."""
    pr = None if patcher is None else patcher.patches
    rep = coverage_report(route, t, poses, poc, distance, outcome, done, collisions, objects, patches=pr)
    if patcher is not None:
        rep.missed_spans = [sp.to_dict() for sp in patcher.spans]
        rep.patches_done = len(patcher.done)
        rep.patch_error = patcher.error
    return rep
