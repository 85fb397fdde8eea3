"""The one place the benchmark touches the simulator (``orchard_plugins.sim``).

- :func:`section_targets`: the simulator dataclasses scenario sections are checked against;
- :func:`world_geometry`: trunks, bounds and alley count for the geometry checks;
- :func:`episode_config`: a scenario and a seed -> the simulator's ``EpisodeConfig``;
- :func:`run_one`: one episode of one configuration -> figures (+ trace, decision times, bag).
"""
from __future__ import annotations

import dataclasses

from typing import Any, Dict, List, Optional, Tuple

import numpy as np

__all__ = ["section_targets", "check_planner_config", "obstacle_kinds", "world_geometry", "episode_config", "run_one",
           "error_figures", "reference_polyline", "config_of", "episode_log", "figures_from_log",
           "safety_series"]


def _sim():
    from orchard_plugins import sim

    return sim


#: EpisodeConfig fields a scenario sets through its own top-level keys (not through ``sim:``).
SCENARIO_KEYS = {"world": "world", "robot": "robot", "lidar": "sensor", "costmap": "costmap",
                 "obstacles": "obstacles", "route": "route", "reference_line": "reference",
                 "time_limit_factor": "time_limit_factor", "nominal_speed": "nominal_speed",
                 "goal_xy_tolerance": "goal_tolerance_xy",
                 "goal_yaw_tolerance": "goal_tolerance_yaw"}


def section_targets() -> Dict[str, Any]:
    """Scenario section -> simulator dataclass its keys are checked against (``sim`` is the
    rest of ``EpisodeConfig``: rates, re-plan timing, ...)."""
    sim = _sim()
    return {"world": sim.OrchardSpec, "robot": sim.RobotSpec, "sensor": sim.LidarSpec,
            "costmap": sim.CostmapSpec, "obstacle": sim.ObstacleSpec, "sim": sim.EpisodeConfig}


def check_planner_config(params: Dict[str, Any]) -> Optional[Tuple[str, str]]:
    """Build the planners of a ``planner_params`` dict once, as the simulator will; returns
    (section, message) of the first error ("ImprovedAStarPlanner", "ImprovedDWAPlanner" or
    "ImprovedDWAPlanner.tracker"), or None.

    Presets, parameter names and values are judged by the planners themselves.
    """
    import orchard_plugins as op
    from orchard_plugins.planner_config import ASTAR, DWA, TRACKER, split_planner_params

    args = split_planner_params(params)
    builders = ((ASTAR, lambda: op.ImprovedAStar(args.astar_preset, **args.astar)),
                (DWA, lambda: op.ImprovedDWA(args.dwa_preset, **args.dwa)),
                (f"{DWA}.{TRACKER}", lambda: op.ObstacleTracker(args.dwa_preset, **args.tracker)))
    for section, build in builders:
        try:
            build()
        except (TypeError, ValueError, RuntimeError) as exc:
            return section, str(exc)
    return None


def obstacle_kinds() -> Tuple[str, ...]:
    from orchard_plugins.sim import obstacles

    return tuple(obstacles.KINDS)


def _world(scenario, rng=None):
    sim = _sim()
    spec = sim.OrchardSpec.from_dict(dict(scenario.world))
    return sim.OrchardWorld(spec, rng)


def world_geometry(scenario) -> Dict[str, Any]:
    """Keyword arguments of :func:`~.scenario.check_geometry` for the scenario's orchard (drawn
    with its first seed)."""
    world = _world(scenario, np.random.default_rng(scenario.seed))
    half_width = float(scenario.robot.get("width", 0.50)) / 2.0
    discs, _ = world.discs()
    return {"trunks": discs, "bounds": world.bounds(), "n_alleys": world.n_alleys,
            "half_width": half_width}


def reference_polyline(scenario, world=None) -> Optional[np.ndarray]:
    """(N, 2) reference line of a scenario (alley centre line or explicit points); None when the
    reference is the current global path."""
    ref = scenario.reference
    if ref.kind == "line":
        return np.asarray(ref.points, dtype=float)
    if ref.kind == "alley":
        world = world or _world(scenario)
        return world.alley_centerline(ref.alley)
    return None


def error_figures(cause: str) -> Dict[str, Any]:
    """Figures of an episode that could not be run (the simulator raised): kept, never dropped."""
    from .metrics import FIGURES

    figs: Dict[str, Any] = {name: None for name in FIGURES}
    figs.update(safe_success_rate=0.0, success_rate=0.0, collision_rate=0.0, trunk_collisions=0,
                replans=0, stops=0, outcome="error", cause=cause, floors_broken=[],
                first_breach_t=None, safety_cause=None)
    return figs


def episode_config(scenario):
    """The simulator's ``EpisodeConfig`` of a scenario (the seed goes to ``run_episode``)."""
    sim = _sim()
    # Every waypoint gets a yaw: the file's, or the heading of the segment into it. Intermediate
    # yaws are not checked unless sim.waypoint_yaw_check is set, but the planner is handed each
    # waypoint as its goal and rejects a NaN yaw (non_finite_goal).
    route = [tuple(scenario.route.start)] + [tuple(p) for p in scenario.route.poses()]
    d = {"world": dict(scenario.world), "robot": dict(scenario.robot),
         "lidar": dict(scenario.sensor), "costmap": dict(scenario.costmap),
         "obstacles": [dict(o) for o in scenario.obstacles], "route": route,
         "reference_line": reference_polyline(scenario),
         "time_limit_factor": scenario.time_limit_factor,
         "nominal_speed": scenario.nominal_speed,
         "goal_xy_tolerance": scenario.goal_tolerance_xy,
         "goal_yaw_tolerance": scenario.goal_tolerance_yaw, **scenario.sim}
    return sim.EpisodeConfig.from_dict(d)


