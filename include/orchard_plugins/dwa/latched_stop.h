// The emergency stop of the lateral braking (eq. 10's hierarchy): when to stop, and the latch
// that holds a stop, once commanded, until the threat level is back to none (re-deciding on a
// still decelerating robot would release it in the obstacle's way) and moving on is clear of
// every moving track. As base_local_planner's
// LatchedStopRotateController holds its goal stop.
#pragma once

#include <vector>

#include "orchard_plugins/dwa/params.h"
#include "orchard_plugins/dwa/result.h"
#include "orchard_plugins/footprint.h"
#include "orchard_plugins/obstacle_tracker.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

class LatchedStop {
 public:
  struct Decision {
    bool stop = false;         ///< command an emergency stop now (the latch is set)
    bool stop_unsafe = false;  ///< stopping here would leave the robot in an obstacle's way (its nominal prediction)
  };

  /// One control period at threat `level` (after the hysteresis), robot at (pose, v).
  /// `threat_obstacle`: index of the most threatening obstacle (-1: none). Braking only helps if
  /// the robot, once stopped, is out of the obstacle's way; while warned, the robot stops at the
  /// last point where stopping is still safe (one more period of motion would put the stopped
  /// robot in the obstacle's way), or at once where only the margins of the prediction are in
  /// its way (a stop clear of the nominal prediction beats driving out of the way on a velocity
  /// estimate at its least certain).
  Decision decide(ThreatLevel level, const Pose2D& pose, double v, const std::vector<Obstacle>& obstacles,
                  int threat_obstacle, const Footprint& fp, const DWAParams& p);
  /// A stop decided elsewhere (the pass-ahead's): latched while a threat is raised.
  void latchIf(bool raised) { latched_ = raised; }
  bool latched() const { return latched_; }
  void reset() { latched_ = false; }

 private:
  bool latched_ = false;
};

}  // namespace orchard_plugins
