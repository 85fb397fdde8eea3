// The DWA's obstacle-input stage: a malformed obstacle is never dropped silently.
#pragma once

#include <string>
#include <vector>

#include "orchard_plugins/obstacle_tracker.h"

namespace orchard_plugins {

/// [m] Radius given to an obstacle whose radius is NaN, infinite or negative: the largest
/// cluster the tracker reports (ObstacleTrackerParams::max_cluster_radius default, 0.8 m);
/// anything wider is a wall or a hedge, which the costmap holds.
constexpr double kMaxPlausibleObstacleRadius = 0.8;

/// What conditionObstacles() changed.
struct ObstacleInputReport {
  int made_static = 0;  ///< finite position, bad velocity or radius: taken as a static disc
  int dropped = 0;      ///< non-finite position: nowhere to place it
  bool clean() const { return made_static == 0 && dropped == 0; }
  /// One sentence for DWAResult::reason; empty when clean().
  std::string note() const;
};

/// Conservative copy of `in`: an obstacle with a finite position but a NaN / infinite velocity,
/// or a NaN / infinite / negative radius, becomes static (vx = vy = 0) with radius
/// max(its radius if valid, kMaxPlausibleObstacleRadius); one without a finite position is
/// dropped (and counted). Returns `in` itself when every obstacle is well formed (no copy),
/// else `scratch` filled with the conditioned list.
const std::vector<Obstacle>& conditionObstacles(const std::vector<Obstacle>& in,
                                                std::vector<Obstacle>& scratch,
                                                ObstacleInputReport& report);

}  // namespace orchard_plugins
