#include "orchard_plugins/critics/path_distance_critic.h"

#include <algorithm>

namespace orchard_plugins {

double PathDistanceCritic::score(const Trajectory& traj, const CriticContext& ctx) {
  const PathProjection& pr = ctx.endProjection(traj);
  if (!pr.valid) return 1.0;
  return std::min(pr.distance, scale) / scale;
}

}  // namespace orchard_plugins
