"""Episode configuration and log: what one closed-loop run is given and what it returns."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..costmaps import CostmapSpec
from ..planning_gate import PlanningRules
from .ground_truth import PERCEPTIONS
from .lidar import LidarSpec
from .obstacles import ObstacleSpec
from .robot import RobotSpec
from .safety import SafetyLayerSpec
from .world import OrchardSpec

__all__ = ["EpisodeConfig", "EpisodeLog", "OUTCOMES", "SafetySeries"]

OUTCOMES = ("success", "collision", "timeout", "no_plan")


@dataclass
class EpisodeConfig:
    """Everything one episode needs except the seed and the planner parameters.

    ``route`` is a list of waypoints ``(x, y, yaw)`` [m, m, rad] with the start pose first; a
    waypoint's yaw may be NaN (position only). The final waypoint is always checked with
    ``goal_xy_tolerance`` and, unless its yaw is NaN, ``goal_yaw_tolerance``; intermediate
    waypoints with ``waypoint_yaw_check`` False are position only.
    """

    world: OrchardSpec = field(default_factory=OrchardSpec)
    robot: RobotSpec = field(default_factory=RobotSpec)
    lidar: LidarSpec = field(default_factory=LidarSpec)
    costmap: CostmapSpec = field(default_factory=CostmapSpec)
    obstacles: List[ObstacleSpec] = field(default_factory=list)
    route: Sequence[Tuple[float, float, float]] = ((3.0, 3.0, 0.0), (23.0, 3.0, 0.0))
    reference_line: Optional[np.ndarray] = None  #: (N, 2) polyline; None: the current global path
    time_limit_s: Optional[float] = None  #: [s] None: time_limit_factor x nominal travel time
    time_limit_factor: float = 3.0      #: nominal travel time multiplier for the time limit
    nominal_speed: float = 0.3          #: [m/s] operating speed that defines the nominal time
    controller_hz: float = 10.0         #: [Hz] control cycle (costmaps, tracker, DWA)
    physics_hz: float = 50.0            #: [Hz] robot integration and collision checks
    goal_xy_tolerance: float = 0.2      #: [m]
    goal_yaw_tolerance: float = 0.3     #: [rad]
    waypoint_yaw_check: bool = False    #: check yaw at intermediate waypoints too
    waypoint_through_max_turn: float = 0.35  #: [rad] intermediate waypoints turning at most this
                                        #: much are driven through without stopping (0: never)
    replan_min_interval_s: float = 1.0  #: [s] at most one re-plan this often
    planner_patience_s: float = 5.0     #: [s] failing re-plans for this long -> "no_plan"
    plan_name: str = "ImprovedAStarPlanner"  #: bag topic /move_base/<plan_name>/plan
    lookahead_check_m: Optional[float] = None  #: [m] blocked-path test length (None: rest of path)
    perception: str = "sensor"          #: "sensor" (scans -> obstacle layer + tracker) or
                                        #: "ground_truth" (true obstacle states, sim/ground_truth.py)
    safety_layer: SafetyLayerSpec = field(default_factory=SafetyLayerSpec)  #: the independent
                                        #: safety layer between the planner and the wheels (sim/safety.py)
    scan_persistence: int = 0           #: a return reaches the costmaps and the tracker only when
                                        #: each of this many previous scans had one within
                                        #: scan_persistence_radius (sim/scan_filter.py; 0: off):
                                        #: the robot's filter for the lidar's grass clutter
    scan_persistence_radius: float = 0.08  #: [m] (a person at 0.5 m/s moves 6 cm a revolution)

    def validate(self):
        if not isinstance(self.safety_layer, SafetyLayerSpec):   # a plain mapping given
            self.safety_layer = SafetyLayerSpec.from_dict(self.safety_layer)
        for s in (self.world, self.robot, self.lidar, self.costmap, self.safety_layer):
            s.validate()
        for o in self.obstacles:
            o.validate()
        r = np.asarray(self.route, dtype=float)
        if r.ndim != 2 or r.shape[0] < 2 or r.shape[1] != 3:
            raise ValueError("EpisodeConfig.route must be a list of >= 2 waypoints (x, y, yaw)")
        if not np.isfinite(r[:, :2]).all() or not np.isfinite(r[0, 2]):
            raise ValueError("EpisodeConfig.route: x, y (and the start yaw) must be finite")
        for n in ("controller_hz", "physics_hz", "nominal_speed", "time_limit_factor",
                  "goal_xy_tolerance", "goal_yaw_tolerance"):
            v = getattr(self, n)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"EpisodeConfig.{n} must be finite and > 0, got {v!r}")
        if not (isinstance(self.scan_persistence, int) and 0 <= self.scan_persistence <= 10):
            raise ValueError(f"EpisodeConfig.scan_persistence must be an integer in [0, 10], "
                             f"got {self.scan_persistence!r}")
        if not (np.isfinite(self.scan_persistence_radius) and self.scan_persistence_radius > 0):
            raise ValueError(f"EpisodeConfig.scan_persistence_radius must be > 0, got "
                             f"{self.scan_persistence_radius!r}")
        if self.perception not in PERCEPTIONS:
            raise ValueError(f"EpisodeConfig.perception must be one of {PERCEPTIONS}, "
                             f"got {self.perception!r}")
        for n, limit in (("controller_hz", 100.0), ("physics_hz", 1000.0)):
            if getattr(self, n) > limit:
                raise ValueError(f"EpisodeConfig.{n} must be <= {limit:g} Hz, got {getattr(self, n)!r}")
        ratio = self.physics_hz / self.controller_hz
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError("EpisodeConfig.physics_hz must be an integer multiple of controller_hz")
        if self.time_limit_s is not None and not (np.isfinite(self.time_limit_s) and self.time_limit_s > 0):
            raise ValueError("EpisodeConfig.time_limit_s must be > 0 or None")
        if abs(self.costmap.resolution - self.world.resolution) > 1e-12:
            raise ValueError("EpisodeConfig: costmap.resolution must equal world.resolution")
        if self.reference_line is not None:
            ref = np.asarray(self.reference_line, dtype=float)
            if ref.ndim != 2 or ref.shape[0] < 2 or ref.shape[1] < 2 or not np.isfinite(ref).all():
                raise ValueError("EpisodeConfig.reference_line must be an (N >= 2, 2) finite array")

    def planning_rules(self) -> PlanningRules:
        """When the loop plans, re-plans and gives up (``planning_gate``): one plan attempt per
        ``replan_min_interval_s`` at most (a new waypoint excepted), ``planner_patience_s``
        from the first failure, no limit on re-plans, a failed re-plan keeps the old path."""
        return PlanningRules.simulator(self.replan_min_interval_s, self.planner_patience_s)

    def nominal_time(self) -> float:
        """[s] straight-line route length over ``nominal_speed``."""
        r = np.asarray(self.route, dtype=float)
        return float(np.hypot(*np.diff(r[:, :2], axis=0).T).sum() / self.nominal_speed)

    def time_limit(self) -> float:
        return float(self.time_limit_s) if self.time_limit_s is not None else \
            self.time_limit_factor * self.nominal_time()

    @classmethod
    def from_dict(cls, d: dict) -> "EpisodeConfig":
        """From plain dicts (scenario YAML): sub-specs by their from_dict, unknown keys raise."""
        d = dict(d or {})
        names = {f.name for f in dataclasses.fields(cls)}
        bad = set(d) - names
        if bad:
            raise ValueError(f"EpisodeConfig: unknown field(s) {sorted(bad)}")
        if isinstance(d.get("world"), dict):
            d["world"] = OrchardSpec.from_dict(d["world"])
        if isinstance(d.get("robot"), dict):
            d["robot"] = RobotSpec.from_dict(d["robot"])
        if isinstance(d.get("lidar"), dict):
            d["lidar"] = LidarSpec.from_dict(d["lidar"])
        if isinstance(d.get("costmap"), dict):
            d["costmap"] = CostmapSpec.from_dict(d["costmap"])
        if "safety_layer" in d:
            d["safety_layer"] = SafetyLayerSpec.from_dict(d["safety_layer"])
        if "obstacles" in d:
            d["obstacles"] = [o if isinstance(o, ObstacleSpec) else ObstacleSpec.from_dict(o)
                              for o in (d["obstacles"] or [])]
        if d.get("route") is not None:
            d["route"] = [tuple(float(v) for v in w) for w in d["route"]]
        if d.get("reference_line") is not None:
            d["reference_line"] = np.asarray(d["reference_line"], dtype=float)
        cfg = cls(**d)
        cfg.validate()
        return cfg


@dataclass
class EpisodeLog:
    """Time series of one episode (one row per control cycle, 10 Hz by default).

    Arrays (n = number of control cycles):
        t (n,) [s]; pose_true (n, 3), pose_est (n, 3) [m, m, rad] at the cycle start;
        cmd (n, 2) commanded (v, w); odom_twist (n, 2) (v, w) from wheel odometry at the cycle
        start; true_twist (n, 2); decision_ms (n,) wall time of the local planner call;
        core_ms (n,) the planner's own compute_ms (NaN if it gives none); mode (n,) DWA mode
        strings, or "no_plan" while there is no plan to the current waypoint yet (the robot
        is stopped, as move_base does) and "goal_reached" on the final row of a success; lateral_deviation (n,) [m] true centre to the reference line;
        path_distance (n,) [m] true centre to the current global path; min_trunk_clearance
        (n,) [m] smallest footprint-to-trunk distance over the cycle's physics steps;
        min_obstacle_clearance (n,) [m] same for every other object (inf if none);
        obstacle_xy (n, K, 2) true obstacle centres; waypoint_index (n,) current target;
        lateral_error (n,) the DWA's own lateral error (NaN if none).
    Lists: global_plans [(t, (N, 3))], local_plans [(t, (M, 3))] (the chosen trajectory).
    Scalars: outcome ("success" | "collision" | "timeout" | "no_plan"), cause ("success",
    "collision:trunk", "collision:obstacle:<id>", "timeout", "no_plan"), time_to_goal [s]
    (NaN unless success), distance [m] travelled (true), replans (new plans to the same
    waypoint), collision_time [s] or NaN,
    collision_speed [m/s] (the robot's true speed at contact: ~0 when an obstacle walked into a
    stopped robot), seed.

    Per physics step (50 Hz, S steps up to the first contact), for the safety figures
    (docs/benchmark_definition.md): step_t (S,) [s] the step's end time; step_trunk_clearance
    (S,) [m] footprint to the nearest trunk; step_static_clearance (S,) [m] to the nearest static
    object the map does not have (unknown objects, parked obstacles; inf if none);
    step_person_clearance (S, P) [m] to each person (the moving obstacles ``person_names``);
    step_person_approach (S, P) [m/s] the robot's true speed toward each person (centre to
    centre; <= 0 while it stands or moves away). None when the loop that made the log kept none.
    """

    t: np.ndarray
    pose_true: np.ndarray
    pose_est: np.ndarray
    cmd: np.ndarray
    odom_twist: np.ndarray
    true_twist: np.ndarray
    decision_ms: np.ndarray
    core_ms: np.ndarray
    mode: np.ndarray
    lateral_deviation: np.ndarray
    path_distance: np.ndarray
    min_trunk_clearance: np.ndarray
    min_obstacle_clearance: np.ndarray
    obstacle_xy: np.ndarray
    waypoint_index: np.ndarray
    lateral_error: np.ndarray
    global_plans: List[Tuple[float, np.ndarray]]
    local_plans: List[Tuple[float, np.ndarray]]
    outcome: str
    cause: str
    time_to_goal: float
    distance: float
    replans: int
    collision_time: float
    collision_speed: float                  #: [m/s] robot's true speed at contact (NaN if none)
    seed: int
    obstacle_names: List[str] = field(default_factory=list)
    obstacle_radii: np.ndarray = None       #: (K,) bounding radius of each obstacle [m]
    trunks: np.ndarray = None               #: (N, 3) the world's trunks (for plots)
    static_objects: List[Any] = field(default_factory=list)  #: world StaticObject list
    route: np.ndarray = None
    reference_line: Optional[np.ndarray] = None
    world_size: Tuple[float, float] = (0.0, 0.0)
    wall_time_s: float = 0.0
    #: with record=True: scans [(stamp, ranges float32)], scan geometry, odometry poses (n, 3),
    #: tracked obstacles per cycle [(t, (J, 5) x, y, vx, vy, radius)], laser mount (x, y, yaw)
    scans: Optional[List[Tuple[float, np.ndarray]]] = None
    scan_info: Optional[Dict[str, float]] = None
    odom_pose: Optional[np.ndarray] = None
    tracks: Optional[List[Tuple[float, np.ndarray]]] = None
    laser_mount: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: the safety layer's counts when it ran (sim/safety.py SimSafetyLayer.summary): cycles and
    #: events slowed / stopped, the reasons, per cycle (t, state, nearest point distance)
    safety_layer: Optional[Dict[str, Any]] = None
    plan_name: str = "ImprovedAStarPlanner"  #: EpisodeConfig.plan_name (bag topic of the plan)
    step_t: Optional[np.ndarray] = None
    step_trunk_clearance: Optional[np.ndarray] = None
    step_static_clearance: Optional[np.ndarray] = None
    step_person_clearance: Optional[np.ndarray] = None
    step_person_approach: Optional[np.ndarray] = None
    person_names: List[str] = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.outcome == "success"

    def write_bag(self, path: str, plan_name: Optional[str] = None) -> str:
        """Writes a ROS 1 bag (orchard_plugins.bagio) with /odom, /scan, /cmd_vel, /tf
        (map -> odom -> base_link -> laser), /move_base/<plan_name>/plan (default: the
        config's plan_name), the local plan and the tracked obstacles as markers. Needs
        ``record=True``."""
        from .bag import write_episode_bag
        return write_episode_bag(self, path, plan_name or self.plan_name)


class SafetySeries:
    """Collects the per-physics-step safety series of an episode from ``Physics.step`` results
    (``add``), and hands them to the EpisodeLog (``fields``)."""

    def __init__(self):
        self._parts: List[Any] = []
        self._names: List[str] = []

    def add(self, ph, last: int) -> None:
        """The steps ``0 .. last`` of one ``PhysicsSteps`` (the rest come after a contact)."""
        k = int(last) + 1
        S = len(ph.times)
        P = 0 if ph.person_clearance is None else ph.person_clearance.shape[1]
        self._names = list(ph.person_names)
        static = ph.static_clearance if ph.static_clearance is not None else np.full(S, np.inf)
        person = ph.person_clearance if ph.person_clearance is not None else np.zeros((S, 0))
        approach = ph.person_approach if ph.person_approach is not None else np.zeros((S, P))
        self._parts.append((ph.times[:k], ph.trunk_clearance[:k], static[:k], person[:k],
                            approach[:k]))

    def fields(self) -> Dict[str, Any]:
        """The EpisodeLog's ``step_*`` fields and ``person_names``."""
        P = len(self._names)
        if not self._parts:
            return dict(step_t=np.zeros(0), step_trunk_clearance=np.zeros(0),
                        step_static_clearance=np.zeros(0), step_person_clearance=np.zeros((0, P)),
                        step_person_approach=np.zeros((0, P)), person_names=list(self._names))
        cols = list(zip(*self._parts))
        return dict(step_t=np.concatenate(cols[0]), step_trunk_clearance=np.concatenate(cols[1]),
                    step_static_clearance=np.concatenate(cols[2]),
                    step_person_clearance=np.concatenate(cols[3], axis=0),
                    step_person_approach=np.concatenate(cols[4], axis=0),
                    person_names=list(self._names))
