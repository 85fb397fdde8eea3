"""Clairvoyant oracle: could ANY command sequence within the robot's limits have avoided a
failed episode, and kept the safety floors while doing so? (the physical limit,
docs/benchmarks.md "Where failures come from").

A failure is a run without safe success (docs/benchmark_definition.md): a collision, a timeout,
no plan, or a run that broke a safety floor on the way, whether it arrived or not. With
``OracleParams.floors`` (the scenario's; the failure classes always pass them) the oracle searches
for a SAFE win: a branch ends where the footprint touches anything or comes under a floor (a
trunk under ``trunk_floor``, a static object the map does not have under ``static_floor``, a
person under ``person_floor`` while the robot's speed toward them exceeds ``approach_speed``: the
figures' own rules, on ``sim.collision.step_clearance_table`` and ``approach_speeds``). Without
floors it searches for a contact-free way, as it always did.

The oracle replays the failed episode exactly (same seed, the logged commands) up to a start
time shortly before the failure, then searches command sequences from the true state there,
knowing every obstacle's future motion:

* **Start:** the logged true state ``back_s`` seconds before the failure (the first floor
  breach when the run broke one before it failed otherwise; for a collision the collision time;
  for a timeout or no_plan the time the robot stalled, :func:`failure_time`). Each start of ``backs`` (4 s, then
  8 s) is tried in turn until one escapes.
* **Robot:** the simulator's own :class:`~orchard_plugins.sim.robot.Robot` (speed, acceleration
  and yaw-rate limits, wheel-speed limit, emergency braking, the 0.1 s command latency with the
  commands already sent still in the queue), without wheel slip. Commands are piecewise
  constant over ``segment_s`` (sent every control cycle): v in ``speeds`` x v_max (plus v_min
  when the robot can reverse), w in ``yaw_rates`` x w_max; v = 0 brakes.
* **Obstacles:** the episode's own draws (same seed), stepped against the oracle's candidate
  trajectory at the physics rate (``maybe_trigger`` and ``yield_to`` see the oracle's robot, not
  the logged one), so a reacting obstacle reacts to what the oracle does.
* **Contact:** :func:`orchard_plugins.sim.collision.step_clearance_table`, the closed loop's own
  check, per control cycle; a clearance <= ``clearance_m`` ends the branch, and so does a floor
  broken (with ``floors``).
* **Escape:** the robot's progress along the global path in use at the start exceeds the
  conflict point by ``pass_m`` (or comes within 0.1 m of the path's end; the conflict point: the
  collision or first breach pose, or for a timeout the far side of the non-map objects within
  3 m of where the robot stalled), and from there a pure-pursuit continuation along the path
  for ``continue_s`` (braking at its end) keeps the same rules.
* **Search:** best-first over (time, progress still needed / v_max), one node per command
  segment, pruned by bins of (segment index, x, y, yaw, v); at most ``node_budget`` segments
  simulated per start; at most ``horizon_s`` after the start (and never past the time limit).
  Deterministic: no random draws, ties broken by insertion order.
* **Timeouts** (and no_plan) are first given a route check: with every object frozen where it
  stands at the end of the episode, does a disc of the robot's circumscribed radius (+ 0.02 m)
  fit along some way from the stall pose to the goal, short enough to drive at v_max in the
  time left? If so, the episode was avoidable by re-routing (or by passing with room to spare);
  if not, the branch search above decides (a squeeze past with the real footprint). With floors
  each kind of object is kept its floor farther off (trunks, static objects not in the map,
  people).

Results: ``escaped`` (a way was found), ``route`` (timeout, a way around exists),
``exhausted`` (every branch ended in contact, under a floor or at the horizon: unavoidable
under these rules) or ``budget`` (the node budget ran out first: undecided, not counted
unavoidable). An exhausted search with floors names the floor that made it so
(``OracleResult.floor``): the search is run again from the same start with the floors that cut
branches relaxed to contact only, one at a time, most cutting first; the first that opens a way
is named; when none alone does but all together do, their names joined by ``+``; when no way
exists even then, ``contact`` (unavoidable with no floors at all); ``undecided`` when that last
search ran out of budget.
"""
from __future__ import annotations

