#include "orchard_plugins/dwa/params.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace orchard_plugins {

namespace {
constexpr double kPi = 3.141592653589793;
}  // namespace

KinematicLimits DWAParams::limits() const {
  KinematicLimits l;
  l.max_vel_x = max_vel_x;
  l.min_vel_x = min_vel_x;
  l.max_vel_theta = max_vel_theta;
  l.acc_lim_x = acc_lim_x;
  l.acc_lim_theta = acc_lim_theta;
  return l;
}

FusionParams DWAParams::fusion() const {
  FusionParams f;
  f.lookahead = lookahead;
  f.replan_lateral_error = replan_lateral_error;
  f.xy_goal_tolerance = xy_goal_tolerance;
  f.yaw_goal_tolerance = yaw_goal_tolerance;
  f.projection_forward_window = std::max(3.0, 2.0 * max_vel_x * sim_time + 1.0);
  return f;
}

bool DWAParams::preset(const std::string& name, DWAParams& out) {
  out = DWAParams();
  if (name.empty() || name == "improved") return true;
  if (name == "traditional") {
    out.use_rolling_subgoal = false;
    out.use_path_alignment = false;
    out.use_conflict_cone = false;
    out.use_lateral_braking = false;
    out.use_window_expansion = false;
    out.use_rotate_in_place = false;
    out.use_replan_trigger = false;
    out.use_terminal_check = false;
    out.use_pass_ahead = false;
    out.use_lane_choice = false;
    out.unwedge_depth = 0.0;
    // The paper's baseline as published: no safety floors beyond the padding (the benchmark
    // measures it against the floors all the same).
    out.min_trunk_clearance = 0.0;
    out.min_person_clearance = 0.0;
    return true;
  }
  return false;
}

