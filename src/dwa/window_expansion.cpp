#include "orchard_plugins/dwa/window_expansion.h"

#include <algorithm>
#include <cmath>

namespace orchard_plugins {

WindowExpansion::Step WindowExpansion::update(double s, bool threatened, bool no_admissible, const DWAParams& p) {
  Step step;
  if (progress_ref_s_ < 0.0 || s - progress_ref_s_ >= p.escape_progress_distance) {
    progress_ref_s_ = s;
    progress_timer_ = 0.0;
    escapes_since_progress_ = 0;
  } else if (!threatened) {
    progress_timer_ += p.controller_period;  // waiting for a crosser is not a dead-lock
  }
  const bool stalled = progress_timer_ >= p.escape_no_progress_time;
  // Not while a moving obstacle threatens: the escape rollouts are only checked over their
  // braking horizon, which is a static-world argument.
  if (threatened) escape_timer_ = 0.0;
  else if ((no_admissible || stalled) && escape_timer_ <= 0.0) {
    escape_timer_ = p.escape_hold_time;
    progress_timer_ = 0.0;
    ++escapes_since_progress_;
  }
  // A second escape without progress in between: the path is blocked, ask A* for a new one.
  if (escapes_since_progress_ >= 2 && p.use_replan_trigger) step.blocked = true;
  if (escape_timer_ > 0.0) {
    escape_timer_ -= p.controller_period;
    step.active = true;
  }
  return step;
}

double WindowExpansion::escapeVelocity(double remaining, const DWAParams& p) {
  const double d = std::max(0.0, std::min(remaining, p.escape_braking_distance));
  const double v = std::sqrt(2.0 * p.acc_lim_x * d);  // v^2 / 2a <= d
  return std::min(p.max_vel_x, std::max(p.escape_min_vel, v));
}

void WindowExpansion::reset() {
  progress_ref_s_ = -1.0;
  progress_timer_ = 0.0;
  escape_timer_ = 0.0;
  escapes_since_progress_ = 0;
}

}  // namespace orchard_plugins
