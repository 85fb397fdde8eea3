// The DWA's obstacle-input stage: malformed obstacles are taken conservatively and reported.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "orchard_plugins/improved_dwa.h"
#include "orchard_plugins/obstacle_input.h"

#include "dwa_test_scene.h"

using namespace orchard_plugins;
using orchard_plugins::test_support::Scene;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

DWAResult once(const std::vector<Obstacle>& obs) {
  Scene s;
  DWAParams p;
  p.use_lateral_braking = false;  // the sampler's clearance alone decides
  ImprovedDWA dwa(p);
  DWAResult r;
  dwa.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), obs, r);
  return r;
}
}  // namespace

TEST(ObstacleInput, WellFormedListIsPassedThroughWithoutACopy) {
  std::vector<Obstacle> in{Obstacle(1, 0, 0.1, 0, 0.2)}, scratch;
  ObstacleInputReport rep;
  EXPECT_EQ(&conditionObstacles(in, scratch, rep), &in);
  EXPECT_TRUE(rep.clean());
  EXPECT_EQ(rep.note(), "");
}

TEST(ObstacleInput, BadVelocityOrRadiusBecomesStaticAtTheLargestPlausibleRadius) {
  std::vector<Obstacle> in{Obstacle(1, 0, kNaN, 0, 0.2), Obstacle(1, 1, 0.3, kInf, 1.5),
                           Obstacle(2, 0, 0, 0, kNaN), Obstacle(2, 1, 0, 0, -0.1),
                           Obstacle(3, 0, 0, 0, kInf), Obstacle(kNaN, 0, 0, 0, 0.2),
                           Obstacle(0, kInf, 0, 0, 0.2), Obstacle(4, 0, 0.1, 0, 0.3)};
  std::vector<Obstacle> scratch;
  ObstacleInputReport rep;
  const auto& out = conditionObstacles(in, scratch, rep);
  EXPECT_EQ(rep.made_static, 5);
  EXPECT_EQ(rep.dropped, 2);
  ASSERT_EQ(out.size(), 6u);
  const double radius[] = {kMaxPlausibleObstacleRadius, 1.5, kMaxPlausibleObstacleRadius,
                           kMaxPlausibleObstacleRadius, kMaxPlausibleObstacleRadius, 0.3};
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_TRUE(out[i].finite()) << i;
    EXPECT_DOUBLE_EQ(out[i].radius, radius[i]) << i;
  }
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(out[i].vx == 0.0 && out[i].vy == 0.0, true) << i;
  EXPECT_DOUBLE_EQ(out[5].vx, 0.1);  // the well-formed one is untouched
  EXPECT_NE(rep.note().find("5 malformed obstacles"), std::string::npos) << rep.note();
  EXPECT_NE(rep.note().find("2 obstacles without a finite position dropped"), std::string::npos);
}

TEST(ObstacleInput, DWABrakesForAMalformedObstacleInItsWayAndSaysSo) {
  // 0.6 m ahead of the robot's front (x = 0.3): a static 0.8 m disc makes it slow down; no
  // obstacle lets it go on. A NaN velocity, or a NaN / infinite / negative radius, used to make
  // the DWA drop the obstacle and act as with none.
  const DWAResult free = once({});
  const DWAResult ref = once({Obstacle(1.7, 0.0, 0.0, 0.0, kMaxPlausibleObstacleRadius)});
  ASSERT_LT(ref.v, free.v);
  for (const Obstacle& bad : {Obstacle(1.7, 0.0, kNaN, 0.0, 0.2), Obstacle(1.7, 0.0, 0.0, -kInf, 0.2),
                              Obstacle(1.7, 0.0, 0.0, 0.0, kNaN), Obstacle(1.7, 0.0, 0.0, 0.0, kInf),
                              Obstacle(1.7, 0.0, 0.0, 0.0, -0.2)}) {
    const DWAResult r = once({bad});
    EXPECT_DOUBLE_EQ(r.v, ref.v);
    EXPECT_DOUBLE_EQ(r.w, ref.w);
    EXPECT_NE(r.reason.find("malformed obstacle"), std::string::npos) << r.reason;
  }
  EXPECT_EQ(ref.reason.find("malformed"), std::string::npos);
}
