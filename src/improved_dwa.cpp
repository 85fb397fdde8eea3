#include "orchard_plugins/improved_dwa.h"
#include "orchard_plugins/obstacle_input.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>

namespace orchard_plugins {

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
    sampler_.configure(params_, steps_);
  }
  reset();
  return param_error_;
}

void ImprovedDWA::reset() {
  threat_.reset();
  stop_.reset();
  rotate_.reset();
  escape_.reset();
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
  const double s_old = have_projection_ ? last_s_ : 0.0;
  const bool had_path = !path_.empty();
  const Pose2D old_goal = had_path ? path_.goal() : Pose2D();
  const Pose2D& robot = sampler_.context().robot;
  const double old_yaw = had_path && have_projection_ ? path_.at(s_old).tangent_yaw : 0.0;
  path_raw_.assign(path, path + m);
  path_.set(path_raw_.data(), n);
  const PathProjection np = path_.project(robot.x, robot.y);
  // A re-plan to the same goal, leaving the robot the same way, starts at the robot (where the
  // last cycle saw it): a held lane decision moves to the new arc lengths. A path to another goal,
  // or one that leaves the robot the other way (turning back to another alley), is another
  // lane: the held side of the old one would be the wrong side of it, and with the track
  // gone its shift never ramps out while the robot stands (the reference stays off the path, its
  // lateral error above the re-plan threshold, and every re-plan gives the same answer).
  const Pose2D new_goal = path_.goal();
  const bool same_goal = had_path && std::hypot(new_goal.x - old_goal.x, new_goal.y - old_goal.y) < 1e-3 &&
                         std::fabs(normalizeAngle(new_goal.yaw - old_goal.yaw)) < 1e-3;
  const bool same_way = have_projection_ && np.valid && std::cos(np.tangent_yaw - old_yaw) > 0.0;
  if (same_goal && same_way)
    lane_.rebase(s_old - np.s);
  else
    lane_.reset();
  // A new plan: the sub-goal, projection and progress start over.
  sub_goal_.reset();
  have_projection_ = false;
  escape_.reset();
  rotate_.reset();
}

void ImprovedDWA::stopWith(DWAMode mode, const std::string& reason, DWAResult& out) const {
  out.v = 0.0;
  out.w = 0.0;
  out.mode = mode;
  out.reason = reason;
}

double ImprovedDWA::escapeVelocity(double remaining) const {
  return WindowExpansion::escapeVelocity(remaining, params_);
}

