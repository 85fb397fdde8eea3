// What one cycle of the DWA local planner returns: the command, its mode and why, the chosen
// rollout and its scores, and the figures of the cycle (threat, window, sample counts).
#pragma once

#include <string>
#include <vector>

#include "orchard_plugins/critics/trajectory_critic.h"
#include "orchard_plugins/fusion.h"
#include "orchard_plugins/kinematics.h"

namespace orchard_plugins {

/// Mode of one cycle.
enum class DWAMode { kNormal, kWarn, kStop, kEscape, kReplan, kRotate, kGoalReached, kNoValidCommand };
const char* dwaModeName(DWAMode m);

/// Threat level of the hysteresis state machine (eq. 10).
enum class ThreatLevel { kNone, kWarn, kStop };

/// Per-term score of the chosen trajectory.
struct ScoreTerm {
  const char* name = "";
  double cost = 0.0;      ///< normalised [0, 1]
  double weighted = 0.0;  ///< weight * cost
};

/// Result of one cycle.
struct DWAResult {
  double v = 0.0;                       ///< [m/s] command
  double w = 0.0;                       ///< [rad/s] command
  DWAMode mode = DWAMode::kNoValidCommand;
  std::string reason;                   ///< why this mode (human readable)
  std::vector<TrajPose> trajectory;     ///< chosen rollout, current pose first
  std::vector<ScoreTerm> scores;        ///< chosen trajectory's terms
  double total_cost = 0.0;
  double compute_ms = 0.0;              ///< [ms] wall time of the cycle
  double lateral_error = 0.0;           ///< [m] signed, robot to global path
  PathPoint sub_goal;                   ///< sub-goal (improved) or local goal (traditional)
  bool replan_needed = false;
  double threat = 0.0;                  ///< [1/s] max eq. 10 T
  int threat_obstacle = -1;             ///< index of the most threatening obstacle
  ThreatLevel threat_level = ThreatLevel::kNone;
  bool escape_active = false;
  double escape_velocity = 0.0;         ///< [m/s]
  double min_clearance = 0.0;           ///< [m] chosen trajectory's footprint clearance
  DynamicWindow window;
  int n_samples = 0;
  int n_admissible = 0;
  int n_rejected = 0;                   ///< rejected by collision
  int n_pruned = 0;                     ///< scoring stopped early
  // publish_samples only: every sample (n_samples x steps poses) and its total cost (-1 rejected).
  std::vector<TrajPose> samples;
  std::vector<double> sample_costs;
  int steps = 0;
};

}  // namespace orchard_plugins
