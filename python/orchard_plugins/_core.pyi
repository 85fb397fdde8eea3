"""
ROS-free C++17 core of orchard_plugins (improved A*-DWA fusion, Xu et al.)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['AStarParams', 'COST_FREE', 'COST_INSCRIBED', 'COST_LETHAL', 'COST_UNKNOWN', 'DWAParams', 'DWAResult', 'DistanceField', 'DynamicWindow', 'Footprint', 'FusionParams', 'GlobalPath', 'Heuristic', 'ImprovedAStar', 'ImprovedDWA', 'InflationParams', 'KinematicLimits', 'Obstacle', 'ObstacleTracker', 'ObstacleTrackerParams', 'PathCheckResult', 'PathPoint', 'PathProjection', 'PlanResult', 'PlanStatus', 'RollingSubGoal', 'SafetyLayer', 'SafetyLayerParams', 'SafetyResult', 'SmoothStats', 'SmootherParams', 'TrackerResult', 'beam_poses', 'braking_distance', 'dynamic_window', 'goal_reached', 'inflate_costs', 'plan_status_name', 'polygon_radii', 'propagate', 'replan_needed', 'simplify_path', 'smooth_path']
class DistanceField:
    """
    Exact Euclidean distance [m] of every cell centre to the nearest obstacle cell centre (Felzenszwalb-Huttenlocher), cached by content.
    """
    bytes_per_cell: typing.ClassVar[int] = 4
    def __init__(self) -> None:
        ...
    def distance(self, x: typing.SupportsInt | typing.SupportsIndex, y: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        [m] at cell (x, y); 0 outside the field
        """
    def distance_at(self, wx: typing.SupportsFloat | typing.SupportsIndex, wy: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        [m] at the cell holding world point (wx, wy); 0 outside the grid
        """
    def invalidate(self) -> None:
        """
        Forces the next update() to recompute.
        """
    def update(self, costs: numpy.ndarray, resolution: typing.SupportsFloat | typing.SupportsIndex = 0.05, origin: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex] = (0.0, 0.0), obstacle_threshold: typing.SupportsInt | typing.SupportsIndex = 254) -> bool:
        """
        Recomputes from a 2-D uint8 array (rows = y, cols = x) unless size, resolution, origin, threshold and contents are unchanged; returns True when it recomputed. Thread-safe: concurrent calls on one field run one after the other (the first computes, the others find it cached).
        """
    @property
    def compute_count(self) -> int:
        ...
    @property
    def data(self) -> numpy.typing.NDArray[numpy.float32]:
        """
        (height, width) float32 read-only view of the distances [m] (no copy; refreshed in place by an update of the same size, so read it while no other thread updates this field)
        """
    @property
    def has_obstacles(self) -> bool:
        ...
    @property
    def height(self) -> int:
        ...
    @property
    def last_compute_ms(self) -> float:
        ...
    @property
    def last_update_ms(self) -> float:
        ...
    @property
    def origin_x(self) -> float:
        ...
    @property
    def origin_y(self) -> float:
        ...
    @property
    def resolution(self) -> float:
        ...
    @property
    def threshold(self) -> int:
        ...
    @property
    def width(self) -> int:
        ...
class InflationParams:
    """
    costmap_2d inflation layer parameters
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self) -> str:
        """
        Empty string when usable, else the reason.
        """
    @property
    def cost_scaling_factor(self) -> float:
        """
        [1/m]
        """
    @cost_scaling_factor.setter
    def cost_scaling_factor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def inflation_radius(self) -> float:
        """
        [m]
        """
    @inflation_radius.setter
    def inflation_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def inscribed_radius(self) -> float:
        """
        [m]
        """
    @inscribed_radius.setter
    def inscribed_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Heuristic:
    """
    Heuristic h of eq. 5
    
    Members:
    
      octile
    
      euclidean
    
      zero
    """
    __members__: typing.ClassVar[dict[str, Heuristic]]
    euclidean: typing.ClassVar[Heuristic]
    octile: typing.ClassVar[Heuristic]
    zero: typing.ClassVar[Heuristic]
    @typing.overload
    def __eq__(self, other: Heuristic) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Heuristic) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class PlanStatus:
    """
    Outcome of ImprovedAStar.plan
    
    Members:
    
      ok
    
      invalid_map
    
      empty_map
    
      invalid_resolution
    
      non_finite_start
    
      non_finite_goal
    
      start_off_map
    
      goal_off_map
    
      start_occupied
    
      goal_occupied
    
      no_path
    
      expansion_limit
    
      invalid_params
    """
    __members__: typing.ClassVar[dict[str, PlanStatus]]
    empty_map: typing.ClassVar[PlanStatus]
    expansion_limit: typing.ClassVar[PlanStatus]
    goal_occupied: typing.ClassVar[PlanStatus]
    goal_off_map: typing.ClassVar[PlanStatus]
    invalid_map: typing.ClassVar[PlanStatus]
    invalid_params: typing.ClassVar[PlanStatus]
    invalid_resolution: typing.ClassVar[PlanStatus]
    no_path: typing.ClassVar[PlanStatus]
    non_finite_goal: typing.ClassVar[PlanStatus]
    non_finite_start: typing.ClassVar[PlanStatus]
    ok: typing.ClassVar[PlanStatus]
    start_occupied: typing.ClassVar[PlanStatus]
    start_off_map: typing.ClassVar[PlanStatus]
    @typing.overload
    def __eq__(self, other: PlanStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: PlanStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class AStarParams:
    """
    Improved A* parameters (eq. 5-7); units in the docs
    """
    @staticmethod
    def preset(name: str) -> AStarParams:
        """
        'improved' or 'traditional'
        """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def smoother_params(self) -> ...:
        ...
    def validate(self) -> str:
        """
        Empty string when usable, else the problems.
        """
    @property
    def allow_inscribed(self) -> bool:
        """
        cells of cost INSCRIBED (253) may be on a path (default False)
        """
    @allow_inscribed.setter
    def allow_inscribed(self, arg0: bool) -> None:
        ...
    @property
    def allow_unknown(self) -> bool:
        """
        unknown cells are traversable
        """
    @allow_unknown.setter
    def allow_unknown(self, arg0: bool) -> None:
        ...
    @property
    def alpha(self) -> float:
        """
        [1/m] growth rate of P inside r_safe
        """
    @alpha.setter
    def alpha(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def corner_fraction(self) -> float:
        """
        [-] (0, 0.5]
        """
    @corner_fraction.setter
    def corner_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def default_tolerance(self) -> float:
        """
        [m] goal tolerance
        """
    @default_tolerance.setter
    def default_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def escape_start(self) -> bool:
        """
        leave a non-lethal blocked start cell along non-decreasing clearance
        """
    @escape_start.setter
    def escape_start(self, arg0: bool) -> None:
        ...
    @property
    def heuristic(self) -> Heuristic:
        """
        octile, euclidean or zero
        """
    @heuristic.setter
    def heuristic(self, arg0: Heuristic) -> None:
        ...
    @property
    def inscribed_radius(self) -> float:
        """
        [m] hard clearance floor
        """
    @inscribed_radius.setter
    def inscribed_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def keep_side(self) -> int:
        """
        side of the start-goal line a detour takes: 1 left, -1 right, 0 either
        """
    @keep_side.setter
    def keep_side(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def keep_side_band(self) -> float:
        """
        [m] how far the kept side reaches (beyond it a step costs as on the other side)
        """
    @keep_side_band.setter
    def keep_side_band(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def keep_side_weight(self) -> float:
        """
        [1/m] cost per metre of a step on the other side, per metre of offset (capped at 1 m)
        """
    @keep_side_weight.setter
    def keep_side_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def l1(self) -> float:
        """
        [-] weight of the path length g
        """
    @l1.setter
    def l1(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def l2(self) -> float:
        """
        [-] weight of the heuristic h
        """
    @l2.setter
    def l2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def l3(self) -> float:
        """
        [1/m] weight of the clearance penalty P (0: traditional)
        """
    @l3.setter
    def l3(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lethal_cost(self) -> int:
        """
        [cost] obstacle threshold
        """
    @lethal_cost.setter
    def lethal_cost(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_corner_cut(self) -> float:
        """
        [m]
        """
    @max_corner_cut.setter
    def max_corner_cut(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_expansions(self) -> int:
        """
        [-] 0 = no cap
        """
    @max_expansions.setter
    def max_expansions(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_trunk_clearance(self) -> float:
        """
        [m] trunk floor where room exists: the search first keeps d >= inscribed_radius + this, else plans on inscribed_radius alone (0: off; traditional preset 0)
        """
    @min_trunk_clearance.setter
    def min_trunk_clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def path_check_clearance(self) -> float:
        """
        [m] blocked-path test clearance (check_path); 0 = lethal cells only
        """
    @path_check_clearance.setter
    def path_check_clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def r_safe(self) -> float:
        """
        [m] safety distance of eq. 6
        """
    @r_safe.setter
    def r_safe(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def resample_step(self) -> float:
        """
        [m] 0 = one resolution
        """
    @resample_step.setter
    def resample_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def smooth(self) -> bool:
        """
        eq. 7 smoothing on
        """
    @smooth.setter
    def smooth(self, arg0: bool) -> None:
        ...
class SmootherParams:
    """
    Path smoother parameters (eq. 7)
    """
    simplify: bool
    def __init__(self) -> None:
        ...
    def validate(self) -> str:
        ...
    @property
    def corner_fraction(self) -> float:
        """
        [-] (0, 0.5]
        """
    @corner_fraction.setter
    def corner_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def inscribed_radius(self) -> float:
        """
        [m]
        """
    @inscribed_radius.setter
    def inscribed_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_corner_cut(self) -> float:
        """
        [m]
        """
    @max_corner_cut.setter
    def max_corner_cut(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def r_safe(self) -> float:
        """
        [m]
        """
    @r_safe.setter
    def r_safe(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def resample_step(self) -> float:
        """
        [m] 0 = one resolution
        """
    @resample_step.setter
    def resample_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shrink_steps(self) -> int:
        """
        [-]
        """
    @shrink_steps.setter
    def shrink_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class SmoothStats:
    @property
    def corners_full(self) -> int:
        ...
    @property
    def corners_raw(self) -> int:
        ...
    @property
    def corners_reduced(self) -> int:
        ...
    @property
    def input_points(self) -> int:
        ...
    @property
    def ms(self) -> float:
        ...
    @property
    def vertices(self) -> int:
        ...
class PlanResult:
    """
    Outcome of ImprovedAStar.plan
    """
    def ok(self) -> bool:
        ...
    @property
    def compute_ms(self) -> float:
        ...
    @property
    def distance_field_cached(self) -> bool:
        ...
    @property
    def distance_field_ms(self) -> float:
        ...
    @property
    def expansions(self) -> int:
        ...
    @property
    def goal_adjusted(self) -> bool:
        ...
    @property
    def length(self) -> float:
        """
        [m]
        """
    @property
    def message(self) -> str:
        ...
    @property
    def min_clearance(self) -> float:
        """
        [m]
        """
    @property
    def poses(self) -> numpy.ndarray:
        """
        (N, 3) float64 read-only view: x, y, yaw
        """
    @property
    def raw_cells(self) -> int:
        ...
    @property
    def search_ms(self) -> float:
        ...
    @property
    def smooth_ms(self) -> float:
        ...
    @property
    def smoothing(self) -> SmoothStats:
        ...
    @property
    def start_escaped(self) -> bool:
        ...
    @property
    def status(self) -> PlanStatus:
        ...
class PathCheckResult:
    """
    Outcome of ImprovedAStar.check_path
    """
    def __repr__(self) -> str:
        ...
    @property
    def blocked(self) -> bool:
        ...
    @property
    def blocked_s(self) -> float:
        """
        [m] along the path from the robot's nearest pose
        """
    @property
    def blocked_x(self) -> float:
        """
        [m]
        """
    @property
    def blocked_y(self) -> float:
        """
        [m]
        """
    @property
    def checked(self) -> int:
        ...
    @property
    def min_clearance(self) -> float:
        """
        [m]
        """
class ImprovedAStar:
    """
    8-connected improved A* (eq. 5-6) + eq. 7 smoothing
    """
    bytes_per_cell: typing.ClassVar[int] = 13
    def __init__(self, params: AStarParams = ...) -> None:
        ...
    def check_path(self, costs: numpy.ndarray, resolution: typing.SupportsFloat | typing.SupportsIndex, origin: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], path: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex, skip: typing.SupportsFloat | typing.SupportsIndex, distance: typing.SupportsFloat | typing.SupportsIndex) -> PathCheckResult:
        """
        Would this planner still make `path`: every point of the stretch [skip, skip + distance] m after the pose nearest (x, y) at least path_check_clearance from a lethal cell (0: not on a lethal cell)?
        """
    def plan(self, costs: numpy.ndarray, resolution: typing.SupportsFloat | typing.SupportsIndex, origin: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], start: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], goal: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> PlanResult:
        """
        Plans on a 2-D uint8 cost array (rows = y); never raises for a bad start/goal/map: see status. Thread-safe: concurrent calls on one planner run one after the other (its buffers are per object); separate planners run in parallel.
        """
    @property
    def distance_field(self) -> DistanceField:
        ...
    @property
    def heap_peak(self) -> int:
        ...
    @property
    def memory_bytes(self) -> int:
        ...
    @property
    def params(self) -> AStarParams:
        """
        A copy of the parameters; assign a whole AStarParams to change them (validated).
        """
    @params.setter
    def params(self, arg1: AStarParams) -> None:
        ...
class Footprint:
    """
    Robot outline in base_link: a polygon (convex or not), a circle (radius > 0) or the length x width rectangle, with its covering circles
    """
    def __init__(self, polygon: collections.abc.Sequence[tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]] = [], radius: typing.SupportsFloat | typing.SupportsIndex = 0.0, length: typing.SupportsFloat | typing.SupportsIndex = 0.6, width: typing.SupportsFloat | typing.SupportsIndex = 0.5, padding: typing.SupportsFloat | typing.SupportsIndex = 0.02, circle_spacing: typing.SupportsFloat | typing.SupportsIndex = 0.25) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def clearance(self, field: DistanceField, pose: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> float:
        """
        [m] min over the covering circles of field distance - radius (negative = collision)
        """
    def collides(self, field: DistanceField, pose: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], margin: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> bool:
        """
        clearance() < margin
        """
    def distance_to(self, pose: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], point: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> float:
        """
        [m] distance of a world point to the footprint at pose (0 inside)
        """
    @property
    def circle_radius(self) -> float:
        """
        [m] radius of the covering circles
        """
    @property
    def circles(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (n, 2) covering circle centres in base_link [m]
        """
    @property
    def circular(self) -> bool:
        """
        the shape is one circle
        """
    @property
    def circumscribed_radius(self) -> float:
        """
        [m] farthest outline point
        """
    @property
    def inscribed_radius(self) -> float:
        """
        [m] nearest outline edge to base_link
        """
    @property
    def padding(self) -> float:
        """
        [m] clearance a rollout must keep
        """
    @property
    def vertices(self) -> list[tuple[float, float]]:
        """
        outline polygon [m] (empty for a circle)
        """
class KinematicLimits:
    """
    Speed and acceleration limits
    """
    def __init__(self) -> None:
        ...
    def validate(self) -> str:
        ...
    @property
    def acc_lim_theta(self) -> float:
        """
        [rad/s^2] angular acceleration limit
        """
    @acc_lim_theta.setter
    def acc_lim_theta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def acc_lim_x(self) -> float:
        """
        [m/s^2] linear acceleration (and deceleration) limit
        """
    @acc_lim_x.setter
    def acc_lim_x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_vel_theta(self) -> float:
        """
        [rad/s] |w| limit
        """
    @max_vel_theta.setter
    def max_vel_theta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_vel_x(self) -> float:
        """
        [m/s] forward speed limit
        """
    @max_vel_x.setter
    def max_vel_x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_vel_x(self) -> float:
        """
        [m/s] lowest forward speed (negative allows reversing)
        """
    @min_vel_x.setter
    def min_vel_x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class DynamicWindow:
    """
    Velocity rectangle [v_min, v_max] x [w_min, w_max]
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def contains(self, v: typing.SupportsFloat | typing.SupportsIndex, w: typing.SupportsFloat | typing.SupportsIndex, eps: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> bool:
        ...
    @property
    def v_max(self) -> float:
        """
        [m/s]
        """
    @v_max.setter
    def v_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def v_min(self) -> float:
        """
        [m/s]
        """
    @v_min.setter
    def v_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_max(self) -> float:
        """
        [rad/s]
        """
    @w_max.setter
    def w_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_min(self) -> float:
        """
        [rad/s]
        """
    @w_min.setter
    def w_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class FusionParams:
    """
    Closed-loop parameters (sub-goal, re-plan, goal)
    """
    def __init__(self) -> None:
        ...
    def validate(self) -> str:
        ...
    @property
    def lookahead(self) -> float:
        """
        [m] rolling sub-goal distance ahead of the projection
        """
    @lookahead.setter
    def lookahead(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def projection_back_window(self) -> float:
        """
        [m] projection search behind the last one
        """
    @projection_back_window.setter
    def projection_back_window(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def projection_forward_window(self) -> float:
        """
        [m] projection search ahead of the last one
        """
    @projection_forward_window.setter
    def projection_forward_window(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def replan_lateral_error(self) -> float:
        """
        [m] |lateral error| above this asks for a new A* plan
        """
    @replan_lateral_error.setter
    def replan_lateral_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def xy_goal_tolerance(self) -> float:
        """
        [m]
        """
    @xy_goal_tolerance.setter
    def xy_goal_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_goal_tolerance(self) -> float:
        """
        [rad]
        """
    @yaw_goal_tolerance.setter
    def yaw_goal_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PathProjection:
    """
    A point projected onto the global path
    """
    @property
    def distance(self) -> float:
        """
        [m]
        """
    @property
    def lateral_error(self) -> float:
        """
        [m] signed, > 0 left of the path
        """
    @property
    def s(self) -> float:
        """
        [m] arc length
        """
    @property
    def segment(self) -> int:
        ...
    @property
    def tangent_yaw(self) -> float:
        """
        [rad]
        """
    @property
    def valid(self) -> bool:
        ...
    @property
    def x(self) -> float:
        """
        [m]
        """
    @property
    def y(self) -> float:
        """
        [m]
        """
class PathPoint:
    """
    A point on the path by arc length
    """
    def __iter__(self) -> collections.abc.Iterator:
        ...
    @property
    def s(self) -> float:
        ...
    @property
    def tangent_yaw(self) -> float:
        ...
    @property
    def x(self) -> float:
        ...
    @property
    def y(self) -> float:
        ...
class GlobalPath:
    """
    A global path with arc lengths (fusion helpers)
    """
    def __init__(self, poses: typing.Any) -> None:
        ...
    def __len__(self) -> int:
        ...
    def at(self, s: typing.SupportsFloat | typing.SupportsIndex) -> PathPoint:
        ...
    def project(self, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex, s_hint: typing.SupportsFloat | typing.SupportsIndex = -1.0, back: typing.SupportsFloat | typing.SupportsIndex = 1000000000.0, forward: typing.SupportsFloat | typing.SupportsIndex = 1000000000.0) -> PathProjection:
        ...
    @property
    def dropped_poses(self) -> int:
        ...
    @property
    def goal(self) -> tuple[float, float, float]:
        ...
    @property
    def length(self) -> float:
        """
        [m]
        """
class RollingSubGoal:
    """
    Sub-goal `lookahead` ahead of the projection, never moving back
    """
    def __init__(self) -> None:
        ...
    def reset(self) -> None:
        ...
    def update(self, path: GlobalPath, projection: PathProjection, lookahead: typing.SupportsFloat | typing.SupportsIndex) -> PathPoint:
        ...
    @property
    def s(self) -> float:
        ...
class Obstacle:
    """
    A disc obstacle with a constant velocity (map frame)
    """
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, x: typing.SupportsFloat | typing.SupportsIndex, y: typing.SupportsFloat | typing.SupportsIndex, vx: typing.SupportsFloat | typing.SupportsIndex = 0.0, vy: typing.SupportsFloat | typing.SupportsIndex = 0.0, radius: typing.SupportsFloat | typing.SupportsIndex = 0.2) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def age(self) -> float:
        """
        [s]
        """
    @age.setter
    def age(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def covariance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        4x4 covariance of (x, y, vx, vy)
        """
    @covariance.setter
    def covariance(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]) -> None:
        ...
    @property
    def hits(self) -> int:
        ...
    @hits.setter
    def hits(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def id(self) -> int:
        ...
    @id.setter
    def id(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def radius(self) -> float:
        """
        [m]
        """
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def speed(self) -> float:
        ...
    @property
    def standing(self) -> bool:
        """
        the tracker's standing test holds it standing (lane choice and blocked-path tests ignore its velocity)
        """
    @standing.setter
    def standing(self, arg0: bool) -> None:
        ...
    @property
    def vx(self) -> float:
        """
        [m/s]
        """
    @vx.setter
    def vx(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vy(self) -> float:
        """
        [m/s]
        """
    @vy.setter
    def vy(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def walked(self) -> bool:
        """
        the tracker has seen it walk (moving_displacement from where its track was born; a person who stops stays one): the DWA keeps min_person_clearance to it while approaching, standing or not
        """
    @walked.setter
    def walked(self, arg0: bool) -> None:
        ...
    @property
    def x(self) -> float:
        """
        [m]
        """
    @x.setter
    def x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def y(self) -> float:
        """
        [m]
        """
    @y.setter
    def y(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ObstacleTrackerParams:
    """
    Obstacle tracker parameters
    """
    @staticmethod
    def preset(name: str) -> ObstacleTrackerParams:
        ...
    def __init__(self) -> None:
        ...
    def validate(self) -> str:
        ...
    @property
    def bearing_noise_beams(self) -> float:
        """
        [beams] 1-sigma of a cluster centre across the beam, in beam spacings at its range; 0: isotropic
        """
    @bearing_noise_beams.setter
    def bearing_noise_beams(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def birth_hits(self) -> int:
        """
        associations before a track is reported
        """
    @birth_hits.setter
    def birth_hits(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def breakpoint_lambda(self) -> float:
        """
        [rad] adaptive breakpoint angle (Borges-Aldon), 10 deg
        """
    @breakpoint_lambda.setter
    def breakpoint_lambda(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def breakpoint_max_distance(self) -> float:
        """
        [m] points farther apart are never one object
        """
    @breakpoint_max_distance.setter
    def breakpoint_max_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def death_misses(self) -> int:
        """
        consecutive scans without association before deletion
        """
    @death_misses.setter
    def death_misses(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def gate_chi2(self) -> float:
        """
        Mahalanobis^2 gate (2 dof; 13.8 = 99.9%)
        """
    @gate_chi2.setter
    def gate_chi2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gate_max_distance(self) -> float:
        """
        [m] Euclidean gate on top of the Mahalanobis one
        """
    @gate_max_distance.setter
    def gate_max_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def initial_velocity_sigma(self) -> float:
        """
        [m/s] velocity sigma of a new track
        """
    @initial_velocity_sigma.setter
    def initial_velocity_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_cluster_radius(self) -> float:
        """
        [m] wider clusters (walls, hedges) are not tracked
        """
    @max_cluster_radius.setter
    def max_cluster_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_dt(self) -> float:
        """
        [s] a longer gap between scans restarts all tracks
        """
    @max_dt.setter
    def max_dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def measurement_noise(self) -> float:
        """
        [m] 1-sigma of a cluster centre
        """
    @measurement_noise.setter
    def measurement_noise(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_cluster_points(self) -> int:
        """
        clusters with fewer points are noise
        """
    @min_cluster_points.setter
    def min_cluster_points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_radius(self) -> float:
        """
        [m] lower bound of the reported radius
        """
    @min_radius.setter
    def min_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def moving_confirm_scans(self) -> int:
        """
        ... in this many consecutive updates is moving
        """
    @moving_confirm_scans.setter
    def moving_confirm_scans(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def moving_displacement(self) -> float:
        """
        [m] a standing track this far from where it stands is moving
        """
    @moving_displacement.setter
    def moving_displacement(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def moving_min_age(self) -> float:
        """
        [s] a younger track moves only by its displacement
        """
    @moving_min_age.setter
    def moving_min_age(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def moving_speed_on(self) -> float:
        """
        [m/s] an older standing track this fast ...
        """
    @moving_speed_on.setter
    def moving_speed_on(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def process_accel_noise(self) -> float:
        """
        [m/s^2] white-acceleration sigma of the CV model
        """
    @process_accel_noise.setter
    def process_accel_noise(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def range_max(self) -> float:
        """
        [m] longer returns are ignored
        """
    @range_max.setter
    def range_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def range_min(self) -> float:
        """
        [m] shorter returns are ignored (RPLIDAR A1)
        """
    @range_min.setter
    def range_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def range_noise_min(self) -> float:
        """
        [m] lower bound of that sigma
        """
    @range_noise_min.setter
    def range_noise_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def range_noise_ratio(self) -> float:
        """
        [-] 1-sigma range noise as a fraction of the range
        """
    @range_noise_ratio.setter
    def range_noise_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rebirth_distance(self) -> float:
        """
        [m] a birth, or an unmatched cluster of a confirmed track that missed, this close to its prediction is it
        """
    @rebirth_distance.setter
    def rebirth_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rebirth_time(self) -> float:
        """
        [s] how long a lost moving track is remembered (0: off)
        """
    @rebirth_time.setter
    def rebirth_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def standing_anchor_time(self) -> float:
        """
        [s] time constant of where it stands (mean position)
        """
    @standing_anchor_time.setter
    def standing_anchor_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def standing_speed_off(self) -> float:
        """
        [m/s] a moving track slower than this ...
        """
    @standing_speed_off.setter
    def standing_speed_off(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def standing_time(self) -> float:
        """
        [s] ... for this long is standing again
        """
    @standing_time.setter
    def standing_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def static_margin(self) -> float:
        """
        [m] points this close to a mapped obstacle are dropped
        """
    @static_margin.setter
    def static_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def use_restart(self) -> bool:
        """
        a confirmed track that missed restarts from an unmatched cluster within rebirth_distance (off: traditional)
        """
    @use_restart.setter
    def use_restart(self, arg0: bool) -> None:
        ...
    @property
    def use_standing_test(self) -> bool:
        """
        classify tracks standing / moving (Obstacle.standing)
        """
    @use_standing_test.setter
    def use_standing_test(self, arg0: bool) -> None:
        ...
class TrackerResult:
    """
    Result of one tracker update
    """
    @property
    def compute_ms(self) -> float:
        ...
    @property
    def n_clusters(self) -> int:
        ...
    @property
    def n_dynamic_points(self) -> int:
        ...
    @property
    def n_points(self) -> int:
        ...
    @property
    def n_restarts(self) -> int:
        ...
    @property
    def n_tentative(self) -> int:
        ...
    @property
    def reason(self) -> str:
        ...
    @property
    def status(self) -> str:
        ...
    @property
    def tracks(self) -> list[Obstacle]:
        ...
class ObstacleTracker:
    """
    Laser scan -> constant-velocity obstacle tracks
    """
    def __init__(self, params: ObstacleTrackerParams = ...) -> None:
        ...
    def reset(self) -> None:
        ...
    def set_params(self, params: ObstacleTrackerParams) -> str:
        ...
    def update(self, ranges: typing.Any, angle_min: typing.SupportsFloat | typing.SupportsIndex, angle_increment: typing.SupportsFloat | typing.SupportsIndex, sensor_pose: typing.Any, stamp: typing.SupportsFloat | typing.SupportsIndex, static_costs: typing.Any = None, resolution: typing.SupportsFloat | typing.SupportsIndex = 0.05, origin: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex] = (0.0, 0.0)) -> TrackerResult:
        """
        One scan, from one sensor pose (x, y, yaw) or one per beam ((N, 3)). Thread-safe: concurrent updates of one tracker run one after the other (in whatever order the threads get there); separate trackers run in parallel.
        """
    @property
    def params(self) -> ObstacleTrackerParams:
        ...
class DWAParams:
    """
    Every parameter of the (improved) DWA
    """
    @staticmethod
    def preset(name: str) -> DWAParams:
        ...
    def __init__(self) -> None:
        ...
    def validate(self) -> str:
        """
        Empty string when consistent, else the problems
        """
    @property
    def acc_lim_theta(self) -> float:
        """
        [rad/s^2]
        """
    @acc_lim_theta.setter
    def acc_lim_theta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def acc_lim_x(self) -> float:
        """
        [m/s^2]
        """
    @acc_lim_x.setter
    def acc_lim_x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def clearance_cap(self) -> float:
        """
        [m] traditional clearance range (cost 0 beyond)
        """
    @clearance_cap.setter
    def clearance_cap(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def clearance_weight(self) -> float:
        """
        [-] clearance (eq. 8 dist / eq. 9)
        """
    @clearance_weight.setter
    def clearance_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def closing_gain(self) -> float:
        """
        [s] eq. 9 extra forward range per m/s of closing speed
        """
    @closing_gain.setter
    def closing_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def conflict_angle(self) -> float:
        """
        [rad] eq. 9 forward cone half-angle (30 deg)
        """
    @conflict_angle.setter
    def conflict_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def controller_period(self) -> float:
        """
        [s] control period (dynamic window, timers)
        """
    @controller_period.setter
    def controller_period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def emergency_decel(self) -> float:
        """
        [m/s^2] braking of an emergency stop (where a stop ends)
        """
    @emergency_decel.setter
    def emergency_decel(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def escape_braking_distance(self) -> float:
        """
        [m] max braking distance of the escape velocity
        """
    @escape_braking_distance.setter
    def escape_braking_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def escape_heading_weight(self) -> float:
        """
        global heading weight of the escape candidates
        """
    @escape_heading_weight.setter
    def escape_heading_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def escape_hold_time(self) -> float:
        """
        [s] escape lasts at least this long
        """
    @escape_hold_time.setter
    def escape_hold_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def escape_min_vel(self) -> float:
        """
        [m/s] escape velocity floor
        """
    @escape_min_vel.setter
    def escape_min_vel(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def escape_no_progress_time(self) -> float:
        """
        [s] without progress before escaping
        """
    @escape_no_progress_time.setter
    def escape_no_progress_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def escape_progress_distance(self) -> float:
        """
        [m] path progress that counts
        """
    @escape_progress_distance.setter
    def escape_progress_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def footprint_circle_spacing(self) -> float:
        """
        [m] pitch of the covering circles
        """
    @footprint_circle_spacing.setter
    def footprint_circle_spacing(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def footprint_length(self) -> float:
        """
        [m] rectangle along x, centred on base_link
        """
    @footprint_length.setter
    def footprint_length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def footprint_padding(self) -> float:
        """
        [m] added on every side
        """
    @footprint_padding.setter
    def footprint_padding(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def footprint_width(self) -> float:
        """
        [m] rectangle along y
        """
    @footprint_width.setter
    def footprint_width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def forward_clearance(self) -> float:
        """
        [m] eq. 9 forward range at zero closing speed
        """
    @forward_clearance.setter
    def forward_clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def heading_weight(self) -> float:
        """
        [-] heading to the (sub-)goal
        """
    @heading_weight.setter
    def heading_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lane_horizon(self) -> float:
        """
        [s] an oncoming track meeting the robot within this shifts the reference aside
        """
    @lane_horizon.setter
    def lane_horizon(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lane_margin(self) -> float:
        """
        [m] wanted gap between the footprint's side and the oncoming track's disc
        """
    @lane_margin.setter
    def lane_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lane_max_offset(self) -> float:
        """
        [m] largest sideways shift of the reference
        """
    @lane_max_offset.setter
    def lane_max_offset(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lane_min_travel(self) -> float:
        """
        [m] an oncoming track shifts the reference only after coming this far toward the robot since first seen (0: its velocity alone)
        """
    @lane_min_travel.setter
    def lane_min_travel(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lane_standing_distance(self) -> float:
        """
        [m] standing tracks at most this far ahead along the path are given that room
        """
    @lane_standing_distance.setter
    def lane_standing_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lane_standing_gap(self) -> float:
        """
        [m] wanted gap between the footprint's side and a standing track's disc beside the path (0: off)
        """
    @lane_standing_gap.setter
    def lane_standing_gap(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lane_standing_static_gap(self) -> float:
        """
        [m] that shift keeps the footprint's side this far from lethal cells
        """
    @lane_standing_static_gap.setter
    def lane_standing_static_gap(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lateral_clearance(self) -> float:
        """
        [m] eq. 9 tolerant range of lateral obstacles
        """
    @lateral_clearance.setter
    def lateral_clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def local_goal_margin(self) -> float:
        """
        [m] traditional local goal: last path point this far inside the window
        """
    @local_goal_margin.setter
    def local_goal_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lookahead(self) -> float:
        """
        [m] rolling sub-goal ahead of the projection
        """
    @lookahead.setter
    def lookahead(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_vel_theta(self) -> float:
        """
        [rad/s] |w| limit
        """
    @max_vel_theta.setter
    def max_vel_theta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_vel_x(self) -> float:
        """
        [m/s] hardware forward speed limit
        """
    @max_vel_x.setter
    def max_vel_x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_vel_x(self) -> float:
        """
        [m/s] lowest forward speed (< 0 allows reversing)
        """
    @min_vel_x.setter
    def min_vel_x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_person_clearance(self) -> float:
        """
        [m] hard floor to a moving track while the robot approaches it; a stopped robot a track keeps closing on backs away when min_vel_x < 0 (0: off; traditional preset 0)
        """
    @min_person_clearance.setter
    def min_person_clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_trunk_clearance(self) -> float:
        """
        [m] hard floor to lethal cells and standing tracks: a rollout whose footprint comes closer (or within the padding) is rejected (0: the padding alone; traditional preset 0)
        """
    @min_trunk_clearance.setter
    def min_trunk_clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def moving_speed_min(self) -> float:
        """
        [m/s] slower tracks count as standing for the terminal check
        """
    @moving_speed_min.setter
    def moving_speed_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def obstacle_margin(self) -> float:
        """
        [m] added to a moving track's radius (size / velocity error)
        """
    @obstacle_margin.setter
    def obstacle_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def path_alignment_weight(self) -> float:
        """
        improved only (use_path_alignment)
        """
    @path_alignment_weight.setter
    def path_alignment_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def path_distance_scale(self) -> float:
        """
        [m] path distance at which its cost saturates
        """
    @path_distance_scale.setter
    def path_distance_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def path_distance_weight(self) -> float:
        """
        improved only (use_path_alignment)
        """
    @path_distance_weight.setter
    def path_distance_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def prediction_margin_rate(self) -> float:
        """
        [m/s] growth of that margin with the prediction time (velocity error)
        """
    @prediction_margin_rate.setter
    def prediction_margin_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def publish_samples(self) -> bool:
        """
        keep every sample (and score all fully) for display
        """
    @publish_samples.setter
    def publish_samples(self, arg0: bool) -> None:
        ...
    @property
    def replan_lateral_error(self) -> float:
        """
        [m] re-plan trigger
        """
    @replan_lateral_error.setter
    def replan_lateral_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rotate_exit_threshold(self) -> float:
        """
        [rad] heading error that ends it
        """
    @rotate_exit_threshold.setter
    def rotate_exit_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rotate_heading_threshold(self) -> float:
        """
        [rad] heading error to the path that starts it
        """
    @rotate_heading_threshold.setter
    def rotate_heading_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sim_granularity(self) -> float:
        """
        [s] rollout time step (dwa_local_planner: a distance)
        """
    @sim_granularity.setter
    def sim_granularity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sim_time(self) -> float:
        """
        [s] rollout horizon
        """
    @sim_time.setter
    def sim_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def target_vel_x(self) -> float:
        """
        [m/s] operating speed: normal samples are capped to it
        """
    @target_vel_x.setter
    def target_vel_x(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threat_alpha(self) -> float:
        """
        [-] alpha_t
        """
    @threat_alpha.setter
    def threat_alpha(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threat_hold_time(self) -> float:
        """
        [s] minimum time in a raised mode before lowering
        """
    @threat_hold_time.setter
    def threat_hold_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threat_horizon(self) -> float:
        """
        [s] collision-course look-ahead
        """
    @threat_horizon.setter
    def threat_horizon(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threat_min_lateral(self) -> float:
        """
        [m] floor of |d_lat| in eq. 10
        """
    @threat_min_lateral.setter
    def threat_min_lateral(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threat_range(self) -> float:
        """
        [m] obstacles farther ahead are not threats
        """
    @threat_range.setter
    def threat_range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threat_stop_off(self) -> float:
        """
        [1/s] T below this: stop -> warn
        """
    @threat_stop_off.setter
    def threat_stop_off(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threat_stop_on(self) -> float:
        """
        [1/s] T above this: emergency stop
        """
    @threat_stop_on.setter
    def threat_stop_on(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threat_warn_off(self) -> float:
        """
        [1/s] T below this: back to normal
        """
    @threat_warn_off.setter
    def threat_warn_off(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def threat_warn_on(self) -> float:
        """
        [1/s] T above this: warn (speed cap)
        """
    @threat_warn_on.setter
    def threat_warn_on(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def unwedge_depth(self) -> float:
        """
        [m] wedged inside the padding (at most this deep), the robot may take a rollout whose clearance only grows (0: off)
        """
    @unwedge_depth.setter
    def unwedge_depth(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def use_conflict_cone(self) -> bool:
        """
        eq. 9 clearance
        """
    @use_conflict_cone.setter
    def use_conflict_cone(self, arg0: bool) -> None:
        ...
    @property
    def use_lane_choice(self) -> bool:
        """
        shift the reference away from an oncoming track's corridor
        """
    @use_lane_choice.setter
    def use_lane_choice(self, arg0: bool) -> None:
        ...
    @property
    def use_lateral_braking(self) -> bool:
        """
        eq. 10 warn / stop
        """
    @use_lateral_braking.setter
    def use_lateral_braking(self, arg0: bool) -> None:
        ...
    @property
    def use_pass_ahead(self) -> bool:
        """
        accelerating candidates when no constant-speed sample is admissible
        """
    @use_pass_ahead.setter
    def use_pass_ahead(self, arg0: bool) -> None:
        ...
    @property
    def use_path_alignment(self) -> bool:
        """
        path distance + path-tangent alignment critics
        """
    @use_path_alignment.setter
    def use_path_alignment(self, arg0: bool) -> None:
        ...
    @property
    def use_replan_trigger(self) -> bool:
        """
        report re-plan on lateral error or a blocked path
        """
    @use_replan_trigger.setter
    def use_replan_trigger(self, arg0: bool) -> None:
        ...
    @property
    def use_rolling_subgoal(self) -> bool:
        """
        heading to the rolling sub-goal (else local goal at window end)
        """
    @use_rolling_subgoal.setter
    def use_rolling_subgoal(self, arg0: bool) -> None:
        ...
    @property
    def use_rotate_in_place(self) -> bool:
        """
        turn on the spot when the heading error is large
        """
    @use_rotate_in_place.setter
    def use_rotate_in_place(self, arg0: bool) -> None:
        ...
    @property
    def use_terminal_check(self) -> bool:
        """
        a rollout must end where braking or driving on is clear of moving tracks
        """
    @use_terminal_check.setter
    def use_terminal_check(self, arg0: bool) -> None:
        ...
    @property
    def use_window_expansion(self) -> bool:
        """
        escape velocity candidates
        """
    @use_window_expansion.setter
    def use_window_expansion(self, arg0: bool) -> None:
        ...
    @property
    def velocity_weight(self) -> float:
        """
        [-] speed toward target_vel_x
        """
    @velocity_weight.setter
    def velocity_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vth_samples(self) -> int:
        """
        angular velocity samples of the window
        """
    @vth_samples.setter
    def vth_samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def vx_samples(self) -> int:
        """
        linear velocity samples of the window
        """
    @vx_samples.setter
    def vx_samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def warn_speed_ratio(self) -> float:
        """
        [-] warn caps v at this times target_vel_x
        """
    @warn_speed_ratio.setter
    def warn_speed_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def xy_goal_tolerance(self) -> float:
        """
        [m]
        """
    @xy_goal_tolerance.setter
    def xy_goal_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_goal_tolerance(self) -> float:
        """
        [rad]
        """
    @yaw_goal_tolerance.setter
    def yaw_goal_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class DWAResult:
    """
    One DWA cycle: command, mode, trajectory, scores
    """
    def __repr__(self) -> str:
        ...
    @property
    def compute_ms(self) -> float:
        """
        [ms]
        """
    @property
    def escape_active(self) -> bool:
        ...
    @property
    def escape_velocity(self) -> float:
        """
        [m/s]
        """
    @property
    def lateral_error(self) -> float:
        """
        [m] signed
        """
    @property
    def min_clearance(self) -> float:
        """
        [m]
        """
    @property
    def mode(self) -> str:
        ...
    @property
    def n_admissible(self) -> int:
        ...
    @property
    def n_pruned(self) -> int:
        ...
    @property
    def n_rejected(self) -> int:
        ...
    @property
    def n_samples(self) -> int:
        ...
    @property
    def raw_scores(self) -> dict:
        """
        normalised cost [0, 1] of every term
        """
    @property
    def reason(self) -> str:
        ...
    @property
    def replan_needed(self) -> bool:
        ...
    @property
    def sample_costs(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        total cost of every sample, -1 = rejected (publish_samples only)
        """
    @property
    def samples(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (n_samples, steps, 3) every rollout (publish_samples only)
        """
    @property
    def scores(self) -> dict:
        """
        weighted cost of every term of the chosen trajectory, and 'total'
        """
    @property
    def sub_goal(self) -> tuple[float, float, float]:
        ...
    @property
    def threat(self) -> float:
        """
        [1/s] eq. 10
        """
    @property
    def threat_level(self) -> str:
        ...
    @property
    def threat_obstacle(self) -> int:
        ...
    @property
    def total_cost(self) -> float:
        ...
    @property
    def trajectory(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N, 3) chosen rollout, current pose first
        """
    @property
    def v(self) -> float:
        """
        [m/s]
        """
    @property
    def w(self) -> float:
        """
        [rad/s]
        """
    @property
    def window(self) -> DynamicWindow:
        ...
class ImprovedDWA:
    """
    The improved DWA local planner (C++ core)
    """
    def __init__(self, params: DWAParams = ...) -> None:
        ...
    def compute(self, costs: numpy.ndarray, resolution: typing.SupportsFloat | typing.SupportsIndex, origin: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], pose: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], velocity: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], global_path: typing.Any, obstacles: typing.Any = None) -> DWAResult:
        """
        One control cycle. Thread-safe: concurrent calls on one planner run one after the other, each a whole cycle (its state, e.g. the threat hysteresis, then follows the order the threads get there); separate planners run in parallel.
        """
    def escape_velocity(self, remaining_path: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        [m/s]
        """
    def lateral_threat(self, pose: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], v: typing.SupportsFloat | typing.SupportsIndex, obstacle: Obstacle) -> float:
        """
        Eq. 10 T of one obstacle [1/s]
        """
    def reset(self) -> None:
        """
        Clears hysteresis, progress, rotation and sub-goal state
        """
    def set_footprint(self, polygon: collections.abc.Sequence[tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]] = [], radius: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Robot outline instead of the footprint_length x footprint_width rectangle (a polygon, convex or not, or radius > 0: a circle; neither: the rectangle again)
        """
    def set_params(self, params: DWAParams) -> None:
        ...
    @property
    def footprint(self) -> Footprint:
        """
        the Footprint the rollouts are checked with
        """
    @property
    def params(self) -> DWAParams:
        ...
class SafetyLayerParams:
    """
    Safety layer parameters (stop and slow-down zones)
    """
    def __init__(self) -> None:
        ...
    def validate(self) -> str:
        ...
    @property
    def accel_v(self) -> float:
        """
        [m/s^2] linear acceleration toward the command
        """
    @accel_v.setter
    def accel_v(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def accel_w(self) -> float:
        """
        [rad/s^2] angular acceleration
        """
    @accel_w.setter
    def accel_w(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def bisection_steps(self) -> int:
        """
        halvings of the largest safe fraction
        """
    @bisection_steps.setter
    def bisection_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def brake_decel(self) -> float:
        """
        [m/s^2] emergency deceleration
        """
    @brake_decel.setter
    def brake_decel(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def horizon(self) -> float:
        """
        [s] how long the command is rolled forward
        """
    @horizon.setter
    def horizon(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def latency(self) -> float:
        """
        [s] cmd_vel to wheels
        """
    @latency.setter
    def latency(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_invalid_fraction(self) -> float:
        """
        [-] NaN beams above this share -> zero command
        """
    @max_invalid_fraction.setter
    def max_invalid_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def scan_timeout(self) -> float:
        """
        [s] an older scan -> zero command
        """
    @scan_timeout.setter
    def scan_timeout(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sim_dt(self) -> float:
        """
        [s] rollout sample period
        """
    @sim_dt.setter
    def sim_dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def slow_margin(self) -> float:
        """
        [m] clearance below which the speed is scaled down
        """
    @slow_margin.setter
    def slow_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def slow_min_scale(self) -> float:
        """
        [-] speed fraction at the slow zone's inner edge
        """
    @slow_min_scale.setter
    def slow_min_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stop_margin(self) -> float:
        """
        [m] clearance the footprint must keep to every scan point
        """
    @stop_margin.setter
    def stop_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SafetyResult:
    """
    The command the safety layer lets through, and why
    """
    @property
    def fraction(self) -> float:
        """
        [-] sent over asked (0 on a stop)
        """
    @property
    def min_clearance(self) -> float:
        """
        [m] least point distance over the sent command's rollout, of the points within reach (inf: none)
        """
    @property
    def nearest(self) -> typing.Any:
        """
        (x, y, footprint distance) [m] of the nearest scan point in base_link at the scan stamp, or None
        """
    @property
    def reason(self) -> str:
        """
        empty when clear, else why
        """
    @property
    def state(self) -> str:
        """
        'clear', 'slow' or 'stop'
        """
    @property
    def v(self) -> float:
        """
        [m/s] command to send
        """
    @property
    def w(self) -> float:
        """
        [rad/s]
        """
class SafetyLayer:
    """
    Stop and slow-down zones around the footprint on the raw scan
    """
    def __init__(self, params: SafetyLayerParams = ..., footprint: Footprint = ...) -> None:
        ...
    def clear_scan(self) -> None:
        ...
    def filter(self, v: typing.SupportsFloat | typing.SupportsIndex, w: typing.SupportsFloat | typing.SupportsIndex, velocity: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], now: typing.SupportsFloat | typing.SupportsIndex) -> SafetyResult:
        """
        The command to send for the planner's (v, w), the current twist (v0, w0), at time now [s]
        """
    def invalidate(self, why: str) -> None:
        """
        Forgets the scan as unusable: every command is a stop with this reason
        """
    def set_points(self, xs: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], ys: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], stamp: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Scan points already in base_link at stamp
        """
    def set_scan(self, ranges: typing.Any, angle_min: typing.SupportsFloat | typing.SupportsIndex, angle_increment: typing.SupportsFloat | typing.SupportsIndex, range_min: typing.SupportsFloat | typing.SupportsIndex, range_max: typing.SupportsFloat | typing.SupportsIndex, mount: typing.Any, stamp: typing.SupportsFloat | typing.SupportsIndex) -> str:
        """
        A scan in its laser frame (mount: the laser in base_link, one pose or one per beam); returns '' or why it is unusable
        """
    @property
    def params(self) -> SafetyLayerParams:
        ...
    @property
    def point_count(self) -> int:
        ...
def beam_poses(first: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], last: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], n: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    (n, 3) laser poses of a scan's beams, interpolated from the first beam's to the last's (x, y linearly, the yaw along the shorter arc), as laser_geometry's high-fidelity projection
    """
def braking_distance(v: typing.SupportsFloat | typing.SupportsIndex, a: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    [m] v^2 / 2a
    """
def dynamic_window(v: typing.SupportsFloat | typing.SupportsIndex, w: typing.SupportsFloat | typing.SupportsIndex, limits: KinematicLimits, period: typing.SupportsFloat | typing.SupportsIndex) -> DynamicWindow:
    """
    Velocities reachable from (v, w) within `period` [s], clipped to the limits
    """
def goal_reached(pose: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], goal: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], xy_goal_tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.2, yaw_goal_tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.3) -> bool:
    ...
def inflate_costs(costs: numpy.ndarray, resolution: typing.SupportsFloat | typing.SupportsIndex = 0.05, origin: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex] = (0.0, 0.0), params: InflationParams = ..., distance_field: DistanceField = None, obstacle_threshold: typing.SupportsInt | typing.SupportsIndex = 254) -> numpy.typing.NDArray[numpy.uint8]:
    """
    Inflated copy of a uint8 cost array like costmap_2d's inflation layer. A DistanceField passed in is updated (cached) and reused.
    """
def plan_status_name(status: PlanStatus) -> str:
    ...
def polygon_radii(polygon: collections.abc.Sequence[tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]]) -> tuple[float, float]:
    """
    costmap_2d's calculateMinAndMaxDistances: (inscribed, circumscribed) radius [m]
    """
def propagate(pose: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex], v: typing.SupportsFloat | typing.SupportsIndex, w: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex) -> tuple[float, float, float]:
    """
    Eq. 2 pose update (one Euler step)
    """
def replan_needed(projection: PathProjection, replan_lateral_error: typing.SupportsFloat | typing.SupportsIndex = 0.3) -> bool:
    ...
def simplify_path(points: numpy.ndarray, distance_field: DistanceField, params: SmootherParams = ...) -> numpy.typing.NDArray[numpy.float64]:
    """
    Line-of-sight simplification of an (N, 2) polyline (the smoother's step 1)
    """
def smooth_path(points: numpy.ndarray, goal_yaw: typing.SupportsFloat | typing.SupportsIndex, distance_field: DistanceField, params: SmootherParams = ...) -> tuple[numpy.typing.NDArray[numpy.float64], SmoothStats]:
    """
    Eq. 7 smoothing of an (N, 2) float64 polyline against a DistanceField -> ((M, 3) poses, SmoothStats)
    """
COST_FREE: int = 0
COST_INSCRIBED: int = 253
COST_LETHAL: int = 254
COST_UNKNOWN: int = 255
__version__: str = '0.1.0'
