// The improved DWA local planner (paper eq. 8-10) and, with its improvements switched off, the
// traditional DWA baseline: one planner, one parameter struct, like-for-like comparisons.
//
// One cycle: input checks -> path projection, lateral error, sub-goal (fusion.h) -> goal check ->
// lateral threat (eq. 10, with hysteresis) -> rotate in place -> dynamic window (kinematics.h) ->
// rollouts (eq. 2) scored by the critics (dwa_critics.h, eq. 8-9) -> window expansion (escape)
// when nothing is admissible or no progress is made -> (v, w) and a mode.
#pragma once

#include <string>
#include <vector>

#include "orchard_plugins/call_mutex.h"
#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/dwa_critics.h"
#include "orchard_plugins/fusion.h"
#include "orchard_plugins/grid.h"
#include "orchard_plugins/kinematics.h"
#include "orchard_plugins/lane_choice.h"
#include "orchard_plugins/obstacle_tracker.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// Every parameter of the planner, flat so that the same names serve C++, Python keywords, ROS
/// parameters and dynamic_reconfigure. Names follow dwa_local_planner where it has one.
struct DWAParams {
  // --- robot (dwa_local_planner names) ---
  double max_vel_x = 0.5;        ///< [m/s] hardware forward speed limit
  double min_vel_x = 0.0;        ///< [m/s] lowest forward speed (< 0 allows reversing)
  double max_vel_theta = 1.0;    ///< [rad/s] |w| limit
  double acc_lim_x = 0.5;        ///< [m/s^2]
  double acc_lim_theta = 1.5;    ///< [rad/s^2]
  double target_vel_x = 0.3;     ///< [m/s] operating speed: normal samples are capped to it
  double footprint_length = 0.60;   ///< [m] rectangle along x, centred on base_link
  double footprint_width = 0.50;    ///< [m] rectangle along y
  double footprint_padding = 0.02;  ///< [m] clearance every rollout pose must keep
  double footprint_circle_spacing = 0.25;  ///< [m] pitch of the covering circles

  // --- trajectory sampling ---
  int vx_samples = 20;              ///< linear velocity samples of the window
  int vth_samples = 41;             ///< angular velocity samples of the window
  double sim_time = 2.0;            ///< [s] rollout horizon
  double sim_granularity = 0.1;     ///< [s] rollout time step (dwa_local_planner: a distance)
  double controller_period = 0.1;   ///< [s] control period (dynamic window, timers)
  bool publish_samples = false;     ///< keep every sample (and score all fully) for display

  // --- goal ---
  double xy_goal_tolerance = 0.2;   ///< [m]
  double yaw_goal_tolerance = 0.3;  ///< [rad]

  // --- score weights (eq. 8; costs normalised to [0, 1]) ---
  double heading_weight = 1.0;        ///< [-] heading to the (sub-)goal
  double clearance_weight = 1.0;      ///< [-] clearance (eq. 8 dist / eq. 9)
  double velocity_weight = 0.5;       ///< [-] speed toward target_vel_x
  double path_distance_weight = 1.0;   ///< improved only (use_path_alignment)
  double path_alignment_weight = 0.5;  ///< improved only (use_path_alignment)
  double escape_heading_weight = 2.0;  ///< global heading weight of the escape candidates

  // --- critic settings ---
  double clearance_cap = 0.6;         ///< [m] traditional clearance range (cost 0 beyond)
  double conflict_angle = 0.5236;     ///< [rad] eq. 9 forward cone half-angle (30 deg)
  double forward_clearance = 0.5;     ///< [m] eq. 9 forward range at zero closing speed
  double closing_gain = 1.0;          ///< [s] eq. 9 extra forward range per m/s of closing speed
  double lateral_clearance = 0.1;     ///< [m] eq. 9 tolerant range of lateral obstacles
  double path_distance_scale = 0.5;   ///< [m] path distance at which its cost saturates

