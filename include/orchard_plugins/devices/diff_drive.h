// Differential-drive kinematics used by the chassis driver (paper eq. 1 and the exact arc of
// eq. 2's motion model).
//
// Eq. 1: v = (v_r + v_l) / 2, w = (v_r - v_l) / B, with B the track width. Its inverse gives
// the wheel speeds v_l = v - w B / 2, v_r = v + w B / 2.
#pragma once

#include <string>

#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// Outcome of wheelSpeedsFromTwist().
enum class WheelCommandStatus {
  kOk = 0,        ///< within limits
  kSaturated,     ///< both wheels scaled down by the same factor (curvature w / v kept)
  kInvalidInput,  ///< v or w not finite: zero wheel speeds
};

/// Wheel speeds for a body twist.
struct WheelSpeeds {
  double left = 0.0;   ///< [m/s]
  double right = 0.0;  ///< [m/s]
  WheelCommandStatus status = WheelCommandStatus::kOk;
  double scale = 1.0;  ///< factor applied to both wheels (1 when not saturated)
  std::string reason;  ///< empty when kOk
};

/// Body twist of a differential drive.
struct Twist2D {
  double v = 0.0;  ///< [m/s] forward
  double w = 0.0;  ///< [rad/s] counter-clockwise
};

/// Inverse of eq. 1 with saturation: when a wheel exceeds max_wheel_speed both wheels are scaled
/// by max_wheel_speed / max(|v_l|, |v_r|), which keeps the curvature w / v (the path's shape)
/// and lowers the speed along it. Throws std::invalid_argument when track_width or
/// max_wheel_speed is not finite and positive.
WheelSpeeds wheelSpeedsFromTwist(double v, double w, double track_width, double max_wheel_speed);

/// Eq. 1: body twist from wheel speeds. Throws std::invalid_argument on a bad track_width.
Twist2D twistFromWheelSpeeds(double left, double right, double track_width);

/// Exact arc integration of a constant twist (v, w) over dt (the closed form of eq. 2): the pose
/// moves on a circle of radius v / w (a line when w = 0) by the chord ds sinc(w dt / 2) along
/// the mid heading. The returned yaw is wrapped to [-pi, pi).
Pose2D integrateArc(const Pose2D& pose, double v, double w, double dt);

/// Odometry step from wheel travel: the arc with ds = (d_l + d_r) / 2 and
/// dtheta = (d_r - d_l) / B, i.e. integrateArc(pose, ds, dtheta, 1).
Pose2D integrateWheelTravel(const Pose2D& pose, double d_left, double d_right, double track_width);

}  // namespace orchard_plugins