import copy
import dataclasses
import heapq
import math
import time
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from ..se2 import wrap_angle

__all__ = ["OracleParams", "OracleResult", "Rules", "replay", "explain_failure", "failure_time",
           "first_breach_time", "escape_trajectory", "FLOORS"]

#: The floors an exhausted search can name, and the reason a branch ended by contact.
FLOORS = ("trunk_floor", "static_floor", "person_floor")


@dataclass
class OracleParams:
    """Bounds and rules of the oracle's search (see the module docstring)."""

    backs: Tuple[float, ...] = (4.0, 8.0)   #: [s] starts tried, before the failure
    segment_s: float = 0.5                  #: [s] length of a constant-command segment
    horizon_s: float = 12.0                 #: [s] search at most this long after the start
    speeds: Tuple[float, ...] = (0.0, 0.5, 1.0)          #: x v_max (v_min added if < 0)
    yaw_rates: Tuple[float, ...] = (-1.0, 0.0, 1.0)   #: x w_max
    weight: float = 2.0                     #: weight of the progress term (1: A*; > 1 greedier)
    pass_m: float = 1.0                     #: [m] past the conflict point along the path
    continue_s: float = 3.0                 #: [s] contact-free path following after that
    lookahead_m: float = 1.0                #: [m] pure-pursuit look-ahead of the continuation
    clearance_m: float = 0.0                #: [m] a clearance at or below this is contact
    node_budget: int = 3000                 #: segments simulated per start at most
    bin_xy: float = 0.1                     #: [m] pruning bins
    bin_yaw: float = math.radians(15.0)     #: [rad]
    bin_v: float = 0.1                      #: [m/s]
    route_margin: float = 0.02              #: [m] added to the circumscribed radius (route check)
    floors: Any = None                      #: metrics.SafetyFloors to keep (None: contact only)

    def validate(self):
        for n in ("segment_s", "horizon_s", "continue_s", "lookahead_m", "bin_xy", "bin_yaw",
                  "bin_v", "weight"):
            v = getattr(self, n)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"OracleParams.{n} must be finite and > 0, got {v!r}")
        if not self.backs or not all(math.isfinite(b) and b > 0 for b in self.backs):
            raise ValueError("OracleParams.backs must be a non-empty list of seconds > 0")
        if int(self.node_budget) < 1:
            raise ValueError("OracleParams.node_budget must be >= 1")
        if not self.speeds or not self.yaw_rates:
            raise ValueError("OracleParams.speeds and yaw_rates must not be empty")
        if self.floors is not None:
            self.floors.validate()


@dataclass
class OracleResult:
    """status: escaped | route | exhausted | budget (see the module docstring); nodes: segments
    simulated in all; start_t: [s] start of the last search; escape_t: [s] when the escape was
    reached (escaped); commands: the escaping (t, v, w) segments; seconds: wall time."""

    status: str
    nodes: int = 0
    start_t: float = math.nan
    failure_t: float = math.nan
    escape_t: float = math.nan
    commands: List[Tuple[float, float, float]] = dataclasses.field(default_factory=list)
    seconds: float = 0.0
    replay_error_m: float = math.nan
    segment_cycles: int = 5
    #: why branches ended: {"contact" | floor name: count}
    pruned: Dict[str, int] = dataclasses.field(default_factory=dict)
    #: exhausted with floors: the floor that made it so (module docstring), else None
    floor: Optional[str] = None
    #: the failure searched was the run's first floor breach
    breach: bool = False

    @property
    def unavoidable(self) -> bool:
        return self.status == "exhausted"

    def as_dict(self) -> Dict[str, Any]:
        out = {"status": self.status, "nodes": int(self.nodes), "start_t": self.start_t,
               "failure_t": self.failure_t, "escape_t": self.escape_t,
               "seconds": round(self.seconds, 3), "replay_error_m": self.replay_error_m}
        if self.floor is not None:
            out["floor"] = self.floor
        if self.breach:
            out["breach"] = True
        return out


