// One test per score term, with the arithmetic in comments.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "dwa_test_scene.h"
#include "orchard_plugins/critics/clearance_critic.h"
#include "orchard_plugins/critics/heading_critic.h"
#include "orchard_plugins/critics/path_alignment_critic.h"
#include "orchard_plugins/critics/path_distance_critic.h"
#include "orchard_plugins/critics/trajectory_critic.h"
#include "orchard_plugins/critics/velocity_critic.h"

using namespace orchard_plugins;
using Scene = test_support::CriticScene;

namespace {
TrajPose tp(double x, double y, double yaw) {
  TrajPose p;
  p.x = x;
  p.y = y;
  p.yaw = yaw;
  p.c = std::cos(yaw);
  p.s = std::sin(yaw);
  return p;
}

Trajectory single(const std::vector<TrajPose>& poses, double v = 0.3, double w = 0.0) {
  Trajectory t;
  t.poses = poses.data();
  t.n = static_cast<int>(poses.size());
  t.v = v;
  t.w = w;
  t.dt = 0.1;
  return t;
}
}  // namespace

TEST(Footprint, CirclesCoverTheRectangle) {
  Footprint fp;  // 0.60 x 0.50, pitch <= 0.25: 3 x 2 circles of radius 0.5*hypot(0.2, 0.25)
  fp.build();
  ASSERT_EQ(fp.cx.size(), 6u);
  EXPECT_NEAR(fp.circle_radius, 0.5 * std::hypot(0.2, 0.25), 1e-12);
  EXPECT_NEAR(fp.circumradius, std::hypot(0.3, 0.25), 1e-12);
  std::mt19937 rng(0);
  std::uniform_real_distribution<double> ux(-0.3, 0.3), uy(-0.25, 0.25);
  for (int i = 0; i < 2000; ++i) {
    const double x = ux(rng), y = uy(rng);
    double best = 1e9;
    for (std::size_t j = 0; j < fp.cx.size(); ++j) best = std::min(best, std::hypot(x - fp.cx[j], y - fp.cy[j]));
    EXPECT_LE(best, fp.circle_radius + 1e-12);
  }
  // Exact point-to-rectangle distance: (1, 1) from a robot at the origin heading +x.
  EXPECT_NEAR(fp.distanceTo(tp(0, 0, 0), 1.0, 1.0), std::hypot(0.7, 0.75), 1e-12);
  EXPECT_NEAR(fp.distanceTo(tp(0, 0, M_PI / 2), 1.0, 0.0), 0.75, 1e-12);  // rotated: half width 0.25
  EXPECT_DOUBLE_EQ(fp.distanceTo(tp(0, 0, 0), 0.1, 0.1), 0.0);
}

TEST(HeadingCritic, AngleToTheSubGoalOverPi) {
  Scene s;
  s.prepare();
  s.ctx.sub_goal.x = 2.0;
  s.ctx.sub_goal.y = 1.0;
  HeadingCritic h;
  // End pose (1, 0) heading 0; the sub-goal is at 45 deg: 0.25.
  const std::vector<TrajPose> poses{tp(0.5, 0, 0), tp(1.0, 0, 0)};
  EXPECT_NEAR(h.score(single(poses), s.ctx), 0.25, 1e-12);
  // Rolling: the target is 0.5 m ahead of the end's own projection, (1.5, 0): 0 for yaw 0,
  // 0.5 for yaw pi/2.
  h.rolling = true;
  s.ctx.lookahead = 0.5;
  EXPECT_NEAR(h.score(single(poses), s.ctx), 0.0, 1e-12);
  const std::vector<TrajPose> up{tp(1.0, 0, M_PI / 2)};
  EXPECT_NEAR(h.score(single(up), s.ctx), 0.5, 1e-12);
}

TEST(VelocityCritic, FastestOrTargetSpeed) {
  Scene s;
  s.prepare();
  s.ctx.max_vel_x = 0.5;
  VelocityCritic c;
  const std::vector<TrajPose> poses{tp(0, 0, 0)};
  EXPECT_NEAR(c.score(single(poses, 0.2), s.ctx), 0.6, 1e-12);  // (0.5 - 0.2) / 0.5
  c.target_vel = 0.3;
  EXPECT_NEAR(c.score(single(poses, 0.2), s.ctx), 0.2, 1e-12);  // |0.2 - 0.3| / 0.5
  EXPECT_NEAR(c.score(single(poses, 0.4), s.ctx), 0.2, 1e-12);
}