double ImprovedDWA::lateralThreat(const Pose2D& pose, double v, const Obstacle& o) const {
  return orchard_plugins::lateralThreat(pose, v, o, footprint_, params_);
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

// ------------------------------------------------------------------------------------------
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
  out.threat_level = threat_.level();
  out.escape_active = false;
  out.escape_velocity = 0.0;
  out.min_clearance = 0.0;
  out.window = DynamicWindow();
  out.n_samples = out.n_admissible = out.n_rejected = out.n_pruned = 0;
  out.samples.clear();
  out.sample_costs.clear();
  out.steps = steps_;

  cycle_valid_ = false;
  cycle(field, grid, pose, v, w, path, n_path, obstacles, out);
  if (cycle_valid_ && (out.mode == DWAMode::kStop || out.mode == DWAMode::kNoValidCommand) && out.v == 0.0 &&
      out.w == 0.0)
    retreat(pose, v, w, obstacles, out);

  if (!obstacle_report.clean()) out.reason += (out.reason.empty() ? "" : "; ") + obstacle_report.note();
  if (out.trajectory.empty() && pose.finite()) out.trajectory.push_back(toTrajPose(pose));
  out.compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The paper's cycle; each step that ends it returns.
void ImprovedDWA::cycle(const DistanceField& field, const GridView& grid, const Pose2D& pose, double v,
                        double w, const double* path, std::size_t n_path, const std::vector<Obstacle>& obstacles,
                        DWAResult& out) {
  const DWAParams& p = params_;
  if (!inputsValid(field, grid, pose, v, w, out)) return;
  if (path == nullptr) n_path = 0;
  setPath(path, n_path);
  if (path_.empty()) {
    stopWith(DWAMode::kNoValidCommand, n_path == 0 ? "empty global path" : "global path has no finite pose", out);
    return;
  }
  cycle_valid_ = true;
  // Fusion with the global path: projection, lateral error, sub-goal, re-plan trigger.
  const PathProjection proj = followPath(field, grid, pose, v, w, obstacles, out);
  // The robot already in collision: nothing is safe to command.
  const TrajPose cur = toTrajPose(pose);
  if (inCollision(cur, obstacles, out)) return;
  const DynamicWindow win = dynamicWindow(v, w, limits_, p.controller_period);
  out.window = win;
  if (atGoal(pose, cur, win, out)) return;
  // Eq. 10: lateral threat, hysteresis, latched emergency stop.
  bool stop_unsafe = false;
  if (p.use_lateral_braking && lateralBraking(pose, v, obstacles, stop_unsafe, out)) return;
  if (p.use_rotate_in_place && rotateInPlace(pose, cur, win, proj, obstacles, out)) return;
  // Eq. 8: the dynamic window's samples scored by the critics.
  Choice choice = sampleWindow(win, stop_unsafe, out);
  if (choice.best < 0 && p.use_pass_ahead && win.v_max > 0.0 && passAhead(pose, v, win, obstacles, choice, out))
    return;
  const bool blocked = p.use_window_expansion && expandWindow(proj, choice, out);
  commit(choice, blocked, out);
}

bool ImprovedDWA::inputsValid(const DistanceField& field, const GridView& grid, const Pose2D& pose, double v,
                              double w, DWAResult& out) const {
  if (!param_error_.empty()) {
    stopWith(DWAMode::kNoValidCommand, "invalid parameters: " + param_error_, out);
    return false;
  }
  if (!pose.finite()) {
    stopWith(DWAMode::kNoValidCommand, "pose is not finite", out);
    return false;
  }
  if (!std::isfinite(v) || !std::isfinite(w)) {
    stopWith(DWAMode::kNoValidCommand, "velocity is not finite", out);
    return false;
  }
  if (!grid.valid() || field.width() != grid.width || field.height() != grid.height) {
    stopWith(DWAMode::kNoValidCommand, "local costmap is empty or malformed", out);
    return false;
  }
  return true;
}

PathProjection ImprovedDWA::followPath(const DistanceField& field, const GridView& grid, const Pose2D& pose,
                                       double v, double w, const std::vector<Obstacle>& obstacles, DWAResult& out) {
  const DWAParams& p = params_;
  CriticContext& ctx = sampler_.context();
  ctx.robot = pose;
  ctx.v = v;
  ctx.w = w;
  ctx.field = &field;
  ctx.footprint = &footprint_;
  ctx.obstacles = &obstacles;
  ctx.lookahead = p.lookahead;
  ctx.max_vel_x = p.max_vel_x;
  ctx.goal_tolerance = p.xy_goal_tolerance;
  ctx.horizon = steps_ * p.sim_granularity;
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
  ctx.path = &ref;
  ctx.robot_projection = rproj;
  out.lateral_error = rproj.lateral_error;
  out.replan_needed = p.use_replan_trigger && replanNeeded(rproj, fusion_);
  ctx.sub_goal = p.use_rolling_subgoal ? sub_goal_.update(ref, rproj, p.lookahead)
                                       : localGoalInWindow(ref, rproj, grid, p.local_goal_margin);
  out.sub_goal = ctx.sub_goal;
  sampler_.prepare();
  return proj;
}

bool ImprovedDWA::inCollision(const TrajPose& cur, const std::vector<Obstacle>& obstacles, DWAResult& out) const {
  // Within unwedge_depth past contact the sampler may still find a way out (ClearanceCritic).
  if (sampler_.clearance().staticClearance(cur) < -params_.unwedge_depth) {
    stopWith(DWAMode::kNoValidCommand, "robot footprint already in collision with the local costmap", out);
    return true;
  }
  for (const Obstacle& o : obstacles) {
    if (o.finite() && footprint_.distanceTo(cur, o.x, o.y) <= o.radius) {
      stopWith(DWAMode::kNoValidCommand, "robot footprint already overlaps a tracked obstacle", out);
      return true;
    }
  }
  return false;
}

bool ImprovedDWA::atGoal(const Pose2D& pose, const TrajPose& cur, const DynamicWindow& win, DWAResult& out) const {
  const DWAParams& p = params_;
  const Pose2D goal = path_.goal();
  if (!xyGoalReached(pose, goal, p.xy_goal_tolerance)) return false;
  const double err = normalizeAngle(goal.yaw - pose.yaw);
  if (std::fabs(err) <= p.yaw_goal_tolerance) {
    stopWith(DWAMode::kGoalReached, "goal reached", out);
  } else if (RotateInPlace::turn(err, cur, win, sampler_.context().horizon, sampler_.clearance(), turnFloor(cur),
                                 p, out)) {
    out.mode = DWAMode::kRotate;
    out.reason = "at the goal position: rotating to the goal yaw";
  } else {
    stopWith(DWAMode::kNoValidCommand, "at the goal position but rotating to its yaw collides", out);
  }
  return true;
}

bool ImprovedDWA::lateralBraking(const Pose2D& pose, double v, const std::vector<Obstacle>& obstacles,
                                 bool& stop_unsafe, DWAResult& out) {
  const DWAParams& p = params_;
  // The nominal motion (operating speed) decides the collision course, so braking itself
  // does not clear the threat and make the mode chatter.
  strongestThreat(pose, std::max(v, p.target_vel_x), obstacles, footprint_, p, out.threat, out.threat_obstacle);
  out.threat_level = threat_.update(out.threat, p);
  const LatchedStop::Decision d = stop_.decide(threat_.level(), pose, v, obstacles, out.threat_obstacle, footprint_, p);
  stop_unsafe = d.stop_unsafe;
  if (!d.stop) return false;
  std::ostringstream r;
  r << "lateral threat T=" << out.threat << " (stop above " << p.threat_stop_on
    << ", or the last safe stopping point): emergency stop";
  stopWith(DWAMode::kStop, r.str(), out);
  return true;
}

bool ImprovedDWA::rotateInPlace(const Pose2D& pose, const TrajPose& cur, const DynamicWindow& win,
                                const PathProjection& proj, const std::vector<Obstacle>& obstacles, DWAResult& out) {
  const DWAParams& p = params_;
  // Not while an obstacle threatens, or a moving track is near: turning on the spot is checked
  // against the static map only, and a crosser walks into a robot that stands turning.
  bool moving_near = false;
  if (p.use_terminal_check) {
    for (const Obstacle& o : obstacles)
      moving_near = moving_near || (isMovingTrack(o, p.moving_speed_min) &&
                                    std::hypot(o.x - pose.x, o.y - pose.y) <= p.threat_range);
  }
  if (threat_.raised() || moving_near) {
    rotate_.cancel();
    return false;
  }
  const CriticContext& ctx = sampler_.context();
  const double gx = ctx.sub_goal.x - pose.x, gy = ctx.sub_goal.y - pose.y;
  const double bearing = (gx * gx + gy * gy > 0.01) ? std::atan2(gy, gx) : proj.tangent_yaw;
  const double err = normalizeAngle(bearing - pose.yaw);
  if (!rotate_.update(err, p)) return false;
  if (RotateInPlace::turn(err, cur, win, ctx.horizon, sampler_.clearance(), turnFloor(cur), p, out)) {
    out.mode = out.replan_needed ? DWAMode::kReplan : DWAMode::kRotate;
    out.reason = out.replan_needed ? "lateral error above replan_lateral_error (rotating)"
                                   : "heading error to the path above rotate_heading_threshold";
    return true;
  }
  rotate_.cancel();  // blocked: let the sampler find a way
  out.trajectory.clear();
  return false;
}

ImprovedDWA::Choice ImprovedDWA::sampleWindow(const DynamicWindow& win, bool stop_unsafe, DWAResult& out) {
  const DWAParams& p = params_;
  // Normal samples are capped to the operating speed, to the warn speed under a threat; when
  // stopping would leave the robot in the obstacle's way, the whole window (up to max_vel_x).
  double vcap = p.target_vel_x;
  if (threat_.raised()) vcap = stop_unsafe ? p.max_vel_x : std::min(vcap, p.warn_speed_ratio * p.target_vel_x);
  const double v_hi = std::max(win.v_min, std::min(win.v_max, vcap));
  Choice c;
  c.best = sampler_.sampleAndScore(win.v_min, v_hi, p.vx_samples, win.w_min, win.w_max, p.vth_samples,
                                   SampleKind::kNormal, out);
  c.mode = threat_.raised() ? DWAMode::kWarn : DWAMode::kNormal;
  c.reason = !threat_.raised() ? ""
                               : (stop_unsafe ? "lateral threat, but stopping here is in its way: avoiding"
                                              : "lateral threat: speed capped");
  return c;
}

// No constant-speed sample is admissible, but accelerating may clear a moving obstacle's way (a
// constant-speed rollout cannot represent "speed up, then hold"). Stopping is preferred: while an
// emergency stop from here is clear of every moving track, the robot stops (the window's gentler
// braking was not enough); only when it is not does it try to pass ahead.
bool ImprovedDWA::passAhead(const Pose2D& pose, double v, const DynamicWindow& win,
                            const std::vector<Obstacle>& obstacles, Choice& choice, DWAResult& out) {
  const DWAParams& p = params_;
  const bool any_moving = std::any_of(obstacles.begin(), obstacles.end(),
                                      [&p](const Obstacle& o) { return isMovingTrack(o, p.moving_speed_min); });
  if (!any_moving) return false;
  if (stopClearOfMovingTracks(pose, v, obstacles, footprint_, p, false)) {
    stop_.latchIf(threat_.raised());
    stopWith(DWAMode::kStop, "a moving obstacle blocks every sample, stopping here is clear of it: emergency stop", out);
    return true;
  }
  const int pb = sampler_.sampleAndScore(win.v_max, win.v_max, 1, win.w_min, win.w_max, p.vth_samples,
                                         SampleKind::kPassAhead, out);
  if (pb >= 0) {
    choice.best = pb;
    choice.reason =
        "a moving obstacle blocks every constant-speed sample and stopping is in its way: passing ahead (accelerating)";
  }
  // Nothing keeps the safety margins of the moving tracks: the nominal prediction (margins
  // off) still separates a command that clears the track from one that does not, and any
  // motion that keeps clear beats standing in its way.
  if (choice.best < 0 && (p.obstacle_margin > 0.0 || p.prediction_margin_rate > 0.0)) {
    if (stopClearOfMovingTracks(pose, v, obstacles, footprint_, p, true)) {
      stop_.latchIf(threat_.raised());
      stopWith(DWAMode::kStop, "no command keeps the margin of a moving obstacle, stopping here clears its nominal prediction: emergency stop", out);
      return true;
    }
    ClearanceCritic& clearance = sampler_.clearance();
    clearance.moving_margin = 0.0;
    clearance.moving_margin_rate = 0.0;
    choice.best = sampler_.sampleAndScore(win.v_min, std::max(win.v_min, std::min(win.v_max, p.max_vel_x)),
                                          p.vx_samples, win.w_min, win.w_max, p.vth_samples, SampleKind::kNormal,
                                          out);
    if (choice.best < 0)
      choice.best = sampler_.sampleAndScore(win.v_max, win.v_max, 1, win.w_min, win.w_max, p.vth_samples,
                                            SampleKind::kPassAhead, out);
    clearance.moving_margin = p.obstacle_margin;
    clearance.moving_margin_rate = p.prediction_margin_rate;
    if (choice.best >= 0) choice.reason = "no command keeps the margin of a moving obstacle: clearing its nominal prediction";
  }
  return false;
}

bool ImprovedDWA::expandWindow(const PathProjection& proj, Choice& choice, DWAResult& out) {
  const DWAParams& p = params_;
  const WindowExpansion::Step step = escape_.update(proj.s, threat_.raised(), choice.best < 0, p);
  if (step.blocked) out.replan_needed = true;
  if (step.active) {
    out.escape_active = true;
    out.escape_velocity = WindowExpansion::escapeVelocity(remainingLength(path_, proj), p);
    const bool had_best = choice.best >= 0;
    const int eb = sampler_.sampleAndScore(out.escape_velocity, out.escape_velocity, 1, -p.max_vel_theta,
                                           p.max_vel_theta, p.vth_samples, SampleKind::kEscape, out);
    if (eb >= 0) {
      choice.best = eb;
      choice.mode = DWAMode::kEscape;
      choice.reason = had_best ? "no progress: window expanded to the escape velocity"
                               : "no admissible sample: window expanded to the escape velocity";
    }
  }
  return step.blocked;
}

void ImprovedDWA::commit(const Choice& choice, bool blocked, DWAResult& out) const {
  const DWAParams& p = params_;
  if (choice.best < 0) {
    std::ostringstream r;
    r << "no admissible trajectory (" << out.n_rejected << " of " << out.n_samples << " samples collide";
    const int nf = sampler_.clearance().floorRejections();
    if (nf > 0)
      r << " or break a safety floor, " << nf << " only a floor: min_trunk_clearance " << p.min_trunk_clearance
        << " m, min_person_clearance " << p.min_person_clearance << " m";
    r << ")";
    stopWith(DWAMode::kNoValidCommand, r.str(), out);
    if (p.use_replan_trigger) out.replan_needed = true;
    return;
  }
  out.mode = choice.mode;
  out.reason = choice.reason;
  if (out.replan_needed) {
    out.mode = DWAMode::kReplan;
    out.reason = blocked ? "blocked: no progress after an escape, new global path needed"
                         : "lateral error above replan_lateral_error";
  }
  out.trajectory = sampler_.bestPoses();
  out.scores.assign(sampler_.bestTerms().begin(), sampler_.bestTerms().end());
  if (p.publish_samples) sampler_.copySamples(static_cast<std::size_t>(out.n_samples), out);
}

double ImprovedDWA::turnFloor(const TrajPose& cur) const {
  const ClearanceCritic& c = sampler_.clearance();
  const double required = c.staticRequired();
  if (required <= footprint_.padding) return footprint_.padding;
  return std::max(footprint_.padding, std::min(required, c.staticClearance(cur) - 1e-3));
}

// A person who keeps walking at a stopped robot: standing is all the sampler can offer (every
// forward sample approaches them), and the floor they asked for is gone within seconds. Backing
// away, where the space behind keeps the trunk floor, gives them the room back.
bool ImprovedDWA::retreat(const Pose2D& pose, double v, double w, const std::vector<Obstacle>& obstacles,
                          DWAResult& out) {
  const DWAParams& p = params_;
  if (p.min_person_clearance <= 0.0 || v >= ClearanceCritic::kApproachSpeed) return false;
  const TrajPose cur = toTrajPose(pose);
  const double dt = p.sim_granularity;
  const int n_t = std::max(1, static_cast<int>(std::ceil(p.threat_horizon / dt - 1e-9)));
  // How much room a robot that follows `poses` (n of them, one per dt) and then stands at the
  // last leaves the closing tracks: the sum over time of each one's
  // clearance, capped at min_person_clearance (the room wanted; beyond it nothing is gained).
  // A sum, not the least value: a person who would reach the robot either way is reached later
  // and for less time by a robot that backs off, and the least value (contact) is the same.
  std::vector<std::size_t> closing;
  std::vector<char> is_closing(obstacles.size(), 0);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    if (!isMovingTrack(o, p.moving_speed_min)) continue;
    const double dx = pose.x - o.x, dy = pose.y - o.y, dn = std::hypot(dx, dy);
    if (dn < 1e-9 || (o.vx * dx + o.vy * dy) / dn < p.moving_speed_min) continue;  // not coming at the robot
    closing.push_back(i);
    is_closing[i] = 1;
  }
  // Each track is counted until its closest approach to where the robot stands now: the
  // constant-velocity prediction walks it on through the robot, and beyond that point a robot
  // that backed off would be nearer the receding prediction than one that stood.
  std::vector<int> k_close(obstacles.size(), n_t);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    const double vv = o.vx * o.vx + o.vy * o.vy;
    if (!o.finite() || vv < 1e-12) continue;
    const double t_close = ((pose.x - o.x) * o.vx + (pose.y - o.y) * o.vy) / vv;
    k_close[i] = std::max(0, std::min(n_t, static_cast<int>(std::ceil(t_close / dt))));
  }
  auto room = [&](const TrajPose* poses, int n) {
    double m = 0.0;
    for (std::size_t i : closing) {
      const Obstacle& o = obstacles[i];
      for (int k = 0; k <= k_close[i]; ++k) {
        const double t = k * dt;
        const TrajPose& q = n == 0 || k == 0 ? cur : poses[std::min(k, n) - 1];
        m += std::min(p.min_person_clearance, footprint_.distanceTo(q, o.x + o.vx * t, o.y + o.vy * t) - o.radius);
      }
    }
    return m;
  };
  // Standing, the least clearance to a closing track over the horizon: below the floor, it keeps coming.
  double stand_min = 1e9;
  for (std::size_t i : closing) {
    const Obstacle& o = obstacles[i];
    for (int k = 0; k <= n_t; ++k)
      stand_min = std::min(stand_min, footprint_.distanceTo(cur, o.x + o.vx * k * dt, o.y + o.vy * k * dt) - o.radius);
  }
  if (closing.empty() || stand_min >= p.min_person_clearance) return false;
  const double stand = room(nullptr, 0);
  const DynamicWindow win = dynamicWindow(v, w, limits_, p.controller_period);
  if (win.v_min >= 0.0) {
    std::ostringstream r;
    r << "; a moving obstacle keeps closing on the stopped robot, but reversing is outside the limits (min_vel_x "
      << p.min_vel_x << ")";
    out.reason += r.str();
    return false;
  }
  const ClearanceCritic& clear = sampler_.clearance();
  const double required = clear.staticRequired();
  const int steps = steps_;
  std::vector<TrajPose> poses(static_cast<std::size_t>(steps));
  std::vector<double> vs, ws;
  const double v_hi = std::min(win.v_max, 0.5 * win.v_min);  // backwards, at least half the window's reach
  TrajectoryGenerator::samples(win.v_min, v_hi, 3, win.w_min, win.w_max, std::min(p.vth_samples, 21), vs, ws);
  TrajectoryGenerator gen;
  gen.configure(dt, steps);
  const double c0 = clear.staticClearance(cur);
  double best = stand + 1e-3, best_v = 0.0, best_w = 0.0;
  bool found = false, blocked_behind = false;
  for (double vs_i : vs) {
    for (double ws_j : ws) {
      gen.rollout(pose, vs_i, ws_j, poses.data(), vs_i, 0.0);
      // Behind: every pose keeps the trunk floor (inside it, what the robot has: it may only grow).
      double floor_k = std::min(required, c0 - 1e-3);
      bool ok = true;
      for (int k = 0; k < steps && ok; ++k) {
        const double c = clear.staticClearance(poses[k]);
        if (c < floor_k) ok = false;
        floor_k = std::max(floor_k, std::min(required, c - 1e-4));
        // Every other track: no contact, and the person floor toward any it backs at (the
        // closing ones are what the candidates are ranked by: backing off is better than
        // standing even when they would still reach the robot).
        const double t = (k + 1) * dt;
        for (std::size_t i = 0; i < obstacles.size() && ok; ++i) {
          const Obstacle& o = obstacles[i];
          if (!o.finite() || is_closing[i]) continue;
          const double ox = o.x + o.vx * t, oy = o.y + o.vy * t;
          const double d = footprint_.distanceTo(poses[k], ox, oy) - o.radius;
          const double rx = ox - poses[k].x, ry = oy - poses[k].y, rn = std::hypot(rx, ry);
          const double toward = rn > 1e-9 ? vs_i * (poses[k].c * rx + poses[k].s * ry) / rn : 0.0;
          if (d <= footprint_.padding || (toward > ClearanceCritic::kApproachSpeed && d < p.min_person_clearance))
            ok = false;
        }
      }
      if (!ok) {
        blocked_behind = true;
        continue;
      }
      const double m = room(poses.data(), steps);
      // The most room to the closing tracks; between equals (1 mm), the straighter.
      if (m > best + 1e-3 || (found && m > best - 1e-3 && std::fabs(ws_j) < std::fabs(best_w))) {
        best = std::max(best, m);
        best_v = vs_i;
        best_w = ws_j;
        found = true;
      }
    }
  }
  if (!found) {
    out.reason += blocked_behind ? "; a moving obstacle keeps closing on the stopped robot, and the space behind is "
                                   "not free (min_trunk_clearance): staying"
                                 : "; a moving obstacle keeps closing on the stopped robot, and backing away gains no room";
    return false;
  }
  out.v = best_v;
  out.w = best_w;
  out.mode = DWAMode::kEscape;
  std::ostringstream r;
  r << "a moving obstacle keeps closing on the stopped robot (" << stand_min << " m standing, min_person_clearance "
    << p.min_person_clearance << " m): backing away";
  out.reason = r.str();
  out.trajectory.clear();
  out.trajectory.push_back(cur);
  gen.rollout(pose, best_v, best_w, poses.data(), best_v, 0.0);
  out.trajectory.insert(out.trajectory.end(), poses.begin(), poses.end());
  out.scores.clear();
  out.total_cost = 0.0;
  out.min_clearance = stand_min;
  return true;
}

}  // namespace orchard_plugins
