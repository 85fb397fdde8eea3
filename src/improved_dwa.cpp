#include "orchard_plugins/improved_dwa.h"
#include "orchard_plugins/obstacle_input.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>

namespace orchard_plugins {

namespace {
constexpr double kPi = 3.141592653589793;

inline double wrapFast(double a) {
  if (a >= kPi) a -= 2.0 * kPi;
  if (a < -kPi) a += 2.0 * kPi;
  return a;
}

inline TrajPose makePose(const Pose2D& p) {
  TrajPose t;
  t.x = p.x;
  t.y = p.y;
  t.yaw = p.yaw;
  t.c = std::cos(p.yaw);
  t.s = std::sin(p.yaw);
  return t;
}

inline double clampd(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }
}  // namespace

const char* dwaModeName(DWAMode m) {
  switch (m) {
    case DWAMode::kNormal: return "normal";
    case DWAMode::kWarn: return "warn";
    case DWAMode::kStop: return "stop";
    case DWAMode::kEscape: return "escape";
    case DWAMode::kReplan: return "replan";
    case DWAMode::kRotate: return "rotate";
    case DWAMode::kGoalReached: return "goal_reached";
    case DWAMode::kNoValidCommand: return "no_valid_command";
  }
  return "unknown";
}

// ------------------------------------------------------------------------------------------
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
      sim_time, sim_granularity, controller_period, xy_goal_tolerance, yaw_goal_tolerance,
      heading_weight, clearance_weight, velocity_weight, path_distance_weight,
      path_alignment_weight, escape_heading_weight, clearance_cap, conflict_angle,
      forward_clearance, closing_gain, lateral_clearance, path_distance_scale, lookahead,
      replan_lateral_error, local_goal_margin, threat_alpha, threat_warn_on, threat_warn_off,
      threat_stop_on, threat_stop_off, threat_hold_time, threat_range, threat_horizon, emergency_decel,
      threat_min_lateral, warn_speed_ratio, obstacle_margin, moving_speed_min, prediction_margin_rate,
      lane_horizon, lane_margin, lane_max_offset, escape_no_progress_time, escape_progress_distance,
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
  if (xy_goal_tolerance <= 0.0 || yaw_goal_tolerance <= 0.0) err << "goal tolerances must be > 0; ";
  if (heading_weight < 0.0 || clearance_weight < 0.0 || velocity_weight < 0.0 ||
      path_distance_weight < 0.0 || path_alignment_weight < 0.0 || escape_heading_weight < 0.0)
    err << "weights must be >= 0; ";
  if (clearance_cap <= 0.0) err << "clearance_cap must be > 0; ";
  if (conflict_angle <= 0.0 || conflict_angle > kPi) err << "conflict_angle must be in (0, pi]; ";
  if (forward_clearance < 0.0 || closing_gain < 0.0 || lateral_clearance < 0.0)
    err << "forward_clearance, closing_gain, lateral_clearance must be >= 0; ";
  if (path_distance_scale <= 0.0) err << "path_distance_scale must be > 0; ";
  if (lookahead <= 0.0) err << "lookahead must be > 0; ";
  if (replan_lateral_error <= 0.0) err << "replan_lateral_error must be > 0; ";
  if (local_goal_margin < 0.0) err << "local_goal_margin must be >= 0; ";
  if (threat_alpha < 0.0) err << "threat_alpha must be >= 0; ";
  if (!(threat_warn_off <= threat_warn_on && threat_warn_on <= threat_stop_on &&
        threat_stop_off <= threat_stop_on && threat_warn_off <= threat_stop_off && threat_warn_off >= 0.0))
    err << "threat thresholds must satisfy 0 <= warn_off <= warn_on <= stop_on, warn_off <= stop_off <= stop_on; ";
  if (threat_hold_time < 0.0 || threat_range <= 0.0 || threat_horizon <= 0.0 || threat_min_lateral <= 0.0)
    err << "threat_hold_time >= 0, threat_range, threat_horizon, threat_min_lateral > 0 required; ";
  if (emergency_decel < acc_lim_x) err << "emergency_decel must be >= acc_lim_x; ";
  if (obstacle_margin < 0.0 || moving_speed_min < 0.0 || prediction_margin_rate < 0.0)
    err << "obstacle_margin, moving_speed_min and prediction_margin_rate must be >= 0; ";
  if (warn_speed_ratio < 0.0 || warn_speed_ratio > 1.0) err << "warn_speed_ratio must be in [0, 1]; ";
  if (lane_horizon <= 0.0 || lane_margin < 0.0 || lane_max_offset < 0.0)
    err << "lane_horizon > 0, lane_margin >= 0 and lane_max_offset >= 0 required; ";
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
  l.half_width = 0.5 * footprint_width + footprint_padding;
  l.static_clearance = l.half_width + 0.05;  // 0.05 m to every surface on the shifted reference
  l.speed_min = moving_speed_min;
  l.nominal_speed = target_vel_x;
  return l;
}