@dataclass(frozen=True)
class Rules:
    """What ends a branch: a clearance <= ``margin`` to anything, and with ``floors`` (a
    metrics.SafetyFloors) a floor broken as the safety figures count it."""

    margin: float = 0.0
    floors: Any = None

    def relaxed(self, names) -> "Rules":
        """These rules with the floors ``names`` down to contact only."""
        return Rules(self.margin, dataclasses.replace(self.floors, **{n: 0.0 for n in names}))


# ------------------------------------------------------------------------------ the episode
class _Episode:
    """The static parts of an episode as run_episode builds them (same seed, same draws)."""

    def __init__(self, config, seed: int):
        from orchard_plugins.sim import loop
        from orchard_plugins.sim.obstacles import draw_obstacles
        from orchard_plugins.sim.robot import Robot
        from orchard_plugins.sim.world import OrchardWorld

        config.validate()
        self.config = config
        rw, ro, _, rr = loop._streams(seed)
        self.world = OrchardWorld(config.world, rw)
        route = np.asarray(config.route, dtype=float)
        self.route = route
        self.obstacles = draw_obstacles(config.obstacles, self.world, ro,
                                        (float(route[:, 0].min()), float(route[:, 0].max())))
        self.robot = Robot(config.robot, tuple(route[0]), rr)
        rs = config.robot
        self.hl, self.hw = rs.half_length, rs.half_width
        discs, ids = self.world.discs()
        n = len(self.world.trunks)
        self.obj_discs, self.obj_ids = discs[n:], ids[n:]
        self.boxes, self.box_ids = self.world.boxes()
        from orchard_plugins.sim.collision import known_flags

        self.disc_known, self.box_known = known_flags(self.world)
        self.dt_c = 1.0 / config.controller_hz
        self.n_sub = int(round(config.physics_hz / config.controller_hz))
        self.dt_p = self.dt_c / self.n_sub
        self.t_limit = config.time_limit()

    def cycle(self, robot, obstacles, t: float, v: float, w: float, brake: bool,
              rules: Optional[Rules]) -> str:
        """One control cycle from time t with command (v, w) as the closed loop runs it;
        returns why it broke ``rules`` ("" when it did not; None rules: nothing checked)."""
        return self.cycles(robot, obstacles, t, v, w, brake, rules, 1)

    def cycles(self, robot, obstacles, t: float, v: float, w: float, brake: bool,
               rules: Optional[Rules], n: int) -> str:
        """``n`` control cycles with the same command; the rule broken ("contact" or a floor's
        name, "" when none). The check is the closed loop's: the clearance table over a cycle's
        physics steps with the obstacles' state at the cycle's end; cycles in which no obstacle
        paused (so their positions do not depend on which of those ends) are checked in one
        batch."""
        ns = self.n_sub
        steps = np.empty((n * ns, 3))
        times = np.empty(n * ns)
        speeds = np.empty(n * ns)
        first = 0
        before = [o.paused for o in obstacles]
        for c in range(n):
            tc = t + c * self.dt_c
            robot.command(tc, v, w, brake)
            for j in range(ns):
                tp = tc + j * self.dt_p
                for o in obstacles:
                    o.maybe_trigger(tp, robot.pose[0], robot.pose[1], robot.pose[2], robot.true_v)
                    o.yield_to(tp, self.dt_p, robot.pose, self.hl, self.hw)
                robot.step(tp, self.dt_p)
                steps[c * ns + j] = robot.pose
                times[c * ns + j] = tp + self.dt_p
                speeds[c * ns + j] = robot.true_v
            now = [o.paused for o in obstacles]
            if rules is None:
                continue
            if now != before and c * ns > first:
                # an obstacle paused in this cycle: the pending cycles are checked with the
                # state they ended in, then this one with its own
                for o, p in zip(obstacles, before):
                    o.paused = p
                hit = self._broken(steps[first:c * ns], times[first:c * ns], speeds[first:c * ns],
                                   obstacles, rules)
                for o, p in zip(obstacles, now):
                    o.paused = p
                if hit:
                    return hit
                first = c * ns
            before = now
        if rules is None:
            return ""
        return self._broken(steps[first:], times[first:], speeds[first:], obstacles, rules)

    def _broken(self, steps, times, speeds, obstacles, rules: Rules) -> str:
        """The rule these steps break: "contact", a floor's name, or ""."""
        from orchard_plugins.sim.collision import approach_speeds, step_clearance_table

        tb = step_clearance_table(steps, times, self.world.trunks, self.obj_discs, self.obj_ids,
                                  self.boxes, self.box_ids, obstacles, self.hl, self.hw,
                                  self.disc_known, self.box_known)
        if (tb.trunk <= rules.margin).any() or (tb.objects <= rules.margin).any():
            return "contact"
        f = rules.floors
        if f is None:
            return ""
        if (tb.trunk < f.trunk_floor).any():
            return "trunk_floor"
        if (tb.least("static") < f.static_floor).any():
            return "static_floor"
        if tb.person_cols.size:
            closing = approach_speeds(steps, speeds, tb.person_xy) > f.approach_speed
            if (closing & (tb.person < f.person_floor)).any():
                return "person_floor"
        return ""


