"""The standalone navigation stack without ROS: costmaps from a map and laser scans, the
improved A* and improved DWA from the core, the obstacle tracker, and the decisions move_base
takes between them (goal validation, the blocked-path test; when to plan again is
``planning_gate``'s, the simulator's too). ``nav_node`` wraps it in move_base's ROS interface;
tests drive it directly too.

Every algorithm here is the core's (through ``orchard_plugins``' Python front ends) or the
costmap layers (``orchard_plugins.costmaps``, costmap_2d's layers on numpy arrays with the
core's inflation, which the simulator uses too): this module only wires them.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .. import global_planner as gp
from .. import local_planner as lp
from ..costmaps import (INSCRIBED, INSCRIBED_SAMPLES, CostmapSpec, OrchardCostmaps, path_blocked,
                        standing_track_layer_on)
from ..planner_config import ASTAR, DWA, split_planner_params
# PlanningGate and REPLAN_CAUSES lived here: imported from here they still work
from ..planning_gate import REPLAN_CAUSES, PlanningGate, PlanningRules  # noqa: F401

__all__ = ["NavParams", "GoalCheck", "NavCore", "PlanningGate", "footprint_half_sizes", "costmap_spec_from_params"]


@dataclass
class NavParams:
    """The standalone node's own parameters (move_base's names and defaults where it has them,
    except controller_patience: move_base's is 15 s, config/move_base.yaml sets 5 s)."""

    controller_frequency: float = 10.0  #: [Hz] control cycles
    planner_frequency: float = 0.0      #: [Hz] planning rate; 0: on a new goal and when asked
    planner_patience: float = 5.0       #: [s] failing plans before the goal is aborted
    max_planning_retries: int = -1      #: failed plans in a row before the goal is aborted (-1: no limit)
    controller_patience: float = 5.0    #: [s] without a valid command before the goal is aborted
    sensor_timeout: float = 1.0         #: [s] a /scan or /odom older than this stops the robot
    blocked_check_distance: float = 3.0  #: [m] of the remaining path checked for new obstacles
    max_replans: int = 50               #: re-plans of one goal (asked ones) before it is aborted

    def validate(self):
        for n in ("controller_frequency", "planner_patience", "controller_patience",
                  "sensor_timeout", "blocked_check_distance"):
            v = getattr(self, n)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"~{n} must be finite and > 0, got {v!r}")
        f = self.planner_frequency
        if not (isinstance(f, (int, float)) and math.isfinite(f) and f >= 0):
            raise ValueError(f"~planner_frequency must be finite and >= 0, got {f!r}")
        for n, lo in (("max_replans", 0), ("max_planning_retries", -1)):
            v = getattr(self, n)
            # move_base documents max_planning_retries as "-1.0": an integral float is accepted
            if (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)
                    or v != int(v) or v < lo):
                raise ValueError(f"~{n} must be an integer >= {lo}, got {v!r}")
            setattr(self, n, int(v))

    def planning_rules(self) -> PlanningRules:
        """When to plan, re-plan and give up: move_base's rules with these parameters."""
        return PlanningRules.move_base(self.planner_frequency, self.planner_patience,
                                       self.max_planning_retries, self.max_replans)


