"""The closed loop: world, obstacles, lidar, robot, costmaps and the planners, one episode.

Per control cycle (``controller_hz``, 10 Hz): localisation estimate -> every scan completed since
the last cycle goes into the obstacle layer and the obstacle tracker (sensor data only: the
planners never see the true obstacle states, unless ``perception`` is "ground_truth", see
:mod:`.ground_truth`) -> waypoint / goal check -> re-plan when the DWA asks for it (mode 'replan'),
when it has no valid command, or when the remaining global path is blocked
(``costmaps.path_blocked``), as the planning gate allows (``planning_gate``, the navigation node's
too, with the simulator's rules) -> local planner on the rolling local costmap -> cmd_vel with
command latency. Physics and collision checks run at ``physics_hz`` (50 Hz) in between; the
lidar's beams are cast at their own times along the way (:mod:`.physics`, the step the ROS
simulator node advances too).

Random streams: one ``SeedSequence(seed)`` spawns independent generators for the world, the
obstacles, the lidar noise and the robot noise, so one seed gives every planner configuration
the same world and obstacle draws, and the same seed gives an identical log.
"""
from __future__ import annotations

import math
import time
from typing import Callable, List, Optional

import numpy as np

from ..se2 import compose, relative, wrap_angle
from ..costmaps import LETHAL_POSES, OrchardCostmaps, path_blocked, standing_track_layer_on
from ..planner_config import planner_sections, split_planner_params
from ..planning_gate import PlanningGate, local_planner_cause
from .episode import EpisodeConfig, EpisodeLog, SafetySeries
from .ground_truth import GroundTruthPerception
from .safety import SimSafetyLayer
from .lidar import Lidar
from .scan_filter import ScanPersistence
from .obstacles import MovingObstacle, draw_obstacles
from .physics import Physics
from .planners import DefaultPlanners, LocalCommand, PlanFailed, smooth_joined_path, tracker_param_default
from .robot import Robot
from .world import OrchardWorld, polyline_distance

__all__ = ["run_episode", "build_world"]


def _streams(seed: int):
    ss = np.random.SeedSequence(int(seed))
    world, obstacles, lidar, robot = ss.spawn(4)
    return (np.random.default_rng(world), np.random.default_rng(obstacles),
            np.random.default_rng(lidar), np.random.default_rng(robot))


def build_world(config: EpisodeConfig, seed: int):
    """The world and obstacles an episode with this seed runs in (same draws as run_episode)."""
    rw, ro, _, _ = _streams(seed)
    world = OrchardWorld(config.world, rw)
    route = np.asarray(config.route, dtype=float)
    obstacles = draw_obstacles(config.obstacles, world, ro, (float(route[:, 0].min()), float(route[:, 0].max())))
    return world, obstacles


def _guard_scans(persist, scans, odom_history, mount):
    """The scans the safety layer gets: as cast, or through the grass filter (beam poses in the
    odometry frame, which is continuous from one scan to the next)."""
    if persist is None:
        return scans
    out = []
    for sc in scans:
        od = odom_history.at(sc.stamp + np.arange(sc.ranges.size) * sc.time_increment)
        out.append(persist.filter(sc, compose(od, np.asarray(mount)[None, :])))
    return out


def _nearest_index(path: np.ndarray, xy) -> int:
    d = (path[:, 0] - xy[0]) ** 2 + (path[:, 1] - xy[1]) ** 2
    return int(np.argmin(d))


def _plan_goal(route: np.ndarray, i: int, start) -> np.ndarray:
    """The goal pose handed to the global planner for waypoint ``i``: a position-only waypoint
    (NaN yaw) gets the heading toward the next waypoint (or, for the last, from the start)."""
    g = route[i].copy()
    if math.isnan(g[2]):
        nxt = route[i + 1] if i + 1 < len(route) else None
        if nxt is not None and math.hypot(nxt[0] - g[0], nxt[1] - g[1]) > 1e-9:
            g[2] = math.atan2(nxt[1] - g[1], nxt[0] - g[0])
        else:
            g[2] = math.atan2(g[1] - start[1], g[0] - start[0])
    return g


_THROUGH_RADIUS = 1.0   #: [m] a driven-through waypoint is passed only within this distance