TEST(PathCritics, DistanceAndTangentAlignment) {
  Scene s;
  s.prepare();
  PathDistanceCritic d;
  d.scale = 0.5;
  PathAlignmentCritic a;
  const std::vector<TrajPose> poses{tp(1.0, 0.25, 0.3)};
  EXPECT_NEAR(d.score(single(poses), s.ctx), 0.5, 1e-12);              // 0.25 / 0.5
  EXPECT_NEAR(a.score(single(poses), s.ctx), 0.3 / (M_PI / 2), 1e-12);  // |0.3 - 0| / (pi/2)
  const std::vector<TrajPose> far{tp(1.0, 2.0, 2.0)};
  EXPECT_DOUBLE_EQ(d.score(single(far), s.ctx), 1.0);  // saturated
  EXPECT_DOUBLE_EQ(a.score(single(far), s.ctx), 1.0);
}

TEST(ClearanceCritic, RejectsACollisionAndScoresTheWorstPose) {
  Scene s;
  s.lethalAt(1.0, 0.0);
  s.prepare();
  ClearanceCritic c;
  c.clearance_cap = 0.6;
  c.prepare(s.ctx);
  // Driving through the lethal cell: rejected.
  std::vector<TrajPose> through;
  for (int k = 1; k <= 10; ++k) through.push_back(tp(0.1 * k, 0.0, 0.0));
  EXPECT_LT(c.score(single(through), s.ctx), 0.0);
  // Stopping 0.3 m short: front at 0.7 - 0.3 = 0.4; the lethal cell centre is 0.025 m beyond
  // x = 1.0 - 0.025 => clearance ~0.275 m (circle approximation: a little less).
  std::vector<TrajPose> stop{tp(0.2, 0.0, 0.0), tp(0.4, 0.0, 0.0)};
  const double cost = c.score(single(stop), s.ctx);
  EXPECT_GT(cost, 0.0);
  EXPECT_LT(cost, 1.0);
  EXPECT_NEAR(c.lastMinClearance(), 0.275, 0.05);
  EXPECT_NEAR(cost, 1.0 - c.lastMinClearance() / 0.6, 1e-9);
  // The start pose itself: clearance = 1.0 - 0.025 - 0.3 - (circle overhang).
  EXPECT_GT(c.staticClearance(tp(0, 0, 0)), 0.6);
}

TEST(ClearanceCritic, ConflictConeIsTolerantToLateralTrunks) {
  Scene s;
  s.lethalAt(0.5, 0.6);  // a trunk beside the robot's path: 0.35 m from its side
  s.prepare();
  std::vector<TrajPose> straight;
  for (int k = 1; k <= 10; ++k) straight.push_back(tp(0.1 * k, 0.0, 0.0));
  ClearanceCritic trad, cone;
  cone.use_conflict_cone = true;
  cone.lateral_clearance = 0.1;
  trad.prepare(s.ctx);
  cone.prepare(s.ctx);
  EXPECT_GT(trad.score(single(straight), s.ctx), 0.2);  // 1 - ~0.3/0.6
  EXPECT_DOUBLE_EQ(cone.score(single(straight), s.ctx), 0.0);  // lateral and > 0.1 m away
}

TEST(ClearanceCritic, ForwardSafetyDistanceGrowsWithClosingSpeed) {
  Scene s;
  s.lethalAt(1.5, 0.0);  // straight ahead
  s.prepare();
  ClearanceCritic cone;
  cone.use_conflict_cone = true;
  cone.forward_clearance = 0.5;
  cone.closing_gain = 1.0;
  cone.prepare(s.ctx);
  const std::vector<TrajPose> poses{tp(0.5, 0.0, 0.0)};
  const double slow = cone.score(single(poses, 0.1), s.ctx);
  const double fast = cone.score(single(poses, 0.5), s.ctx);
  // Clearance ~0.675 m: at 0.1 m/s the range is 0.6 (no cost), at 0.5 m/s it is 1.0 (cost ~0.33).
  EXPECT_DOUBLE_EQ(slow, 0.0);
  EXPECT_NEAR(fast, 1.0 - cone.lastMinClearance() / 1.0, 0.01);  // closing = v cos(bearing)
  EXPECT_GT(fast, 0.25);
}

