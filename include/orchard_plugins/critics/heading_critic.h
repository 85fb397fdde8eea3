#pragma once

#include "orchard_plugins/critics/trajectory_critic.h"

namespace orchard_plugins {

/// Heading (eq. 8): angle between the end pose's yaw and the direction from the end position to
/// the target, / pi. Target: the context's sub-goal (a fixed point), or with `rolling` the path
/// point `lookahead` ahead of the end pose's own projection (the rolling sub-goal seen from
/// where the trajectory ends, so the target never falls behind a long rollout).
class HeadingCritic : public TrajectoryCritic {
 public:
  bool rolling = false;
  const char* name() const override { return "heading"; }
  double score(const Trajectory& traj, const CriticContext& ctx) override;
};

}  // namespace orchard_plugins