def _drive_through(route: np.ndarray, i: int, max_turn: float) -> bool:
    """True when intermediate waypoint ``i`` is driven through: it is not the final one and the
    heading change between the straight legs i-1 -> i and i -> i+1 is at most ``max_turn``."""
    if max_turn <= 0 or i <= 0 or i >= len(route) - 1:
        return False
    a = route[i, :2] - route[i - 1, :2]
    b = route[i + 1, :2] - route[i, :2]
    if math.hypot(*a) < 1e-9 or math.hypot(*b) < 1e-9:
        return False
    return abs(wrap_angle(math.atan2(b[1], b[0]) - math.atan2(a[1], a[0]))) <= max_turn + 1e-12


def run_episode(config: EpisodeConfig, seed: int, planner_params: Optional[dict] = None,
                record: bool = False, planners=None,
                progress: Optional[Callable[[float, np.ndarray, int], None]] = None,
                extend: Optional[Callable[[float, np.ndarray, np.ndarray], Optional[np.ndarray]]] = None) -> EpisodeLog:
    """Runs one closed-loop episode and returns its EpisodeLog.

    Args:
        config: the EpisodeConfig (validated here).
        seed: the episode seed (world, obstacles, sensor and robot noise).
        planner_params: {"ImprovedAStarPlanner": {...}, "ImprovedDWAPlanner": {..., "tracker":
            {...}}} for the planners, the ROS parameters' shape (``orchard_plugins.planner_config``).
        record: also keep scans, odometry and tracks, enough for ``EpisodeLog.write_bag``.
        planners: an object with the DefaultPlanners interface (plan, compute, track,
            tracks_array, reset) to drive instead of the project's planners (tests).
        progress: called every control cycle with (t, true pose, current waypoint index)
            (progress bars of a coverage job).
        extend: called when the final waypoint is reached, with (t, the estimated poses so far
            (k, 3), their waypoint indices (k,)); waypoints (M, 3) it returns (NaN yaw:
            position only) are appended to the route and driven on in the same episode (a
            cover job's patch passes over what it missed), None ends the episode.

    Intermediate waypoints: a waypoint whose turn (between the straight legs into and out of
    it) is at most ``config.waypoint_through_max_turn`` is driven through without stopping:
    the path handed to the local planner continues past it by the leg to the next waypoint
    (planned when the path to it is; the joint is rounded by the core's eq. 7 smoother), and the waypoint counts as reached when the pose is
    within ``goal_xy_tolerance`` of it or, within 1 m of it, projects beyond it on that path; the robot then keeps
    driving on the already planned leg (no planner reset, no new plan). A sharper turn (or
    ``waypoint_through_max_turn`` 0) is approached as a goal: the robot brakes to it, the
    planners are reset and the next leg is planned from the pose reached.
    """
    wall0 = time.perf_counter()
    config.validate()
    planner_params = planner_sections(planner_params, stacklevel=2)  # the former shape, converted
    rw, ro, rl, rr = _streams(seed)
    world = OrchardWorld(config.world, rw)
    route = np.asarray(config.route, dtype=float)
    obstacles: List[MovingObstacle] = draw_obstacles(
        config.obstacles, world, ro, (float(route[:, 0].min()), float(route[:, 0].max())))
    lidar = Lidar(config.lidar, rl)
    robot = Robot(config.robot, tuple(route[0]), rr)
    rs = config.robot
    hl, hw = rs.half_length, rs.half_width
    cms = OrchardCostmaps(world.static_costs(), (0.0, 0.0), config.costmap, (hl, hw))
    track_layer = standing_track_layer_on(config.costmap, planner_params)
    track_min_age = _tracker_param(planner_params, "moving_min_age")
    track_max_speed = _tracker_param(planner_params, "moving_speed_on")
    P = planners if planners is not None else DefaultPlanners(planner_params)
    P.reset()
    # the independent safety layer between the planner's command and the wheels (raw scan)
    guard = SimSafetyLayer(config.safety_layer, config.robot, config.lidar) if config.safety_layer.enabled else None
    persist = (ScanPersistence(config.scan_persistence, config.scan_persistence_radius)
               if config.scan_persistence else None)   # the robot's filter for grass returns
    # the grass filter is a laser filter: the safety layer reads its output too (its own
    # history, in the odometry frame, whatever the perception)
    guard_persist = (ScanPersistence(config.scan_persistence, config.scan_persistence_radius)
                     if config.scan_persistence and guard is not None else None)

    dt_c = 1.0 / config.controller_hz
    n_sub = int(round(config.physics_hz / config.controller_hz))
    dt_p = dt_c / n_sub
    t_limit = config.time_limit()
    n_max = int(math.ceil(t_limit / dt_c)) + 1
    # with ground-truth perception a scan is only recorded (for the bag): not cast unless it is
    physics = Physics(world, robot, obstacles, lidar, dt_p, t0=0.0, capacity=n_max * n_sub + 2,
                      cast_scans=config.perception != "ground_truth" or record or guard is not None)

    # logs (preallocated; trimmed at the end)
    K = len(obstacles)
    L = {k: np.full((n_max,) + shp, np.nan) for k, shp in (
        ("t", ()), ("pose_true", (3,)), ("pose_est", (3,)), ("cmd", (2,)), ("odom_twist", (2,)),
        ("true_twist", (2,)), ("decision_ms", ()), ("core_ms", ()), ("lateral_deviation", ()),
        ("path_distance", ()), ("min_trunk_clearance", ()), ("min_obstacle_clearance", ()),
        ("obstacle_xy", (K, 2)), ("waypoint_index", ()), ("lateral_error", ()))}
    modes: List[str] = []
    safety = SafetySeries()   # per physics step, for the safety figures
    plan_index = np.full(n_max, -1, dtype=np.int64)   # global plan in use at each cycle
    odom_log = np.full((n_max, 3), np.nan) if record else None
    scans_log = [] if record else None
    tracks_log = [] if record else None
    global_plans: list = []
    local_plans: list = []

    wp_i = 1
    path: Optional[np.ndarray] = None
    path_wp = 0              # waypoint the current path leads to
    replans = 0
    gate = PlanningGate(config.planning_rules())
    replan_lateral_error = _replan_lateral_error(P)
    outcome, cause, t_goal, t_coll, v_coll = "timeout", "timeout", math.nan, math.nan, math.nan
    distance = 0.0
    pending_scans = []       # revolutions completed by the last cycle's physics
    tracks = []

    def est_at(stamp: float) -> np.ndarray:
        # the TF at the scan stamp: true pose then, plus the current localisation error
        p = physics.history.at(np.array([stamp]))[0]
        e = p + (robot.estimate() - robot.pose)
        e[2] = wrap_angle(e[2])
        return e

    def plan_if_due(t: float, start):
        """Plans to the current waypoint when the gate says so; a failure keeps the old path
        (the gate keeps the patience clock). A new plan to the same waypoint counts as a re-plan."""
        nonlocal path, path_wp, replans
        if gate.due(t) is None:
            return
        try:
            new = P.plan(cms.global_costmap(), start, _plan_goal(route, wp_i, start))
        except PlanFailed as e:
            gate.failed(t, str(e))
            return
        if path is not None and path_wp == wp_i:
            replans += 1
        path, path_wp = _through(new), wp_i
        gate.planned(t)
        global_plans.append((t, path.copy()))

    truth = None
    if config.perception == "ground_truth":
        truth = GroundTruthPerception(world, obstacles, cms, config.costmap.obstacle_range,
                                      config.lidar.range_max, _max_track_radius(planner_params),
                                      _tracker_param(planner_params, "moving_displacement"))
    lidar_mount = np.array([config.lidar.mount_x, config.lidar.mount_y, config.lidar.mount_yaw])

    junction: Optional[int] = None   # index of waypoint wp_i in `path` when it is driven through
    wp_goal = route[wp_i, :2].copy()  # where the path to waypoint wp_i ends (see _through)

    def _through(new: np.ndarray) -> np.ndarray:
        """``new`` (a path ending at waypoint wp_i) continued by the leg to the next waypoint when
        wp_i is driven through (``_drive_through``), so the local planner does not brake at it.

        Where the path ends is waypoint wp_i from now on (``wp_goal``): a waypoint that an
        obstacle covers is moved by the global planner to the nearest free cell within its
        default_tolerance, and the robot is to reach that cell, as move_base's local planner
        reaches the end of its plan. The leg on starts there too: from the waypoint itself,
        inside the obstacle's clearance, it led back into the obstacle, and the robot crept
        toward a waypoint it could never reach to within the goal tolerance."""
        nonlocal junction, wp_goal
        junction = None
        wp_goal = _planned_goal(route[wp_i], new)
        if not _drive_through(route, wp_i, config.waypoint_through_max_turn):
            return new
        leg_start = _plan_goal(route, wp_i, route[wp_i - 1])
        leg_start[:2] = wp_goal
        try:
            leg = P.plan(cms.global_costmap(), leg_start, _plan_goal(route, wp_i + 1, route[wp_i]))
        except PlanFailed:
            return new
        joined = np.concatenate([new, leg[1:]])
        gp = getattr(P, "global_planner", None)
        if gp is not None:     # round the corner at the joint like the planner's own (eq. 7)
            smooth = smooth_joined_path(joined, gp.distance_field, gp.params.smoother_params())
            if smooth is not None:
                joined = smooth
        junction = _nearest_index(joined, wp_goal)
        return joined

    k = 0
    t = 0.0
    est = robot.estimate()
    plan_if_due(0.0, est)   # the first goal; a failure is retried in the loop until planner_patience_s
    while outcome == "timeout" and k < n_max:
        t = k * dt_c
        if t > t_limit + 1e-9:
            break
        # localised once per control cycle (the ROS node does it every physics step): its
        # error shares the robot's random stream with the slip, so it stays where it was drawn
        est = robot.localize(dt_c) if k > 0 else est
        start_state = (robot.pose.copy(), (robot.enc_v, robot.enc_w), (robot.true_v, robot.true_w))
        # ---- sensing: scans completed since the last cycle (perception "ground_truth": the
        # true obstacle states instead, every cycle; scans are cast only to be recorded)
        if truth is not None:
            tracks = truth.update(t, compose(robot.pose[None, :], lidar_mount[None, :])[0])
        for sc in ([] if truth is not None else pending_scans):
            sp = est_at(sc.stamp)
            lm = config.lidar
            mount = np.array([lm.mount_x, lm.mount_y, lm.mount_yaw])
            # Per-beam laser poses as the TF tree gives them (laser_geometry's high-fidelity
            # projection that costmap_2d uses): the map pose at the stamp moved by the odometry
            # between the stamp and each beam's time. The costmaps and the tracker both take
            # them: with the scan's one pose, a turning robot's far returns miss their trunks
            # and are tracked as obstacles that are not there.
            bt = sc.stamp + np.arange(sc.ranges.size) * sc.time_increment
            od = physics.odom_history.at(bt)
            beams = compose(compose(sp[None, :], relative(od[0], od)), mount[None, :])
            seen = persist.filter(sc, beams) if persist is not None else sc   # (the bag: raw)
            if track_layer:   # the tracks so far; this scan's ray-tracing clears what it sees
                cms.mark_standing_tracks(tracks, track_min_age, track_max_speed, beams)
            cms.update_scan(seen.ranges, seen.angle_min, seen.angle_increment, beams, seen.range_min)
            tracks = P.track(seen, beams, cms.static_costmap)
            if record:
                scans_log.append((sc.stamp, sc.ranges.copy()))
        if truth is not None and record:
            scans_log.extend((sc.stamp, sc.ranges.copy()) for sc in pending_scans)
        sensed = bool(pending_scans) or truth is not None
        if sensed and record:
            tracks_log.append((t, P.tracks_array(tracks)))
        cms.clear_footprint(est)

        # ---- waypoint and goal checks (on the estimated pose, as the robot knows it)
        goal = route[wp_i]
        final = wp_i == len(route) - 1
        gx, gy = wp_goal if path_wp == wp_i else goal[:2]
        d_goal = math.hypot(est[0] - gx, est[1] - gy)
        yaw_ok = (math.isnan(goal[2]) or (not final and not config.waypoint_yaw_check)
                  or abs(wrap_angle(est[2] - goal[2])) <= config.goal_yaw_tolerance)
        # a waypoint driven through is passed once the pose projects beyond it on the path
        passed = (junction is not None and path_wp == wp_i and path is not None
                  and d_goal <= _THROUGH_RADIUS and _nearest_index(path, est) >= junction)
        if final and extend is not None and d_goal <= config.goal_xy_tolerance and yaw_ok:
            more = extend(t, L["pose_est"][:k].copy(), L["waypoint_index"][:k].copy())
            if more is not None and len(more):
                route = np.vstack([route, np.asarray(more, dtype=float).reshape(-1, 3)])
                final = False
        if (d_goal <= config.goal_xy_tolerance and yaw_ok) or passed:
            if final:
                outcome, cause, t_goal = "success", "success", t
            elif junction is not None and path_wp == wp_i:
                # drive through: keep the already planned leg, no stop, no planner reset
                rest = path[junction:]
                wp_i += 1
                path, path_wp = _through(rest), wp_i
                global_plans.append((t, path.copy()))
            else:
                wp_i += 1
                P.reset()
                gate.new_goal()
                plan_if_due(t, est)
        if progress is not None:
            progress(t, robot.pose, wp_i)
        if outcome != "timeout":
            _log_cycle(L, modes, k, t, start_state, est, (0.0, 0.0), math.nan, math.nan, "goal_reached",
                       math.nan, path, config, obstacles, wp_i, math.nan, math.nan)
            plan_index[k] = len(global_plans) - 1
            k += 1
            break

        # ---- a failed plan is retried when the gate says (every replan_min_interval_s, as
        # move_base's planner_frequency), until the patience runs out
        plan_if_due(t, est)
        # ---- blocked path (the global costmap changes only when a scan came in): the global
        # planner's own test (a remaining path point within its path_check_clearance of a
        # lethal cell: it would not make this path now), else remaining path poses on lethal
        # cells; lookahead_check_m is the length of either (the first's beyond the footprint
        # and the clearance, the second's from the pose nearest the robot)
        if sensed and path is not None and gate.blocked_test_due(t):
            if path_blocked(cms, path, est, skip=math.hypot(hl, hw), check=getattr(P, "check_path", None),
                            distance=config.lookahead_check_m, ahead=config.lookahead_check_m, tracks=tracks,
                            without_check=LETHAL_POSES):
                gate.request("blocked")
                plan_if_due(t, est)

        # ---- local planner (no plan to the current waypoint yet: stand still, as move_base)
        if gate.following:
            lc = cms.local_costmap(est)
            w0 = time.perf_counter()
            cmd = P.compute(lc, est, (robot.enc_v, robot.enc_w), path, tracks)
            dec_ms = (time.perf_counter() - w0) * 1e3
        else:
            cmd = LocalCommand(v=0.0, w=0.0, mode="no_plan", trajectory=None, compute_ms=math.nan,
                               lateral_error=math.nan, replan=False)
            dec_ms = math.nan
        wants = getattr(cmd, "replan", False) or cmd.mode in ("replan", "no_valid_command")
        if wants:
            gate.request(local_planner_cause(cmd.mode, cmd.lateral_error, replan_lateral_error))
            plan_if_due(t, est)
        if gate.expired(t):
            outcome = cause = "no_plan"
        v_cmd, w_cmd = (cmd.v, cmd.w)
        if not (math.isfinite(v_cmd) and math.isfinite(w_cmd)):
            v_cmd, w_cmd = 0.0, 0.0
        brake = cmd.mode in ("stop", "no_valid_command", "no_plan")
        if guard is not None:   # whatever the planner decided: the latest raw scan has the last word
            guard.update(_guard_scans(guard_persist, pending_scans, physics.odom_history,
                                      lidar_mount), physics.odom_history)
            v_cmd, w_cmd, stopped = guard.filter(t, v_cmd, w_cmd, (robot.enc_v, robot.enc_w))
            brake = brake or stopped
        robot.command(t, v_cmd, w_cmd, brake)
        if cmd.trajectory is not None:
            local_plans.append((t, cmd.trajectory))
        if record:
            odom_log[k] = robot.odom

        # ---- physics until the next cycle: its n_sub steps in one call, so that their
        # collision checks are one batch; the cycle's figures stop at the first contact
        ph = physics.step(t, n_sub)
        pending_scans = ph.scans
        hit = ph.first_contact()
        last = n_sub - 1 if hit is None else hit
        distance += float(ph.distances[:last + 1].sum())
        min_trunk = float(ph.trunk_clearance[:last + 1].min())
        min_obs = float(ph.other_clearance[:last + 1].min())
        safety.add(ph, last)
        if hit is not None:
            cause = ("collision:trunk" if ph.trunk_clearance[hit] <= 0.0
                     else f"collision:obstacle:{ph.nearest_other[hit]}")
            outcome, t_coll, v_coll = "collision", float(ph.times[hit]), float(ph.speeds[hit])
        _log_cycle(L, modes, k, t, start_state, est, (v_cmd, w_cmd), dec_ms, cmd.compute_ms, cmd.mode,
                   cmd.lateral_error, path, config, obstacles, wp_i, min_trunk, min_obs)
        plan_index[k] = len(global_plans) - 1
        k += 1

    n = k
    _path_metrics(L, n, plan_index, global_plans, config.reference_line)
    out = {key: arr[:n] for key, arr in L.items()}
    ref = None if config.reference_line is None else np.asarray(config.reference_line, dtype=float)
    log = EpisodeLog(
        **out, mode=np.array(modes[:n], dtype=object), global_plans=global_plans, local_plans=local_plans,
        outcome=outcome, cause=cause, time_to_goal=t_goal, distance=distance, replans=replans,
        collision_time=t_coll, collision_speed=v_coll, seed=int(seed), obstacle_names=[o.name for o in obstacles],
        obstacle_radii=np.array([o.bounding_radius for o in obstacles]), trunks=world.trunks.copy(),
        static_objects=list(world.objects), route=route.copy(), reference_line=ref,
        world_size=(world.width, world.height), wall_time_s=time.perf_counter() - wall0,
        scans=scans_log, odom_pose=None if odom_log is None else odom_log[:n], tracks=tracks_log,
        scan_info=None if not record else dict(
            angle_min=lidar.spec.angle_min, angle_increment=lidar.spec.angle_increment,
            time_increment=lidar.spec.time_increment, scan_time=lidar.spec.period,
            range_min=lidar.spec.range_min, range_max=lidar.spec.range_max),
        laser_mount=(config.lidar.mount_x, config.lidar.mount_y, config.lidar.mount_yaw),
        plan_name=config.plan_name, **safety.fields())
    if guard is not None:
        log.safety_layer = guard.summary()
    return log


