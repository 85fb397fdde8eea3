#include "orchard_plugins/dwa/latched_stop.h"

#include <algorithm>
#include <cmath>

#include "orchard_plugins/dwa/threat.h"

namespace orchard_plugins {

LatchedStop::Decision LatchedStop::decide(ThreatLevel level, const Pose2D& pose, double v,
                                          const std::vector<Obstacle>& obstacles, int threat_obstacle,
                                          const Footprint& fp, const DWAParams& p) {
  // Braking only helps if the robot, once stopped, is out of the obstacle's way; when the
  // obstacle would walk into the stopped robot (its nominal prediction, without the margins),
  // the sampler (which checks every rollout against the obstacle at the same future time) must
  // drive out of its way instead, uncapped.
  // While warned, the robot stops at the last point where stopping is still safe (one more
  // period of motion would put the stopped robot in the obstacle's way).
  // A stop, once commanded, holds until the threat is over (re-deciding on a still
  // decelerating robot would release it in the obstacle's way), and after that while moving on
  // would put the robot in a moving track's way: eq. 10 falls to 0 once the crosser's (under-
  // estimated) entry into the robot's corridor lies beyond threat_horizon, and a robot that
  // creeps on then meets the crosser halfway across the alley.
  Decision d;
  const bool was_latched = latched_;
  if (level == ThreatLevel::kNone) latched_ = false;
  bool stop_now = level == ThreatLevel::kStop || latched_;
  if (level != ThreatLevel::kNone || was_latched) {
    // Held past the threat: only tracks the tracker holds moving count (a bin's wander must
    // not hold the robot), and only while stopping here is itself safe.
    const bool holding = level == ThreatLevel::kNone;
    // Every obstacle that could walk into the stopped robot counts, not only the top threat:
    // the raised level outlives the threat that raised it (hysteresis), and T falls to 0 once
    // the robot's own speed takes it off the collision course.
    // Moving on (at least at the warn speed, so that a stopped robot stays stopped) for one
    // more period, could it still stop out of the way?
    const double v_next = std::max(v, p.warn_speed_ratio * p.target_vel_x);
    const double step = v_next * p.controller_period;
    const Pose2D next(pose.x + step * std::cos(pose.yaw), pose.y + step * std::sin(pose.yaw), pose.yaw);
    bool next_unsafe = false;
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const Obstacle& o = obstacles[i];
      if (!o.finite()) continue;
      const bool relevant = holding ? p.use_terminal_check && !o.standing && isMovingTrack(o, p.moving_speed_min)
                                    : static_cast<int>(i) == threat_obstacle ||
                                          (p.use_terminal_check && isMovingTrack(o, p.moving_speed_min));
      if (!relevant) continue;
      // Past the last point where a stop keeps the margins, but a stop still clears the nominal
      // prediction: stop now. Driving out of the way bets on the track's velocity when it is at
      // its least certain (the threat is first seen just after a person starts to move); a stop
      // clear of the nominal prediction holds across most of that uncertainty.
      if (!stopIsSafe(pose, v, o, fp, p)) {
        if (!stopIsSafe(pose, v, o, fp, p, true)) d.stop_unsafe = true;
        else next_unsafe = true;
      } else if (!stopIsSafe(next, v_next, o, fp, p)) {
        next_unsafe = true;
      }
    }
    if (!d.stop_unsafe && next_unsafe) stop_now = true;
  }
  if (latched_) d.stop_unsafe = false;
  if (stop_now && !d.stop_unsafe) {
    latched_ = true;
    d.stop = true;
  }
  return d;
}

}  // namespace orchard_plugins
