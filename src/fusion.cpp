#include "orchard_plugins/fusion.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace orchard_plugins {

std::string FusionParams::validate() const {
  std::ostringstream err;
  auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
  if (!positive(xy_goal_tolerance) || !positive(yaw_goal_tolerance)) err << "goal tolerances must be > 0; ";
  if (!positive(lookahead)) err << "lookahead must be > 0; ";
  if (!(replan_lateral_error > 0.0)) err << "replan_lateral_error must be > 0; ";
  if (!(projection_back_window >= 0.0) || !(projection_forward_window > 0.0))
    err << "projection windows must be >= 0 / > 0; ";
  return err.str();
}

void GlobalPath::clear() {
  ux_.clear();
  uy_.clear();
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
  ux_.reserve(n);
  uy_.reserve(n);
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
  ux_.clear();
  uy_.clear();
  for (std::size_t i = 0; i + 1 < xs_.size(); ++i) {
    const double len = s_[i + 1] - s_[i];
    ux_.push_back((xs_[i + 1] - xs_[i]) / len);
    uy_.push_back((ys_[i + 1] - ys_[i]) / len);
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
  // First segment whose end reaches the window (binary search: the window is short, the path long).
  std::size_t i0 = 0;
  if (lo > 0.0) {
    i0 = static_cast<std::size_t>(std::lower_bound(s_.begin(), s_.end(), lo) - s_.begin());
    i0 = i0 > 0 ? i0 - 1 : 0;
  }
  std::size_t best_i = 0;
  double best_t = 0.0;
  for (std::size_t i = i0; i + 1 < xs_.size(); ++i) {
    if (s_[i + 1] < lo) continue;
    if (s_[i] > hi) break;
    const double rx = x - xs_[i], ry = y - ys_[i];
    const double len = s_[i + 1] - s_[i];
    const double t = std::min(len, std::max(0.0, rx * ux_[i] + ry * uy_[i]));  // along the segment [m]
    const double ex = rx - t * ux_[i], ey = ry - t * uy_[i];
    const double d2 = ex * ex + ey * ey;
    if (d2 < best_d2) {
      best_d2 = d2;
      best_i = i;
      best_t = t;
      best.valid = true;
    }
  }
  if (best.valid) {
    const std::size_t i = best_i;
    best.segment = i;
    best.s = s_[i] + best_t;
    best.x = xs_[i] + best_t * ux_[i];
    best.y = ys_[i] + best_t * uy_[i];
    best.tangent_yaw = std::atan2(uy_[i], ux_[i]);
    best.lateral_error = ux_[i] * (y - ys_[i]) - uy_[i] * (x - xs_[i]);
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
