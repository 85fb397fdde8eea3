#include "orchard_plugins/critics/path_alignment_critic.h"

#include <algorithm>
#include <cmath>

namespace orchard_plugins {

namespace {
constexpr double kPi = 3.141592653589793;
}

double PathAlignmentCritic::score(const Trajectory& traj, const CriticContext& ctx) {
  const PathProjection& pr = ctx.endProjection(traj);
  if (!pr.valid) return 1.0;
  const double err = std::fabs(normalizeAngle(traj.end().yaw - pr.tangent_yaw));
  return std::min(1.0, err / (0.5 * kPi));
}

}  // namespace orchard_plugins
