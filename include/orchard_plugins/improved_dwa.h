// The improved DWA local planner (paper eq. 8-10) and, with its improvements switched off, the
// traditional DWA baseline: one planner, one parameter struct, like-for-like comparisons.
//
// One cycle (compute()): input checks -> path projection, lateral error, sub-goal (fusion.h) ->
// goal check -> lateral threat (eq. 10) with hysteresis and the latched emergency stop
// (dwa/threat.h, dwa/latched_stop.h) -> rotate in place (dwa/rotate_in_place.h) -> dynamic window
// (kinematics.h) -> rollouts (eq. 2, dwa/trajectory_generator.h) scored by the critics
// (critics/, eq. 8-9) in the scored sampler (dwa/scored_sampler.h) -> pass-ahead when no
// constant-speed sample is admissible -> window expansion (escape, dwa/window_expansion.h) when
// nothing is admissible or no progress is made -> (v, w) and a mode.
// The parameters are in dwa/params.h, the result of a cycle in dwa/result.h.
#pragma once

#include <string>
#include <vector>

#include "orchard_plugins/call_mutex.h"
#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/dwa/latched_stop.h"
#include "orchard_plugins/dwa/params.h"
#include "orchard_plugins/dwa/result.h"
#include "orchard_plugins/dwa/rotate_in_place.h"
#include "orchard_plugins/dwa/scored_sampler.h"
#include "orchard_plugins/dwa/threat.h"
#include "orchard_plugins/dwa/window_expansion.h"
#include "orchard_plugins/fusion.h"
#include "orchard_plugins/grid.h"
#include "orchard_plugins/kinematics.h"
#include "orchard_plugins/lane_choice.h"
#include "orchard_plugins/obstacle_tracker.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// The planner. Not thread-safe by itself (one instance per robot); a caller sharing one
/// instance between threads holds callMutex() for each call, as the Python bindings do.
class ImprovedDWA {
 public:
  /// The per-object lock of a caller sharing this object between threads (see call_mutex.h);
  /// the Python bindings hold it for every call. Separate objects never contend.
  std::mutex& callMutex() const { return call_mutex_.m; }
  explicit ImprovedDWA(const DWAParams& params = DWAParams());

  /// Replaces the parameters (and resets state); returns the validation error (empty = ok).
  /// Invalid parameters are kept but every compute() returns kNoValidCommand with the reason.
  std::string setParams(const DWAParams& params);
  const DWAParams& params() const { return params_; }
  /// Clears hysteresis, progress, rotation and sub-goal state.
  void reset();

  /// One cycle. `path` is n row-major (x, y, yaw) poses; it is copied only when it changed
  /// (a new path resets the sub-goal and progress state).
  void compute(const GridView& local_costmap, const Pose2D& pose, double v, double w,
               const double* path, std::size_t n_path, const std::vector<Obstacle>& obstacles,
               DWAResult& out);
  /// Same, with a distance field computed by the caller (of the local costmap).
  void compute(const DistanceField& field, const GridView& local_costmap, const Pose2D& pose,
               double v, double w, const double* path, std::size_t n_path,
               const std::vector<Obstacle>& obstacles, DWAResult& out);

  /// Eq. 10 lateral threat T of one obstacle for a robot at `pose` moving at v (0 when it is
  /// not approaching, behind, out of range or not on a collision course).
  double lateralThreat(const Pose2D& pose, double v, const Obstacle& o) const;
  /// Escape velocity: min(max_vel_x, sqrt(2 acc_lim_x min(remaining, escape_braking_distance))),
  /// at least escape_min_vel.
  double escapeVelocity(double remaining_path) const;

  const GlobalPath& path() const { return path_; }
  const DistanceField& field() const { return field_; }

  /// Robot outline instead of the parameters' footprint_length x footprint_width rectangle:
  /// a polygon in base_link (convex or not, as costmap_2d's footprint) or, with radius > 0, a
  /// circle; an empty polygon and radius 0 return to the rectangle. Kept across setParams()
  /// (which still sets padding and circle spacing). Returns "" or the problem (then the
  /// previous footprint stays).
  std::string setFootprint(const std::vector<std::pair<double, double>>& polygon, double radius = 0.0);
  const Footprint& footprint() const { return footprint_; }

 private:
  /// The winner of the sampling so far: its index in the last pass (-1: none), mode and reason.
  struct Choice {
    int best = -1;
    DWAMode mode = DWAMode::kNormal;
    std::string reason;
  };