// ------------------------------------------------------------------------------------------
ImprovedDWA::ImprovedDWA(const DWAParams& params) { setParams(params); }

std::string ImprovedDWA::setParams(const DWAParams& params) {
  params_ = params;
  param_error_ = params_.validate();
  if (param_error_.empty()) {
    limits_ = params_.limits();
    fusion_ = params_.fusion();
    footprint_.length = params_.footprint_length;
    footprint_.width = params_.footprint_width;
    footprint_.padding = params_.footprint_padding;
    footprint_.circle_spacing = params_.footprint_circle_spacing;
    footprint_.build();
    lane_params_ = params_.laneChoice();
    steps_ = std::max(1, static_cast<int>(std::ceil(params_.sim_time / params_.sim_granularity - 1e-9)));
    const std::size_t n_normal = static_cast<std::size_t>(params_.vx_samples) * params_.vth_samples;
    // Normal samples, then the escape and the pass-ahead candidates (one per angular sample).
    const std::size_t n_total = n_normal + 2 * static_cast<std::size_t>(params_.vth_samples);
    buffer_.assign(n_total * static_cast<std::size_t>(steps_), TrajPose());
    costs_.assign(n_total, 0.0);
    vs_.reserve(params_.vx_samples);
    ws_.reserve(params_.vth_samples);
    best_poses_.reserve(steps_ + 1);
    configureCritics();
  }
  reset();
  return param_error_;
}

void ImprovedDWA::configureCritics() {
  const DWAParams& p = params_;
  velocity_.setWeight(p.velocity_weight);
  velocity_.target_vel = p.target_vel_x;
  heading_.setWeight(p.heading_weight);
  heading_.rolling = p.use_rolling_subgoal;
  path_distance_.setWeight(p.use_path_alignment ? p.path_distance_weight : 0.0);
  path_distance_.scale = p.path_distance_scale;
  path_alignment_.setWeight(p.use_path_alignment ? p.path_alignment_weight : 0.0);
  clearance_.setWeight(p.clearance_weight);
  clearance_.use_conflict_cone = p.use_conflict_cone;
  clearance_.clearance_cap = p.clearance_cap;
  clearance_.conflict_angle = p.conflict_angle;
  clearance_.forward_clearance = p.forward_clearance;
  clearance_.closing_gain = p.closing_gain;
  clearance_.lateral_clearance = p.lateral_clearance;
  clearance_.terminal_check = p.use_terminal_check;
  clearance_.terminal_horizon = p.threat_horizon;
  clearance_.brake_decel = p.emergency_decel;
  clearance_.commit_time = p.controller_period;
  clearance_.moving_speed_min = p.moving_speed_min;
  clearance_.moving_margin = p.use_terminal_check ? p.obstacle_margin : 0.0;
  clearance_.moving_margin_rate = p.use_terminal_check ? p.prediction_margin_rate : 0.0;
  // Scoring order: the cheap terms first so that pruning skips the expensive collision check.
  critics_ = {&velocity_, &heading_, &path_distance_, &path_alignment_, &clearance_};
  terms_.resize(critics_.size());
  best_terms_.resize(critics_.size());
}

void ImprovedDWA::reset() {
  threat_level_ = ThreatLevel::kNone;
  threat_timer_ = 0.0;
  stop_latched_ = false;
  rotating_ = false;
  progress_ref_s_ = -1.0;
  progress_timer_ = 0.0;
  escape_timer_ = 0.0;
  escapes_since_progress_ = 0;
  have_projection_ = false;
  last_s_ = 0.0;
  sub_goal_.reset();
  lane_.reset();
}

void ImprovedDWA::setPath(const double* path, std::size_t n) {
  const std::size_t m = 3 * n;
  const bool same = path_raw_.size() == m &&
                    (m == 0 || std::memcmp(path_raw_.data(), path, m * sizeof(double)) == 0);
  if (same) return;
  path_raw_.assign(path, path + m);
  const double s_old = have_projection_ ? last_s_ : 0.0;
  path_.set(path_raw_.data(), n);
  // A re-plan starts at the robot: a held lane decision moves to the new arc lengths.
  const PathProjection np = path_.project(ctx_.robot.x, ctx_.robot.y);
  lane_.rebase(s_old - (np.valid ? np.s : 0.0));
  // A new plan: the sub-goal, projection and progress start over.
  sub_goal_.reset();
  have_projection_ = false;
  progress_ref_s_ = -1.0;
  progress_timer_ = 0.0;
  escape_timer_ = 0.0;
  escapes_since_progress_ = 0;
  rotating_ = false;
}

void ImprovedDWA::stopWith(DWAMode mode, const std::string& reason, DWAResult& out) const {
  out.v = 0.0;
  out.w = 0.0;
  out.mode = mode;
  out.reason = reason;
}

double ImprovedDWA::escapeVelocity(double remaining) const {
  const double d = std::max(0.0, std::min(remaining, params_.escape_braking_distance));
  const double v = std::sqrt(2.0 * params_.acc_lim_x * d);  // v^2 / 2a <= d
  return std::min(params_.max_vel_x, std::max(params_.escape_min_vel, v));
}

