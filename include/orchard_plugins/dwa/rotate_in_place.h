// Turning on the spot: toward the goal yaw at the goal position, or toward the path when the
// heading error to it is large. The hysteresis (start above rotate_heading_threshold, end below
// rotate_exit_threshold) is this part's state; the turn itself is checked over the swept angle
// against the static map.
#pragma once

#include "orchard_plugins/critics/clearance_critic.h"
#include "orchard_plugins/dwa/params.h"
#include "orchard_plugins/dwa/result.h"
#include "orchard_plugins/kinematics.h"

namespace orchard_plugins {

class RotateInPlace {
 public:
  /// One control period with heading error `err` [rad] to the path; returns whether the robot
  /// should be rotating (started above rotate_heading_threshold, not yet below rotate_exit_threshold).
  bool update(double err, const DWAParams& p);
  bool active() const { return rotating_; }
  /// Stop rotating (a threat, a moving track near, or the turn is blocked).
  void cancel() { rotating_ = false; }
  void reset() { rotating_ = false; }

  /// The command turning on the spot by `err` from `cur`: the slowest reachable forward speed
  /// and the angular speed that can still brake to zero over the remaining angle, within the
  /// window. out.trajectory gets the swept poses (every 0.1 rad, over at most max_vel_theta x
  /// horizon); false when one of them is closer than `padding` to the static map.
  static bool turn(double err, const TrajPose& cur, const DynamicWindow& win, double horizon,
                   const ClearanceCritic& clearance, double padding, const DWAParams& p, DWAResult& out);

 private:
  bool rotating_ = false;
};

}  // namespace orchard_plugins
