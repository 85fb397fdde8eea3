#include "orchard_plugins/fusion.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace orchard_plugins {

std::string FusionParams::validate() const {
  std::ostringstream err;
  if (!(lookahead > 0.0) || !std::isfinite(lookahead)) err << "lookahead must be > 0; ";
  if (!(replan_lateral_error > 0.0)) err << "replan_lateral_error must be > 0; ";
  if (!(xy_goal_tolerance > 0.0) || !std::isfinite(xy_goal_tolerance)) err << "xy_goal_tolerance must be > 0; ";
  if (!(yaw_goal_tolerance > 0.0) || !std::isfinite(yaw_goal_tolerance)) err << "yaw_goal_tolerance must be > 0; ";
  if (!(projection_back_window >= 0.0) || !(projection_forward_window > 0.0))
    err << "projection windows must be >= 0 / > 0; ";
  return err.str();
}

void GlobalPath::clear() {
  xs_.clear();
  ys_.clear();
  s_.clear();
  goal_yaw_ = 0.0;
  dropped_ = 0;
}

void GlobalPath::set(const double* p, std::size_t n) {
  clear();
  xs_.reserve(n);
  ys_.reserve(n);
  s_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = p[3 * i], y = p[3 * i + 1], yaw = p[3 * i + 2];
    if (!std::isfinite(x) || !std::isfinite(y)) {
      ++dropped_;
      continue;
    }
    if (std::isfinite(yaw)) goal_yaw_ = yaw;
    if (!xs_.empty()) {
      const double d = std::hypot(x - xs_.back(), y - ys_.back());
      if (d < 1e-9) continue;  // consecutive duplicate
      s_.push_back(s_.back() + d);
    } else {
      s_.push_back(0.0);
    }
    xs_.push_back(x);
    ys_.push_back(y);
  }
  // A goal yaw that was never given (all NaN) falls back to the last segment's direction.
  if (xs_.size() >= 2 && !std::isfinite(p[3 * (n - 1) + 2])) goal_yaw_ = segmentYaw(xs_.size() - 2);
}

void GlobalPath::set(const std::vector<Pose2D>& poses) {
  std::vector<double> buf;
  buf.reserve(poses.size() * 3);
  for (const auto& q : poses) {
    buf.push_back(q.x);
    buf.push_back(q.y);
    buf.push_back(q.yaw);
  }
  set(buf.data(), poses.size());
}

Pose2D GlobalPath::goal() const {
  if (xs_.empty()) return Pose2D();
  return Pose2D(xs_.back(), ys_.back(), goal_yaw_);
}

double GlobalPath::segmentYaw(std::size_t i) const {
  if (xs_.size() < 2) return goal_yaw_;
  i = std::min(i, xs_.size() - 2);
  return std::atan2(ys_[i + 1] - ys_[i], xs_[i + 1] - xs_[i]);
}

