// The planner: window limits, eq. 2 rollouts, presets, eq. 10 and its hysteresis, escape
// velocity, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "orchard_plugins/improved_dwa.h"

#include "dwa_test_scene.h"

using namespace orchard_plugins;
using orchard_plugins::test_support::Scene;


TEST(ImprovedDWA, CommandStaysInsideTheDynamicWindowAndSpeedLimits) {
  Scene s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uv(0.0, 0.5), uw(-1.0, 1.0), uy(-0.2, 0.2), uyaw(-0.6, 0.6);
  for (const char* preset : {"traditional", "improved"}) {
    DWAParams p;
    ASSERT_TRUE(DWAParams::preset(preset, p));
    p.use_rotate_in_place = false;  // rotation commands v = slowest reachable, also in the window
    ImprovedDWA dwa(p);
    for (int i = 0; i < 200; ++i) {
      const double v = uv(rng), w = uw(rng);
      dwa.reset();  // independent states (no stall timer: the escape window is meant to leave it)
      DWAResult r;
      dwa.compute(s.grid, Pose2D(0.0, uy(rng), uyaw(rng)), v, w, s.path.data(), s.n(), s.none, r);
      ASSERT_NE(r.mode, DWAMode::kNoValidCommand) << r.reason;
      ASSERT_NE(r.mode, DWAMode::kEscape);
      const DynamicWindow win = dynamicWindow(v, w, p.limits(), p.controller_period);
      EXPECT_TRUE(win.contains(r.v, r.w)) << preset << " v " << v << " w " << w << " -> " << r.v << ", " << r.w;
      EXPECT_LE(std::fabs(r.v - v), p.acc_lim_x * p.controller_period + 1e-9);
      EXPECT_LE(std::fabs(r.w - w), p.acc_lim_theta * p.controller_period + 1e-9);
      EXPECT_LE(r.v, p.max_vel_x + 1e-12);
      EXPECT_GE(r.v, p.min_vel_x - 1e-12);
      EXPECT_LE(std::fabs(r.w), p.max_vel_theta + 1e-12);
      // Normal samples never exceed the operating speed unless the window forces it.
      EXPECT_LE(r.v, std::max(p.target_vel_x, win.v_min) + 1e-12);
    }
  }
}

TEST(ImprovedDWA, ChosenRolloutIsEq2) {
  Scene s;
  ImprovedDWA dwa;
  DWAResult r;
  const Pose2D start(0.1, 0.05, 0.2);
  dwa.compute(s.grid, start, 0.3, 0.1, s.path.data(), s.n(), s.none, r);
  ASSERT_EQ(r.trajectory.size(), 21u);  // current pose + sim_time / sim_granularity poses
  Pose2D q = start;
  EXPECT_DOUBLE_EQ(r.trajectory[0].x, start.x);
  for (std::size_t k = 1; k < r.trajectory.size(); ++k) {
    q = propagate(q, r.v, r.w, 0.1);
    EXPECT_NEAR(r.trajectory[k].x, q.x, 1e-9);
    EXPECT_NEAR(r.trajectory[k].y, q.y, 1e-9);
    EXPECT_NEAR(normalizeAngle(r.trajectory[k].yaw - q.yaw), 0.0, 1e-9);
    EXPECT_NEAR(r.trajectory[k].c, std::cos(q.yaw), 1e-9);
  }
  EXPECT_EQ(r.n_samples, 20 * 41);
  EXPECT_EQ(r.scores.size(), 5u);
  double total = 0.0;
  for (const ScoreTerm& t : r.scores) total += t.weighted;
  EXPECT_NEAR(total, r.total_cost, 1e-9);
}

TEST(ImprovedDWA, PresetsDifferOnlyInTheSwitches) {
  DWAParams imp, trad;
  ASSERT_TRUE(DWAParams::preset("improved", imp));
  ASSERT_TRUE(DWAParams::preset("traditional", trad));
  EXPECT_FALSE(DWAParams::preset("nope", trad) );
  ASSERT_TRUE(DWAParams::preset("traditional", trad));
  EXPECT_TRUE(imp.use_conflict_cone && imp.use_lateral_braking && imp.use_window_expansion);
  EXPECT_FALSE(trad.use_conflict_cone || trad.use_lateral_braking || trad.use_window_expansion ||
               trad.use_rolling_subgoal || trad.use_path_alignment || trad.use_rotate_in_place ||
               trad.use_replan_trigger);
  EXPECT_EQ(trad.vx_samples, imp.vx_samples);
  EXPECT_EQ(trad.heading_weight, imp.heading_weight);
  EXPECT_EQ(imp.validate(), "");
  EXPECT_EQ(trad.validate(), "");
}

