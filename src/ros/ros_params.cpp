#include "ros_params.h"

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
  ORCHARD_LOAD(p, use_rotate_in_place);
  ORCHARD_LOAD(p, use_replan_trigger);
  return p;
}

ObstacleTrackerParams loadTrackerParams(const ros::NodeHandle& nh) {
  ObstacleTrackerParams p;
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
  return p;
}

}  // namespace ros_params
}  // namespace orchard_plugins