def safety_series(log) -> Optional[Dict[str, Any]]:
    """The per-physics-step series of an EpisodeLog as :func:`~.metrics.safety_figures` takes
    them (None for a log without them)."""
    if getattr(log, "step_t", None) is None:
        return None
    return dict(step_t=log.step_t, trunk=log.step_trunk_clearance, static=log.step_static_clearance,
                person=log.step_person_clearance, approach=log.step_person_approach)


def figures_from_log(log, floors=None) -> Dict[str, Any]:
    """Every figure of one EpisodeLog, plus its outcome and cause; ``floors``: the scenario's
    SafetyFloors (None: the defaults)."""
    from .metrics import episode_figures_from_series

    ttg = float(log.time_to_goal)
    figs = episode_figures_from_series(
        t=log.t, lateral_distance=log.lateral_deviation, path_distance=log.path_distance,
        w_cmd=log.cmd[:, 1], w_actual=log.odom_twist[:, 1], v_cmd=log.cmd[:, 0],
        decision_ms=log.decision_ms, clearance=log.min_trunk_clearance,
        obstacle_clearance=log.min_obstacle_clearance, distance_m=float(log.distance),
        outcome=str(log.outcome), cause=str(log.cause),
        time_to_goal_s=ttg if np.isfinite(ttg) else None, replans=int(log.replans),
        success=log.outcome == "success", safety=safety_series(log), floors=floors)
    figs["outcome"] = str(log.outcome)
    figs["cause"] = str(log.cause)
    return figs


def trace_from_log(log) -> Dict[str, Any]:
    """The time series the report plots (trajectories, deviation, Fig. 8 velocities)."""
    from orchard_plugins.analysis.metrics import cumulative_distance

    xy = np.asarray(log.pose_true[:, :2], dtype=float)
    ok = np.isfinite(xy).all(axis=1)
    s = np.full(len(xy), np.nan)
    s[ok] = cumulative_distance(xy[ok])
    boxes = []
    for o in log.static_objects or []:
        if getattr(o, "is_box", False):
            from orchard_plugins.sim.geometry import box_corners

            boxes.append(np.asarray(box_corners(np.array([[o.x, o.y, o.length / 2,
                                                           o.width / 2, o.yaw]])))[0])
    w, h = log.world_size
    return {"seed": int(log.seed), "outcome": str(log.outcome), "cause": str(log.cause),
            "t": np.asarray(log.t), "x": xy[:, 0], "y": xy[:, 1], "s": s,
            "lateral": np.asarray(log.lateral_deviation),
            "v_cmd": log.cmd[:, 0], "w_cmd": log.cmd[:, 1],
            "v_act": log.odom_twist[:, 0], "w_act": log.odom_twist[:, 1],
            "plans": [np.asarray(p)[:, :2] for _, p in log.global_plans],
            "obstacles": np.asarray(log.obstacle_xy),
            "obstacle_radii": [] if log.obstacle_radii is None else
            [float(r) for r in log.obstacle_radii],
            "trunks": np.asarray(log.trunks), "boxes": boxes, "bounds": (0.0, 0.0, w, h)}


def config_of(scenario, config: str):
    """The EpisodeConfig of one configuration (the scenario's, with its ``perception`` and its
    ``safety_layer`` switch)."""
    cfg = episode_config(scenario)
    pc = scenario.configs[config]
    if pc.perception is not None:
        cfg.perception = pc.perception
    if getattr(pc, "safety_layer", None) is not None:
        cfg.safety_layer = dataclasses.replace(cfg.safety_layer, enabled=bool(pc.safety_layer))
    return cfg


def episode_log(scenario, config: str, seed: int, *, record: bool = False, planners=None):
    """(EpisodeConfig, EpisodeLog) of one episode of configuration ``config`` (``planners`` as
    in :func:`run_one`); the same seed gives the same log every time."""
    from orchard_plugins.sim import run_episode

    cfg = config_of(scenario, config)
    params = scenario.configs[config].planner_params()
    driver = None if planners is None else planners(params)
    return cfg, run_episode(cfg, int(seed), params, record=record, planners=driver)


def run_one(scenario, config: str, seed: int, *, bag_path: Optional[str] = None,
            keep_trace: bool = False, planners=None):
    """One episode of configuration ``config`` with ``seed``.

    ``planners``: None for the project's planners, or a callable ``planner_params -> object``
    with the simulator's planner interface (``run_episode(planners=...)``) to benchmark other
    planners (or a test double). Returns (figures, trace or None, decision_ms, bag path or
    None); the bag is written with ``EpisodeLog.write_bag`` when ``bag_path`` is given (the
    episode is then recorded).
    """
    _, log = episode_log(scenario, config, seed, record=bag_path is not None, planners=planners)
    figures = figures_from_log(log, getattr(scenario, "safety", None))
    bag = None
    if bag_path is not None:
        import pathlib

        pathlib.Path(bag_path).parent.mkdir(parents=True, exist_ok=True)
        bag = str(log.write_bag(bag_path) or bag_path)
    trace = trace_from_log(log) if keep_trace else None
    return figures, trace, np.asarray(log.decision_ms, dtype=float), bag
