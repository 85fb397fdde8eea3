// The DWA's motion model: the dynamic window (velocities reachable in one control period under
// the acceleration limits, clipped to the speed limits) and the pose update of the paper's eq. 2.
//
// Wheel speeds <-> (v, w) (eq. 1) and exact-arc integration for the chassis live with the
// device code in devices/diff_drive.h (library orchard_devices); this file is what the local
// planner predicts with.
#pragma once

#include <string>

#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// Speed and acceleration limits of a differential-drive base (dwa_local_planner names).
struct KinematicLimits {
  double max_vel_x = 0.5;      ///< [m/s] forward speed limit
  double min_vel_x = 0.0;      ///< [m/s] lowest forward speed (negative allows reversing)
  double max_vel_theta = 1.0;  ///< [rad/s] |w| limit
  double acc_lim_x = 0.5;      ///< [m/s^2] linear acceleration (and deceleration) limit
  double acc_lim_theta = 1.5;  ///< [rad/s^2] angular acceleration limit

  /// Empty string when consistent, otherwise what is wrong.
  std::string validate() const;
};

/// A rectangle of velocities [v_min, v_max] x [w_min, w_max].
struct DynamicWindow {
  double v_min = 0.0;  ///< [m/s]
  double v_max = 0.0;  ///< [m/s]
  double w_min = 0.0;  ///< [rad/s]
  double w_max = 0.0;  ///< [rad/s]
  bool contains(double v, double w, double eps = 1e-9) const {
    return v >= v_min - eps && v <= v_max + eps && w >= w_min - eps && w <= w_max + eps;
  }
};

/// The dynamic window of eq. 8: velocities reachable from (v, w) within `period` seconds at the
/// acceleration limits, intersected with the speed limits. A current velocity outside the limits
/// (e.g. after a push) is first clamped into them, so the window is never empty.
DynamicWindow dynamicWindow(double v, double w, const KinematicLimits& limits, double period);

/// Eq. 2, one step of length dt at constant (v, w):
///   x' = x + v dt cos(yaw),  y' = y + v dt sin(yaw),  yaw' = yaw + w dt.
inline Pose2D propagate(const Pose2D& p, double v, double w, double dt) {
  return Pose2D(p.x + v * dt * std::cos(p.yaw), p.y + v * dt * std::sin(p.yaw),
                normalizeAngle(p.yaw + w * dt));
}

/// Stopping distance [m] from speed v at deceleration a (v^2 / 2a); infinity when a <= 0.
double brakingDistance(double v, double a);

}  // namespace orchard_plugins