def _guard_stops(log, dt_c: float) -> set:
    """The control cycles in which the simulator's safety layer (its summary in the log, when it
    ran) stopped the robot: the loop braked then whatever the planner's mode said."""
    summary = getattr(log, "safety_layer", None)
    if not isinstance(summary, dict) or "t" not in summary or "state" not in summary:
        return set()
    return {int(round(float(t) / dt_c)) for t, st in zip(summary["t"], summary["state"])
            if str(st) == "stop"}


def replay(config, seed: int, log, t_stop: float):
    """The episode replayed with its logged commands up to the cycle at ``t_stop``: (episode,
    robot, obstacles, k, largest distance [m] between the replayed and the logged true poses)."""
    ep = _Episode(config, seed)
    robot, obstacles = ep.robot, ep.obstacles
    k_stop = int(math.floor(t_stop / ep.dt_c + 1e-9))
    k_stop = max(0, min(k_stop, len(log.t) - 1))
    err = 0.0
    guard_stop = _guard_stops(log, ep.dt_c)
    for k in range(k_stop):
        t = k * ep.dt_c
        if k > 0:
            robot.localize(ep.dt_c)
        err = max(err, float(np.hypot(*(robot.pose[:2] - log.pose_true[k, :2]))))
        v, w = (float(c) for c in log.cmd[k])
        if not (math.isfinite(v) and math.isfinite(w)):
            v, w = 0.0, 0.0
        brake = str(log.mode[k]) in ("stop", "no_valid_command", "no_plan") or k in guard_stop
        ep.cycle(robot, obstacles, t, v, w, brake, None)
    err = max(err, float(np.hypot(*(robot.pose[:2] - log.pose_true[k_stop, :2]))))
    return ep, robot, obstacles, k_stop, err


