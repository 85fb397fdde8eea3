// Every parameter of the DWA local planner in one flat struct (DWAParams), with its validation
// and the settings of the planner's parts it gives (kinematic limits, fusion, lane choice).
#pragma once

#include <string>

#include "orchard_plugins/footprint.h"
#include "orchard_plugins/fusion.h"
#include "orchard_plugins/kinematics.h"
#include "orchard_plugins/lane_choice.h"

namespace orchard_plugins {

/// Every parameter of the planner, flat so that the same names serve C++, Python keywords, ROS
/// parameters and dynamic_reconfigure. Names follow dwa_local_planner where it has one.
/// The in-class defaults are the parameters' defaults (cfg/, config/, the bindings and the docs
/// are tested equal to them); a field that a part's own struct also has (KinematicLimits,
/// Footprint, FusionParams: limits(), fusion(), ImprovedDWA::setParams()) takes that struct's
/// default, so the part standing alone and the planner start from one value.
struct DWAParams {
  // --- robot (dwa_local_planner names) ---
  double max_vel_x = KinematicLimits().max_vel_x;          ///< [m/s] hardware forward speed limit
  double min_vel_x = KinematicLimits().min_vel_x;          ///< [m/s] lowest forward speed (< 0 allows reversing)
  double max_vel_theta = KinematicLimits().max_vel_theta;  ///< [rad/s] |w| limit
  double acc_lim_x = KinematicLimits().acc_lim_x;          ///< [m/s^2]
  double acc_lim_theta = KinematicLimits().acc_lim_theta;  ///< [rad/s^2]
  double target_vel_x = 0.3;     ///< [m/s] operating speed: normal samples are capped to it
  double footprint_length = Footprint().length;           ///< [m] rectangle along x, centred on base_link
  double footprint_width = Footprint().width;             ///< [m] rectangle along y
  double footprint_padding = Footprint().padding;         ///< [m] clearance every rollout pose must keep
  double footprint_circle_spacing = Footprint().circle_spacing;  ///< [m] pitch of the covering circles
  /// [m] a robot already inside footprint_padding of a lethal cell, at most this deep past
  /// contact, may take a rollout whose clearance only grows (0: it stays; the traditional
  /// preset)
  double unwedge_depth = 0.05;
  /// [m] hard floor to the surfaces of the costmap (trunks, objects not in the map) and to
  /// standing tracks: a rollout whose footprint comes closer than this (or than
  /// footprint_padding, whichever is larger) is rejected; a robot already closer may only take
  /// rollouts that lead out (as wedged). 0: the padding alone (the traditional preset)
  double min_trunk_clearance = 0.10;
  /// [m] hard floor to a person (a moving track, or a standing one seen walking: Obstacle::walked)
  /// while the robot approaches them (its speed toward them above ClearanceCritic::kApproachSpeed,
  /// 0.025 m/s, half the benchmark's): a rollout pose closer than this to their predicted disc is rejected;
  /// with min_vel_x < 0 a stopped robot a track keeps closing on backs away where the space
  /// behind keeps min_trunk_clearance. 0: off (the traditional preset)
  double min_person_clearance = 0.30;

  // --- trajectory sampling ---
  int vx_samples = 20;              ///< linear velocity samples of the window
  int vth_samples = 41;             ///< angular velocity samples of the window
  double sim_time = 2.0;            ///< [s] rollout horizon
  double sim_granularity = 0.1;     ///< [s] rollout time step (dwa_local_planner: a distance)
  double controller_period = 0.1;   ///< [s] control period (dynamic window, timers)
  bool publish_samples = false;     ///< keep every sample (and score all fully) for display

  // --- goal ---
  double xy_goal_tolerance = FusionParams().xy_goal_tolerance;    ///< [m]
  double yaw_goal_tolerance = FusionParams().yaw_goal_tolerance;  ///< [rad]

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
  double lookahead = FusionParams().lookahead;                        ///< [m] rolling sub-goal ahead of the projection
  double replan_lateral_error = FusionParams().replan_lateral_error;  ///< [m] re-plan trigger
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
  double lane_min_travel = 0.8;       ///< [m] an oncoming track shifts the reference only after coming this far toward the robot since first seen (0: its velocity alone)
  double lane_standing_gap = 0.8;     ///< [m] wanted gap between the footprint's side and a standing track's disc beside the path (0: off)
  double lane_standing_distance = 4.0;  ///< [m] standing tracks at most this far ahead along the path are given that room
  double lane_standing_static_gap = 0.4;   ///< [m] that shift keeps the footprint's side this far from lethal cells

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

}  // namespace orchard_plugins
