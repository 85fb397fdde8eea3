// An independent safety layer between the local planner's command and the wheels (cmd_vel), on
// the raw laser scan: no costmap, no tracker, no map. Like Nav2's collision monitor: a stop zone
// and a slow-down zone around the footprint, judged on where the command takes the footprint
// within a short horizon (time to collision), not on where the robot is.
#pragma once

#include <string>
#include <vector>

#include "orchard_plugins/call_mutex.h"
#include "orchard_plugins/footprint.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// The layer's parameters. Defaults for the reference robot (0.60 x 0.50 m, 0.5 m/s, latency
/// 0.1 s, acc 0.5 m/s^2, braking 1.0 m/s^2): the stop margin sits below the planners' 0.10 m
/// trunk floor, so the layer acts only where the planner has already failed. The slow margin
/// is the floor itself, 0.10 m: wider zones slowed the planners' own passes at their floor
/// (at 0.30 m every detour past a trunk: S5, S6 up to +19 s of 70-80 s; at 0.15 m, passes at
/// 0.10-0.15 m of an object, and a robot slowed there beside a bin wedged itself: a timeout on
/// one of our S5 seeds that succeeds at 0.10 m).
struct SafetyLayerParams {
  double stop_margin = 0.05;     ///< [m] clearance the footprint must keep to every scan point
  double slow_margin = 0.10;     ///< [m] clearance below which the speed is scaled down
  double slow_min_scale = 0.3;   ///< [-] speed fraction at the inner edge (stop_margin) of the slow zone
  double horizon = 1.0;          ///< [s] how long the command is rolled forward from now
  double latency = 0.1;          ///< [s] cmd_vel to wheels: the current twist is kept this long
  double accel_v = 0.5;          ///< [m/s^2] linear acceleration / deceleration toward the command
  double accel_w = 1.5;          ///< [rad/s^2] angular acceleration / deceleration
  double brake_decel = 1.0;      ///< [m/s^2] emergency deceleration: on a stop and after the horizon
  double sim_dt = 0.02;          ///< [s] rollout sample period (at 0.75 m/s: 1.5 cm between poses)
  double scan_timeout = 0.5;     ///< [s] a scan older than this (or none) -> zero command
  double max_invalid_fraction = 0.25;  ///< [-] NaN beams above this share -> scan unusable -> zero
  int bisection_steps = 10;      ///< [-] halvings of the largest safe fraction (resolution 2^-n)

  /// Empty when usable, else the first problem (non-finite, negative, out of order).
  std::string validate() const;
};

enum class SafetyState { Clear = 0, Slow = 1, Stop = 2 };

/// "clear", "slow", "stop".
const char* safetyStateName(SafetyState s);

struct SafetyResult {
  double v = 0.0;                ///< [m/s] command to send
  double w = 0.0;                ///< [rad/s]
  double fraction = 0.0;         ///< [-] the sent command over the input one (0 on a stop)
  SafetyState state = SafetyState::Stop;
  /// Empty when clear; else why: "slow zone", "stop zone", "cannot stop before the stop
  /// margin", "no scan", "scan stale", "scan invalid: ...", "command not finite", ...
  std::string reason;
  bool has_nearest = false;      ///< a valid scan point exists
  double nearest_x = 0.0;        ///< [m] nearest scan point to the footprint, base_link at the scan stamp
  double nearest_y = 0.0;        ///< [m]
  double nearest_distance = 0.0;  ///< [m] its footprint distance (negative: inside the footprint)
  /// [m] least point distance over the sent command's rollout, of the points that could come
  /// within slow_margin of it (inf: none could)
  double min_clearance = 0.0;
};

/// The layer: give it a footprint and each scan; filter() each command.
///
/// The check: the command (v, w), scaled by a fraction s, is rolled forward from the scan's
/// stamp: the current twist (v0, w0) for the scan's age plus the latency, then toward s*(v, w)
/// at the acceleration limits until now + horizon, then a stop at brake_decel. The scan points
/// stay where the scan saw them (static). At every rollout pose, each point must keep
/// min(stop_margin, its distance at the start): a point already inside the stop zone may not
/// come closer, so turning away and backing away stay possible, while nothing new enters it.
/// The sent fraction is the largest safe one (bisection) not above the slow zone's scale: the
/// commanded rollout's least distance to a point it approaches, mapped linearly from
/// slow_margin (1) to stop_margin (slow_min_scale). Scaling v and w alike keeps the path.
class SafetyLayer {
 public:
  SafetyLayer() { footprint_.build(); }
  /// Throws std::invalid_argument when params.validate() or footprint.validate() fails.
  SafetyLayer(const SafetyLayerParams& params, const Footprint& footprint);

  const SafetyLayerParams& params() const { return params_; }
  const Footprint& footprint() const { return footprint_; }

  /// A scan in its laser frame: beam i at angle_min + i * angle_increment, taken with the laser
  /// at mounts[i] (or at mounts[0] for every beam when one is given) in base_link at `stamp`
  /// [s]. +inf, finite values outside [range_min, range_max]: no return (ignored); NaN: an
  /// invalid beam (ignored up to max_invalid_fraction); -inf: something closer than range_min
  /// (a point at range_min). Returns an empty string, or why the scan is unusable (then the
  /// layer stops until a usable one comes).
  std::string setScan(const std::vector<double>& ranges, double angle_min, double angle_increment, double range_min,
                      double range_max, const std::vector<Pose2D>& mounts, double stamp);
  /// Scan points (x, y) already in base_link at `stamp` (tests, other sensors).
  void setPoints(const std::vector<double>& xs, const std::vector<double>& ys, double stamp);
  /// Forgets the scan (the next filter() stops until a new one comes).
  void clearScan();
  /// Forgets the scan because a caller found it unusable: filter() stops with `why`.
  void invalidate(const std::string& why);
  std::size_t pointCount() const { return px_.size(); }

  /// The command to send at time `now` [s] for the planner's (v, w), the robot's current twist
  /// (v0, w0) [m/s, rad/s].
  SafetyResult filter(double v, double w, double v0, double w0, double now) const;

  /// Held by callers that share one layer between threads (the Python bindings).
  std::mutex& callMutex() const { return call_mutex_.m; }

 private:
  struct Rollout {
    std::vector<double> x, y, c, s;
    double length = 0.0;  // [m] path length of the footprint centre
  };
  Rollout rollout(double v, double w, double v0, double w0, double age) const;
  double signedDistance(double lx, double ly) const;
  // Least distance over the rollout to the points; `safe` false when a point breaks its
  // threshold; `approach` the least distance over points the rollout brings closer.
  void check(const Rollout& r, bool& safe, double& least, double& approach) const;

  SafetyLayerParams params_;
  Footprint footprint_;
  std::vector<double> px_, py_, d0_;  // points in base_link at the stamp, their start distances
  double stamp_ = 0.0;
  bool has_scan_ = false;
  std::string scan_error_ = "no scan";
  CallMutex call_mutex_;
};

}  // namespace orchard_plugins
