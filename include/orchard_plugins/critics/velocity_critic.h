#pragma once

#include "orchard_plugins/critics/trajectory_critic.h"

namespace orchard_plugins {

/// Velocity (eq. 8): (max_vel_x - v) / max_vel_x, or with a target speed |v - target| / max_vel_x
/// (operating speed of the improved planner).
class VelocityCritic : public TrajectoryCritic {
 public:
  double target_vel = 0.0;  ///< [m/s]; <= 0 means "as fast as allowed"
  const char* name() const override { return "velocity"; }
  double score(const Trajectory& traj, const CriticContext& ctx) override;
};

}  // namespace orchard_plugins
