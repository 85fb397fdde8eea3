// Planar pose and small angle helpers shared by the planners.
#pragma once

#include <cmath>

namespace orchard_plugins {

/// A planar pose in a fixed frame (REP 103: x forward, y left, yaw counter-clockwise).
struct Pose2D {
  double x = 0.0;    ///< [m]
  double y = 0.0;    ///< [m]
  double yaw = 0.0;  ///< [rad]
  Pose2D() = default;
  Pose2D(double px, double py, double pyaw) : x(px), y(py), yaw(pyaw) {}
  bool finite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(yaw); }
};

/// Wrap an angle to [-pi, pi).
inline double normalizeAngle(double a) {
  constexpr double kTwoPi = 6.283185307179586;
  a = std::fmod(a + 3.141592653589793, kTwoPi);
  if (a < 0.0) a += kTwoPi;
  return a - 3.141592653589793;
}

}  // namespace orchard_plugins