# ------------------------------------------------------------------------------ geometry helpers
class _Path:
    """Arc-length projection onto a polyline (N, 2)."""

    def __init__(self, xy: np.ndarray):
        xy = np.asarray(xy, dtype=float)[:, :2]
        keep = np.concatenate([[True], np.hypot(*np.diff(xy, axis=0).T) > 1e-9])
        self.xy = xy[keep]
        if len(self.xy) < 2:
            self.xy = np.vstack([self.xy, self.xy[-1] + [1e-3, 0.0]])
        self.seg = np.diff(self.xy, axis=0)
        self.len = np.hypot(self.seg[:, 0], self.seg[:, 1])
        self.cum = np.concatenate([[0.0], np.cumsum(self.len)])

    def progress(self, p) -> float:
        d = np.asarray(p, dtype=float)[:2] - self.xy[:-1]
        u = np.clip((d * self.seg).sum(axis=1) / self.len ** 2, 0.0, 1.0)
        q = self.xy[:-1] + u[:, None] * self.seg
        i = int(np.argmin(np.hypot(*(q - p[:2]).T)))
        return float(self.cum[i] + u[i] * self.len[i])

    def point(self, s: float) -> np.ndarray:
        s = min(max(s, 0.0), self.cum[-1])
        return np.array([np.interp(s, self.cum, self.xy[:, 0]), np.interp(s, self.cum, self.xy[:, 1])])


def _path_at(log, t: float) -> np.ndarray:
    """The global plan in use at time t (the last one made by then), else the route."""
    plans = [p for tp, p in log.global_plans if tp <= t + 1e-9]
    if plans:
        return np.asarray(plans[-1])[:, :2]
    if log.global_plans:
        return np.asarray(log.global_plans[0][1])[:, :2]
    return np.asarray(log.route)[:, :2]


#: [m] a timed-out robot that stays within this of where it ended has stalled there
STALL_RADIUS = 0.5


def failure_time(log) -> float:
    """[s] when an episode failed: the collision time, else the start of its final stay, the
    first time after which the robot never was more than STALL_RADIUS from where it ended
    (where it stalled). Progress along the last global path, used before, puts the stall at
    the start when that path is a detour back past the start (a re-route from the stall)."""
    if str(log.outcome) == "collision" and math.isfinite(float(log.collision_time)):
        return float(log.collision_time)
    p = np.asarray(log.pose_true, dtype=float)
    ok = np.isfinite(p).all(axis=1)
    if not ok.any():
        return 0.0
    idx = np.flatnonzero(ok)
    end = p[idx[-1], :2]
    away = np.hypot(p[idx, 0] - end[0], p[idx, 1] - end[1]) > STALL_RADIUS
    k = idx[0] if not away.any() else idx[min(int(np.flatnonzero(away)[-1]) + 1, idx.size - 1)]
    return float(log.t[k])


def first_breach_time(log, floors) -> Optional[float]:
    """[s] the first physics step at which the run broke one of ``floors`` (the safety figures'
    own rules on the log's per-step series), or None (none broken, or a log without the series)."""
    from .metrics import safety_figures
    from .sim_adapter import safety_series

    series = safety_series(log)
    if floors is None or series is None or len(series["step_t"]) == 0:
        return None
    return safety_figures(floors=floors, **series)["first_breach_t"]


def _conflict_progress(ep: _Episode, log, path: _Path, t_fail: float, obstacles,
                       at_pose: bool) -> float:
    """Progress [m] along the path of the conflict point (module docstring); ``at_pose``: the
    pose at ``t_fail`` is the conflict (a collision, a floor breach)."""
    k = min(int(round(t_fail / ep.dt_c)), len(log.t) - 1)
    pose = log.pose_true[k]
    s = path.progress(pose)
    if at_pose:
        return s
    far = s
    things = [(o.x, o.y, o.radius if not o.is_box else math.hypot(o.length, o.width) / 2)
              for o in ep.world.objects if not o.known]
    for o in obstacles:
        q = o.position(float(log.t[-1]))
        things.append((float(q[0]), float(q[1]), o.bounding_radius))
    for x, y, r in things:
        if math.hypot(x - pose[0], y - pose[1]) - r <= 3.0:
            far = max(far, path.progress(np.array([x, y])) + r)
    return far


# ------------------------------------------------------------------------------ the search
def _no_slip(robot):
    """From here on the robot's wheels do not slip (the replay before used the episode's slip)."""
    robot.spec = dataclasses.replace(robot.spec, slip_sigma=0.0)
    robot._slip[:] = 0.0


