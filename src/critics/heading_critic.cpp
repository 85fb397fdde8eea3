#include "orchard_plugins/critics/heading_critic.h"

#include <cmath>

namespace orchard_plugins {

namespace {
constexpr double kPi = 3.141592653589793;
}

double HeadingCritic::score(const Trajectory& traj, const CriticContext& ctx) {
  const TrajPose& e = traj.end();
  double gx = ctx.sub_goal.x, gy = ctx.sub_goal.y;
  if (rolling) {
    const PathProjection& pr = ctx.endProjection(traj);
    const PathPoint g = ctx.path->at(pr.s + ctx.lookahead);
    gx = g.x;
    gy = g.y;
  }
  const double dx = gx - e.x, dy = gy - e.y;
  if (dx * dx + dy * dy < ctx.goal_tolerance * ctx.goal_tolerance) return 0.0;
  // Angle between (c, s) and (dx, dy) without an atan2 of the difference.
  const double cross = e.c * dy - e.s * dx, dot = e.c * dx + e.s * dy;
  return std::fabs(std::atan2(cross, dot)) / kPi;
}

}  // namespace orchard_plugins