std::string ImprovedDWA::setFootprint(const std::vector<std::pair<double, double>>& polygon, double radius) {
  Footprint f = footprint_;
  f.polygon = polygon;
  f.radius = radius;
  const std::string err = f.validate();
  if (!err.empty()) return err;
  footprint_ = f;
  footprint_.build();
  return "";
}

double ImprovedDWA::lateralThreat(const Pose2D& pose, double v, const Obstacle& o) const {
  if (!o.finite() || !pose.finite()) return 0.0;
  // A standing object (slower than moving_speed_min: a bin, a parked tractor, whose track
  // velocity is only the tracker's noise) is no lateral threat: next to the path it makes eq. 10
  // large through the d_lat floor alone and would hold the robot in a stop forever; the
  // clearance critic and the blocked-path re-plan deal with it.
  if (!isMoving(o)) return 0.0;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double dx = o.x - pose.x, dy = o.y - pose.y;
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  const double vxr = c * o.vx + s * o.vy, vyr = -s * o.vx + c * o.vy;  // obstacle velocity, robot frame
  const double hl = footprint_.halfLength(), hw = footprint_.halfWidth();
  if (lx - o.radius > params_.threat_range || lx + o.radius < -hl) return 0.0;  // far ahead / behind
  if (std::fabs(vyr) < 1e-6) return 0.0;                                       // no lateral motion
  const double d_lat = std::fabs(ly) - hw - o.radius;
  if (d_lat > 0.0 && ly * vyr >= 0.0) return 0.0;                              // moving away
  // Collision course: the obstacle is inside the robot's corridor |ly| <= hw + r during
  // [t_in, t_out]; the robot drives straight at v; do their x ranges overlap then?
  const double band = hw + o.radius;
  double t_in = (-band - ly) / vyr, t_out = (band - ly) / vyr;
  if (t_in > t_out) std::swap(t_in, t_out);
  t_in = std::max(t_in, 0.0);
  t_out = std::min(t_out, params_.threat_horizon);
  if (t_in > t_out) return 0.0;
  const double rel = vxr - v;
  const double x_a = lx + rel * t_in, x_b = lx + rel * t_out;
  const double reach = hl + o.radius;
  if (std::min(x_a, x_b) > reach || std::max(x_a, x_b) < -reach) return 0.0;
  // Eq. 10: T = alpha_t |v_obs sin(theta_obs)| / |d_lat|.
  return params_.threat_alpha * std::fabs(vyr) / std::max(d_lat, params_.threat_min_lateral);
}

bool ImprovedDWA::stopIsSafe(const Pose2D& pose, double v, const Obstacle& o, bool nominal) const {
  // Where the robot stands after an emergency stop (emergency_decel), and the obstacle's swept path over the
  // threat horizon sampled every 0.05 m.
  // One control period passes before the stop command acts (command latency), then braking.
  const double d = std::max(v, 0.0) * params_.controller_period +
                   brakingDistance(std::max(v, 0.0), params_.emergency_decel);
  TrajPose stop;
  stop.x = pose.x + d * std::cos(pose.yaw);
  stop.y = pose.y + d * std::sin(pose.yaw);
  stop.yaw = pose.yaw;
  stop.c = std::cos(pose.yaw);
  stop.s = std::sin(pose.yaw);
  const double speed = std::hypot(o.vx, o.vy);
  const bool pad = params_.use_terminal_check && !nominal;
  const double margin = footprint_.padding + (pad ? params_.obstacle_margin : 0.0);
  const double len = speed * params_.threat_horizon;
  const int n = std::max(1, static_cast<int>(std::ceil(len / 0.05)));
  for (int i = 0; i <= n; ++i) {
    const double t = params_.threat_horizon * i / n;
    const double grow = pad ? params_.prediction_margin_rate * t : 0.0;
    if (footprint_.distanceTo(stop, o.x + o.vx * t, o.y + o.vy * t) <= o.radius + margin + grow)
      return false;
  }
  return true;
}

bool ImprovedDWA::isMoving(const Obstacle& o) const {
  return o.finite() && std::hypot(o.vx, o.vy) >= params_.moving_speed_min;
}

bool ImprovedDWA::stopClearOfMovingTracks(const Pose2D& pose, double v, const std::vector<Obstacle>& obstacles,
                                          bool nominal) const {
  for (const Obstacle& o : obstacles)
    if (isMoving(o) && !stopIsSafe(pose, v, o, nominal)) return false;
  return true;
}

