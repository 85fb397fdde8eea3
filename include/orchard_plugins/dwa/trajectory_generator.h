// The DWA's trajectory generator: the velocity samples of a window and the eq. 2 rollout of one
// (v, w) from the robot's pose (base_local_planner's SimpleTrajectoryGenerator, in two calls).
#pragma once

#include <vector>

#include "orchard_plugins/critics/trajectory_critic.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

class TrajectoryGenerator {
 public:
  /// Rollouts of `steps` poses, `dt` apart.
  void configure(double dt, int steps) {
    dt_ = dt;
    steps_ = steps;
  }
  double dt() const { return dt_; }
  int steps() const { return steps_; }

  /// nv x nw samples of [v0, v1] x [w0, w1], evenly spaced (one sample: v1, and w = 0 clamped
  /// into [w0, w1]). When [w0, w1] holds 0, the angular sample nearest it is snapped onto it, so
  /// that the straight line is representable.
  static void samples(double v0, double v1, int nv, double w0, double w1, int nw, std::vector<double>& vs,
                      std::vector<double>& ws);
  /// Eq. 2 rollout from `from` into poses[0 .. steps-1] (t = dt .. steps dt); the speed starts at
  /// v and ramps at `accel` up to v_end.
  void rollout(const Pose2D& from, double v, double w, TrajPose* poses, double v_end, double accel) const;

 private:
  double dt_ = 0.1;
  int steps_ = 20;
};

}  // namespace orchard_plugins
