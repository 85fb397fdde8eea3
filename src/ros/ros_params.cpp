#include "ros_params.h"

#include <algorithm>
#include <cstdint>
#include <limits>

#include <ros/console.h>

#include "ros_utils.h"

#define ORCHARD_LOAD(p, field) ::orchard_plugins::ros_utils::loadParam(nh, #field, p.field)

namespace orchard_plugins {
namespace ros_params {

DWAParams loadDWAParams(const ros::NodeHandle& nh) {
  std::string preset = "improved";
  nh.param("preset", preset, preset);
  DWAParams p;
  if (!DWAParams::preset(preset, p)) {
    ROS_ERROR("%s/preset \"%s\" is not improved or traditional; using improved",
              nh.getNamespace().c_str(), preset.c_str());
    p = DWAParams();
  }
  ORCHARD_LOAD(p, max_vel_x);
  ORCHARD_LOAD(p, min_vel_x);
  ORCHARD_LOAD(p, max_vel_theta);
  ORCHARD_LOAD(p, acc_lim_x);
  ORCHARD_LOAD(p, acc_lim_theta);
  ORCHARD_LOAD(p, target_vel_x);
  ORCHARD_LOAD(p, footprint_length);
  ORCHARD_LOAD(p, footprint_width);
  ORCHARD_LOAD(p, footprint_padding);
  ORCHARD_LOAD(p, unwedge_depth);
  ORCHARD_LOAD(p, min_trunk_clearance);
  ORCHARD_LOAD(p, min_person_clearance);
  ORCHARD_LOAD(p, footprint_circle_spacing);
  ORCHARD_LOAD(p, vx_samples);
  ORCHARD_LOAD(p, vth_samples);
  ORCHARD_LOAD(p, sim_time);
  ORCHARD_LOAD(p, sim_granularity);
  ORCHARD_LOAD(p, controller_period);
  ORCHARD_LOAD(p, publish_samples);
  ORCHARD_LOAD(p, xy_goal_tolerance);
  ORCHARD_LOAD(p, yaw_goal_tolerance);
  ORCHARD_LOAD(p, heading_weight);
  ORCHARD_LOAD(p, clearance_weight);
  ORCHARD_LOAD(p, velocity_weight);
  ORCHARD_LOAD(p, path_distance_weight);
  ORCHARD_LOAD(p, path_alignment_weight);
  ORCHARD_LOAD(p, escape_heading_weight);
  ORCHARD_LOAD(p, clearance_cap);
  ORCHARD_LOAD(p, conflict_angle);
  ORCHARD_LOAD(p, forward_clearance);
  ORCHARD_LOAD(p, closing_gain);
  ORCHARD_LOAD(p, lateral_clearance);
  ORCHARD_LOAD(p, path_distance_scale);
  ORCHARD_LOAD(p, lookahead);
  ORCHARD_LOAD(p, replan_lateral_error);
  ORCHARD_LOAD(p, local_goal_margin);
  ORCHARD_LOAD(p, threat_alpha);
  ORCHARD_LOAD(p, threat_warn_on);
  ORCHARD_LOAD(p, threat_warn_off);
  ORCHARD_LOAD(p, threat_stop_on);
  ORCHARD_LOAD(p, threat_stop_off);
  ORCHARD_LOAD(p, threat_hold_time);
  ORCHARD_LOAD(p, threat_range);
  ORCHARD_LOAD(p, threat_horizon);
  ORCHARD_LOAD(p, threat_min_lateral);
  ORCHARD_LOAD(p, warn_speed_ratio);
  ORCHARD_LOAD(p, emergency_decel);
  ORCHARD_LOAD(p, obstacle_margin);
  ORCHARD_LOAD(p, moving_speed_min);
  ORCHARD_LOAD(p, prediction_margin_rate);
  ORCHARD_LOAD(p, lane_horizon);
  ORCHARD_LOAD(p, lane_margin);
  ORCHARD_LOAD(p, lane_max_offset);
  ORCHARD_LOAD(p, lane_min_travel);
  ORCHARD_LOAD(p, lane_standing_gap);
  ORCHARD_LOAD(p, lane_standing_distance);
  ORCHARD_LOAD(p, lane_standing_static_gap);
  ORCHARD_LOAD(p, escape_no_progress_time);
  ORCHARD_LOAD(p, escape_progress_distance);
  ORCHARD_LOAD(p, escape_braking_distance);
  ORCHARD_LOAD(p, escape_min_vel);
  ORCHARD_LOAD(p, escape_hold_time);
  ORCHARD_LOAD(p, rotate_heading_threshold);
  ORCHARD_LOAD(p, rotate_exit_threshold);
  ORCHARD_LOAD(p, use_rolling_subgoal);
  ORCHARD_LOAD(p, use_path_alignment);
  ORCHARD_LOAD(p, use_conflict_cone);
  ORCHARD_LOAD(p, use_lateral_braking);
  ORCHARD_LOAD(p, use_window_expansion);
  ORCHARD_LOAD(p, use_terminal_check);
  ORCHARD_LOAD(p, use_pass_ahead);
  ORCHARD_LOAD(p, use_lane_choice);
  ORCHARD_LOAD(p, use_rotate_in_place);
  ORCHARD_LOAD(p, use_replan_trigger);
  return p;
}

ObstacleTrackerParams loadTrackerParams(const ros::NodeHandle& nh, const std::string& preset) {
  ObstacleTrackerParams p;
  if (!ObstacleTrackerParams::preset(preset, p)) p = ObstacleTrackerParams();  // loadDWAParams reports it
  ORCHARD_LOAD(p, range_min);
  ORCHARD_LOAD(p, range_max);
  ORCHARD_LOAD(p, static_margin);
  ORCHARD_LOAD(p, range_noise_ratio);
  ORCHARD_LOAD(p, range_noise_min);
  ORCHARD_LOAD(p, breakpoint_lambda);
  ORCHARD_LOAD(p, breakpoint_max_distance);
  ORCHARD_LOAD(p, min_cluster_points);
  ORCHARD_LOAD(p, max_cluster_radius);
  ORCHARD_LOAD(p, min_radius);
  ORCHARD_LOAD(p, gate_chi2);
  ORCHARD_LOAD(p, gate_max_distance);
  ORCHARD_LOAD(p, process_accel_noise);
  ORCHARD_LOAD(p, measurement_noise);
  ORCHARD_LOAD(p, initial_velocity_sigma);
  ORCHARD_LOAD(p, birth_hits);
  ORCHARD_LOAD(p, death_misses);
  ORCHARD_LOAD(p, max_dt);
  ORCHARD_LOAD(p, bearing_noise_beams);
  ORCHARD_LOAD(p, use_standing_test);
  ORCHARD_LOAD(p, moving_min_age);
  ORCHARD_LOAD(p, moving_speed_on);
  ORCHARD_LOAD(p, moving_confirm_scans);
  ORCHARD_LOAD(p, moving_displacement);
  ORCHARD_LOAD(p, standing_anchor_time);
  ORCHARD_LOAD(p, standing_speed_off);
  ORCHARD_LOAD(p, standing_time);
  ORCHARD_LOAD(p, rebirth_time);
  ORCHARD_LOAD(p, rebirth_distance);
  ORCHARD_LOAD(p, use_restart);
  return p;
}

bool parseHeuristic(const std::string& name, Heuristic& out) {
  if (name == "octile") out = Heuristic::kOctile;
  else if (name == "euclidean") out = Heuristic::kEuclidean;
  else if (name == "zero" || name == "dijkstra") out = Heuristic::kZero;
  else return false;
  return true;
}

const char* heuristicName(Heuristic h) {
  switch (h) {
    case Heuristic::kOctile: return "octile";
    case Heuristic::kEuclidean: return "euclidean";
    case Heuristic::kZero: return "zero";
  }
  return "octile";
}

#ifdef ORCHARD_WITH_DYNRECONF
// The fields of cfg/ImprovedAStarPlanner.cfg and cfg/ImprovedDWAPlanner.cfg (heuristic, a
// string there and an enum here, is converted apart). test_config_dynreconf.py checks that these
// lists name every Params field.
#define ORCHARD_ASTAR_CONFIG_FIELDS(X)                                                          \
  X(l1) X(l2) X(l3) X(alpha) X(r_safe) X(inscribed_radius) X(allow_unknown) X(allow_inscribed) X(default_tolerance) \
  X(keep_side) X(keep_side_weight) X(keep_side_band)                                                            \
  X(path_check_clearance) X(min_trunk_clearance)                                                \
  X(escape_start) X(lethal_cost) X(max_expansions) X(smooth) X(resample_step)                   \
  X(corner_fraction) X(max_corner_cut)
#define ORCHARD_DWA_CONFIG_FIELDS(X)                                                            \
  X(max_vel_x) X(min_vel_x) X(max_vel_theta) X(acc_lim_x) X(acc_lim_theta) X(target_vel_x)      \
  X(footprint_length) X(footprint_width) X(footprint_padding) X(footprint_circle_spacing) X(unwedge_depth)       \
  X(min_trunk_clearance) X(min_person_clearance)                                                \
  X(vx_samples) X(vth_samples) X(sim_time) X(sim_granularity) X(controller_period)              \
  X(publish_samples) X(xy_goal_tolerance) X(yaw_goal_tolerance) X(heading_weight)               \
  X(clearance_weight) X(velocity_weight) X(path_distance_weight) X(path_alignment_weight)       \
  X(escape_heading_weight) X(clearance_cap) X(conflict_angle) X(forward_clearance)              \
  X(closing_gain) X(lateral_clearance) X(path_distance_scale) X(lookahead)                      \
  X(replan_lateral_error) X(local_goal_margin) X(threat_alpha) X(threat_warn_on)                \
  X(threat_warn_off) X(threat_stop_on) X(threat_stop_off) X(threat_hold_time) X(threat_range)   \
  X(threat_horizon) X(threat_min_lateral) X(warn_speed_ratio) X(emergency_decel)                \
  X(obstacle_margin) X(moving_speed_min) X(prediction_margin_rate)                              \
  X(lane_horizon) X(lane_margin) X(lane_max_offset) X(lane_standing_gap) X(lane_standing_distance) \
  X(lane_standing_static_gap) X(lane_min_travel)                                               \
  X(escape_no_progress_time) X(escape_progress_distance) X(escape_braking_distance)             \
  X(escape_min_vel) X(escape_hold_time) X(rotate_heading_threshold) X(rotate_exit_threshold)    \
  X(use_rolling_subgoal) X(use_path_alignment) X(use_conflict_cone) X(use_lateral_braking)      \
  X(use_window_expansion) X(use_rotate_in_place) X(use_replan_trigger) X(use_terminal_check)    \
  X(use_pass_ahead) X(use_lane_choice)

// dynamic_reconfigure's int_t is a 32-bit int: max_expansions (int64) is clamped into it.
#define ORCHARD_TO_CONFIG(field) c.field = static_cast<decltype(c.field)>(p.field);
#define ORCHARD_FROM_CONFIG(field) p.field = static_cast<decltype(p.field)>(c.field);

ImprovedAStarPlannerConfig toConfig(const AStarParams& p_in) {
  AStarParams p = p_in;
  p.max_expansions = std::min<std::int64_t>(p.max_expansions, std::numeric_limits<int>::max());
  ImprovedAStarPlannerConfig c = ImprovedAStarPlannerConfig::__getDefault__();
  ORCHARD_ASTAR_CONFIG_FIELDS(ORCHARD_TO_CONFIG)
  c.heuristic = heuristicName(p.heuristic);
  return c;
}

bool fromConfig(const ImprovedAStarPlannerConfig& c, AStarParams& out, std::string& error) {
  AStarParams p = out;
  ORCHARD_ASTAR_CONFIG_FIELDS(ORCHARD_FROM_CONFIG)
  if (!parseHeuristic(c.heuristic, p.heuristic)) {
    error = "heuristic \"" + c.heuristic + "\" is not octile, euclidean or zero";
    return false;
  }
  out = p;
  return true;
}

ImprovedDWAPlannerConfig toConfig(const DWAParams& p) {
  ImprovedDWAPlannerConfig c = ImprovedDWAPlannerConfig::__getDefault__();
  ORCHARD_DWA_CONFIG_FIELDS(ORCHARD_TO_CONFIG)
  return c;
}

DWAParams fromConfig(const ImprovedDWAPlannerConfig& c) {
  DWAParams p;
  ORCHARD_DWA_CONFIG_FIELDS(ORCHARD_FROM_CONFIG)
  return p;
}

#undef ORCHARD_TO_CONFIG
#undef ORCHARD_FROM_CONFIG
#endif  // ORCHARD_WITH_DYNRECONF

}  // namespace ros_params
}  // namespace orchard_plugins