def _clone(robot, obstacles):
    r = copy.copy(robot)
    r.pose, r.odom, r._slip = robot.pose.copy(), robot.odom.copy(), robot._slip.copy()
    r._queue = copy.copy(robot._queue)
    return r, [copy.copy(o) for o in obstacles]


def _actions(spec, params: OracleParams) -> List[Tuple[float, float]]:
    vs = [f * spec.v_max for f in params.speeds] + ([spec.v_min] if spec.v_min < 0 else [])
    ws = [f * spec.w_max for f in params.yaw_rates]
    return [(v, w) for v in vs for w in ws]


#: [m] a branch this close to the end of its path has arrived (the escape, the continuation's stop)
END_M = 0.1


def _continuation_clear(ep: _Episode, robot, obstacles, t: float, path: _Path, v: float,
                        rules: Rules, params: OracleParams) -> bool:
    """Pure pursuit along the path for continue_s from this state, braking at the path's end,
    without breaking ``rules``."""
    robot, obstacles = _clone(robot, obstacles)
    spec = robot.spec
    v = v if v > 0 else 0.5 * spec.v_max
    for c in range(int(round(params.continue_s / ep.dt_c))):
        tc = t + c * ep.dt_c
        p = robot.pose
        s = path.progress(p)
        if s >= path.cum[-1] - END_M:     # arrived: it stands (and a person may still come)
            if ep.cycle(robot, obstacles, tc, 0.0, 0.0, True, rules):
                return False
            continue
        target = path.point(s + params.lookahead_m)
        alpha = math.atan2(target[1] - p[1], target[0] - p[0]) - p[2]
        alpha = wrap_angle(alpha)
        w = max(-spec.w_max, min(spec.w_max, 2.0 * v * math.sin(alpha) / params.lookahead_m))
        if ep.cycle(robot, obstacles, tc, v, w, False, rules):
            return False
    return True


def _search(ep: _Episode, robot, obstacles, t0: float, path: _Path, s_escape: float,
            params: OracleParams, rules: Rules) -> OracleResult:
    spec = robot.spec
    n_cyc = max(1, int(round(params.segment_s / ep.dt_c)))
    seg_t = n_cyc * ep.dt_c
    t_end = min(t0 + params.horizon_s, ep.t_limit)
    actions = _actions(spec, params)
    counter = 0
    heap = [(0.0, counter, t0, robot, obstacles, ())]
    seen = set()
    nodes = 0
    budget = int(params.node_budget)
    pruned: Dict[str, int] = {}
    s_escape = min(s_escape, path.cum[-1] - END_M)
    while heap:
        _, _, t, rb, obs, cmds = heapq.heappop(heap)
        if t + seg_t > t_end + 1e-9:
            continue
        for v, w in actions:
            if nodes >= budget:
                return OracleResult("budget", nodes, t0, pruned=pruned)
            nodes += 1
            r2, o2 = _clone(rb, obs)
            why = ep.cycles(r2, o2, t, v, w, v == 0.0, rules, n_cyc)
            if why:
                pruned[why] = pruned.get(why, 0) + 1
                continue
            tn = t + seg_t
            p = r2.pose
            key = (int(round((tn - t0) / seg_t)), int(math.floor(p[0] / params.bin_xy)),
                   int(math.floor(p[1] / params.bin_xy)),
                   int(math.floor((p[2] % (2 * math.pi)) / params.bin_yaw)),
                   int(math.floor(r2.v / params.bin_v)))
            if key in seen:
                continue
            seen.add(key)
            s = path.progress(p)
            new_cmds = cmds + ((t, v, w),)
            if s >= s_escape and _continuation_clear(ep, r2, o2, tn, path, v, rules, params):
                return OracleResult("escaped", nodes, t0, escape_t=tn, commands=list(new_cmds),
                                    segment_cycles=n_cyc, pruned=pruned)
            counter += 1
            f = (tn - t0) + params.weight * max(0.0, s_escape - s) / spec.v_max
            heapq.heappush(heap, (f, counter, tn, r2, o2, new_cmds))
    return OracleResult("exhausted", nodes, t0, pruned=pruned)