void ImprovedDWA::updateThreat(double T, DWAResult& out) {
  const DWAParams& p = params_;
  threat_timer_ += p.controller_period;
  const ThreatLevel cur = threat_level_;
  ThreatLevel target = ThreatLevel::kNone;
  if (T >= p.threat_stop_on || (cur == ThreatLevel::kStop && T > p.threat_stop_off))
    target = ThreatLevel::kStop;
  else if (T >= p.threat_warn_on || (cur != ThreatLevel::kNone && T > p.threat_warn_off))
    target = ThreatLevel::kWarn;
  if (static_cast<int>(target) > static_cast<int>(cur)) {
    threat_level_ = target;  // raise at once
    threat_timer_ = 0.0;
  } else if (static_cast<int>(target) < static_cast<int>(cur) && threat_timer_ >= p.threat_hold_time) {
    threat_level_ = static_cast<ThreatLevel>(static_cast<int>(cur) - 1);  // lower one step at a time
    threat_timer_ = 0.0;
  }
  out.threat_level = threat_level_;
}

void ImprovedDWA::rollout(double v, double w, TrajPose* poses, double v_end, double accel) const {
  const double dt = params_.sim_granularity;
  const double cw = std::cos(w * dt), sw = std::sin(w * dt);
  double x = ctx_.robot.x, y = ctx_.robot.y, yaw = ctx_.robot.yaw;
  double c = std::cos(yaw), s = std::sin(yaw);
  double speed = v;
  const double dv = accel * dt, dyaw = w * dt;
  for (int k = 0; k < steps_; ++k) {
    // Eq. 2 with the heading's cosine and sine advanced by a rotation (no trigonometry per pose).
    const double step = speed * dt;
    speed = std::min(v_end, speed + dv);
    x += step * c;
    y += step * s;
    yaw = wrapFast(yaw + dyaw);
    const double c2 = c * cw - s * sw;
    s = s * cw + c * sw;
    c = c2;
    TrajPose& p = poses[k];
    p.x = x;
    p.y = y;
    p.yaw = yaw;
    p.c = c;
    p.s = s;
  }
}

int ImprovedDWA::sampleAndScore(double v0, double v1, int nv, double w0, double w1, int nw,
                                int kind, DWAResult& out) {
  const DWAParams& p = params_;
  const bool escape = kind == 1;
  // Pass-ahead candidates: command v1 now and keep accelerating to max_vel_x along the rollout.
  const bool ramp = kind == 2;
  const double v_end_ramp = std::max(v1, p.max_vel_x);
  vs_.clear();
  ws_.clear();
  for (int i = 0; i < nv; ++i) vs_.push_back(nv == 1 ? v1 : v0 + (v1 - v0) * i / (nv - 1));
  for (int j = 0; j < nw; ++j) ws_.push_back(nw == 1 ? clampd(0.0, w0, w1) : w0 + (w1 - w0) * j / (nw - 1));
  if (nw > 1 && w0 <= 0.0 && w1 >= 0.0) {
    // Make the straight line representable: snap the sample nearest to w = 0 onto it.
    std::size_t jz = 0;
    for (std::size_t j = 1; j < ws_.size(); ++j)
      if (std::fabs(ws_[j]) < std::fabs(ws_[jz])) jz = j;
    ws_[jz] = 0.0;
  }
  // Weights of this pass; escape candidates use the global heading weight and clearance only rejects.
  const std::size_t nc = critics_.size();
  double wts[8];
  for (std::size_t c = 0; c < nc; ++c) wts[c] = critics_[c]->weight();
  clearance_.reject_only = escape;
  if (escape) {
    wts[0] = 0.0;                          // velocity: the escape velocity is fixed
    wts[1] = p.escape_heading_weight;      // heading
    wts[4] = 0.0;                          // clearance rejects only
  }
  const bool prune = !p.publish_samples;
  ctx_.rollout_reach = (ramp ? v_end_ramp : std::max(std::fabs(v0), std::fabs(v1))) * ctx_.horizon;
  const std::size_t n_normal = static_cast<std::size_t>(p.vx_samples) * p.vth_samples;
  const std::size_t base = kind == 0 ? 0 : (escape ? n_normal : n_normal + static_cast<std::size_t>(p.vth_samples));
  double best_cost = 1e300;
  int best = -1;
  int idx = 0;
  Trajectory t;
  t.dt = p.sim_granularity;
  t.n = steps_;
  t.escape = escape;
  if (escape) {
    // An escape candidate is re-planned next cycle: it must be clear for one period plus the
    // stop from the escape velocity (its maximum braking distance), not for the full horizon.
    const double need = p.controller_period + v1 / p.acc_lim_x;
    t.n = std::min(steps_, std::max(1, static_cast<int>(std::ceil(need / p.sim_granularity - 1e-9))));
  }
  for (double v : vs_) {
    for (double w : ws_) {
      TrajPose* poses = buffer_.data() + (base + idx) * steps_;
      rollout(v, w, poses, ramp ? v_end_ramp : v, ramp ? p.acc_lim_x : 0.0);
      t.v = v;
      t.v_end = ramp ? std::min(v_end_ramp, v + p.acc_lim_x * p.sim_granularity * steps_) : v;
      t.w = w;
      t.poses = poses;
      t.projected = false;
      double total = 0.0;
      bool rejected = false, pruned = false;
      for (std::size_t c = 0; c < nc; ++c) {
        if (wts[c] == 0.0 && !critics_[c]->canReject()) continue;
        const double cost = critics_[c]->score(t, ctx_);
        if (cost < 0.0) {
          rejected = true;
          break;
        }
        total += wts[c] * cost;
        if (prune && total >= best_cost) {
          pruned = true;
          break;
        }
      }
      ++out.n_samples;
      if (rejected) {
        ++out.n_rejected;
        costs_[base + idx] = -1.0;
      } else {
        ++out.n_admissible;
        if (pruned) {
          ++out.n_pruned;
          costs_[base + idx] = total;  // a lower bound
        } else {
          costs_[base + idx] = total;
          if (total < best_cost) {
            best_cost = total;
            best = idx;
          }
        }
      }
      ++idx;
    }
  }
  clearance_.reject_only = false;
  if (best < 0) return -1;
  // Full per-term scores of the winner.
  t.poses = buffer_.data() + (base + best) * steps_;
  t.v = vs_[best / nw];
  t.v_end = ramp ? std::min(v_end_ramp, t.v + p.acc_lim_x * p.sim_granularity * steps_) : t.v;
  t.w = ws_[best % nw];
  t.projected = false;
  clearance_.reject_only = escape;
  for (std::size_t c = 0; c < nc; ++c) {
    const double cost = critics_[c]->score(t, ctx_);
    best_terms_[c].name = critics_[c]->name();
    best_terms_[c].cost = cost;
    best_terms_[c].weighted = wts[c] * cost;
  }
  out.min_clearance = clearance_.lastMinClearance();
  clearance_.reject_only = false;
  out.total_cost = best_cost;
  out.v = t.v;
  out.w = t.w;
  best_poses_.clear();
  best_poses_.push_back(makePose(ctx_.robot));
  best_poses_.insert(best_poses_.end(), t.poses, t.poses + t.n);
  return best;
}

