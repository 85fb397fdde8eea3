#include "orchard_plugins/dwa/rotate_in_place.h"

#include <algorithm>
#include <cmath>

namespace orchard_plugins {

namespace {
inline double clampd(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }
}  // namespace

bool RotateInPlace::update(double err, const DWAParams& p) {
  if (!rotating_ && std::fabs(err) > p.rotate_heading_threshold) rotating_ = true;
  if (rotating_ && std::fabs(err) < p.rotate_exit_threshold) rotating_ = false;
  return rotating_;
}

bool RotateInPlace::turn(double err, const TrajPose& cur, const DynamicWindow& win, double horizon,
                         const ClearanceCritic& clearance, double padding, const DWAParams& p, DWAResult& out) {
  const double v_stop = clampd(0.0, win.v_min, win.v_max);  // slowest reachable forward speed
  // Angular speed that can still brake to zero over the remaining angle, within the window.
  const double w_des =
      std::copysign(std::min(p.max_vel_theta, std::sqrt(2.0 * p.acc_lim_theta * std::fabs(err))), err);
  out.v = v_stop;
  out.w = clampd(w_des, win.w_min, win.w_max);
  // The footprint must be clear over the swept angle.
  const double sweep = std::min(std::fabs(err), p.max_vel_theta * horizon);
  TrajPose q = cur;
  out.trajectory.clear();
  out.trajectory.push_back(cur);
  for (double a = 0.1; a < sweep + 0.1; a += 0.1) {
    q.yaw = normalizeAngle(cur.yaw + std::copysign(std::min(a, sweep), err));
    q.c = std::cos(q.yaw);
    q.s = std::sin(q.yaw);
    out.trajectory.push_back(q);
    if (clearance.staticClearance(q) < padding) return false;
  }
  return true;
}

}  // namespace orchard_plugins
