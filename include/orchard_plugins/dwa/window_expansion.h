// Adaptive window expansion (the escape): without path progress for escape_no_progress_time, or
// with no admissible sample, the window is expanded to escape-velocity candidates for
// escape_hold_time; a second escape without progress in between means the path is blocked.
// The progress reference, the timers and the escape count are this part's state.
#pragma once

#include "orchard_plugins/dwa/params.h"

namespace orchard_plugins {

class WindowExpansion {
 public:
  struct Step {
    bool active = false;   ///< sample the escape candidates this cycle
    bool blocked = false;  ///< two escapes without progress: a new global path is needed
  };

  /// One control period with the robot at arc length `s` on the path. `threatened`: a lateral
  /// threat is raised (waiting for a crosser is no dead-lock, and the escape rollouts, checked
  /// only over their braking horizon, are not for moving obstacles). `no_admissible`: no
  /// sample of the window is admissible.
  Step update(double s, bool threatened, bool no_admissible, const DWAParams& p);
  /// min(max_vel_x, sqrt(2 acc_lim_x min(remaining, escape_braking_distance))), at least escape_min_vel.
  static double escapeVelocity(double remaining_path, const DWAParams& p);
  /// A new path (or a reset): progress and escapes start over.
  void reset();

 private:
  double progress_ref_s_ = -1.0;
  double progress_timer_ = 0.0;     // [s] since the last progress
  double escape_timer_ = 0.0;       // [s] escape remaining
  int escapes_since_progress_ = 0;  // escapes started since the last path progress
};

}  // namespace orchard_plugins
