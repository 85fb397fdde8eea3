#include "orchard_plugins/critics/trajectory_critic.h"

namespace orchard_plugins {

const PathProjection& CriticContext::endProjection(const Trajectory& t) const {
  if (!t.projected) {
    const TrajPose& e = t.end();
    // The end pose is at most max_vel_x * horizon from the robot: search that much around it
    // (plus a margin for the robot's own lateral offset).
    const double reach = rollout_reach + 0.5;
    t.end_projection = path->project(e.x, e.y, robot_projection.s, reach, reach);
    t.projected = true;
  }
  return t.end_projection;
}

}  // namespace orchard_plugins