def _planned_goal(waypoint: np.ndarray, path: np.ndarray) -> np.ndarray:
    """(x, y) where ``path``, planned to ``waypoint``, ends: the waypoint itself unless the
    planner moved it (its goal cell was not free: default_tolerance)."""
    end = np.asarray(path[-1, :2], dtype=float)
    if math.hypot(end[0] - waypoint[0], end[1] - waypoint[1]) > 1e-6:
        return end.copy()
    return np.asarray(waypoint[:2], dtype=float).copy()


def _tracker_param(planner_params: Optional[dict], name: str) -> float:
    """The tracker parameter ``name`` of this episode (its override, else the default)."""
    tr = split_planner_params(planner_params).tracker
    return float(tr[name]) if name in tr else float(tracker_param_default(name))


def _max_track_radius(planner_params: Optional[dict]) -> float:
    """[m] the tracker's max_cluster_radius (objects wider are not tracked)."""
    return _tracker_param(planner_params, "max_cluster_radius")


def _replan_lateral_error(P) -> float:
    """[m] the local planner's replan_lateral_error, which names the cause of its re-plan
    requests (inf for planners without one: their requests count as "blocked")."""
    params = getattr(getattr(P, "local_planner", None), "params", None)
    return float(getattr(params, "replan_lateral_error", math.inf))