  // --- fusion (closed loop with A*) ---
  double lookahead = 0.5;             ///< [m] rolling sub-goal ahead of the projection
  double replan_lateral_error = 0.3;  ///< [m] re-plan trigger
  double local_goal_margin = 0.3;     ///< [m] traditional local goal: last path point this far inside the window

  // --- lateral threat (eq. 10) and hierarchical braking ---
  double threat_alpha = 1.0;          ///< [-] alpha_t
  double threat_warn_on = 0.25;       ///< [1/s] T above this: warn (speed cap)
  double threat_warn_off = 0.15;      ///< [1/s] T below this: back to normal
  double threat_stop_on = 0.6;        ///< [1/s] T above this: emergency stop
  double threat_stop_off = 0.4;       ///< [1/s] T below this: stop -> warn
  double threat_hold_time = 0.5;      ///< [s] minimum time in a raised mode before lowering
  double threat_range = 3.0;          ///< [m] obstacles farther ahead are not threats
  double threat_horizon = 6.0;        ///< [s] collision-course look-ahead
  double threat_min_lateral = 0.05;   ///< [m] floor of |d_lat| in eq. 10
  double warn_speed_ratio = 0.5;      ///< [-] warn caps v at this times target_vel_x
  double emergency_decel = 1.0;       ///< [m/s^2] braking of an emergency stop (where a stop ends)

  // --- moving obstacles beyond the rollout (terminal check) and passing ahead ---
  double obstacle_margin = 0.05;      ///< [m] added to a moving track's radius (size / velocity error)
  double moving_speed_min = 0.1;      ///< [m/s] slower tracks count as standing for the terminal check
  double prediction_margin_rate = 0.05;  ///< [m/s] growth of that margin with the prediction time (velocity error)

  // --- lane choice for oncoming tracks (lane_choice.h) ---
  double lane_horizon = 12.0;         ///< [s] an oncoming track meeting the robot within this shifts the reference aside
  double lane_margin = 0.2;           ///< [m] wanted gap between the footprint's side and the oncoming track's disc
  double lane_max_offset = 0.6;       ///< [m] largest sideways shift of the reference

  // --- adaptive window expansion (escape) ---
  double escape_no_progress_time = 3.0;   ///< [s] without progress before escaping
  double escape_progress_distance = 0.05; ///< [m] path progress that counts
  double escape_braking_distance = 0.05;  ///< [m] max braking distance of the escape velocity
  double escape_min_vel = 0.05;           ///< [m/s] escape velocity floor
  double escape_hold_time = 2.0;          ///< [s] escape lasts at least this long

  // --- rotate in place ---
  double rotate_heading_threshold = 1.0;  ///< [rad] heading error to the path that starts it
  double rotate_exit_threshold = 0.3;     ///< [rad] heading error that ends it

  // --- improvement switches (all false = traditional DWA, eq. 8 alone) ---
  bool use_rolling_subgoal = true;   ///< heading to the rolling sub-goal (else local goal at window end)
  bool use_path_alignment = true;    ///< path distance + path-tangent alignment critics
  bool use_conflict_cone = true;     ///< eq. 9 clearance
  bool use_lateral_braking = true;   ///< eq. 10 warn / stop
  bool use_window_expansion = true;  ///< escape velocity candidates
  bool use_rotate_in_place = true;   ///< turn on the spot when the heading error is large
  bool use_replan_trigger = true;    ///< report re-plan on lateral error or a blocked path
  bool use_terminal_check = true;    ///< a rollout must end where braking or driving on is clear of moving tracks
  bool use_pass_ahead = true;        ///< accelerating candidates when no constant-speed sample is admissible
  bool use_lane_choice = true;       ///< shift the reference away from an oncoming track's corridor (lane_choice.h)

  /// Empty string when consistent, otherwise every problem found.
  std::string validate() const;
  /// The LaneChoice settings these parameters give (footprint, speeds, lane_* fields).
  LaneChoiceParams laneChoice() const;
  KinematicLimits limits() const;
  FusionParams fusion() const;
  /// "improved" (the defaults) or "traditional"; false for an unknown name.
  static bool preset(const std::string& name, DWAParams& out);
};