TEST(ClearanceCritic, MovingObstaclesAreCheckedAtTheSameFutureTime) {
  Scene s;
  s.prepare();
  // The robot drives along y = 0 at 0.5 m/s: at t = k * 0.1 it is at x = 0.05 k.
  std::vector<TrajPose> poses;
  for (int k = 1; k <= 20; ++k) poses.push_back(tp(0.05 * k, 0.0, 0.0));
  // An obstacle crossing x = 0.5 downward at 0.5 m/s, reaching y = 0 at t = 1.0 s: collision.
  s.obstacles = {Obstacle(0.5, 0.5, 0.0, -0.5, 0.1)};
  ClearanceCritic c;
  c.prepare(s.ctx);
  EXPECT_LT(c.score(single(poses, 0.5), s.ctx), 0.0);
  // The same path crossed 2 s later (starting 1 m further up): the robot is long gone, and a
  // frozen snapshot would not have seen it either; it passes x = 0.5 at t = 1 s when the
  // obstacle is still at y = 1.0.
  s.obstacles = {Obstacle(0.5, 1.5, 0.0, -0.5, 0.1)};
  c.prepare(s.ctx);
  EXPECT_GE(c.score(single(poses, 0.5), s.ctx), 0.0);
  // A snapshot check would reject this one (obstacle now on the path), the time-indexed one
  // does not: it moves away at 1 m/s along +y before the robot gets there.
  s.obstacles = {Obstacle(0.8, 0.0, 0.0, 1.0, 0.1)};
  c.prepare(s.ctx);
  EXPECT_GE(c.score(single(poses, 0.5), s.ctx), 0.0);
}

TEST(ClearanceCritic, ASlowRolloutCostsWhatAFastOneDoesOverTheCommonArc) {
  // A trunk 1.1 m ahead, in the forward cone. Over its own 2 s a rollout at 0.05 m/s ends
  // 0.1 m out and sees the trunk at ~0.7 m: beyond its range, no cost; one at 0.3 m/s ends at
  // 0.6 m and pays. Without a common arc the slowest rollout is the cheapest and the DWA slows
  // to a standstill before a trunk its path turns past; continued to the common arc (0.6 m),
  // the slow rollout pays what the fast one does (at its own, lower, closing speed).
  Scene s;
  s.lethalAt(1.1, 0.0);
  s.prepare();
  auto rollout = [](double v, std::vector<TrajPose>& poses) {
    poses.clear();
    for (int k = 1; k <= 20; ++k) poses.push_back(tp(v * 0.1 * k, 0.0, 0.0));
    Trajectory t = single(poses, v);
    t.v_end = v;
    return t;
  };
  std::vector<TrajPose> ps, pf;
  const Trajectory slow = rollout(0.05, ps), fast = rollout(0.3, pf);
  ClearanceCritic horizon, common;
  for (ClearanceCritic* c : {&horizon, &common}) {
    c->use_conflict_cone = true;
    c->prepare(s.ctx);
  }
  common.common_arc = 0.6;
  EXPECT_DOUBLE_EQ(horizon.score(slow, s.ctx), 0.0);
  const double fast_cost = horizon.score(fast, s.ctx);
  EXPECT_GT(fast_cost, 0.2);
  EXPECT_DOUBLE_EQ(common.score(fast, s.ctx), fast_cost);  // already that long: unchanged
  const double slow_cost = common.score(slow, s.ctx);
  EXPECT_GT(slow_cost, 0.5 * fast_cost);
  EXPECT_LT(slow_cost, fast_cost);  // the closing speed's share of the range stays its own
  // Standing still (v 0) and escape scoring (reject only) are not continued.
  std::vector<TrajPose> p0;
  EXPECT_DOUBLE_EQ(common.score(rollout(0.0, p0), s.ctx), 0.0);
}