def _log_cycle(L, modes, k, t, start_state, est, cmd, dec_ms, core_ms, mode, lat_err, path, config,
               obstacles, wp_i, min_trunk, min_obs):
    p, odom_tw, true_tw = start_state
    L["t"][k] = t
    L["pose_true"][k] = p
    L["pose_est"][k] = est
    L["cmd"][k] = cmd
    L["odom_twist"][k] = odom_tw
    L["true_twist"][k] = true_tw
    L["decision_ms"][k] = dec_ms
    L["core_ms"][k] = core_ms
    L["lateral_error"][k] = lat_err
    L["waypoint_index"][k] = wp_i
    L["min_trunk_clearance"][k] = min_trunk
    L["min_obstacle_clearance"][k] = min_obs
    modes.append(str(mode))
    for i, o in enumerate(obstacles):
        L["obstacle_xy"][k, i] = o.position(t)


def _path_metrics(L, n, plan_index, global_plans, reference_line):
    """Distance of the true pose to the global path in use at each cycle, and to the reference
    line (None: that same path), computed in one batch per plan."""
    p = L["pose_true"][:n, :2]
    pd = np.full(n, np.nan)
    for j, (_, plan) in enumerate(global_plans):
        sel = np.where(plan_index[:n] == j)[0]
        if sel.size:
            pd[sel] = polyline_distance(p[sel], plan)
    L["path_distance"][:n] = pd
    if reference_line is None:
        L["lateral_deviation"][:n] = pd
    else:
        L["lateral_deviation"][:n] = polyline_distance(p, np.asarray(reference_line, dtype=float))