  void setPath(const double* path, std::size_t n);
  void stopWith(DWAMode mode, const std::string& reason, DWAResult& out) const;
  /// The cycle after the result is cleared; every return ends it (compute() then finishes the result).
  void cycle(const DistanceField& field, const GridView& grid, const Pose2D& pose, double v, double w,
             const double* path, std::size_t n_path, const std::vector<Obstacle>& obstacles, DWAResult& out);
  /// False (and the result says why) when the parameters, the pose, the velocity or the costmap are unusable.
  bool inputsValid(const DistanceField& field, const GridView& grid, const Pose2D& pose, double v, double w,
                   DWAResult& out) const;
  /// Fusion: projection, the lane choice's reference, lateral error, sub-goal, re-plan trigger; fills
  /// the critics' context and prepares them. Returns the robot's projection on the global path.
  PathProjection followPath(const DistanceField& field, const GridView& grid, const Pose2D& pose, double v,
                            double w, const std::vector<Obstacle>& obstacles, DWAResult& out);
  /// True (stopped) when the robot's footprint already touches the costmap or a tracked obstacle.
  bool inCollision(const TrajPose& cur, const std::vector<Obstacle>& obstacles, DWAResult& out) const;
  /// True when the robot is at the goal position: stopped at the goal, or turning to its yaw.
  bool atGoal(const Pose2D& pose, const TrajPose& cur, const DynamicWindow& win, DWAResult& out) const;
  /// Eq. 10 with hysteresis and the latched stop; true when an emergency stop is commanded.
  bool lateralBraking(const Pose2D& pose, double v, const std::vector<Obstacle>& obstacles, bool& stop_unsafe,
                      DWAResult& out);
  /// True when the robot turns on the spot toward the path this cycle.
  bool rotateInPlace(const Pose2D& pose, const TrajPose& cur, const DynamicWindow& win, const PathProjection& proj,
                     const std::vector<Obstacle>& obstacles, DWAResult& out);
  /// The normal samples of the window (capped to the operating or the warn speed).
  Choice sampleWindow(const DynamicWindow& win, bool stop_unsafe, DWAResult& out);
  /// No constant-speed sample is admissible: stop where that is clear of the moving tracks, else
  /// accelerating candidates, else the nominal prediction. True when an emergency stop is commanded.
  bool passAhead(const Pose2D& pose, double v, const DynamicWindow& win, const std::vector<Obstacle>& obstacles,
                 Choice& choice, DWAResult& out);
  /// Window expansion: escape candidates when stalled or nothing is admissible; true when blocked.
  bool expandWindow(const PathProjection& proj, Choice& choice, DWAResult& out);
  /// The chosen command into the result (or no valid command).
  void commit(const Choice& choice, bool blocked, DWAResult& out) const;
  /// The static clearance a turn on the spot must keep: the trunk floor (or the padding), or
  /// just below the robot's own clearance when it already stands inside the floor.
  double turnFloor(const TrajPose& cur) const;
  /// After a stop of a robot that is not driving forward: when a moving track keeps closing on
  /// it (its predicted disc within min_person_clearance of the standing footprint over
  /// threat_horizon), the reverse sample of the window (min_vel_x < 0) that keeps the trunk floor
  /// behind and every track's floors and leaves the most room to the closing tracks, if it
  /// leaves more than standing does. True when it commanded one; else the stop stays and its
  /// reason says why the robot does not back away.
  bool retreat(const Pose2D& pose, double v, double w, const std::vector<Obstacle>& obstacles, DWAResult& out);

  DWAParams params_;
  std::string param_error_;
  KinematicLimits limits_;
  FusionParams fusion_;
  Footprint footprint_;
  int steps_ = 20;

  DistanceField field_;
  GlobalPath path_;
  std::vector<double> path_raw_;
  RollingSubGoal sub_goal_;
  LaneChoice lane_;            // sideways shift of the reference for an oncoming track
  LaneChoiceParams lane_params_;
  GlobalPath lane_path_;       // the shifted reference while lane_ is active

  // The parts of the cycle, each with its own state.
  ScoredSampler sampler_;       // trajectory generator, critics, scoring (and the critics' context)
  ThreatHysteresis threat_;     // eq. 10 threat level
  LatchedStop stop_;            // an emergency stop holds until the threat is over
  RotateInPlace rotate_;        // turning on the spot toward the path
  WindowExpansion escape_;      // progress watch and escape candidates

  // State.
  bool have_projection_ = false;
  bool cycle_valid_ = false;  // this cycle's inputs and path are usable (a retreat may follow a stop)
  double last_s_ = 0.0;
  CallMutex call_mutex_;
};

}  // namespace orchard_plugins
