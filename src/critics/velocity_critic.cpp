#include "orchard_plugins/critics/velocity_critic.h"

#include <algorithm>
#include <cmath>

namespace orchard_plugins {

double VelocityCritic::score(const Trajectory& traj, const CriticContext& ctx) {
  const double vmax = ctx.max_vel_x > 0.0 ? ctx.max_vel_x : 1.0;
  if (target_vel > 0.0) return std::min(1.0, std::fabs(traj.v - target_vel) / vmax);
  return std::min(1.0, std::max(0.0, (vmax - traj.v) / vmax));
}

}  // namespace orchard_plugins
