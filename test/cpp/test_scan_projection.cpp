// Beam poses of one scan (scan_projection.h): the laser's pose interpolated from the first to
// the last beam, the yaw along the shorter arc across +-pi.
#include <gtest/gtest.h>

#include <cmath>

#include "orchard_plugins/scan_projection.h"

using namespace orchard_plugins;

TEST(ScanProjection, InterpolatesFromTheFirstToTheLastBeam) {
  const auto p = beamPoses(Pose2D(1.0, 2.0, 0.1), Pose2D(1.2, 2.0, 0.4), 4);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_DOUBLE_EQ(p[0].x, 1.0);
  EXPECT_NEAR(p[1].x, 1.0 + 0.2 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(p[3].x, 1.2);
  EXPECT_NEAR(p[2].yaw, 0.3, 1e-12);
  EXPECT_NEAR(p[3].yaw, 0.4, 1e-12);
}

TEST(ScanProjection, TheYawTakesTheShorterArcAcrossPi) {
  const auto p = beamPoses(Pose2D(0, 0, 3.1), Pose2D(0, 0, -3.1), 3);
  ASSERT_EQ(p.size(), 3u);
  // 3.1 -> -3.1 is 0.083 rad through pi, not 6.2 rad back through 0
  EXPECT_NEAR(std::fabs(p[1].yaw), M_PI, 1e-9);
  for (const Pose2D& q : p) EXPECT_GT(std::fabs(q.yaw), 3.0);
}

TEST(ScanProjection, DegenerateCounts) {
  EXPECT_TRUE(beamPoses(Pose2D(), Pose2D(1, 1, 1), 0).empty());
  EXPECT_TRUE(beamPoses(Pose2D(), Pose2D(1, 1, 1), -3).empty());
  const auto one = beamPoses(Pose2D(0.5, 0, 0), Pose2D(1, 1, 1), 1);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_DOUBLE_EQ(one[0].x, 0.5);
  const auto bad = beamPoses(Pose2D(0, 0, 0), Pose2D(std::nan(""), 0, 0), 3);
  EXPECT_TRUE(bad[0].finite());  // beam 0 is the first pose itself
  EXPECT_FALSE(bad[2].finite());
}