def _route_exists(ep: _Episode, log, t_fail: float, obstacles, params: OracleParams) -> bool:
    """Timeout route check (module docstring) on the map grid with scipy: each kind of object
    (trunks, objects the map has, static objects it does not have, people, the world's edge)
    is rasterised on its own and kept the circumscribed radius plus its floor off."""
    from scipy import ndimage
    from scipy.sparse import csgraph, csr_matrix
    from orchard_plugins.sim.collision import PERSON_KINDS
    from orchard_plugins.sim.world import rasterize_static

    world = ep.world
    res = world.resolution
    fl = params.floors
    floor = {"trunk": 0.0, "map": 0.0, "static": 0.0, "person": 0.0, "edge": 0.0} if fl is None else \
        {"trunk": fl.trunk_floor, "map": 0.0, "static": fl.static_floor, "person": fl.person_floor,
         "edge": 0.0}
    groups = {k: ([], []) for k in floor}        # kind -> (discs, boxes)
    groups["trunk"][0].extend(world.trunks)
    for o in world.objects:
        g = groups["map" if o.known else "static"]
        if o.is_box:
            g[1].append([o.x, o.y, o.length / 2, o.width / 2, o.yaw])
        else:
            g[0].append([o.x, o.y, o.radius])
    last = np.asarray(log.obstacle_xy)[-1]        # where each obstacle stands at the end
    for j, o in enumerate(obstacles):
        g = o.geometry(0.0)
        g[:2] = last[j]
        groups["person" if o.kind in PERSON_KINDS else "static"][0 if g.size == 3 else 1].append(g)
    r_c = math.hypot(ep.hl, ep.hw) + params.route_margin
    free = None
    for kind, (d, b) in groups.items():
        if kind == "edge":
            occ = rasterize_static(np.zeros((0, 3)), np.zeros((0, 5)), world.width, world.height,
                                   res, (0.0, 0.0))
            occ[0, :] = occ[-1, :] = True
            occ[:, 0] = occ[:, -1] = True
        elif not d and not b:
            continue
        else:
            occ = rasterize_static(np.asarray(d, dtype=float).reshape(-1, 3),
                                   np.asarray(b, dtype=float).reshape(-1, 5), world.width,
                                   world.height, res, (0.0, 0.0))
        ok = ndimage.distance_transform_edt(~occ) * res > r_c + floor[kind]
        free = ok if free is None else free & ok
    k = min(int(round(t_fail / ep.dt_c)), len(log.t) - 1)
    start, goal = log.pose_true[k], ep.route[-1]
    h, w = free.shape

    def cell(p):
        return int(min(max(p[1] // res, 0), h - 1)), int(min(max(p[0] // res, 0), w - 1))

    (sj, si), (gj, gi) = cell(start), cell(goal)
    if not free[gj, gi]:
        return False
    ids = np.arange(h * w).reshape(h, w)
    src, dst, wts = [], [], []
    for dj, di in ((0, 1), (1, 0), (1, 1), (1, -1)):
        i0, i1 = max(0, -di), w - max(0, di)
        a = free[:h - dj, i0:i1] & free[dj:, i0 + di:i1 + di]
        src.append(ids[:h - dj, i0:i1][a])
        dst.append(ids[dj:, i0 + di:i1 + di][a])
        wts.append(np.full(int(a.sum()), math.hypot(dj, di) * res))
    g = csr_matrix((np.concatenate(wts), (np.concatenate(src), np.concatenate(dst))),
                   shape=(h * w, h * w))
    # the robot stalled close to something: any free cell within 0.5 m of it is a start
    win = ids[max(sj - 10, 0):sj + 11, max(si - 10, 0):si + 11][
        free[max(sj - 10, 0):sj + 11, max(si - 10, 0):si + 11]]
    if win.size == 0:
        return False
    dist = csgraph.dijkstra(g, directed=False, indices=win, min_only=True)
    d_goal = float(dist[gj * w + gi])
    return math.isfinite(d_goal) and t_fail + d_goal / ep.config.robot.v_max <= ep.t_limit


def explain_failure(config, seed: int, log, params: Optional[OracleParams] = None) -> OracleResult:
    """Runs the oracle on one failed episode (its EpisodeConfig, seed and EpisodeLog): with
    ``params.floors`` it searches for a safe win (module docstring)."""
    params = params or OracleParams()
    params.validate()
    wall = time.perf_counter()
    rules = Rules(params.clearance_m, params.floors)
    t_fail = failure_time(log)
    breach_t = first_breach_time(log, params.floors)
    breach = breach_t is not None and (str(log.outcome) == "success" or breach_t <= t_fail)
    if breach:
        t_fail = breach_t
    at_pose = breach or str(log.outcome) == "collision"
    nodes = 0
    result = None
    err = math.nan
    if not at_pose:
        ep = _Episode(config, seed)
        if _route_exists(ep, log, t_fail, ep.obstacles, params):
            return OracleResult("route", 0, math.nan, t_fail, seconds=time.perf_counter() - wall)
    for back in params.backs:
        t0 = max(0.0, t_fail - back)
        ep, robot, obstacles, k0, err = replay(config, seed, log, t0)
        _no_slip(robot)
        t0 = k0 * ep.dt_c
        path = _Path(_path_at(log, t0))
        s_escape = _conflict_progress(ep, log, path, t_fail, obstacles, at_pose) + params.pass_m
        result = _search(ep, robot, obstacles, t0, path, s_escape, params, rules)
        nodes += result.nodes
        if result.status == "escaped" or t0 == 0.0:
            break
    if result.status == "exhausted" and params.floors is not None:
        result.floor, extra = _name_floor(ep, robot, obstacles, t0, path, s_escape, params, rules,
                                          result.pruned)
        nodes += extra
    result.nodes = nodes
    result.failure_t = t_fail
    result.replay_error_m = err
    result.breach = breach
    result.seconds = time.perf_counter() - wall
    return result


def _name_floor(ep, robot, obstacles, t0, path, s_escape, params, rules: Rules, pruned):
    """(the floor that made an exhausted search so, segments simulated): the module docstring's
    relaxed searches from the same start (the search only ever clones its root state)."""
    cut = sorted((n for n in FLOORS if pruned.get(n)), key=lambda n: (-pruned[n], FLOORS.index(n)))
    nodes = 0
    if not cut:
        return "contact", 0
    for name in cut if len(cut) > 1 else []:
        res = _search(ep, robot, obstacles, t0, path, s_escape, params, rules.relaxed([name]))
        nodes += res.nodes
        if res.status == "escaped":
            return name, nodes
    res = _search(ep, robot, obstacles, t0, path, s_escape, params, rules.relaxed(cut))
    nodes += res.nodes
    if res.status == "escaped":
        return "+".join(cut), nodes
    return ("contact" if res.status == "exhausted" else "undecided"), nodes


def escape_trajectory(config, seed: int, log, result: OracleResult) -> np.ndarray:
    """(S, 2) positions of the oracle's escaping command sequence (empty when none)."""
    if result.status != "escaped" or not result.commands:
        return np.zeros((0, 2))
    ep, robot, obstacles, _, _ = replay(config, seed, log, result.start_t)
    _no_slip(robot)
    n_cyc = result.segment_cycles
    out = [robot.pose[:2].copy()]
    for t, v, w in result.commands:
        for c in range(n_cyc):
            ep.cycle(robot, obstacles, t + c * ep.dt_c, v, w, v == 0.0, None)
            out.append(robot.pose[:2].copy())
    return np.array(out)