TEST(ImprovedDWA, LateralThreatEq10) {
  ImprovedDWA dwa;
  const Pose2D robot(0.0, 0.0, 0.0);
  // Crosser 1.5 m ahead, 0.9 m left, moving right at 0.2 m/s, radius 0.2:
  // d_lat = 0.9 - 0.25 - 0.2 = 0.45; T = 1.0 * 0.2 / 0.45.
  const Obstacle o(1.5, 0.9, 0.0, -0.2, 0.2);
  EXPECT_NEAR(dwa.lateralThreat(robot, 0.3, o), 0.2 / 0.45, 1e-12);
  // Moving away, standing still, behind the robot or beyond threat_range: no threat.
  EXPECT_EQ(dwa.lateralThreat(robot, 0.3, Obstacle(1.5, 0.9, 0.0, 0.2, 0.2)), 0.0);
  EXPECT_EQ(dwa.lateralThreat(robot, 0.3, Obstacle(1.5, 0.9, 0.0, 0.0, 0.2)), 0.0);
  EXPECT_EQ(dwa.lateralThreat(robot, 0.3, Obstacle(-1.5, 0.9, 0.0, -0.2, 0.2)), 0.0);
  EXPECT_EQ(dwa.lateralThreat(robot, 0.3, Obstacle(3.5, 0.9, 0.0, -0.2, 0.2)), 0.0);
  // Not on a collision course: crossing 1.5 m ahead, but fast enough to be gone (1.0 m/s).
  EXPECT_EQ(dwa.lateralThreat(robot, 0.3, Obstacle(1.5, 0.9, 0.0, -1.0, 0.2)), 0.0);
  // Rotated robot: the same geometry in its frame gives the same T.
  const double a = 0.7, c = std::cos(a), s = std::sin(a);
  const Obstacle r(c * 1.5 - s * 0.9, s * 1.5 + c * 0.9, 0.2 * s, -0.2 * c, 0.2);
  EXPECT_NEAR(dwa.lateralThreat(Pose2D(0, 0, a), 0.3, r), 0.2 / 0.45, 1e-12);
}

TEST(ImprovedDWA, StandingObjectWithTrackerNoiseIsNoLateralThreat) {
  // A parked bin 1.5 m ahead next to the path whose track carries the tracker's velocity noise
  // (0.05 m/s sideways, below moving_speed_min 0.1 m/s): the d_lat floor alone would make
  // T = 0.05 / 0.05 = 1 (an emergency stop, forever). It is a static obstacle: T = 0.
  Scene s;
  ImprovedDWA dwa;
  const Obstacle bin(1.5, 0.35, 0.0, -0.05, 0.17);
  EXPECT_EQ(dwa.lateralThreat(Pose2D(0, 0, 0), 0.3, bin), 0.0);
  std::vector<Obstacle> obs{bin};
  for (int k = 0; k < 5; ++k) {
    DWAResult r;
    dwa.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), obs, r);
    ASSERT_NE(r.mode, DWAMode::kStop) << k << ": " << r.reason;
    ASSERT_EQ(r.threat, 0.0);
  }
  // Walking at 0.2 m/s it is a threat again.
  EXPECT_GT(dwa.lateralThreat(Pose2D(0, 0, 0), 0.3, Obstacle(1.5, 0.6, 0.0, -0.2, 0.17)), 0.0);
}

