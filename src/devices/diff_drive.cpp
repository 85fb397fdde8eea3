// Differential-drive kinematics: see diff_drive.h.
#include "orchard_plugins/devices/diff_drive.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace orchard_plugins {

namespace {
void checkPositive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0)
    throw std::invalid_argument(std::string(name) + " must be finite and > 0");
}
}  // namespace

WheelSpeeds wheelSpeedsFromTwist(double v, double w, double track_width, double max_wheel_speed) {
  checkPositive(track_width, "track_width");
  checkPositive(max_wheel_speed, "max_wheel_speed");
  WheelSpeeds out;
  if (!std::isfinite(v) || !std::isfinite(w)) {
    out.status = WheelCommandStatus::kInvalidInput;
    out.scale = 0.0;
    out.reason = "v or w is not finite";
    return out;
  }
  // Inverse of eq. 1.
  out.left = v - 0.5 * w * track_width;
  out.right = v + 0.5 * w * track_width;
  const double peak = std::max(std::fabs(out.left), std::fabs(out.right));
  if (peak > max_wheel_speed) {
    out.scale = max_wheel_speed / peak;
    out.left *= out.scale;
    out.right *= out.scale;
    out.status = WheelCommandStatus::kSaturated;
    out.reason = "a wheel exceeded max_wheel_speed: both scaled, curvature kept";
  }
  return out;
}

Twist2D twistFromWheelSpeeds(double left, double right, double track_width) {
  checkPositive(track_width, "track_width");
  return Twist2D{0.5 * (left + right), (right - left) / track_width};  // eq. 1
}

Pose2D integrateArc(const Pose2D& pose, double v, double w, double dt) {
  // The arc of radius v / w and angle dtheta = w dt has the chord 2 (v / w) sin(dtheta / 2) =
  // ds sinc(dtheta / 2) along the mid heading: exact, and free of the cancellation of the
  // r (sin(yaw + dtheta) - sin(yaw)) form when dtheta is small.
  const double dtheta = w * dt;
  const double ds = v * dt;
  const double half = 0.5 * dtheta;
  const double sinc = std::fabs(half) < 1e-4 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  const double chord = ds * sinc;
  const double mid = pose.yaw + half;
  Pose2D out;
  out.x = pose.x + chord * std::cos(mid);
  out.y = pose.y + chord * std::sin(mid);
  out.yaw = normalizeAngle(pose.yaw + dtheta);
  return out;
}

Pose2D integrateWheelTravel(const Pose2D& pose, double d_left, double d_right, double track_width) {
  checkPositive(track_width, "track_width");
  const Twist2D t = twistFromWheelSpeeds(d_left, d_right, track_width);
  return integrateArc(pose, t.v, t.w, 1.0);
}

}  // namespace orchard_plugins
