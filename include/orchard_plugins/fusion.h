// The closed loop of A* and DWA ("fusion"): the robot's projection onto the global path, its
// lateral error, the rolling sub-goal `lookahead` ahead along the path, the local goal of the
// traditional DWA (the last path point inside the local window), the re-plan trigger and the goal
// checks. Used by ImprovedDWA every cycle and by the simulator loop.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "orchard_plugins/grid.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// Parameters of the closed loop (paper defaults).
struct FusionParams {
  double lookahead = 0.5;              ///< [m] rolling sub-goal distance ahead of the projection
  double replan_lateral_error = 0.3;   ///< [m] |lateral error| above this asks for a new A* plan
  double xy_goal_tolerance = 0.2;      ///< [m]
  double yaw_goal_tolerance = 0.3;     ///< [rad]
  double projection_back_window = 1.0;     ///< [m] projection search behind the last one
  double projection_forward_window = 3.0;  ///< [m] projection search ahead of the last one

  /// Empty string when consistent, otherwise what is wrong.
  std::string validate() const;
};

/// The robot (or any point) projected onto the path.
struct PathProjection {
  bool valid = false;
  std::size_t segment = 0;    ///< index i of the segment [i, i+1] (or 0 for a one-pose path)
  double s = 0.0;             ///< [m] arc length of the projected point from the path start
  double x = 0.0;             ///< [m] projected point
  double y = 0.0;             ///< [m]
  double tangent_yaw = 0.0;   ///< [rad] direction of the path at the projection
  double lateral_error = 0.0; ///< [m] signed distance, > 0 when the point is left of the path
  double distance = 0.0;      ///< [m] unsigned distance to the path
};

/// A point on the path by arc length.
struct PathPoint {
  double x = 0.0;            ///< [m]
  double y = 0.0;            ///< [m]
  double tangent_yaw = 0.0;  ///< [rad]
  double s = 0.0;            ///< [m]
};

/// A global path (x, y, yaw poses) with cumulative arc length; non-finite poses are dropped and
/// consecutive duplicates merged, so every segment has positive length.
class GlobalPath {
 public:
  GlobalPath() = default;
  /// Copy n poses from a row-major n x 3 array (x, y, yaw).
  void set(const double* xyyaw, std::size_t n);
  void set(const std::vector<Pose2D>& poses);
  void clear();

  bool empty() const { return xs_.empty(); }
  std::size_t size() const { return xs_.size(); }
  double length() const { return s_.empty() ? 0.0 : s_.back(); }
  /// Number of input poses dropped because they were not finite.
  std::size_t droppedPoses() const { return dropped_; }
  /// Yaw of the last input pose (the goal orientation).
  double goalYaw() const { return goal_yaw_; }
  Pose2D goal() const;

  /// Nearest point of the path to (x, y); with `s_hint` >= 0 the search is restricted to arc
  /// lengths in [s_hint - back, s_hint + forward] (keeps the projection from jumping across a loop).
  PathProjection project(double x, double y, double s_hint = -1.0, double back = 1e9,
                         double forward = 1e9) const;
  /// The point at arc length s (clamped to [0, length]).
  PathPoint at(double s) const;
  /// Tangent direction of segment i.
  double segmentYaw(std::size_t i) const;

  const std::vector<double>& xs() const { return xs_; }
  const std::vector<double>& ys() const { return ys_; }
  const std::vector<double>& arcLengths() const { return s_; }

 private:
  std::vector<double> xs_, ys_, s_;
  std::vector<double> ux_, uy_;  // unit direction of every segment
  double goal_yaw_ = 0.0;
  std::size_t dropped_ = 0;
};

/// The rolling sub-goal: `lookahead` ahead of the robot's projection along the path, clamped to
/// the path end. It only moves forward (a robot pushed back does not pull it back) until reset.
class RollingSubGoal {
 public:
  void reset() { s_ = -1.0; }
  /// Advance with the robot's projection; returns the sub-goal.
  PathPoint update(const GlobalPath& path, const PathProjection& robot, double lookahead);
  double s() const { return s_; }

 private:
  double s_ = -1.0;
};

/// The traditional DWA's local goal: walking forward from the projection, the last path point
/// that lies inside the local grid (shrunk by `margin` metres); the projection itself when even
/// that is outside.
PathPoint localGoalInWindow(const GlobalPath& path, const PathProjection& robot,
                            const GridView& grid, double margin);

/// Remaining path length [m] from the projection to the path end.
inline double remainingLength(const GlobalPath& path, const PathProjection& p) {
  return path.length() - p.s;
}

/// Re-plan trigger: the lateral error beyond `replan_lateral_error`.
inline bool replanNeeded(const PathProjection& p, const FusionParams& params) {
  return p.valid && std::fabs(p.lateral_error) > params.replan_lateral_error;
}

/// Position part of the goal check.
bool xyGoalReached(const Pose2D& pose, const Pose2D& goal, double xy_tolerance);
/// Full goal check (position and yaw).
bool goalReached(const Pose2D& pose, const Pose2D& goal, double xy_tolerance, double yaw_tolerance);

}  // namespace orchard_plugins
