// Path projection, lateral error, rolling sub-goal, local goal, re-plan trigger, goal checks.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "orchard_plugins/fusion.h"

using namespace orchard_plugins;

namespace {
GlobalPath lPath() {
  // (0,0) -> (4,0) -> (4,4): 8 m, a left turn at (4, 0).
  std::vector<Pose2D> p;
  for (int i = 0; i <= 8; ++i) p.emplace_back(0.5 * i, 0.0, 0.0);
  for (int i = 1; i <= 8; ++i) p.emplace_back(4.0, 0.5 * i, M_PI / 2);
  GlobalPath g;
  g.set(p);
  return g;
}
}  // namespace

TEST(GlobalPath, ArcLengthAndInterpolation) {
  const GlobalPath g = lPath();
  EXPECT_EQ(g.size(), 17u);
  EXPECT_DOUBLE_EQ(g.length(), 8.0);
  const PathPoint a = g.at(5.0);
  EXPECT_NEAR(a.x, 4.0, 1e-12);
  EXPECT_NEAR(a.y, 1.0, 1e-12);
  EXPECT_NEAR(a.tangent_yaw, M_PI / 2, 1e-12);
  EXPECT_NEAR(g.at(-3.0).x, 0.0, 1e-12);  // clamped
  EXPECT_NEAR(g.at(99.0).y, 4.0, 1e-12);
  EXPECT_NEAR(g.goal().yaw, M_PI / 2, 1e-12);
}

TEST(GlobalPath, ProjectionAndSignedLateralError) {
  const GlobalPath g = lPath();
  PathProjection p = g.project(1.3, 0.25);  // left of the first leg
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.s, 1.3, 1e-12);
  EXPECT_NEAR(p.lateral_error, 0.25, 1e-12);
  EXPECT_NEAR(p.tangent_yaw, 0.0, 1e-12);
  p = g.project(1.3, -0.4);  // right
  EXPECT_NEAR(p.lateral_error, -0.4, 1e-12);
  p = g.project(4.3, 2.0);  // right of the second leg (heading +y)
  EXPECT_NEAR(p.s, 6.0, 1e-12);
  EXPECT_NEAR(p.lateral_error, -0.3, 1e-12);
  EXPECT_FALSE(g.project(std::nan(""), 0.0).valid);
}

TEST(GlobalPath, WindowedProjectionDoesNotJumpAcrossALoop) {
  // Out along y = 0 and back along y = 0.4: the nearest point from (2, 0.25) is on the return
  // leg, but a robot known to be near s = 2 stays on the outbound leg.
  std::vector<Pose2D> p;
  for (int i = 0; i <= 10; ++i) p.emplace_back(0.5 * i, 0.0, 0.0);
  for (int i = 0; i <= 10; ++i) p.emplace_back(5.0 - 0.5 * i, 0.4, M_PI);
  GlobalPath g;
  g.set(p);
  EXPECT_GT(g.project(2.0, 0.25).s, 5.0);
  const PathProjection w = g.project(2.0, 0.25, 2.0, 1.0, 3.0);
  EXPECT_NEAR(w.s, 2.0, 1e-12);
  EXPECT_NEAR(w.lateral_error, 0.25, 1e-12);
}

TEST(GlobalPath, NonFiniteAndDuplicatePosesAreDropped) {
  const double raw[] = {0, 0, 0, 0, 0, 0, std::nan(""), 1, 0, 1, 0, 0, 2, 0, std::nan("")};
  GlobalPath g;
  g.set(raw, 5);
  EXPECT_EQ(g.size(), 3u);
  EXPECT_EQ(g.droppedPoses(), 1u);
  EXPECT_DOUBLE_EQ(g.length(), 2.0);
  EXPECT_NEAR(g.goal().yaw, 0.0, 1e-12);  // NaN goal yaw: the last segment's direction
  g.set(raw, 0);
  EXPECT_TRUE(g.empty());
  EXPECT_FALSE(g.project(0, 0).valid);
}

TEST(RollingSubGoal, LookaheadAheadOfTheProjectionNeverBack) {
  const GlobalPath g = lPath();
  RollingSubGoal sg;
  PathPoint p = sg.update(g, g.project(1.0, 0.1), 0.5);
  EXPECT_NEAR(p.x, 1.5, 1e-12);
  p = sg.update(g, g.project(0.5, 0.1), 0.5);  // pushed back: the sub-goal stays
  EXPECT_NEAR(p.x, 1.5, 1e-12);
  p = sg.update(g, g.project(3.8, 0.0), 0.5);  // around the corner
  EXPECT_NEAR(p.x, 4.0, 1e-12);
  EXPECT_NEAR(p.y, 0.3, 1e-12);
  p = sg.update(g, g.project(4.0, 3.9), 0.5);  // clamped to the goal
  EXPECT_NEAR(p.y, 4.0, 1e-12);
  sg.reset();
  EXPECT_NEAR(sg.update(g, g.project(0.0, 0.0), 0.5).x, 0.5, 1e-12);
}

TEST(Fusion, LocalGoalAtTheEndOfTheWindow) {
  const GlobalPath g = lPath();
  std::vector<std::uint8_t> cells(80 * 80, 0);
  const GridView grid(cells.data(), 80, 80, 0.05, -1.0, -2.0);  // x -1..3, y -2..2
  const PathPoint lg = localGoalInWindow(g, g.project(0.2, 0.0), grid, 0.3);
  EXPECT_NEAR(lg.x, 2.5, 1e-12);  // last path vertex with x <= 3 - 0.3
  EXPECT_NEAR(lg.y, 0.0, 1e-12);
}

TEST(Fusion, ReplanTriggerAndGoalChecks) {
  const GlobalPath g = lPath();
  FusionParams f;  // replan_lateral_error 0.3
  EXPECT_FALSE(replanNeeded(g.project(1.0, 0.29), f));
  EXPECT_TRUE(replanNeeded(g.project(1.0, 0.31), f));
  EXPECT_TRUE(replanNeeded(g.project(1.0, -0.31), f));
  EXPECT_NEAR(remainingLength(g, g.project(4.0, 1.0)), 3.0, 1e-12);
  const Pose2D goal(4.0, 4.0, M_PI / 2);
  EXPECT_TRUE(goalReached(Pose2D(4.1, 3.9, M_PI / 2 + 0.2), goal, 0.2, 0.3));
  EXPECT_FALSE(goalReached(Pose2D(4.1, 3.9, M_PI / 2 + 0.4), goal, 0.2, 0.3));
  EXPECT_TRUE(xyGoalReached(Pose2D(4.1, 3.9, 0.0), goal, 0.2));
  EXPECT_FALSE(xyGoalReached(Pose2D(4.3, 3.9, M_PI / 2), goal, 0.2));
  EXPECT_FALSE(goalReached(Pose2D(std::nan(""), 4.0, 0.0), goal, 0.2, 0.3));
  EXPECT_EQ(f.validate(), "");
  f.lookahead = 0.0;
  EXPECT_NE(f.validate(), "");
}
