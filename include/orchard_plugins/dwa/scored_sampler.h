// The DWA's scored sampler: rolls out a grid of (v, w) samples (trajectory_generator.h), scores
// each with the critics (critics/, eq. 8-9), cheap ones first, pruning a sample once its partial
// sum exceeds the best total, and keeps the winner with its per-term scores
// (base_local_planner's SimpleScoredSamplingPlanner). It owns the critics, their per-cycle
// context and the rollout buffers (sized once per parameter set: no allocation in the hot loop).
#pragma once

#include <array>
#include <vector>

#include "orchard_plugins/critics/clearance_critic.h"
#include "orchard_plugins/critics/heading_critic.h"
#include "orchard_plugins/critics/path_alignment_critic.h"
#include "orchard_plugins/critics/path_distance_critic.h"
#include "orchard_plugins/critics/trajectory_critic.h"
#include "orchard_plugins/critics/velocity_critic.h"
#include "orchard_plugins/dwa/params.h"
#include "orchard_plugins/dwa/result.h"
#include "orchard_plugins/dwa/trajectory_generator.h"

namespace orchard_plugins {

/// What a sampling pass samples.
enum class SampleKind {
  kNormal = 0,     ///< constant-speed samples of the window
  kEscape = 1,     ///< escape candidates (escape heading weight, clearance only rejects, braking horizon)
  kPassAhead = 2,  ///< the speed ramps from v1 to max_vel_x at acc_lim_x along the rollout
};

class ScoredSampler {
 public:
  /// The critics' settings, the generator's steps and the buffers of a parameter set (valid).
  void configure(const DWAParams& p, int steps);

  /// The critics' context of this cycle (the caller fills it, then calls prepare()).
  CriticContext& context() { return ctx_; }
  const CriticContext& context() const { return ctx_; }
  /// Once per cycle, after the context is filled: every critic's prepare().
  void prepare();

  /// Rolls out and scores nv x nw samples of [v0, v1] x [w0, w1]; returns the best index or -1.
  /// Counts go to out.n_*; the winner's command, cost, clearance to out.v, w, total_cost, min_clearance.
  int sampleAndScore(double v0, double v1, int nv, double w0, double w1, int nw, SampleKind kind, DWAResult& out);

  ClearanceCritic& clearance() { return clearance_; }
  const ClearanceCritic& clearance() const { return clearance_; }
  const TrajectoryGenerator& generator() const { return generator_; }
  /// The last winner: current pose first, then its rollout; and its per-term scores.
  const std::vector<TrajPose>& bestPoses() const { return best_poses_; }
  const std::vector<ScoreTerm>& bestTerms() const { return best_terms_; }
  /// The first n samples of this cycle (n x steps poses) and their costs (-1 rejected), for display.
  void copySamples(std::size_t n, DWAResult& out) const;

 private:
  /// Scoring order: the cheap terms first so that pruning skips the expensive collision check.
  std::array<TrajectoryCritic*, 5> critics() {
    return {{&velocity_, &heading_, &path_distance_, &path_alignment_, &clearance_}};
  }

  DWAParams params_;
  TrajectoryGenerator generator_;
  HeadingCritic heading_;
  VelocityCritic velocity_;
  PathDistanceCritic path_distance_;
  PathAlignmentCritic path_alignment_;
  ClearanceCritic clearance_;
  CriticContext ctx_;

  std::vector<TrajPose> buffer_;  // all rollouts of a cycle: normal, then escape, then pass-ahead
  std::vector<double> costs_;
  std::vector<double> vs_, ws_;
  std::vector<TrajPose> best_poses_;
  std::vector<ScoreTerm> best_terms_;
};

}  // namespace orchard_plugins
