// The interface of the DWA's score terms (paper eq. 8 and its improvements) and what they read:
// the sampled trajectory and the per-cycle context. One critic per file beside this one.
//
// Every critic returns a normalised cost in [0, 1] for a trajectory (lower is better; the paper's
// eq. 8 maximises G = sum of weighted "goodness" terms, which is the same ordering as minimising
// the sum of weighted costs 1 - goodness), or a negative value to reject it. The planner calls
// prepare() once per cycle, then score() for every sample, cheap critics first, and stops scoring a
// sample as soon as its partial weighted sum exceeds the best total so far (costs are >= 0).
#pragma once

#include <cmath>
#include <vector>

#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/footprint.h"
#include "orchard_plugins/fusion.h"
#include "orchard_plugins/obstacle_tracker.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// One predicted pose with its heading's cosine and sine (the rollout keeps them, so critics
/// never call trigonometric functions per pose).
struct TrajPose {
  double x = 0.0, y = 0.0, yaw = 0.0;
  double c = 1.0, s = 0.0;  ///< cos(yaw), sin(yaw)
};

/// The pose with its heading's cosine and sine.
inline TrajPose toTrajPose(const Pose2D& p) {
  TrajPose t;
  t.x = p.x;
  t.y = p.y;
  t.yaw = p.yaw;
  t.c = std::cos(p.yaw);
  t.s = std::sin(p.yaw);
  return t;
}

/// A sampled trajectory: poses at t = dt, 2 dt, ... n dt under constant (v, w) (eq. 2).
struct Trajectory {
  double v = 0.0;                  ///< [m/s] commanded speed (the first step's)
  double v_end = 0.0;              ///< [m/s] speed at the last pose (= v unless the rollout ramps)
  double w = 0.0;                  ///< [rad/s]
  double dt = 0.1;                 ///< [s] time between poses
  const TrajPose* poses = nullptr; ///< n poses owned by the planner's buffer
  int n = 0;
  bool escape = false;             ///< an escape candidate of the expanded window
  const TrajPose& end() const { return poses[n - 1]; }
  // Shared per-trajectory cache of the end pose's path projection (filled on first use).
  mutable bool projected = false;
  mutable PathProjection end_projection;
};

/// What every critic may read in one cycle.
struct CriticContext {
  Pose2D robot;                          ///< current pose
  double v = 0.0, w = 0.0;               ///< current velocity
  const DistanceField* field = nullptr;  ///< local costmap distances
  const Footprint* footprint = nullptr;
  const std::vector<Obstacle>* obstacles = nullptr;  ///< tracked obstacles (map frame)
  const GlobalPath* path = nullptr;
  PathProjection robot_projection;       ///< robot on the path
  PathPoint sub_goal;                    ///< rolling sub-goal (improved) or local goal (traditional)
  double lookahead = 0.5;                ///< [m] for per-trajectory sub-goals
  double max_vel_x = 0.5;                ///< [m/s]
  double goal_tolerance = 0.2;           ///< [m] near the path end the heading term is 0
  double horizon = 2.0;                  ///< [s] rollout length (sim_time)
  double rollout_reach = 1.0;            ///< [m] farthest end pose of this sampling pass
  /// End pose projected onto the path (cached in the trajectory).
  const PathProjection& endProjection(const Trajectory& t) const;
};

/// Base class of the score terms.
class TrajectoryCritic {
 public:
  virtual ~TrajectoryCritic() = default;
  /// Short name used in the score dictionary ("heading", "clearance", ...).
  virtual const char* name() const = 0;
  /// Once per cycle, before any score().
  virtual void prepare(const CriticContext& /*ctx*/) {}
  /// Normalised cost in [0, 1], or < 0 to reject the trajectory.
  virtual double score(const Trajectory& traj, const CriticContext& ctx) = 0;
  double weight() const { return weight_; }
  void setWeight(double w) { weight_ = w; }
  /// Critics that can reject must run even with weight 0.
  virtual bool canReject() const { return false; }

 protected:
  double weight_ = 1.0;
};

}  // namespace orchard_plugins
