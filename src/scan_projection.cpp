#include "orchard_plugins/scan_projection.h"

namespace orchard_plugins {

std::vector<Pose2D> beamPoses(const Pose2D& first, const Pose2D& last, int n) {
  std::vector<Pose2D> out;
  if (n <= 0) return out;
  out.reserve(static_cast<std::size_t>(n));
  const double dyaw = normalizeAngle(last.yaw - first.yaw);
  out.push_back(first);
  for (int i = 1; i < n; ++i) {
    const double f = static_cast<double>(i) / (n - 1);
    out.emplace_back(first.x + f * (last.x - first.x), first.y + f * (last.y - first.y),
                     normalizeAngle(first.yaw + f * dyaw));
  }
  return out;
}

}  // namespace orchard_plugins
