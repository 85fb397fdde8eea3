// Moving obstacles beyond the rollout: the terminal check (stop or drive on must stay clear of a
// crosser after the rollout's horizon), passing ahead when stopping is in its way, and no
// rotation on the spot next to a moving track.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "orchard_plugins/improved_dwa.h"

#include "dwa_test_scene.h"

using namespace orchard_plugins;
using orchard_plugins::test_support::Scene;

namespace {

DWAParams improvedNoThreat() {
  DWAParams p;
  // Isolate the sampler's own checks from eq. 10's stop logic, and keep to straight samples
  // (swerving away from the crosser is a legitimate way out that these cases do not test).
  p.use_lateral_braking = false;
  p.vth_samples = 1;
  p.min_person_clearance = 0.0;  // the terminal check's own rejections, not the person floor's
  return p;
}

// The robot (front at x = 0.3, sides at y = +-0.25) drives at 0.3 m/s along +x; a 0.2 m
// crosser at (x, y) walks toward the robot's corridor at 0.2 m/s (-y).
std::vector<Obstacle> crosser(double x, double y) { return {Obstacle(x, y, 0.0, -0.2, 0.2)}; }

DWAResult once(const DWAParams& p, const std::vector<Obstacle>& obs) {
  Scene s;
  ImprovedDWA dwa(p);
  DWAResult r;
  dwa.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), obs, r);
  return r;
}
}  // namespace

TEST(DWAMovingObstacles, TerminalCheckSlowsDownBeforeTheCrossersLane) {
  // Lane 1.1 m ahead, crosser 0.9 m to the side: every 2 s rollout is clear while it lasts,
  // but the faster ones end in the lane when the crosser arrives; only the slower samples,
  // after which braking stops short of the lane, are admissible.
  const auto obs = crosser(1.1, 0.9);
  DWAParams with = improvedNoThreat();
  DWAParams without = with;
  without.use_terminal_check = false;
  without.use_pass_ahead = false;
  const DWAResult a = once(with, obs), b = once(without, obs);
  EXPECT_EQ(b.n_admissible, b.n_samples);
  EXPECT_GT(a.n_admissible, 0) << a.reason;
  EXPECT_LT(a.n_admissible, b.n_admissible);
  EXPECT_LT(a.v, b.v);
}

TEST(DWAMovingObstacles, BrakingInTheLaneIsNotAdmissible) {
  // Lane 0.7 m ahead, crosser 1.2 m to the side: the robot cannot stop short of the lane any
  // more, and at <= 0.35 m/s it does not clear it in time either. A plain DWA brakes in the lane
  // (its rollouts end before the crosser arrives); with the check nothing is admissible.
  const auto obs = crosser(0.7, 1.2);
  DWAParams p = improvedNoThreat();
  p.use_pass_ahead = false;
  const DWAResult r = once(p, obs);
  EXPECT_EQ(r.n_admissible, 0) << r.reason;
  EXPECT_EQ(r.mode, DWAMode::kNoValidCommand);
  p.use_terminal_check = false;
  EXPECT_EQ(once(p, obs).n_admissible, once(p, obs).n_samples);
}

TEST(DWAMovingObstacles, PassesAheadAboveTheOperatingSpeedWhenStoppingIsInTheWay) {
  const auto obs = crosser(0.7, 1.2);
  DWAParams p = improvedNoThreat();
  const DWAResult r = once(p, obs);
  ASSERT_NE(r.mode, DWAMode::kNoValidCommand) << r.reason;
  EXPECT_GT(r.v, p.target_vel_x) << r.reason;
  EXPECT_NE(r.reason.find("passing ahead"), std::string::npos) << r.reason;
  // The chosen rollout speeds up along its poses (ramped toward max_vel_x at acc_lim_x).
  ASSERT_GE(r.trajectory.size(), 3u);
  const auto step = [&](std::size_t i) {
    return std::hypot(r.trajectory[i + 1].x - r.trajectory[i].x, r.trajectory[i + 1].y - r.trajectory[i].y);
  };
  EXPECT_NEAR(step(0), r.v * p.sim_granularity, 1e-9);
  EXPECT_NEAR(step(r.trajectory.size() - 2), p.max_vel_x * p.sim_granularity, 1e-9);
}

TEST(DWAMovingObstacles, NominalPredictionWhenNoCommandKeepsTheMargins) {
  // Margins so wide that nothing keeps them: the planner still separates commands that clear the
  // crosser's nominal (margin-free) prediction from those that do not, instead of standing in
  // its lane.
  const auto obs = crosser(0.5, 1.2);
  DWAParams p = improvedNoThreat();
  p.obstacle_margin = 1.0;
  const DWAResult r = once(p, obs);
  ASSERT_NE(r.mode, DWAMode::kNoValidCommand) << r.reason;
  EXPECT_NE(r.reason.find("nominal"), std::string::npos) << r.reason;
  EXPECT_GT(r.v, 0.0);  // it keeps moving out of the way rather than standing in the lane
  // Where stopping clears the nominal prediction (lane 0.7 m ahead), that wins: a stop.
  const DWAResult s = once(p, crosser(0.7, 1.2));
  EXPECT_EQ(s.mode, DWAMode::kStop) << s.reason;
  EXPECT_NE(s.reason.find("nominal"), std::string::npos) << s.reason;
}

TEST(DWAMovingObstacles, NoRotationOnTheSpotNextToAMovingTrack) {
  Scene s;
  // Heading error 1.4 rad to the path (above rotate_heading_threshold).
  DWAParams p;
  ImprovedDWA dwa(p);
  DWAResult r;
  std::vector<Obstacle> none;
  dwa.compute(s.grid, Pose2D(0, 0, -1.4), 0.0, 0.0, s.path.data(), s.n(), none, r);
  EXPECT_EQ(r.mode, DWAMode::kRotate);
  dwa.reset();
  std::vector<Obstacle> walker{Obstacle(-1.0, -1.5, 0.3, 0.0, 0.2)};  // 1.8 m away, moving
  dwa.compute(s.grid, Pose2D(0, 0, -1.4), 0.0, 0.0, s.path.data(), s.n(), walker, r);
  EXPECT_NE(r.mode, DWAMode::kRotate) << r.reason;
}

TEST(DWAMovingObstacles, TraditionalPresetHasNeither) {
  DWAParams t;
  ASSERT_TRUE(DWAParams::preset("traditional", t));
  EXPECT_FALSE(t.use_terminal_check);
  EXPECT_FALSE(t.use_pass_ahead);
  DWAParams bad;
  bad.obstacle_margin = -0.1;
  EXPECT_NE(bad.validate().find("obstacle_margin"), std::string::npos);
  bad = DWAParams();
  bad.prediction_margin_rate = std::nan("");
  EXPECT_FALSE(bad.validate().empty());
}