/// Mode of one cycle.
enum class DWAMode { kNormal, kWarn, kStop, kEscape, kReplan, kRotate, kGoalReached, kNoValidCommand };
const char* dwaModeName(DWAMode m);

/// Threat level of the hysteresis state machine (eq. 10).
enum class ThreatLevel { kNone, kWarn, kStop };

/// Per-term score of the chosen trajectory.
struct ScoreTerm {
  const char* name = "";
  double cost = 0.0;      ///< normalised [0, 1]
  double weighted = 0.0;  ///< weight * cost
};

/// Result of one cycle.
struct DWAResult {
  double v = 0.0;                       ///< [m/s] command
  double w = 0.0;                       ///< [rad/s] command
  DWAMode mode = DWAMode::kNoValidCommand;
  std::string reason;                   ///< why this mode (human readable)
  std::vector<TrajPose> trajectory;     ///< chosen rollout, current pose first
  std::vector<ScoreTerm> scores;        ///< chosen trajectory's terms
  double total_cost = 0.0;
  double compute_ms = 0.0;              ///< [ms] wall time of the cycle
  double lateral_error = 0.0;           ///< [m] signed, robot to global path
  PathPoint sub_goal;                   ///< sub-goal (improved) or local goal (traditional)
  bool replan_needed = false;
  double threat = 0.0;                  ///< [1/s] max eq. 10 T
  int threat_obstacle = -1;             ///< index of the most threatening obstacle
  ThreatLevel threat_level = ThreatLevel::kNone;
  bool escape_active = false;
  double escape_velocity = 0.0;         ///< [m/s]
  double min_clearance = 0.0;           ///< [m] chosen trajectory's footprint clearance
  DynamicWindow window;
  int n_samples = 0;
  int n_admissible = 0;
  int n_rejected = 0;                   ///< rejected by collision
  int n_pruned = 0;                     ///< scoring stopped early
  // publish_samples only: every sample (n_samples x steps poses) and its total cost (-1 rejected).
  std::vector<TrajPose> samples;
  std::vector<double> sample_costs;
  int steps = 0;
};

/// The planner. Not thread-safe by itself (one instance per robot); a caller sharing one
/// instance between threads holds callMutex() for each call, as the Python bindings do.
class ImprovedDWA {
 public:
  /// The per-object lock of a caller sharing this object between threads (see call_mutex.h);
  /// the Python bindings hold it for every call. Separate objects never contend.
  std::mutex& callMutex() const { return call_mutex_.m; }
  explicit ImprovedDWA(const DWAParams& params = DWAParams());

  /// Replaces the parameters (and resets state); returns the validation error (empty = ok).
  /// Invalid parameters are kept but every compute() returns kNoValidCommand with the reason.
  std::string setParams(const DWAParams& params);
  const DWAParams& params() const { return params_; }
  /// Clears hysteresis, progress, rotation and sub-goal state.
  void reset();

  /// One cycle. `path` is n row-major (x, y, yaw) poses; it is copied only when it changed
  /// (a new path resets the sub-goal and progress state).
  void compute(const GridView& local_costmap, const Pose2D& pose, double v, double w,
               const double* path, std::size_t n_path, const std::vector<Obstacle>& obstacles,
               DWAResult& out);
  /// Same, with a distance field computed by the caller (of the local costmap).
  void compute(const DistanceField& field, const GridView& local_costmap, const Pose2D& pose,
               double v, double w, const double* path, std::size_t n_path,
               const std::vector<Obstacle>& obstacles, DWAResult& out);

  /// Eq. 10 lateral threat T of one obstacle for a robot at `pose` moving at v (0 when it is
  /// not approaching, behind, out of range or not on a collision course).
  double lateralThreat(const Pose2D& pose, double v, const Obstacle& o) const;
  /// Escape velocity: min(max_vel_x, sqrt(2 acc_lim_x min(remaining, escape_braking_distance))),
  /// at least escape_min_vel.
  double escapeVelocity(double remaining_path) const;

