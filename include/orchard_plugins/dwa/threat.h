// Lateral threats (paper eq. 10) and the geometry of an emergency stop: how much a tracked
// obstacle threatens the robot, the hysteresis that turns that figure into a threat level, and
// whether the robot, braked to a stop, stands clear of the obstacles' swept paths.
#pragma once

#include <cmath>
#include <vector>

#include "orchard_plugins/dwa/params.h"
#include "orchard_plugins/dwa/result.h"
#include "orchard_plugins/footprint.h"
#include "orchard_plugins/obstacle_tracker.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// Eq. 10 lateral threat T of one obstacle for a robot of footprint `fp` at `pose` moving at v
/// (0 when it is not moving, not approaching, behind, out of range or not on a collision course).
double lateralThreat(const Pose2D& pose, double v, const Obstacle& o, const Footprint& fp, const DWAParams& p);

/// The most threatening obstacle: the largest T of `obstacles` (eq. 10) above `threat` on entry
/// goes into `threat` and its index into `index` (both left as they are when none is larger).
void strongestThreat(const Pose2D& pose, double v, const std::vector<Obstacle>& obstacles, const Footprint& fp,
                     const DWAParams& p, double& threat, int& index);

/// A finite track at least `moving_speed_min` fast (the terminal check's "moving").
inline bool isMovingTrack(const Obstacle& o, double moving_speed_min) {
  return o.finite() && std::hypot(o.vx, o.vy) >= moving_speed_min;
}

/// The velocity the nominal stop test (stopIsSafe with `nominal`) predicts track `o` with, for
/// the robot stopped at `pose`: for a track ahead of that pose (in front of its centre), the
/// estimate with its component along the heading shrunk toward zero by its own 1-sigma (soft
/// threshold; the covariance's velocity block), the component across the heading as estimated;
/// any other track keeps its estimate. A person who has just stepped out of a tree gap ahead
/// shows a velocity along the alley of +-0.1 m/s that is the noise of a partly seen centre (its
/// sigma is as large); over the 6 s horizon it moves their predicted crossing 0.6 m toward the
/// robot or away: toward, a stop short of them was judged in their way; away, a stop at their
/// edge was judged clear. At or behind the robot's centre (a crossing it is already passing),
/// the motion along the heading decides whether they walk into its side, and shrinking it there
/// stopped a robot in a crosser's lane. A track with no velocity covariance (given by hand,
/// perfect perception) keeps its velocity.
void nominalStopVelocity(const Pose2D& pose, const Obstacle& o, double& vx, double& vy);

/// False when the robot, braked to a stop from (pose, v) after one control period at
/// emergency_decel, would still be in the obstacle's swept path over threat_horizon (with the
/// moving-track margins when use_terminal_check and not `nominal`; `nominal` with
/// use_terminal_check: the track moves with nominalStopVelocity).
bool stopIsSafe(const Pose2D& pose, double v, const Obstacle& o, const Footprint& fp, const DWAParams& p,
                bool nominal = false);

/// True when no track is moving, or an emergency stop from here is clear of every moving one.
bool stopClearOfMovingTracks(const Pose2D& pose, double v, const std::vector<Obstacle>& obstacles,
                             const Footprint& fp, const DWAParams& p, bool nominal);

/// The threat level's hysteresis: raised at once when T passes an "on" threshold, lowered one
/// step at a time once T is below the "off" threshold and the level was held threat_hold_time.
class ThreatHysteresis {
 public:
  /// One control period with threat T; returns the new level.
  ThreatLevel update(double T, const DWAParams& p);
  ThreatLevel level() const { return level_; }
  bool raised() const { return level_ != ThreatLevel::kNone; }
  void reset() {
    level_ = ThreatLevel::kNone;
    timer_ = 0.0;
  }

 private:
  ThreatLevel level_ = ThreatLevel::kNone;
  double timer_ = 0.0;  // [s] in the current level
};

}  // namespace orchard_plugins
