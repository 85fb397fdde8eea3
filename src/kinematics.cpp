#include "orchard_plugins/kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace orchard_plugins {

std::string KinematicLimits::validate() const {
  std::ostringstream err;
  auto finite = [](double x) { return std::isfinite(x); };
  if (!finite(max_vel_x) || !finite(min_vel_x) || !finite(max_vel_theta) || !finite(acc_lim_x) ||
      !finite(acc_lim_theta)) {
    err << "kinematic limits must be finite; ";
  } else {
    if (max_vel_x <= 0.0) err << "max_vel_x must be > 0 (got " << max_vel_x << "); ";
    if (min_vel_x > max_vel_x) err << "min_vel_x (" << min_vel_x << ") > max_vel_x (" << max_vel_x << "); ";
    if (max_vel_theta <= 0.0) err << "max_vel_theta must be > 0; ";
    if (acc_lim_x <= 0.0) err << "acc_lim_x must be > 0; ";
    if (acc_lim_theta <= 0.0) err << "acc_lim_theta must be > 0; ";
  }
  return err.str();
}

DynamicWindow dynamicWindow(double v, double w, const KinematicLimits& lim, double period) {
  DynamicWindow win;
  const double vc = std::min(std::max(std::isfinite(v) ? v : 0.0, lim.min_vel_x), lim.max_vel_x);
  const double wc =
      std::min(std::max(std::isfinite(w) ? w : 0.0, -lim.max_vel_theta), lim.max_vel_theta);
  const double dv = lim.acc_lim_x * period;
  const double dw = lim.acc_lim_theta * period;
  win.v_min = std::max(lim.min_vel_x, vc - dv);
  win.v_max = std::min(lim.max_vel_x, vc + dv);
  win.w_min = std::max(-lim.max_vel_theta, wc - dw);
  win.w_max = std::min(lim.max_vel_theta, wc + dw);
  return win;
}

double brakingDistance(double v, double a) {
  if (!(a > 0.0)) return std::numeric_limits<double>::infinity();
  return v * v / (2.0 * a);
}

}  // namespace orchard_plugins