TEST(ImprovedDWA, WarnThenStopWithHysteresis) {
  Scene s;
  DWAParams p;  // warn 0.25 / 0.15, stop 0.6 / 0.4, hold 0.5 s
  ImprovedDWA dwa(p);
  auto step = [&](double lateral) {
    // A crosser 1.0 m ahead approaching at 0.2 m/s with the given lateral position.
    std::vector<Obstacle> obs{Obstacle(1.0, lateral, 0.0, -0.2, 0.2)};
    DWAResult r;
    dwa.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), obs, r);
    return r;
  };
  // T = 0.2 / (y - 0.45): y = 1.5 -> 0.19 (normal), 1.2 -> 0.27 (warn), 0.75 -> 0.67 (stop).
  EXPECT_EQ(step(1.5).mode, DWAMode::kNormal);
  DWAResult r = step(1.2);
  EXPECT_EQ(r.mode, DWAMode::kWarn);
  EXPECT_LE(r.v, 0.3);
  r = step(0.75);
  EXPECT_EQ(r.mode, DWAMode::kStop);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.w, 0.0);
  // T falls to 0.44 (> stop_off 0.4): stays stopped.
  EXPECT_EQ(step(0.9).mode, DWAMode::kStop);
  // An emergency stop holds while the threat lasts (T = 0.27: still a warning).
  for (int k = 0; k < 20; ++k) ASSERT_EQ(step(1.2).mode, DWAMode::kStop) << k;
  // The threat is gone (y = 2.0: no collision course within threat_horizon): the level, which
  // has already stepped down to warn during the 2 s above, drops to none after at most one
  // hold time (0.5 s) and the robot drives on.
  int cycles = 0;
  DWAResult last;
  while ((last = step(2.0)).mode == DWAMode::kStop && cycles < 100) ++cycles;
  EXPECT_LE(cycles, 5);
  EXPECT_EQ(last.mode, DWAMode::kNormal);
  EXPECT_GT(last.v, 0.0);
  dwa.reset();
  EXPECT_EQ(step(1.5).mode, DWAMode::kNormal);
}

TEST(ImprovedDWA, EscapeVelocityFromRemainingPathAndBrakingDistance) {
  ImprovedDWA dwa;  // acc 0.5, braking distance 0.05, floor 0.05
  EXPECT_NEAR(dwa.escapeVelocity(10.0), std::sqrt(2 * 0.5 * 0.05), 1e-12);
  EXPECT_NEAR(dwa.escapeVelocity(0.02), std::sqrt(2 * 0.5 * 0.02), 1e-12);
  EXPECT_NEAR(dwa.escapeVelocity(0.0), 0.05, 1e-12);
}

TEST(ImprovedDWA, BadInputIsASafeStopWithAReason) {
  Scene s;
  ImprovedDWA dwa;
  DWAResult r;
  auto expectStop = [&](const char* what) {
    EXPECT_EQ(r.mode, DWAMode::kNoValidCommand) << what;
    EXPECT_EQ(r.v, 0.0) << what;
    EXPECT_EQ(r.w, 0.0) << what;
    EXPECT_FALSE(r.reason.empty()) << what;
  };
  dwa.compute(s.grid, Pose2D(std::nan(""), 0, 0), 0.3, 0, s.path.data(), s.n(), s.none, r);
  expectStop("nan pose");
  dwa.compute(s.grid, Pose2D(0, 0, INFINITY), 0.3, 0, s.path.data(), s.n(), s.none, r);
  expectStop("inf yaw");
  dwa.compute(s.grid, Pose2D(0, 0, 0), std::nan(""), 0, s.path.data(), s.n(), s.none, r);
  expectStop("nan velocity");
  dwa.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0, nullptr, 0, s.none, r);
  expectStop("empty path");
  EXPECT_NE(r.reason.find("empty global path"), std::string::npos);
  dwa.compute(GridView(), Pose2D(0, 0, 0), 0.3, 0, s.path.data(), s.n(), s.none, r);
  expectStop("no costmap");
  // Robot already in collision: a lethal cell under the footprint, at the centre of a covering
  // circle (deeper than unwedge_depth past contact).
  s.cells[s.grid.index(43, 42)] = cost::kLethal;
  dwa.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0, s.path.data(), s.n(), s.none, r);
  expectStop("in collision");
  EXPECT_NE(r.reason.find("collision"), std::string::npos);
  s.cells[s.grid.index(43, 42)] = 0;
  // NaN obstacles are ignored, not fatal.
  std::vector<Obstacle> nan_obs{Obstacle(std::nan(""), 0, 0, 0, 0.2)};
  dwa.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0, s.path.data(), s.n(), nan_obs, r);
  EXPECT_EQ(r.mode, DWAMode::kNormal);
}

