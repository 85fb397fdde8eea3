#pragma once

#include <vector>

#include "orchard_plugins/critics/trajectory_critic.h"

namespace orchard_plugins {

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
  /// [m] wedged: a robot whose footprint is already inside its padding of a lethal cell (at most
  /// this deep past contact) may take a rollout whose clearance only grows; 0: every pose must
  /// keep the padding (the robot stays where it is).
  double unwedge_depth = 0.0;
  /// [m] with the conflict cone: a rollout shorter than this is continued (same speed and turn
  /// rate) to this arc length for the static cost, so a slow rollout that stops short of a trunk
  /// the path turns past costs what a fast one does (0: off). Without it the cheapest rollout
  /// near such a trunk is the slowest, and the robot slows to a standstill with every sample
  /// admissible.
  double common_arc = 0.0;
  /// [m] floor to lethal cells and standing tracks (DWAParams::min_trunk_clearance): a pose
  /// closer than this or the padding, whichever is larger, is inadmissible; a robot that starts
  /// closer is wedged (above) against that floor instead of the padding. 0: the padding alone.
  double trunk_floor = 0.0;
  /// [m] floor to a person while the pose approaches it (DWAParams::min_person_clearance): a
  /// moving track, or one the tracker has seen walk (Obstacle::walked: a person who stopped);
  /// the robot's speed toward the track's predicted centre above kApproachSpeed and its
  /// footprint closer than this to the track's disc (radius and obstacle margin) rejects the
  /// rollout. 0: off.
  double person_floor = 0.0;
  /// [m/s] the speed toward a track above which the robot approaches it: half the benchmark's
  /// 0.05 m/s (safety.approach_speed). A sample's speed toward a person is not the robot's true
  /// one (command latency, slip, the pose estimate): a planner that picks samples just under the
  /// benchmark's own threshold, turning away as it creeps on, drives toward them faster than it.
  static constexpr double kApproachSpeed = 0.025;
  /// [m] the static clearance to lethal cell centres every pose must keep when not wedged:
  /// max(padding, trunk_floor + half a cell), 0 floor: the padding.
  double staticRequired() const;

  const char* name() const override { return "clearance"; }
  bool canReject() const override { return true; }
  void prepare(const CriticContext& ctx) override;
  double score(const Trajectory& traj, const CriticContext& ctx) override;
  /// Trajectories rejected since prepare() that only a safety floor (trunk_floor, the standing
  /// tracks' floor, person_floor) rejected: without it they would have been admissible so far.
  int floorRejections() const { return floor_rejections_; }
  /// Smallest footprint clearance [m] of the last scored trajectory (static and dynamic).
  double lastMinClearance() const { return last_min_clearance_; }
  /// [m] footprint clearance of one pose against the static field (negative = collision).
  double staticClearance(const TrajPose& p, int* circle = nullptr) const;

 private:
  double interpolate(double wx, double wy) const;
  /// [m] the static clearance `c` (the covering circles') of pose p, or inside the floor band
  /// [padding, staticRequired()) the exact footprint distance to the lethal cell centres near it.
  double floorClearance(const TrajPose& p, double c) const;
  /// [m] how far beyond a track's disc the floors reach (the range a track must be looked at within).
  double floorRange() const;
  double rangeFor(double ux, double uy, const TrajPose& p, double closing) const;
  /// The conflict-cone cost (1 - c / range, 0 beyond the range) of the static obstacle nearest
  /// footprint circle j of pose p at clearance c, for a robot at speed v.
  double staticCost(const TrajPose& p, int j, double c, double v) const;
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
  std::vector<char> person_;   // per dyn_ entry: moving or walked (the person floor holds)
  /// Per dyn_ entry, the footprint clearance a standing one must keep: trunk_floor, or (the
  /// robot already closer at the start) just below the start's clearance, never below the padding.
  std::vector<double> dyn_floor_;
  double last_min_clearance_ = 0.0;
  int floor_rejections_ = 0;
  /// Poses with less static clearance than this are inadmissible: the padding, or (wedged) just
  /// below the robot's own clearance at the start of the cycle.
  double static_floor_ = 0.0;
  /// Wedged: the lethal cell centres the footprint starts within its padding (plus one cell) of,
  /// and the exact footprint distance to the nearest of them at the start.
  std::vector<std::pair<double, double>> wedge_cells_;
  double wedge_d0_ = 0.0;
  /// Exact distance from the footprint at `p` to the nearest wedge cell.
  double wedgeDistance(const TrajPose& p) const;
};

}  // namespace orchard_plugins
