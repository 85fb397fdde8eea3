// The DWA's score terms (paper eq. 8 and its improvements), one small class each.
//
// Every critic returns a normalised cost in [0, 1] for a trajectory (lower is better; the paper's
// eq. 8 maximises G = sum of weighted "goodness" terms, which is the same ordering as minimising
// the sum of weighted costs 1 - goodness), or a negative value to reject it. The planner calls
// prepare() once per cycle, then score() for every sample, cheap critics first, and stops scoring a
// sample as soon as its partial weighted sum exceeds the best total so far (costs are >= 0).
#pragma once

#include <string>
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

/// Heading (eq. 8): angle between the end pose's yaw and the direction from the end position to
/// the target, / pi. Target: the context's sub-goal (a fixed point), or with `rolling` the path
/// point `lookahead` ahead of the end pose's own projection (the rolling sub-goal seen from
/// where the trajectory ends, so the target never falls behind a long rollout).
class HeadingCritic : public TrajectoryCritic {
 public:
  bool rolling = false;
  const char* name() const override { return "heading"; }
  double score(const Trajectory& traj, const CriticContext& ctx) override;
};

/// Velocity (eq. 8): (max_vel_x - v) / max_vel_x, or with a target speed |v - target| / max_vel_x
/// (operating speed of the improved planner).
class VelocityCritic : public TrajectoryCritic {
 public:
  double target_vel = 0.0;  ///< [m/s]; <= 0 means "as fast as allowed"
  const char* name() const override { return "velocity"; }
  double score(const Trajectory& traj, const CriticContext& ctx) override;
};

/// Distance of the end pose to the global path, min(d, scale) / scale.
class PathDistanceCritic : public TrajectoryCritic {
 public:
  double scale = 0.5;  ///< [m] distance at which the cost saturates
  const char* name() const override { return "path_distance"; }
  double score(const Trajectory& traj, const CriticContext& ctx) override;
};

/// Path-tangent alignment ("cost assimilation"): |yaw_end - tangent at the end's projection| /
/// (pi/2), saturated at 1.
class PathAlignmentCritic : public TrajectoryCritic {
 public:
  const char* name() const override { return "path_alignment"; }
  double score(const Trajectory& traj, const CriticContext& ctx) override;
};

/// Clearance (eq. 8, eq. 9): rejects a trajectory whose footprint touches a lethal cell of the
/// local costmap or a tracked obstacle at the same future time (constant-velocity prediction);
/// otherwise the worst pose's cost 1 - clearance / range, where range is
///  - `clearance_cap` for every obstacle (traditional), or with the conflict cone
///  - forward conflict (|bearing| <= conflict_angle): forward_clearance + closing_gain * closing
///    speed (the safety distance grows with the closing speed),
///  - lateral obstacle (a trunk beside the alley): lateral_clearance (more tolerant).
/// With `terminal_check`, a trajectory is also rejected when neither continuation is clear of the
/// moving tracks (speed >= moving_speed_min) up to terminal_horizon: braking at brake_decel after
/// one control period and standing, or the whole rollout then driving on straight at its end
/// speed. A robot that brakes in a crosser's lane is hit even when the crosser arrives after the
/// rollout's horizon (the failure of a plain DWA: it stops in the lane and the crosser walks
/// into it); this check keeps only commands after which stopping, or going on, stays clear.
class ClearanceCritic : public TrajectoryCritic {
 public:
  bool use_conflict_cone = false;
  double clearance_cap = 0.6;        ///< [m] traditional range
  double conflict_angle = 0.5236;    ///< [rad] half-angle of the forward cone (30 deg)
  double forward_clearance = 0.5;    ///< [m] forward range at zero closing speed
  double closing_gain = 1.0;         ///< [s] extra range per m/s of closing speed
  double lateral_clearance = 0.1;    ///< [m] lateral range
  bool reject_only = false;          ///< escape scoring: only reject, cost 0
  bool terminal_check = false;       ///< check the continuations after the rollout (see above)
  double terminal_horizon = 6.0;     ///< [s] from now: how far the continuations are checked
  double brake_decel = 1.0;          ///< [m/s^2] braking of the stop continuation
  double commit_time = 0.1;          ///< [s] the command runs this long before braking could start
  double moving_speed_min = 0.1;     ///< [m/s] tracks at least this fast are "moving"
  double moving_margin = 0.0;        ///< [m] added to a moving track's radius
  double moving_margin_rate = 0.0;   ///< [m/s] and this much per second of prediction

  const char* name() const override { return "clearance"; }
  bool canReject() const override { return true; }
  void prepare(const CriticContext& ctx) override;
  double score(const Trajectory& traj, const CriticContext& ctx) override;
  /// Smallest footprint clearance [m] of the last scored trajectory (static and dynamic).
  double lastMinClearance() const { return last_min_clearance_; }
  /// [m] footprint clearance of one pose against the static field (negative = collision).
  double staticClearance(const TrajPose& p, int* circle = nullptr) const;

 private:
  double interpolate(double wx, double wy) const;
  double rangeFor(double ux, double uy, const TrajPose& p, double closing) const;
  /// False when neither continuation after the trajectory's end is clear of the moving tracks.
  bool terminalSafe(const Trajectory& traj) const;

  const DistanceField* field_ = nullptr;
  const Footprint* fp_ = nullptr;
  const float* d_ = nullptr;
  int width_ = 0, height_ = 0;
  double inv_res_ = 20.0, ox_ = 0.0, oy_ = 0.0;
  double cos_cone_ = 0.866;
  double max_range_ = 0.6;
  double robot_speed_ = 0.0;
  std::vector<Obstacle> dyn_;  // obstacles that can reach the robot within the horizon
  std::vector<char> moving_;   // per dyn_ entry: fast enough for the margin and terminal check
  double last_min_clearance_ = 0.0;
};

}  // namespace orchard_plugins