TEST(ImprovedDWA, InvalidParametersAreReportedEveryCycle) {
  Scene s;
  for (int which = 0; which < 4; ++which) {
    DWAParams p;
    if (which == 0) p.vx_samples = 0;                      // zero samples
    if (which == 1) p.min_vel_x = 0.8;                     // min > max
    if (which == 2) p.threat_stop_on = 0.1;                // stop below warn
    if (which == 3) p.sim_granularity = -0.1;
    ImprovedDWA dwa(p);
    EXPECT_NE(p.validate(), "");
    DWAResult r;
    dwa.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0, s.path.data(), s.n(), s.none, r);
    EXPECT_EQ(r.mode, DWAMode::kNoValidCommand);
    EXPECT_EQ(r.v, 0.0);
    EXPECT_NE(r.reason.find("invalid parameters"), std::string::npos) << r.reason;
  }
}

TEST(ImprovedDWA, NoAdmissibleSampleWithoutExpansionIsAStop) {
  Scene s;
  DWAParams p;
  ASSERT_TRUE(DWAParams::preset("traditional", p));
  ImprovedDWA dwa(p);
  // A wall 0.1 m in front of the robot's nose and the robot at full speed: every sample of the
  // window (v >= 0.45) hits it.
  for (int y = 0; y < 80; ++y) s.cells[s.grid.index(48, y)] = cost::kLethal;  // x = 0.4..0.45
  DWAResult r;
  dwa.compute(s.grid, Pose2D(0, 0, 0), 0.5, 0, s.path.data(), s.n(), s.none, r);
  EXPECT_EQ(r.mode, DWAMode::kNoValidCommand);
  EXPECT_EQ(r.n_admissible, 0);
  EXPECT_EQ(r.n_rejected, r.n_samples);
  EXPECT_EQ(r.v, 0.0);
}

namespace {
// A lethal wall along x beside the robot at the origin (heading +x, path along y = 0): the cell
// row `iy` (centre y = -2 + 0.05 iy + 0.025).
void wall(Scene& s, int iy) {
  for (int ix = 0; ix < 80; ++ix) s.cells[s.grid.index(ix, iy)] = cost::kLethal;
}
}  // namespace

TEST(DWAWedged, InsideThePaddingTheRobotMovesOutOrAlongNeverDeeper) {
  // Wall cells at y = -0.275: the right covering circles (y = -0.125, radius 0.16) are 0.01 m
  // past contact with the cell centres, inside the 0.02 m padding. Every rollout's first pose
  // is as deep: without unwedging no sample is admissible and the robot would stand there.
  Scene s;
  wall(s, 34);
  ImprovedDWA dwa;
  ASSERT_GT(dwa.params().unwedge_depth, 0.0);
  DWAResult r;
  dwa.compute(s.grid, Pose2D(0, 0, 0), 0.0, 0, s.path.data(), s.n(), s.none, r);
  EXPECT_NE(r.mode, DWAMode::kNoValidCommand) << r.reason;
  EXPECT_GT(r.v, 0.0) << r.reason;
  ASSERT_FALSE(r.trajectory.empty());
  // Along or away from the wall, never toward it: the chosen rollout keeps y >= the start's.
  for (const auto& q : r.trajectory) EXPECT_GE(q.y, -1e-3);
  DWAParams strict;
  strict.unwedge_depth = 0.0;
  ImprovedDWA stays(strict);
  stays.compute(s.grid, Pose2D(0, 0, 0), 0.0, 0, s.path.data(), s.n(), s.none, r);
  EXPECT_EQ(r.mode, DWAMode::kNoValidCommand);
  EXPECT_EQ(r.v, 0.0);
  // Deeper than unwedge_depth (the wall 0.1 m further in): in collision, a stop.
  Scene deep;
  wall(deep, 36);
  dwa.reset();
  dwa.compute(deep.grid, Pose2D(0, 0, 0), 0.0, 0, deep.path.data(), deep.n(), deep.none, r);
  EXPECT_EQ(r.mode, DWAMode::kNoValidCommand);
  EXPECT_NE(r.reason.find("already in collision"), std::string::npos) << r.reason;
  // The traditional preset keeps the padding for every pose.
  DWAParams trad;
  ASSERT_TRUE(DWAParams::preset("traditional", trad));
  EXPECT_EQ(trad.unwedge_depth, 0.0);
}
