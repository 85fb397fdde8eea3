// The blocked-path test (path_check.h, ImprovedAStar::checkPath): an object next to the path
// where the robot does not fit past blocks the path; one it fits past with the planner's
// clearance does not; the robot's own neighbourhood, off-map points and bad input do not.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "orchard_plugins/improved_astar.h"
#include "orchard_plugins/path_check.h"

using namespace orchard_plugins;

namespace {
// A 10 m x 4 m map of 0.05 m cells, a straight path along y = 2 from x = 0.5 to 9.5, and a
// lethal disc of radius r at (5, 2 + offset).
struct Scene {
  int w = 200, h = 80;
  double res = 0.05;
  std::vector<std::uint8_t> cells;
  std::vector<double> path;
  Scene(double offset, double r) : cells(static_cast<std::size_t>(w * h), 0) {
    for (int iy = 0; iy < h; ++iy)
      for (int ix = 0; ix < w; ++ix) {
        const double x = (ix + 0.5) * res, y = (iy + 0.5) * res;
        if (std::hypot(x - 5.0, y - 2.0 - offset) <= r) cells[static_cast<std::size_t>(iy * w + ix)] = cost::kLethal;
      }
    for (double x = 0.5; x <= 9.5 + 1e-9; x += 0.05) {
      path.push_back(x);
      path.push_back(2.0);
      path.push_back(0.0);
    }
  }
  GridView grid() const { return GridView(cells.data(), w, h, res, 0.0, 0.0); }
  std::size_t n() const { return path.size() / 3; }
};
}  // namespace

TEST(PathCheck, ObjectBesideThePathWithinTheClearanceBlocks) {
  // The disc's surface is 0.2 m from the path: the 0.25 m half-width robot does not fit past it.
  Scene s(0.4, 0.2);
  DistanceField df;
  df.update(s.grid());
  const PathCheckResult r = checkPathClearance(df, s.path.data(), s.n(), 1.0, 2.0, 0.4, 20.0, 0.3);
  EXPECT_TRUE(r.blocked);
  EXPECT_NEAR(r.blocked_x, 5.0, 0.3);  // where the path passes the object
  EXPECT_NEAR(r.blocked_s, 4.0, 0.3);  // from the robot's nearest pose (x = 1)
  EXPECT_LT(r.min_clearance, 0.3);
}

TEST(PathCheck, ObjectTheRobotFitsPastDoesNotBlock) {
  // Surface 0.4 m from the path: 0.15 m beyond the half width.
  Scene s(0.6, 0.2);
  DistanceField df;
  df.update(s.grid());
  const PathCheckResult r = checkPathClearance(df, s.path.data(), s.n(), 1.0, 2.0, 0.4, 20.0, 0.3);
  EXPECT_FALSE(r.blocked);
  EXPECT_GT(r.min_clearance, 0.35);
  EXPECT_GT(r.checked, 100u);
}

TEST(PathCheck, OnlyTheStretchAheadIsChecked) {
  Scene s(0.4, 0.2);
  DistanceField df;
  df.update(s.grid());
  // Robot past the object: behind it is not checked.
  EXPECT_FALSE(checkPathClearance(df, s.path.data(), s.n(), 6.5, 2.0, 0.4, 20.0, 0.3).blocked);
  // Robot at the object: its own neighbourhood (skip) is not checked.
  EXPECT_FALSE(checkPathClearance(df, s.path.data(), s.n(), 5.0, 2.0, 0.8, 20.0, 0.3).blocked);
  // A check shorter than the way to the object does not reach it.
  EXPECT_FALSE(checkPathClearance(df, s.path.data(), s.n(), 1.0, 2.0, 0.4, 2.0, 0.3).blocked);
}

TEST(PathCheck, BadInputIsNotBlocked) {
  Scene s(0.0, 0.2);
  DistanceField df;
  EXPECT_FALSE(checkPathClearance(df, s.path.data(), s.n(), 1.0, 2.0, 0.4, 20.0, 0.3).blocked);  // no field
  df.update(s.grid());
  EXPECT_FALSE(checkPathClearance(df, nullptr, 5, 1.0, 2.0, 0.4, 20.0, 0.3).blocked);
  EXPECT_FALSE(checkPathClearance(df, s.path.data(), s.n(), NAN, 2.0, 0.4, 20.0, 0.3).blocked);
  EXPECT_FALSE(checkPathClearance(df, s.path.data(), s.n(), 1.0, 2.0, 0.4, NAN, 0.3).blocked);
  // Off the map: free.
  std::vector<double> off = {20.0, 20.0, 0.0, 30.0, 20.0, 0.0};
  EXPECT_FALSE(checkPathClearance(df, off.data(), 2, 20.0, 20.0, 0.0, 20.0, 0.3).blocked);
  // NaN poses are skipped, the rest still checked.
  std::vector<double> p = s.path;
  p[3 * 10] = NAN;
  EXPECT_TRUE(checkPathClearance(df, p.data(), s.n(), 1.0, 2.0, 0.4, 20.0, 0.3).blocked);
}

TEST(PathCheck, PlannerChecksWithItsOwnClearance) {
  // Surface 0.27 m from the path: blocked for the improved planner (0.3 m), not for the
  // traditional one (only a lethal cell on the path blocks it).
  Scene s(0.47, 0.2);
  ImprovedAStar improved;
  ImprovedAStar traditional(AStarParams::preset("traditional"));
  EXPECT_TRUE(improved.checkPath(s.grid(), s.path.data(), s.n(), 1.0, 2.0, 0.4, 20.0).blocked);
  EXPECT_FALSE(traditional.checkPath(s.grid(), s.path.data(), s.n(), 1.0, 2.0, 0.4, 20.0).blocked);
  // An object on the path blocks both.
  Scene on(0.0, 0.2);
  EXPECT_TRUE(traditional.checkPath(on.grid(), on.path.data(), on.n(), 1.0, 2.0, 0.4, 20.0).blocked);
  // And a plan the improved planner makes around an object it fits past is not blocked.
  Scene side(0.75, 0.2);
  const PlanResult pr = improved.plan(side.grid(), Pose2D(0.5, 2.0, 0.0), Pose2D(9.5, 2.0, 0.0));
  ASSERT_TRUE(pr.ok()) << pr.message;
  std::vector<double> flat;
  for (const Pose2D& q : pr.poses) {
    flat.push_back(q.x);
    flat.push_back(q.y);
    flat.push_back(q.yaw);
  }
  EXPECT_FALSE(improved.checkPath(side.grid(), flat.data(), pr.poses.size(), 0.5, 2.0, 0.4, 20.0).blocked);
}
