#include "orchard_plugins/dwa/threat.h"

#include <algorithm>
#include <cmath>

#include "orchard_plugins/critics/trajectory_critic.h"
#include "orchard_plugins/kinematics.h"

namespace orchard_plugins {

double lateralThreat(const Pose2D& pose, double v, const Obstacle& o, const Footprint& fp, const DWAParams& p) {
  if (!o.finite() || !pose.finite()) return 0.0;
  // A standing object (slower than moving_speed_min: a bin, a parked tractor, whose track
  // velocity is only the tracker's noise) is no lateral threat: next to the path it makes eq. 10
  // large through the d_lat floor alone and would hold the robot in a stop forever; the
  // clearance critic and the blocked-path re-plan deal with it.
  // A track the tracker holds standing (Obstacle::standing) is no threat either: its speed is
  // the wander of a partly seen centre.
  if (o.standing || !isMovingTrack(o, p.moving_speed_min)) return 0.0;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double dx = o.x - pose.x, dy = o.y - pose.y;
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  const double vxr = c * o.vx + s * o.vy, vyr = -s * o.vx + c * o.vy;  // obstacle velocity, robot frame
  const double hl = fp.halfLength(), hw = fp.halfWidth();
  if (lx - o.radius > p.threat_range || lx + o.radius < -hl) return 0.0;  // far ahead / behind
  if (std::fabs(vyr) < 1e-6) return 0.0;                                 // no lateral motion
  const double d_lat = std::fabs(ly) - hw - o.radius;
  if (d_lat > 0.0 && ly * vyr >= 0.0) return 0.0;                        // moving away
  // Collision course: the obstacle is inside the robot's corridor |ly| <= hw + r during
  // [t_in, t_out]; the robot drives straight at v; do their x ranges overlap then?
  const double band = hw + o.radius;
  double t_in = (-band - ly) / vyr, t_out = (band - ly) / vyr;
  if (t_in > t_out) std::swap(t_in, t_out);
  t_in = std::max(t_in, 0.0);
  t_out = std::min(t_out, p.threat_horizon);
  if (t_in > t_out) return 0.0;
  const double rel = vxr - v;
  const double x_a = lx + rel * t_in, x_b = lx + rel * t_out;
  const double reach = hl + o.radius;
  if (std::min(x_a, x_b) > reach || std::max(x_a, x_b) < -reach) return 0.0;
  // Eq. 10: T = alpha_t |v_obs sin(theta_obs)| / |d_lat|.
  return p.threat_alpha * std::fabs(vyr) / std::max(d_lat, p.threat_min_lateral);
}

void strongestThreat(const Pose2D& pose, double v, const std::vector<Obstacle>& obstacles, const Footprint& fp,
                     const DWAParams& p, double& threat, int& index) {
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const double T = lateralThreat(pose, v, obstacles[i], fp, p);
    if (T > threat) {
      threat = T;
      index = static_cast<int>(i);
    }
  }
}

void nominalStopVelocity(const Pose2D& pose, const Obstacle& o, double& vx, double& vy) {
  vx = o.vx;
  vy = o.vy;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  // Only for a track ahead of the stopped robot's centre: at or behind it (a crossing the robot
  // is passing), the motion along the heading decides whether the track walks into the robot's
  // side, and the estimate is kept.
  if (c * (o.x - pose.x) + s * (o.y - pose.y) <= 0.0) return;
  const double along = c * o.vx + s * o.vy, across = -s * o.vx + c * o.vy;
  const double var = c * c * o.covariance(2, 2) + 2.0 * c * s * o.covariance(2, 3) + s * s * o.covariance(3, 3);
  if (!std::isfinite(var) || var <= 0.0) return;
  const double a = std::copysign(std::max(0.0, std::fabs(along) - std::sqrt(var)), along);
  vx = c * a - s * across;
  vy = s * a + c * across;
}

bool stopIsSafe(const Pose2D& pose, double v, const Obstacle& o, const Footprint& fp, const DWAParams& p,
                bool nominal) {
  // Where the robot stands after an emergency stop (emergency_decel), and the obstacle's swept path over the
  // threat horizon sampled every 0.05 m.
  // One control period passes before the stop command acts (command latency), then braking.
  const double d = std::max(v, 0.0) * p.controller_period + brakingDistance(std::max(v, 0.0), p.emergency_decel);
  TrajPose stop;
  stop.x = pose.x + d * std::cos(pose.yaw);
  stop.y = pose.y + d * std::sin(pose.yaw);
  stop.yaw = pose.yaw;
  stop.c = std::cos(pose.yaw);
  stop.s = std::sin(pose.yaw);
  const bool pad = p.use_terminal_check && !nominal;
  double ovx = o.vx, ovy = o.vy;
  if (!pad && p.use_terminal_check) nominalStopVelocity(Pose2D(stop.x, stop.y, stop.yaw), o, ovx, ovy);
  const double speed = std::hypot(ovx, ovy);
  const double margin = fp.padding + (pad ? p.obstacle_margin : 0.0);
  const double len = speed * p.threat_horizon;
  const int n = std::max(1, static_cast<int>(std::ceil(len / 0.05)));
  // The prediction's spread grows with the track's own velocity uncertainty where that is larger
  // than prediction_margin_rate (a person who has just stepped out of a tree gap: 0.1 m/s 1-sigma,
  // twice the rate; the stop decided on the mean ended with the robot's nose in their lane).
  const double sv = std::sqrt(std::max(0.0, 0.5 * (o.covariance(2, 2) + o.covariance(3, 3))));
  const double rate = std::max(p.prediction_margin_rate, std::isfinite(sv) ? sv : 0.0);
  for (int i = 0; i <= n; ++i) {
    const double t = p.threat_horizon * i / n;
    const double grow = pad ? rate * t : 0.0;
    if (fp.distanceTo(stop, o.x + ovx * t, o.y + ovy * t) <= o.radius + margin + grow) return false;
  }
  return true;
}

bool stopClearOfMovingTracks(const Pose2D& pose, double v, const std::vector<Obstacle>& obstacles,
                             const Footprint& fp, const DWAParams& p, bool nominal) {
  for (const Obstacle& o : obstacles)
    if (isMovingTrack(o, p.moving_speed_min) && !stopIsSafe(pose, v, o, fp, p, nominal)) return false;
  return true;
}

ThreatLevel ThreatHysteresis::update(double T, const DWAParams& p) {
  timer_ += p.controller_period;
  const ThreatLevel cur = level_;
  ThreatLevel target = ThreatLevel::kNone;
  if (T >= p.threat_stop_on || (cur == ThreatLevel::kStop && T > p.threat_stop_off))
    target = ThreatLevel::kStop;
  else if (T >= p.threat_warn_on || (cur != ThreatLevel::kNone && T > p.threat_warn_off))
    target = ThreatLevel::kWarn;
  if (static_cast<int>(target) > static_cast<int>(cur)) {
    level_ = target;  // raise at once
    timer_ = 0.0;
  } else if (static_cast<int>(target) < static_cast<int>(cur) && timer_ >= p.threat_hold_time) {
    level_ = static_cast<ThreatLevel>(static_cast<int>(cur) - 1);  // lower one step at a time
    timer_ = 0.0;
  }
  return level_;
}

}  // namespace orchard_plugins