def footprint_half_sizes(footprint) -> Tuple[float, float]:
    """(half length, half width) [m] of a costmap_2d footprint polygon centred on base_link."""
    pts = np.asarray(footprint, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 3 or not np.isfinite(pts).all():
        raise ValueError(f"footprint must be >= 3 finite [x, y] points, got {footprint!r}")
    return float(np.abs(pts[:, 0]).max()), float(np.abs(pts[:, 1]).max())


def costmap_spec_from_params(common: dict, local: dict) -> CostmapSpec:
    """CostmapSpec from costmap_2d-style parameters: ``common`` as config/costmap.yaml,
    ``local`` as the local_costmap namespace (width, height)."""
    obs = dict(common.get("obstacle_layer") or {})
    infl = dict(common.get("inflation_layer") or {})
    sources = str(obs.get("observation_sources", "")).split()
    inf_is_valid = any(bool(dict(obs.get(s) or {}).get("inf_is_valid", False)) for s in sources)
    d = CostmapSpec()
    return CostmapSpec.from_dict(dict(
        resolution=float(common.get("resolution", d.resolution)),
        local_width=float(local.get("width", d.local_width)),
        local_height=float(local.get("height", d.local_height)),
        obstacle_range=float(obs.get("obstacle_range", d.obstacle_range)),
        raytrace_range=float(obs.get("raytrace_range", d.raytrace_range)),
        inf_is_valid=inf_is_valid,
        inflation_radius=float(infl.get("inflation_radius", d.inflation_radius)),
        cost_scaling_factor=float(infl.get("cost_scaling_factor", d.cost_scaling_factor)),
        standing_track_layer=_optional_bool(common, "standing_track_layer"),
    ))


def _optional_bool(d: dict, key: str) -> Optional[bool]:
    """``d[key]`` when it is a boolean, None when absent; anything else is a ValueError."""
    v = d.get(key)
    if v is None or isinstance(v, bool):
        return v
    raise ValueError(f"~global_costmap/{key} must be true or false, got {v!r}")


@dataclass
class GoalCheck:
    ok: bool
    reason: str = ""


class NavCore:
    """Costmaps, planners and tracker for one robot on one map."""

    def __init__(self, static_costs: np.ndarray, resolution: float, origin: Tuple[float, float],
                 costmap: CostmapSpec, footprint_half: Tuple[float, float],
                 astar_params: Optional[dict] = None, dwa_params: Optional[dict] = None):
        if abs(float(resolution) - costmap.resolution) > 1e-9:
            costmap = dataclasses.replace(costmap, resolution=float(resolution))
        self.costmaps = OrchardCostmaps(static_costs, origin, costmap, footprint_half)
        # the ~ImprovedAStarPlanner/ and ~ImprovedDWAPlanner/ dictionaries: the simulator's shape
        params = {ASTAR: dict(astar_params or {}), DWA: dict(dwa_params or {})}
        args = split_planner_params(params)
        self.astar = gp.ImprovedAStar(args.astar_preset, **args.astar)
        self.dwa = lp.ImprovedDWA(args.dwa_preset, **args.dwa)
        self.tracker = lp.ObstacleTracker(args.dwa_preset, **args.tracker)
        # standing tracks' discs in the costmaps (the simulator's rule: on unless traditional)
        self.track_layer = standing_track_layer_on(costmap, params)
        self.static_costmap = self.costmaps.static_costmap
        self.tracks: List = []
        self.path: Optional[np.ndarray] = None  # (N, 3) current global plan in the map frame

    # ------------------------------------------------------------------ sensing
    def add_scan(self, ranges, angle_min, angle_increment, sensor_pose, stamp, range_min=0.0):
        """Obstacle layer and tracker update from one scan: the laser's pose in the map frame,
        (x, y, yaw), or one per beam ((N, 3), ``local_planner.beam_poses``)."""
        if self.track_layer:   # the tracks so far; this scan's ray-tracing clears what it sees
            tp = self.tracker.params
            self.costmaps.mark_standing_tracks(self.tracks, tp.moving_min_age, tp.moving_speed_on,
                                               sensor_pose)
        self.costmaps.update_scan(ranges, angle_min, angle_increment, sensor_pose, range_min)
        self.tracks = self.tracker.update(np.asarray(ranges, dtype=np.float32), angle_min,
                                          angle_increment, sensor_pose, stamp, self.static_costmap)
        return self.tracker.last_result

    # ------------------------------------------------------------------ decisions
    def check_goal(self, goal: Sequence[float]) -> GoalCheck:
        """A goal the robot cannot stand on is refused: not finite, off the map, or inside an
        obstacle or its inscribed radius on the global costmap."""
        x, y, yaw = (float(v) for v in goal)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            return GoalCheck(False, f"goal ({x}, {y}, {yaw}) is not finite")
        cm = self.costmaps
        ix = math.floor((x - cm.origin[0]) / cm.res)
        iy = math.floor((y - cm.origin[1]) / cm.res)
        h, w = cm.static.shape
        if not (0 <= ix < w and 0 <= iy < h):
            return GoalCheck(False, f"goal ({x:.2f}, {y:.2f}) is outside the map "
                                    f"({w * cm.res:.1f} x {h * cm.res:.1f} m)")
        cost = int(cm.global_costs()[iy, ix])
        if cost >= INSCRIBED:
            what = "inside an obstacle" if cost > INSCRIBED else "within the inscribed radius of an obstacle"
            return GoalCheck(False, f"goal ({x:.2f}, {y:.2f}) is {what} (cost {cost}): rejected")
        return GoalCheck(True)

    def plan(self, start, goal) -> gp.PlanResult:
        """A* on the inflated global costmap; raises PlanningError with the core's status."""
        res = self.astar.plan(self.costmaps.global_costmap(), tuple(start), tuple(goal))
        self.path = np.asarray(res.poses, dtype=float).reshape(-1, 3)
        return res

    def path_blocked(self, pose, distance: float) -> bool:
        """The blocked-path test (``costmaps.path_blocked``, the simulator's too) of the next
        ``distance`` metres of the plan, from the pose nearest to the robot, beyond the robot's
        own footprint: an obstacle the map did not have, or seen only after the plan was made.

        With the planner's ``path_check_clearance`` > 0 (the improved preset) the test is the
        planner's own (``ImprovedAStar.check_path``): a point of that stretch within
        ``path_check_clearance`` of a lethal cell, where the planner would not make the path now
        (an object beside the plan that the robot does not fit past); the cells of moving tracks
        are left out (``OrchardCostmaps.master_without_movers``). With 0 (``traditional``): a cell
        the robot cannot be on in the inflated global costmap (cost >= INSCRIBED: within the
        inscribed radius of a lethal cell), the plan sampled every quarter cell, so a one-cell
        obstacle line (the face of an object the laser sees) between two plan poses is not
        stepped over."""
        cm = self.costmaps
        skip = math.hypot(*cm.footprint_half)  # the robot's own cells (cleared by the footprint)
        clear = self.astar.params.path_check_clearance
        if clear <= 0.0:
            return path_blocked(cm, self.path, pose, skip=skip, ahead=distance, without_check=INSCRIBED_SAMPLES)
        # ``distance`` is measured from the robot; the planner's test starts beyond its own cells
        # and its clearance, where they are within the clearance of the path
        if skip + clear >= distance:
            return False
        # Only the window that can hold the checked stretch and every lethal cell within
        # `clear` of it (the stretch is at most `distance` of path from the pose nearest the
        # robot, 1 m of slack for the lateral error).
        return path_blocked(cm, self.path, pose, skip=skip, check=self._check_path, distance=distance - skip - clear,
                            tracks=self.tracks,
                            window=distance + max(clear, self.astar.params.inscribed_radius) + 1.0)

    def _check_path(self, master, path, pose, distance, skip) -> bool:
        """The planner's own test with its clearance added to ``skip`` (DefaultPlanners.check_path)."""
        return bool(self.astar.check_path(master, path, pose, distance,
                                          skip + self.astar.params.path_check_clearance).blocked)

    def control(self, pose, velocity):
        """One DWA cycle on the rolling local costmap; returns the core's DWAResult."""
        self.costmaps.clear_footprint(tuple(pose))
        local = self.costmaps.local_costmap(tuple(pose))
        return self.dwa.compute(local, tuple(pose), tuple(velocity), self.path, self.tracks)

