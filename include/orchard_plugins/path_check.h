// Is a global path still one the planner would make? The blocked-path test of the closed loop:
// every point of the next stretch of the path must keep the planner's hard clearance (the
// improved A*'s inscribed_radius) from the lethal cells of the current global costmap. An object
// the map did not have, seen next to the path where the robot does not fit past it, makes the
// path blocked at once, and the re-plan goes around it (or through another alley), as
// move_base's planner does with the object in its global costmap; an object the robot fits
// past with the planner's clearance leaves the path as it is.
#pragma once

#include <cstddef>
#include <limits>

#include "orchard_plugins/distance_field.h"

namespace orchard_plugins {

/// Outcome of checkPathClearance().
struct PathCheckResult {
  bool blocked = false;     ///< some checked point is closer than the required clearance
  double blocked_s = std::numeric_limits<double>::quiet_NaN();  ///< [m] along the path from the robot's nearest pose
  double blocked_x = std::numeric_limits<double>::quiet_NaN();  ///< [m] first blocked point
  double blocked_y = std::numeric_limits<double>::quiet_NaN();
  double min_clearance = std::numeric_limits<double>::infinity();  ///< [m] smallest field value checked
  std::size_t checked = 0;  ///< points checked
};

/// Checks the stretch of `path` (n poses x, y, yaw, row-major; yaw unused) that starts `skip` m
/// after the pose nearest to (x, y) and is `distance` m long, sampled every quarter cell of
/// `field`, against `min_clearance` [m] (distance from a lethal cell centre). The skip leaves out
/// the robot's own neighbourhood (where it may already stand closer, squeezing past). Points off
/// the field, or a field without cells, are not blocked. Non-finite poses are skipped.
PathCheckResult checkPathClearance(const DistanceField& field, const double* path, std::size_t n, double x,
                                   double y, double skip, double distance, double min_clearance);

}  // namespace orchard_plugins
