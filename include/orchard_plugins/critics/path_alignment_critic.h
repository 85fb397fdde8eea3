#pragma once

#include "orchard_plugins/critics/trajectory_critic.h"

namespace orchard_plugins {

/// Path-tangent alignment ("cost assimilation"): |yaw_end - tangent at the end's projection| /
/// (pi/2), saturated at 1.
class PathAlignmentCritic : public TrajectoryCritic {
 public:
  const char* name() const override { return "path_alignment"; }
  double score(const Trajectory& traj, const CriticContext& ctx) override;
};

}  // namespace orchard_plugins
