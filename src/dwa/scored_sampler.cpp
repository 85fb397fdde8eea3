#include "orchard_plugins/dwa/scored_sampler.h"

#include <algorithm>
#include <cmath>

namespace orchard_plugins {

void ScoredSampler::configure(const DWAParams& p, int steps) {
  params_ = p;
  generator_.configure(p.sim_granularity, steps);
  const std::size_t n_normal = static_cast<std::size_t>(p.vx_samples) * p.vth_samples;
  // Normal samples, then the escape and the pass-ahead candidates (one per angular sample).
  const std::size_t n_total = n_normal + 2 * static_cast<std::size_t>(p.vth_samples);
  buffer_.assign(n_total * static_cast<std::size_t>(steps), TrajPose());
  costs_.assign(n_total, 0.0);
  vs_.reserve(p.vx_samples);
  ws_.reserve(p.vth_samples);
  best_poses_.reserve(steps + 1);

  velocity_.setWeight(p.velocity_weight);
  velocity_.target_vel = p.target_vel_x;
  heading_.setWeight(p.heading_weight);
  heading_.rolling = p.use_rolling_subgoal;
  path_distance_.setWeight(p.use_path_alignment ? p.path_distance_weight : 0.0);
  path_distance_.scale = p.path_distance_scale;
  path_alignment_.setWeight(p.use_path_alignment ? p.path_alignment_weight : 0.0);
  clearance_.setWeight(p.clearance_weight);
  clearance_.use_conflict_cone = p.use_conflict_cone;
  clearance_.clearance_cap = p.clearance_cap;
  clearance_.conflict_angle = p.conflict_angle;
  clearance_.forward_clearance = p.forward_clearance;
  clearance_.closing_gain = p.closing_gain;
  clearance_.lateral_clearance = p.lateral_clearance;
  // Static cost over at least the operating speed's rollout (see ClearanceCritic::common_arc).
  clearance_.common_arc = p.use_conflict_cone ? p.target_vel_x * p.sim_time : 0.0;
  clearance_.terminal_check = p.use_terminal_check;
  clearance_.terminal_horizon = p.threat_horizon;
  clearance_.brake_decel = p.emergency_decel;
  clearance_.commit_time = p.controller_period;
  clearance_.moving_speed_min = p.moving_speed_min;
  clearance_.unwedge_depth = p.unwedge_depth;
  clearance_.trunk_floor = p.min_trunk_clearance;
  clearance_.person_floor = p.min_person_clearance;
  clearance_.moving_margin = p.use_terminal_check ? p.obstacle_margin : 0.0;
  clearance_.moving_margin_rate = p.use_terminal_check ? p.prediction_margin_rate : 0.0;
  best_terms_.resize(critics().size());
}

void ScoredSampler::prepare() {
  for (TrajectoryCritic* c : critics()) c->prepare(ctx_);
}

void ScoredSampler::copySamples(std::size_t n, DWAResult& out) const {
  const std::size_t steps = static_cast<std::size_t>(generator_.steps());
  out.samples.assign(buffer_.begin(), buffer_.begin() + n * steps);
  out.sample_costs.assign(costs_.begin(), costs_.begin() + n);
}

int ScoredSampler::sampleAndScore(double v0, double v1, int nv, double w0, double w1, int nw, SampleKind kind,
                                  DWAResult& out) {
  const DWAParams& p = params_;
  const int steps = generator_.steps();
  const bool escape = kind == SampleKind::kEscape;
  // Pass-ahead candidates: command v1 now and keep accelerating to max_vel_x along the rollout.
  const bool ramp = kind == SampleKind::kPassAhead;
  const double v_end_ramp = std::max(v1, p.max_vel_x);
  TrajectoryGenerator::samples(v0, v1, nv, w0, w1, nw, vs_, ws_);
  // Weights of this pass; escape candidates use the global heading weight and clearance only rejects.
  const std::array<TrajectoryCritic*, 5> critics = this->critics();
  const std::size_t nc = critics.size();
  double wts[8];
  for (std::size_t c = 0; c < nc; ++c) wts[c] = critics[c]->weight();
  clearance_.reject_only = escape;
  if (escape) {
    wts[0] = 0.0;                          // velocity: the escape velocity is fixed
    wts[1] = p.escape_heading_weight;      // heading
    wts[4] = 0.0;                          // clearance rejects only
  }
  const bool prune = !p.publish_samples;
  ctx_.rollout_reach = (ramp ? v_end_ramp : std::max(std::fabs(v0), std::fabs(v1))) * ctx_.horizon;
  const std::size_t n_normal = static_cast<std::size_t>(p.vx_samples) * p.vth_samples;
  const std::size_t base = kind == SampleKind::kNormal
                               ? 0
                               : (escape ? n_normal : n_normal + static_cast<std::size_t>(p.vth_samples));
  double best_cost = 1e300;
  int best = -1;
  int idx = 0;
  Trajectory t;
  t.dt = p.sim_granularity;
  t.n = steps;
  t.escape = escape;
  if (escape) {
    // An escape candidate is re-planned next cycle: it must be clear for one period plus the
    // stop from the escape velocity (its maximum braking distance), not for the full horizon.
    const double need = p.controller_period + v1 / p.acc_lim_x;
    t.n = std::min(steps, std::max(1, static_cast<int>(std::ceil(need / p.sim_granularity - 1e-9))));
  }
  for (double v : vs_) {
    for (double w : ws_) {
      TrajPose* poses = buffer_.data() + (base + idx) * steps;
      generator_.rollout(ctx_.robot, v, w, poses, ramp ? v_end_ramp : v, ramp ? p.acc_lim_x : 0.0);
      t.v = v;
      t.v_end = ramp ? std::min(v_end_ramp, v + p.acc_lim_x * p.sim_granularity * steps) : v;
      t.w = w;
      t.poses = poses;
      t.projected = false;
      double total = 0.0;
      bool rejected = false, pruned = false;
      for (std::size_t c = 0; c < nc; ++c) {
        if (wts[c] == 0.0 && !critics[c]->canReject()) continue;
        const double cost = critics[c]->score(t, ctx_);
        if (cost < 0.0) {
          rejected = true;
          break;
        }
        total += wts[c] * cost;
        if (prune && total >= best_cost) {
          pruned = true;
          break;
        }
      }
      ++out.n_samples;
      if (rejected) {
        ++out.n_rejected;
        costs_[base + idx] = -1.0;
      } else {
        ++out.n_admissible;
        if (pruned) {
          ++out.n_pruned;
          costs_[base + idx] = total;  // a lower bound
        } else {
          costs_[base + idx] = total;
          if (total < best_cost) {
            best_cost = total;
            best = idx;
          }
        }
      }
      ++idx;
    }
  }
  clearance_.reject_only = false;
  if (best < 0) return -1;
  // Full per-term scores of the winner.
  t.poses = buffer_.data() + (base + best) * steps;
  t.v = vs_[best / nw];
  t.v_end = ramp ? std::min(v_end_ramp, t.v + p.acc_lim_x * p.sim_granularity * steps) : t.v;
  t.w = ws_[best % nw];
  t.projected = false;
  clearance_.reject_only = escape;
  for (std::size_t c = 0; c < nc; ++c) {
    const double cost = critics[c]->score(t, ctx_);
    best_terms_[c].name = critics[c]->name();
    best_terms_[c].cost = cost;
    best_terms_[c].weighted = wts[c] * cost;
  }
  out.min_clearance = clearance_.lastMinClearance();
  clearance_.reject_only = false;
  out.total_cost = best_cost;
  out.v = t.v;
  out.w = t.w;
  best_poses_.clear();
  best_poses_.push_back(toTrajPose(ctx_.robot));
  best_poses_.insert(best_poses_.end(), t.poses, t.poses + t.n);
  return best;
}

}  // namespace orchard_plugins