void ImprovedDWA::compute(const GridView& grid, const Pose2D& pose, double v, double w,
                          const double* path, std::size_t n_path,
                          const std::vector<Obstacle>& obstacles, DWAResult& out) {
  const auto t0 = std::chrono::steady_clock::now();
  if (grid.valid()) field_.update(grid);
  compute(field_, grid, pose, v, w, path, n_path, obstacles, out);
  out.compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void ImprovedDWA::compute(const DistanceField& field, const GridView& grid, const Pose2D& pose,
                          double v, double w, const double* path, std::size_t n_path,
                          const std::vector<Obstacle>& obstacles_in, DWAResult& out) {
  const auto t0 = std::chrono::steady_clock::now();
  const DWAParams& p = params_;
  std::vector<Obstacle> conditioned;
  ObstacleInputReport obstacle_report;
  const std::vector<Obstacle>& obstacles = conditionObstacles(obstacles_in, conditioned, obstacle_report);
  out.v = 0.0;
  out.w = 0.0;
  out.mode = DWAMode::kNoValidCommand;
  out.reason.clear();
  out.trajectory.clear();
  out.scores.clear();
  out.total_cost = 0.0;
  out.lateral_error = 0.0;
  out.sub_goal = PathPoint();
  out.replan_needed = false;
  out.threat = 0.0;
  out.threat_obstacle = -1;
  out.threat_level = threat_level_;
  out.escape_active = false;
  out.escape_velocity = 0.0;
  out.min_clearance = 0.0;
  out.window = DynamicWindow();
  out.n_samples = out.n_admissible = out.n_rejected = out.n_pruned = 0;
  out.samples.clear();
  out.sample_costs.clear();
  out.steps = steps_;
  auto finish = [&]() {
    if (!obstacle_report.clean())
      out.reason += (out.reason.empty() ? "" : "; ") + obstacle_report.note();
    if (out.trajectory.empty() && pose.finite()) out.trajectory.push_back(makePose(pose));
    out.compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };

  if (!param_error_.empty()) {
    stopWith(DWAMode::kNoValidCommand, "invalid parameters: " + param_error_, out);
    return finish();
  }
  if (!pose.finite()) {
    stopWith(DWAMode::kNoValidCommand, "pose is not finite", out);
    return finish();
  }
  if (!std::isfinite(v) || !std::isfinite(w)) {
    stopWith(DWAMode::kNoValidCommand, "velocity is not finite", out);
    return finish();
  }
  if (!grid.valid() || field.width() != grid.width || field.height() != grid.height) {
    stopWith(DWAMode::kNoValidCommand, "local costmap is empty or malformed", out);
    return finish();
  }
  if (path == nullptr) n_path = 0;
  setPath(path, n_path);
  if (path_.empty()) {
    stopWith(DWAMode::kNoValidCommand,
             n_path == 0 ? "empty global path" : "global path has no finite pose", out);
    return finish();
  }

  // --- fusion: projection, lateral error, sub-goal, re-plan trigger ---
  ctx_.robot = pose;
  ctx_.v = v;
  ctx_.w = w;
  ctx_.field = &field;
  ctx_.footprint = &footprint_;
  ctx_.obstacles = &obstacles;
  ctx_.lookahead = p.lookahead;
  ctx_.max_vel_x = p.max_vel_x;
  ctx_.goal_tolerance = p.xy_goal_tolerance;
  ctx_.horizon = steps_ * p.sim_granularity;
  const PathProjection proj =
      have_projection_ ? path_.project(pose.x, pose.y, last_s_, fusion_.projection_back_window,
                                       fusion_.projection_forward_window)
                       : path_.project(pose.x, pose.y);
  have_projection_ = true;
  last_s_ = proj.s;
  // The reference the critics, the sub-goal and the re-plan trigger measure against: the path,
  // or the path shifted aside for an oncoming track (lane_choice.h).
  const GlobalPath& ref = p.use_lane_choice && lane_.update(path_, proj.s, obstacles, field, lane_params_).active &&
                                  lane_.shifted(path_, lane_params_, lane_path_)
                              ? lane_path_
                              : path_;
  const PathProjection rproj = &ref == &path_ ? proj
                                              : ref.project(pose.x, pose.y, proj.s, fusion_.projection_back_window,
                                                            fusion_.projection_forward_window);
  ctx_.path = &ref;
  ctx_.robot_projection = rproj;
  out.lateral_error = rproj.lateral_error;
  out.replan_needed = p.use_replan_trigger && replanNeeded(rproj, fusion_);
  ctx_.sub_goal = p.use_rolling_subgoal ? sub_goal_.update(ref, rproj, p.lookahead)
                                        : localGoalInWindow(ref, rproj, grid, p.local_goal_margin);
  out.sub_goal = ctx_.sub_goal;
  for (TrajectoryCritic* c : critics_) c->prepare(ctx_);

  // --- the robot already in collision: nothing is safe to command ---
  const TrajPose cur = makePose(pose);
  if (clearance_.staticClearance(cur) < 0.0) {
    stopWith(DWAMode::kNoValidCommand, "robot footprint already in collision with the local costmap", out);
    return finish();
  }
  for (const Obstacle& o : obstacles) {
    if (o.finite() && footprint_.distanceTo(cur, o.x, o.y) <= o.radius) {
      stopWith(DWAMode::kNoValidCommand, "robot footprint already overlaps a tracked obstacle", out);
      return finish();
    }
  }

  const DynamicWindow win = dynamicWindow(v, w, limits_, p.controller_period);
  out.window = win;
  const double v_stop = clampd(0.0, win.v_min, win.v_max);  // slowest reachable forward speed
  auto rotateTowards = [&](double err) {
    // Angular speed that can still brake to zero over the remaining angle, within the window.
    const double w_des = std::copysign(
        std::min(p.max_vel_theta, std::sqrt(2.0 * p.acc_lim_theta * std::fabs(err))), err);
    out.v = v_stop;
    out.w = clampd(w_des, win.w_min, win.w_max);
    // The footprint must be clear over the swept angle.
    const double sweep = std::min(std::fabs(err), p.max_vel_theta * ctx_.horizon);
    TrajPose q = cur;
    out.trajectory.clear();
    out.trajectory.push_back(cur);
    for (double a = 0.1; a < sweep + 0.1; a += 0.1) {
      q.yaw = normalizeAngle(pose.yaw + std::copysign(std::min(a, sweep), err));
      q.c = std::cos(q.yaw);
      q.s = std::sin(q.yaw);
      out.trajectory.push_back(q);
      if (clearance_.staticClearance(q) < footprint_.padding) return false;
    }
    return true;
  };

  // --- goal tolerances ---
  const Pose2D goal = path_.goal();
  if (xyGoalReached(pose, goal, p.xy_goal_tolerance)) {
    const double err = normalizeAngle(goal.yaw - pose.yaw);
    if (std::fabs(err) <= p.yaw_goal_tolerance) {
      stopWith(DWAMode::kGoalReached, "goal reached", out);
      return finish();
    }
    if (rotateTowards(err)) {
      out.mode = DWAMode::kRotate;
      out.reason = "at the goal position: rotating to the goal yaw";
    } else {
      stopWith(DWAMode::kNoValidCommand, "at the goal position but rotating to its yaw collides", out);
    }
    return finish();
  }

  // --- eq. 10: lateral threat with hysteresis ---
  bool stop_unsafe = false;
  if (p.use_lateral_braking) {
    // The nominal motion (operating speed) decides the collision course, so braking itself
    // does not clear the threat and make the mode chatter.
    const double v_ref = std::max(v, p.target_vel_x);
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const double T = lateralThreat(pose, v_ref, obstacles[i]);
      if (T > out.threat) {
        out.threat = T;
        out.threat_obstacle = static_cast<int>(i);
      }
    }
    updateThreat(out.threat, out);
    // Braking only helps if the robot, once stopped, is out of the obstacle's way; when the
    // obstacle would walk into the stopped robot, the sampler (which checks every rollout against
    // the obstacle at the same future time) must drive out of its way instead, uncapped.
    // While warned, the robot stops at the last point where stopping is still safe (one more
    // period of motion would put the stopped robot in the obstacle's way).
    // A stop, once commanded, holds until the threat is over (re-deciding on a still
    // decelerating robot would release it in the obstacle's way).
    if (threat_level_ == ThreatLevel::kNone) stop_latched_ = false;
    bool stop_now = threat_level_ == ThreatLevel::kStop || stop_latched_;
    if (threat_level_ != ThreatLevel::kNone) {
      // Every obstacle that could walk into the stopped robot counts, not only the top threat:
      // the raised level outlives the threat that raised it (hysteresis), and T falls to 0 once
      // the robot's own speed takes it off the collision course.
      // Moving on (at least at the warn speed, so that a stopped robot stays stopped) for one
      // more period, could it still stop out of the way?
      const double v_next = std::max(v, p.warn_speed_ratio * p.target_vel_x);
      const double step = v_next * p.controller_period;
      const Pose2D next(pose.x + step * std::cos(pose.yaw), pose.y + step * std::sin(pose.yaw), pose.yaw);
      bool next_unsafe = false;
      for (std::size_t i = 0; i < obstacles.size(); ++i) {
        const Obstacle& o = obstacles[i];
        if (!o.finite()) continue;
        const bool relevant = static_cast<int>(i) == out.threat_obstacle || (p.use_terminal_check && isMoving(o));
        if (!relevant) continue;
        if (!stopIsSafe(pose, v, o)) stop_unsafe = true;
        else if (!stopIsSafe(next, v_next, o)) next_unsafe = true;
      }
      if (!stop_unsafe && next_unsafe) stop_now = true;
    }
    if (stop_latched_) stop_unsafe = false;
    if (stop_now && !stop_unsafe) {
      stop_latched_ = true;
      std::ostringstream r;
      r << "lateral threat T=" << out.threat << " (stop above " << p.threat_stop_on
        << ", or the last safe stopping point): emergency stop";
      stopWith(DWAMode::kStop, r.str(), out);
      return finish();
    }
  }

  // --- rotate in place when the heading error to the path is large ---
  // Not while an obstacle threatens, or a moving track is near: turning on the spot is checked
  // against the static map only, and a crosser walks into a robot that stands turning.
  bool moving_near = false;
  if (p.use_terminal_check) {
    for (const Obstacle& o : obstacles)
      moving_near = moving_near || (isMoving(o) && std::hypot(o.x - pose.x, o.y - pose.y) <= p.threat_range);
  }
  if (p.use_rotate_in_place && (threat_level_ != ThreatLevel::kNone || moving_near)) rotating_ = false;
  else if (p.use_rotate_in_place) {
    const double gx = ctx_.sub_goal.x - pose.x, gy = ctx_.sub_goal.y - pose.y;
    const double bearing = (gx * gx + gy * gy > 0.01) ? std::atan2(gy, gx) : proj.tangent_yaw;
    const double err = normalizeAngle(bearing - pose.yaw);
    if (!rotating_ && std::fabs(err) > p.rotate_heading_threshold) rotating_ = true;
    if (rotating_ && std::fabs(err) < p.rotate_exit_threshold) rotating_ = false;
    if (rotating_) {
      if (rotateTowards(err)) {
        out.mode = out.replan_needed ? DWAMode::kReplan : DWAMode::kRotate;
        out.reason = out.replan_needed ? "lateral error above replan_lateral_error (rotating)"
                                       : "heading error to the path above rotate_heading_threshold";
        return finish();
      }
      rotating_ = false;  // blocked: let the sampler find a way
      out.trajectory.clear();
    }
  }

  // --- dynamic window sampling (eq. 8) ---
  // Normal samples are capped to the operating speed, to the warn speed under a threat; when
  // stopping would leave the robot in the obstacle's way, the whole window (up to max_vel_x).
  double vcap = p.target_vel_x;
  if (threat_level_ != ThreatLevel::kNone)
    vcap = stop_unsafe ? p.max_vel_x : std::min(vcap, p.warn_speed_ratio * p.target_vel_x);
  const double v_hi = std::max(win.v_min, std::min(win.v_max, vcap));
  int best = sampleAndScore(win.v_min, v_hi, p.vx_samples, win.w_min, win.w_max, p.vth_samples, 0, out);
  DWAMode mode = threat_level_ != ThreatLevel::kNone ? DWAMode::kWarn : DWAMode::kNormal;
  std::string reason = threat_level_ == ThreatLevel::kNone
                           ? ""
                           : (stop_unsafe ? "lateral threat, but stopping here is in its way: avoiding"
                                          : "lateral threat: speed capped");

  // --- pass ahead: no constant-speed sample is admissible, but accelerating may clear a moving
  // obstacle's way (a constant-speed rollout cannot represent "speed up, then hold") ---
  // Stopping is preferred: while an emergency stop from here is clear of every moving track,
  // the robot stops (the window's gentler braking was not enough); only when it is not does it
  // try to pass ahead.
  if (best < 0 && p.use_pass_ahead && win.v_max > 0.0) {
    const bool any_moving = std::any_of(obstacles.begin(), obstacles.end(),
                                        [this](const Obstacle& o) { return isMoving(o); });
    if (any_moving && stopClearOfMovingTracks(pose, v, obstacles, false)) {
      stop_latched_ = threat_level_ != ThreatLevel::kNone;
      stopWith(DWAMode::kStop, "a moving obstacle blocks every sample, stopping here is clear of it: emergency stop", out);
      return finish();
    }
    if (any_moving) {
      const int pb = sampleAndScore(win.v_max, win.v_max, 1, win.w_min, win.w_max, p.vth_samples, 2, out);
      if (pb >= 0) {
        best = pb;
        reason = "a moving obstacle blocks every constant-speed sample and stopping is in its way: passing ahead (accelerating)";
      }
    }
    // Nothing keeps the safety margins of the moving tracks: the nominal prediction (margins
    // off) still separates a command that clears the track from one that does not, and any
    // motion that keeps clear beats standing in its way.
    if (best < 0 && any_moving && (p.obstacle_margin > 0.0 || p.prediction_margin_rate > 0.0)) {
      if (stopClearOfMovingTracks(pose, v, obstacles, true)) {
        stop_latched_ = threat_level_ != ThreatLevel::kNone;
        stopWith(DWAMode::kStop, "no command keeps the margin of a moving obstacle, stopping here clears its nominal prediction: emergency stop", out);
        return finish();
      }
      clearance_.moving_margin = 0.0;
      clearance_.moving_margin_rate = 0.0;
      best = sampleAndScore(win.v_min, std::max(win.v_min, std::min(win.v_max, p.max_vel_x)), p.vx_samples,
                            win.w_min, win.w_max, p.vth_samples, 0, out);
      if (best < 0)
        best = sampleAndScore(win.v_max, win.v_max, 1, win.w_min, win.w_max, p.vth_samples, 2, out);
      clearance_.moving_margin = p.obstacle_margin;
      clearance_.moving_margin_rate = p.prediction_margin_rate;
      if (best >= 0) reason = "no command keeps the margin of a moving obstacle: clearing its nominal prediction";
    }
  }

  // --- adaptive window expansion: escape velocity candidates ---
  bool blocked = false;
  if (p.use_window_expansion) {
    if (progress_ref_s_ < 0.0 || proj.s - progress_ref_s_ >= p.escape_progress_distance) {
      progress_ref_s_ = proj.s;
      progress_timer_ = 0.0;
      escapes_since_progress_ = 0;
    } else if (threat_level_ == ThreatLevel::kNone) {
      progress_timer_ += p.controller_period;  // waiting for a crosser is not a dead-lock
    }
    const bool stalled = progress_timer_ >= p.escape_no_progress_time;
    // Not while a moving obstacle threatens: the escape rollouts are only checked over their
    // braking horizon, which is a static-world argument.
    if (threat_level_ != ThreatLevel::kNone) escape_timer_ = 0.0;
    else if ((best < 0 || stalled) && escape_timer_ <= 0.0) {
      escape_timer_ = p.escape_hold_time;
      progress_timer_ = 0.0;
      ++escapes_since_progress_;
    }
    // A second escape without progress in between: the path is blocked, ask A* for a new one.
    if (escapes_since_progress_ >= 2 && p.use_replan_trigger) {
      out.replan_needed = true;
      blocked = true;
    }
    if (escape_timer_ > 0.0) {
      escape_timer_ -= p.controller_period;
      out.escape_active = true;
      out.escape_velocity = escapeVelocity(remainingLength(path_, proj));
      const bool had_best = best >= 0;
      const int eb = sampleAndScore(out.escape_velocity, out.escape_velocity, 1, -p.max_vel_theta,
                                    p.max_vel_theta, p.vth_samples, 1, out);
      if (eb >= 0) {
        best = eb;
        mode = DWAMode::kEscape;
        reason = had_best ? "no progress: window expanded to the escape velocity"
                          : "no admissible sample: window expanded to the escape velocity";
      }
    }
  }

  if (best < 0) {
    std::ostringstream r;
    r << "no admissible trajectory (" << out.n_rejected << " of " << out.n_samples << " samples collide)";
    stopWith(DWAMode::kNoValidCommand, r.str(), out);
    if (p.use_replan_trigger) out.replan_needed = true;
    return finish();
  }
  if (out.replan_needed) {
    mode = DWAMode::kReplan;
    reason = blocked ? "blocked: no progress after an escape, new global path needed"
                     : "lateral error above replan_lateral_error";
  }
  out.mode = mode;
  out.reason = reason;
  out.trajectory = best_poses_;
  out.scores.assign(best_terms_.begin(), best_terms_.end());
  if (p.publish_samples) {
    const std::size_t n = static_cast<std::size_t>(out.n_samples);
    out.samples.assign(buffer_.begin(), buffer_.begin() + n * steps_);
    out.sample_costs.assign(costs_.begin(), costs_.begin() + n);
  }
  return finish();
}

}  // namespace orchard_plugins
