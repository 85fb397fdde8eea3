#pragma once

#include "orchard_plugins/critics/trajectory_critic.h"

namespace orchard_plugins {

/// Distance of the end pose to the global path, min(d, scale) / scale.
class PathDistanceCritic : public TrajectoryCritic {
 public:
  double scale = 0.5;  ///< [m] distance at which the cost saturates
  const char* name() const override { return "path_distance"; }
  double score(const Trajectory& traj, const CriticContext& ctx) override;
};

}  // namespace orchard_plugins