  const GlobalPath& path() const { return path_; }
  const DistanceField& field() const { return field_; }

  /// Robot outline instead of the parameters' footprint_length x footprint_width rectangle:
  /// a polygon in base_link (convex or not, as costmap_2d's footprint) or, with radius > 0, a
  /// circle; an empty polygon and radius 0 return to the rectangle. Kept across setParams()
  /// (which still sets padding and circle spacing). Returns "" or the problem (then the
  /// previous footprint stays).
  std::string setFootprint(const std::vector<std::pair<double, double>>& polygon, double radius = 0.0);
  const Footprint& footprint() const { return footprint_; }

 private:
  void configureCritics();
  void setPath(const double* path, std::size_t n);
  void stopWith(DWAMode mode, const std::string& reason, DWAResult& out) const;
  /// Rolls out and scores vx x vth samples of [v0, v1] x [w0, w1]; returns the best index or -1.
  /// `kind`: 0 normal, 1 escape (see escapeVelocity), 2 pass-ahead (the speed ramps from v1 to
  /// max_vel_x at acc_lim_x along the rollout).
  int sampleAndScore(double v0, double v1, int nv, double w0, double w1, int nw, int kind,
                     DWAResult& out);
  /// Eq. 2 rollout from the current pose; the speed starts at v and ramps at `accel` up to v_end.
  void rollout(double v, double w, TrajPose* poses, double v_end, double accel) const;
  void updateThreat(double T, DWAResult& out);
  /// False when the robot, braked to a stop, would still be in the obstacle's swept path
  /// (with the moving-track margins unless `nominal`).
  bool stopIsSafe(const Pose2D& pose, double v, const Obstacle& o, bool nominal = false) const;
  /// A finite track at least moving_speed_min fast (the terminal check's "moving").
  bool isMoving(const Obstacle& o) const;
  /// True when no track is moving, or an emergency stop from here is clear of every moving one.
  bool stopClearOfMovingTracks(const Pose2D& pose, double v, const std::vector<Obstacle>& obstacles,
                               bool nominal) const;

  DWAParams params_;
  std::string param_error_;
  KinematicLimits limits_;
  FusionParams fusion_;
  Footprint footprint_;
  int steps_ = 20;

  HeadingCritic heading_;
  VelocityCritic velocity_;
  PathDistanceCritic path_distance_;
  PathAlignmentCritic path_alignment_;
  ClearanceCritic clearance_;
  std::vector<TrajectoryCritic*> critics_;  // scoring order: cheap first, clearance last

  DistanceField field_;
  GlobalPath path_;
  std::vector<double> path_raw_;
  RollingSubGoal sub_goal_;
  CriticContext ctx_;
  LaneChoice lane_;            // sideways shift of the reference for an oncoming track
  LaneChoiceParams lane_params_;
  GlobalPath lane_path_;       // the shifted reference while lane_ is active

  // Scratch (sized once per parameter set; no allocation in the hot loop).
  std::vector<TrajPose> buffer_;       // all rollouts of a sampling pass
  std::vector<double> costs_;
  std::vector<double> vs_, ws_;
  std::vector<TrajPose> best_poses_;
  std::vector<ScoreTerm> best_terms_;
  std::vector<ScoreTerm> terms_;

  // State.
  ThreatLevel threat_level_ = ThreatLevel::kNone;
  double threat_timer_ = 0.0;          // [s] in the current threat level
  bool stop_latched_ = false;          // an emergency stop holds until the threat is over
  bool rotating_ = false;
  double progress_ref_s_ = -1.0;
  double progress_timer_ = 0.0;        // [s] since the last progress
  double escape_timer_ = 0.0;          // [s] escape remaining
  int escapes_since_progress_ = 0;     // escapes started since the last path progress
  bool have_projection_ = false;
  double last_s_ = 0.0;
  CallMutex call_mutex_;
};

}  // namespace orchard_plugins