std::string DWAParams::validate() const {
  std::ostringstream err;
  const std::string lim = limits().validate();
  if (!lim.empty()) err << lim;
  const double finite_fields[] = {
      target_vel_x, footprint_length, footprint_width, footprint_padding, footprint_circle_spacing,
      unwedge_depth, min_trunk_clearance, min_person_clearance, sim_time, sim_granularity, controller_period, xy_goal_tolerance, yaw_goal_tolerance,
      heading_weight, clearance_weight, velocity_weight, path_distance_weight,
      path_alignment_weight, escape_heading_weight, clearance_cap, conflict_angle,
      forward_clearance, closing_gain, lateral_clearance, path_distance_scale, lookahead,
      replan_lateral_error, local_goal_margin, threat_alpha, threat_warn_on, threat_warn_off,
      threat_stop_on, threat_stop_off, threat_hold_time, threat_range, threat_horizon, emergency_decel,
      threat_min_lateral, warn_speed_ratio, obstacle_margin, moving_speed_min, prediction_margin_rate,
      lane_horizon, lane_margin, lane_max_offset, lane_min_travel, lane_standing_gap, lane_standing_distance,
      lane_standing_static_gap, escape_no_progress_time, escape_progress_distance,
      escape_braking_distance, escape_min_vel, escape_hold_time, rotate_heading_threshold,
      rotate_exit_threshold};
  for (double x : finite_fields) {
    if (!std::isfinite(x)) {
      err << "every parameter must be finite; ";
      return err.str();
    }
  }
  if (vx_samples < 1 || vth_samples < 1)
    err << "vx_samples and vth_samples must be >= 1 (got " << vx_samples << " x " << vth_samples << "); ";
  if (vx_samples > 1000 || vth_samples > 1000) err << "vx_samples and vth_samples must be <= 1000; ";
  if (sim_time <= 0.0 || sim_granularity <= 0.0) err << "sim_time and sim_granularity must be > 0; ";
  else if (sim_time / sim_granularity > 1000.0) err << "sim_time / sim_granularity must be <= 1000; ";
  if (controller_period <= 0.0) err << "controller_period must be > 0; ";
  if (target_vel_x <= 0.0 || target_vel_x > max_vel_x || target_vel_x < min_vel_x)
    err << "target_vel_x must be in (0, max_vel_x] and >= min_vel_x; ";
  if (footprint_length <= 0.0 || footprint_width <= 0.0) err << "footprint sides must be > 0; ";
  if (footprint_padding < 0.0) err << "footprint_padding must be >= 0; ";
  if (footprint_circle_spacing <= 0.0) err << "footprint_circle_spacing must be > 0; ";
  // The fusion's fields (goal tolerances, lookahead, replan_lateral_error), as for the limits above.
  err << fusion().validate();
  if (heading_weight < 0.0 || clearance_weight < 0.0 || velocity_weight < 0.0 ||
      path_distance_weight < 0.0 || path_alignment_weight < 0.0 || escape_heading_weight < 0.0)
    err << "weights must be >= 0; ";
  if (clearance_cap <= 0.0) err << "clearance_cap must be > 0; ";
  if (conflict_angle <= 0.0 || conflict_angle > kPi) err << "conflict_angle must be in (0, pi]; ";
  if (forward_clearance < 0.0 || closing_gain < 0.0 || lateral_clearance < 0.0)
    err << "forward_clearance, closing_gain, lateral_clearance must be >= 0; ";
  if (path_distance_scale <= 0.0) err << "path_distance_scale must be > 0; ";
  if (local_goal_margin < 0.0) err << "local_goal_margin must be >= 0; ";
  if (threat_alpha < 0.0) err << "threat_alpha must be >= 0; ";
  if (!(threat_warn_off <= threat_warn_on && threat_warn_on <= threat_stop_on &&
        threat_stop_off <= threat_stop_on && threat_warn_off <= threat_stop_off && threat_warn_off >= 0.0))
    err << "threat thresholds must satisfy 0 <= warn_off <= warn_on <= stop_on, warn_off <= stop_off <= stop_on; ";
  if (threat_hold_time < 0.0 || threat_range <= 0.0 || threat_horizon <= 0.0 || threat_min_lateral <= 0.0)
    err << "threat_hold_time >= 0, threat_range, threat_horizon, threat_min_lateral > 0 required; ";
  if (emergency_decel < acc_lim_x) err << "emergency_decel must be >= acc_lim_x; ";
  if (unwedge_depth < 0.0 || unwedge_depth > 0.5) err << "unwedge_depth must be in [0, 0.5]; ";
  if (min_trunk_clearance < 0.0 || min_trunk_clearance > 1.0) err << "min_trunk_clearance must be in [0, 1]; ";
  if (min_person_clearance < 0.0 || min_person_clearance > 2.0) err << "min_person_clearance must be in [0, 2]; ";
  if (obstacle_margin < 0.0 || moving_speed_min < 0.0 || prediction_margin_rate < 0.0)
    err << "obstacle_margin, moving_speed_min and prediction_margin_rate must be >= 0; ";
  if (warn_speed_ratio < 0.0 || warn_speed_ratio > 1.0) err << "warn_speed_ratio must be in [0, 1]; ";
  if (lane_horizon <= 0.0 || lane_margin < 0.0 || lane_max_offset < 0.0 || lane_min_travel < 0.0)
    err << "lane_horizon > 0, lane_margin >= 0, lane_max_offset >= 0 and lane_min_travel >= 0 required; ";
  if (lane_standing_gap < 0.0 || lane_standing_distance <= 0.0 || lane_standing_static_gap < 0.0)
    err << "lane_standing_gap >= 0, lane_standing_distance > 0 and lane_standing_static_gap >= 0 required; ";
  if (escape_no_progress_time <= 0.0 || escape_hold_time <= 0.0 || escape_progress_distance <= 0.0)
    err << "escape times and progress distance must be > 0; ";
  if (escape_braking_distance < 0.0 || escape_min_vel < 0.0 || escape_min_vel > max_vel_x)
    err << "escape_braking_distance >= 0 and 0 <= escape_min_vel <= max_vel_x required; ";
  if (rotate_heading_threshold <= 0.0 || rotate_exit_threshold <= 0.0 ||
      rotate_exit_threshold > rotate_heading_threshold)
    err << "0 < rotate_exit_threshold <= rotate_heading_threshold required; ";
  return err.str();
}

LaneChoiceParams DWAParams::laneChoice() const {
  LaneChoiceParams l;
  l.horizon = lane_horizon;
  l.margin = lane_margin;
  l.max_offset = lane_max_offset;
  l.min_travel = lane_min_travel;
  l.standing_gap = lane_standing_gap;
  l.standing_distance = lane_standing_distance;
  l.standing_static_gap = lane_standing_static_gap;
  l.half_width = 0.5 * footprint_width + footprint_padding;
  // The shifted reference keeps the footprint's side 0.05 m beyond the larger of the padding and
  // the trunk floor from every lethal cell: a reference on the floor would have the rollouts
  // that follow it rejected.
  l.static_clearance = 0.5 * footprint_width + std::max(footprint_padding, min_trunk_clearance) + 0.05;
  l.speed_min = moving_speed_min;
  l.nominal_speed = target_vel_x;
  return l;
}

}  // namespace orchard_plugins