PathProjection GlobalPath::project(double x, double y, double s_hint, double back,
                                   double forward) const {
  PathProjection best;
  if (xs_.empty() || !std::isfinite(x) || !std::isfinite(y)) return best;
  if (xs_.size() == 1) {
    best.valid = true;
    best.x = xs_[0];
    best.y = ys_[0];
    best.tangent_yaw = goal_yaw_;
    best.distance = std::hypot(x - xs_[0], y - ys_[0]);
    const double c = std::cos(goal_yaw_), s = std::sin(goal_yaw_);
    best.lateral_error = c * (y - ys_[0]) - s * (x - xs_[0]);
    return best;
  }
  double lo = -1e300, hi = 1e300;
  if (s_hint >= 0.0) {
    lo = s_hint - back;
    hi = s_hint + forward;
  }
  double best_d2 = 1e300;
  for (std::size_t i = 0; i + 1 < xs_.size(); ++i) {
    if (s_[i + 1] < lo) continue;
    if (s_[i] > hi) break;
    const double ax = xs_[i], ay = ys_[i];
    const double dx = xs_[i + 1] - ax, dy = ys_[i + 1] - ay;
    const double len2 = dx * dx + dy * dy;
    double t = ((x - ax) * dx + (y - ay) * dy) / len2;
    t = std::min(1.0, std::max(0.0, t));
    const double px = ax + t * dx, py = ay + t * dy;
    const double d2 = (x - px) * (x - px) + (y - py) * (y - py);
    if (d2 < best_d2) {
      best_d2 = d2;
      best.valid = true;
      best.segment = i;
      best.s = s_[i] + t * (s_[i + 1] - s_[i]);
      best.x = px;
      best.y = py;
      best.tangent_yaw = std::atan2(dy, dx);
      const double len = std::sqrt(len2);
      best.lateral_error = (dx * (y - ay) - dy * (x - ax)) / len;
    }
  }
  if (!best.valid && s_hint >= 0.0) return project(x, y);  // window empty: search everything
  best.distance = std::sqrt(best_d2);
  // At a vertex the perpendicular offset can differ from the distance; keep |lateral| = distance.
  best.lateral_error = std::copysign(best.distance, best.lateral_error == 0.0 ? 1.0 : best.lateral_error);
  return best;
}

PathPoint GlobalPath::at(double s) const {
  PathPoint p;
  if (xs_.empty()) return p;
  if (xs_.size() == 1) {
    p.x = xs_[0];
    p.y = ys_[0];
    p.tangent_yaw = goal_yaw_;
    return p;
  }
  s = std::min(std::max(s, 0.0), s_.back());
  const std::size_t i = static_cast<std::size_t>(
      std::min<std::ptrdiff_t>(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin() - 1,
                               static_cast<std::ptrdiff_t>(xs_.size()) - 2));
  const double t = (s - s_[i]) / (s_[i + 1] - s_[i]);
  p.x = xs_[i] + t * (xs_[i + 1] - xs_[i]);
  p.y = ys_[i] + t * (ys_[i + 1] - ys_[i]);
  p.tangent_yaw = segmentYaw(i);
  p.s = s;
  return p;
}

PathPoint RollingSubGoal::update(const GlobalPath& path, const PathProjection& robot,
                                 double lookahead) {
  const double target = std::min(robot.s + lookahead, path.length());
  if (s_ < 0.0 || target > s_) s_ = target;
  return path.at(s_);
}

PathPoint localGoalInWindow(const GlobalPath& path, const PathProjection& robot,
                            const GridView& grid, double margin) {
  PathPoint goal = path.at(robot.s);
  if (!grid.valid()) return goal;
  const double x0 = grid.origin_x + margin, y0 = grid.origin_y + margin;
  const double x1 = grid.origin_x + grid.width * grid.resolution - margin;
  const double y1 = grid.origin_y + grid.height * grid.resolution - margin;
  auto inside = [&](double x, double y) { return x >= x0 && x <= x1 && y >= y0 && y <= y1; };
  const auto& xs = path.xs();
  const auto& ys = path.ys();
  const auto& s = path.arcLengths();
  for (std::size_t i = robot.segment + 1; i < xs.size(); ++i) {
    if (!inside(xs[i], ys[i])) break;
    goal.x = xs[i];
    goal.y = ys[i];
    goal.s = s[i];
    goal.tangent_yaw = path.segmentYaw(i == 0 ? 0 : i - 1);
  }
  return goal;
}

bool xyGoalReached(const Pose2D& pose, const Pose2D& goal, double tol) {
  return pose.finite() && std::hypot(pose.x - goal.x, pose.y - goal.y) <= tol;
}

bool goalReached(const Pose2D& pose, const Pose2D& goal, double xy_tol, double yaw_tol) {
  return xyGoalReached(pose, goal, xy_tol) &&
         std::fabs(normalizeAngle(pose.yaw - goal.yaw)) <= yaw_tol;
}

}  // namespace orchard_plugins
