// The pose of the laser at each beam of one scan. A spinning laser (an RPLIDAR A1 turns at
// 5.5-10 Hz) measures its beams one after the other while the robot moves; the scan's stamp is
// its first beam. laser_geometry's high-fidelity projection (what costmap_2d's obstacle layer
// uses) looks the laser up at the first and the last beam's times and interpolates between
// them: the same here, so the tracker and the costmaps see each return from where it was taken.
#pragma once

#include <vector>

#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// `n` poses from `first` (beam 0) to `last` (beam n - 1), evenly spaced in time: x and y
/// linearly, the yaw along the shorter arc. n == 1 gives `first`; n <= 0 none. A non-finite
/// end gives non-finite poses (the consumers drop those beams).
std::vector<Pose2D> beamPoses(const Pose2D& first, const Pose2D& last, int n);

}  // namespace orchard_plugins
